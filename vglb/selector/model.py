"""The visually grounded selector: multi-view RGB-D in, one score per behavior out.

A small 2D CNN encodes each view (RGB-D); its features are lifted with depth, K and the
camera-to-world extrinsics into a world-aligned grid placed on the object's 3D box (a cube on
its longest side, estimated from the views' masks and depth), averaged over the views; a 3D
CNN turns that grid into an object code; one learned key per behavior; the score of behavior
k is cos(code, key_k) / temperature. Arrays only: no simulator is imported here.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from vglb.perception.geometry import MASK_OBJECT, estimate_object_box
from vglb.perception.lift import SCENE_HI, SCENE_LO, Grid, crop, lift


@dataclass
class SelectorConfig:
    n_behaviors: int
    task: str = "grasp"
    feat2d: int = 16          # channels of the 2D encoder's output
    grid: int = 16            # object-centric grid, voxels per axis
    code: int = 64            # object code size
    image_stride: int = 2     # the 2D features (and the depth they are lifted with) are 1/stride size
    margin: float = 0.15      # crop grown by this fraction of the box on each side
    temperature: float = 0.1
    # 0: lift straight onto the object's box (the crop is the grid). N: lift into an N^3 grid
    # over the whole workspace, then resample the crop from it, as the original code does.
    scene_grid: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


# Named configurations: ours (trains on this CPU) and the original code's sizes (NOTES.md:
# 64^3 scene grid, 32^3 object crop).
PRESETS = {"default": {}, "original": {"scene_grid": 64, "grid": 32}}


def preset(name: str, n_behaviors: int, task: str = "grasp") -> SelectorConfig:
    if name not in PRESETS:
        from vglb.errors import VglbError

        raise VglbError(f"unknown selector configuration {name!r}; choose one of: {', '.join(PRESETS)}")
    return SelectorConfig(n_behaviors=n_behaviors, task=task, **PRESETS[name])


class Encoder2D(nn.Module):
    def __init__(self, out: int):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(5, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 32, 3, padding=1), nn.ReLU(),
            nn.Conv2d(32, out, 3, padding=1),
        )

    def forward(self, x):
        return self.net(x)


class Encoder3D(nn.Module):
    def __init__(self, inp: int, code: int, grid: int):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv3d(inp, 32, 3, padding=1), nn.LeakyReLU(0.1),
            nn.Conv3d(32, 64, 4, stride=2, padding=1), nn.BatchNorm3d(64), nn.LeakyReLU(0.1),
            nn.Conv3d(64, 128, 4, stride=2, padding=1), nn.BatchNorm3d(128), nn.LeakyReLU(0.1),
        )
        self.head = nn.Linear(128 * (grid // 4) ** 3, code)

    def forward(self, x):
        return self.head(self.net(x).flatten(1))


class Selector(nn.Module):
    def __init__(self, cfg: SelectorConfig):
        super().__init__()
        self.cfg = cfg
        self.enc2d = Encoder2D(cfg.feat2d)
        self.enc3d = Encoder3D(cfg.feat2d + 1, cfg.code, cfg.grid)
        self.keys = nn.Parameter(torch.randn(cfg.n_behaviors, cfg.code) * 0.1)

    def object_grid(self, rgb, depth, mask, K, extrinsics, box=None) -> torch.Tensor:
        """[C + 1, G, G, G]: lifted features and occupancy on the object's box."""
        c = self.cfg
        if box is None:
            views = [{"depth": d, "mask": m, "K": k, "extrinsics": e} for d, m, k, e in zip(depth, mask, K, extrinsics)]
            box = estimate_object_box(views)
        lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
        centre, half = (lo + hi) / 2, np.full(3, ((hi - lo) / 2).max() * (1 + 2 * c.margin))
        grid = Grid(tuple(centre - half), tuple(centre + half), c.grid)
        if c.scene_grid:
            grid = Grid(SCENE_LO, SCENE_HI, c.scene_grid)
        s = c.image_stride
        rgb_t = torch.as_tensor(np.asarray(rgb)).float().permute(0, 3, 1, 2) / 255.0
        depth_t = torch.as_tensor(np.asarray(depth)).float()
        obj = torch.as_tensor(np.asarray(mask) == MASK_OBJECT)
        x = torch.cat([rgb_t, depth_t[:, None], obj[:, None].float()], 1)
        feats = self.enc2d(x)
        depth_s, obj_s = depth_t[:, ::s, ::s], obj[:, ::s, ::s]
        k = torch.as_tensor(np.asarray(K)).float().clone()
        k[:, :2] /= s  # pixel (u, v) at 1/s size sees what pixel (s u, s v) did
        f, occ = lift(feats, depth_s, k, extrinsics, grid, valid=obj_s)
        g = torch.cat([f, occ[None]], 0)
        if c.scene_grid:  # the object-centric crop, resampled from the scene grid
            g = crop(g, grid, lo, hi, c.grid, margin=c.margin)
        return g

    def code(self, grids: torch.Tensor) -> torch.Tensor:
        return F.normalize(self.enc3d(grids), dim=1)

    def scores(self, code: torch.Tensor) -> torch.Tensor:
        return code @ F.normalize(self.keys, dim=1).T / self.cfg.temperature

    def forward(self, batch: list[dict]) -> torch.Tensor:
        grids = torch.stack([self.object_grid(b["rgb"], b["depth"], b["mask"], b["K"], b["extrinsics"],
                                              b.get("box")) for b in batch])
        return self.scores(self.code(grids))
