"""The visually grounded selector: multi-view RGB-D in, one score per behavior out.

The 3D selector (the paper's): a small 2D CNN encodes each view (RGB-D); its features are
lifted with depth, K and the camera-to-world extrinsics into a world-aligned grid placed on
the object's 3D box (a cube on its longest side, estimated from the views' masks and depth),
averaged over the views; a 3D CNN turns that grid into an object code; one learned key per
behavior; the score of behavior k is cos(code, key_k) / temperature. Optionally a decoder
predicts, from the code's features, the object's occupancy as all the observed views see it
(the original's occupancy self-supervision; its view prediction is not implemented).

The 2D selector (the paper's 2D baseline): the same box projected into each view, a square
RGB-D crop around it resampled to 64 x 64, a 2D CNN per view, the view embeddings averaged
(any number of views), the same keys and loss. Arrays only: no simulator is imported here.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from vglb.errors import ObjectNotSeen, VglbError
from vglb.labels.dataset import VIEW_ARRAYS
from vglb.perception.geometry import MASK_OBJECT, estimate_object_box, oriented_box, unproject
from vglb.perception.lift import SCENE_HI, SCENE_LO, Grid, crop, lift
from vglb.settings import ENCODERS, PRESETS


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
    encoder: str = "3d"       # "3d": lifted grid (the paper's selector); "2d": per-view crops (its baseline)
    crop2d: int = 64          # 2D crops' side, pixels
    aux_occupancy: float = 0.0  # weight of the occupancy self-supervision loss (3d only; 0 = off)
    # Lift into the goal's frame (x from the object to the goal) instead of the world's: what a
    # push will do depends on the object's shape along the push (3d only; a goal per sample).
    goal_frame: bool = False

    def __post_init__(self):
        if self.encoder not in ENCODERS:
            raise VglbError(f"unknown encoder {self.encoder!r}; choose one of: {', '.join(ENCODERS)}")
        if self.encoder == "2d" and self.aux_occupancy:
            raise VglbError("occupancy self-supervision needs the 3d encoder")
        if self.goal_frame and (self.encoder == "2d" or self.aux_occupancy):
            raise VglbError("the goal frame is for the 3d encoder without occupancy self-supervision")

    def to_dict(self) -> dict:
        return asdict(self)


def preset(name: str, n_behaviors: int, task: str = "grasp", **overrides) -> SelectorConfig:
    if name not in PRESETS:
        raise VglbError(f"unknown selector configuration {name!r}; choose one of: {', '.join(PRESETS)}")
    return SelectorConfig(n_behaviors=n_behaviors, task=task, **{**PRESETS[name], **overrides})


def build_selector(cfg: SelectorConfig) -> "SelectorBase":
    return Selector2D(cfg) if cfg.encoder == "2d" else Selector(cfg)


def views_sample(obs: list[dict], goal=None) -> dict:
    """A selector sample from observed views (per-view dicts of VIEW_ARRAYS), with the task's
    goal where the selector may need it (goal-frame selectors do)."""
    sample = {k: np.stack([o[k] for o in obs]) for k in VIEW_ARRAYS}
    sample["goal"] = None if goal is None else np.array(goal, float)
    return sample


def sample_box(sample: dict):
    """The object's world box: given, or estimated from the sample's views (as at test time)."""
    if sample.get("box") is not None:
        return np.asarray(sample["box"][0], float), np.asarray(sample["box"][1], float)
    views = [{"depth": d, "mask": m, "K": k, "extrinsics": e}
             for d, m, k, e in zip(sample["depth"], sample["mask"], sample["K"], sample["extrinsics"])]
    return estimate_object_box(views)


def turn_views(sample: dict, theta: float, centre) -> dict:
    """The same images with the world turned by `theta` degrees about the vertical through
    `centre`: what cameras turned with the object would have seen (lighting aside)."""
    c, s_ = np.cos(np.deg2rad(theta)), np.sin(np.deg2rad(theta))
    M = np.eye(4)
    M[:2, :2] = [[c, -s_], [s_, c]]
    M[:3, 3] = np.asarray(centre) - M[:3, :3] @ np.asarray(centre)
    return {**sample, "extrinsics": np.einsum("ij,vjk->vik", M, np.asarray(sample["extrinsics"], float))}


def goal_frame_sample(sample: dict) -> dict:
    """The sample with the world turned about the vertical through the object so that the
    direction from the object to the task's goal is +x: a push seen as it will be pushed."""
    if sample.get("goal") is None:
        raise VglbError("a goal-frame selector needs the task's goal with each sample")
    # The turn is about the centre of the smallest rectangle holding the seen points on the
    # table: it turns with the scene (a world-aligned box's centre does not), so the frame does
    # not depend on the world's yaw, and it rests on the outline, not on which faces the cameras
    # see (the seen points' centroid moved the frame by a median 4.6 deg, at most 12.5, between
    # the random and unseen cameras on 20 train-xl configs; this centre 0.16 and 1.3).
    points = np.concatenate([unproject(d, k, e, m == MASK_OBJECT).reshape(-1, 3) for d, m, k, e in
                             zip(sample["depth"], sample["mask"], sample["K"], sample["extrinsics"])])
    if not len(points):
        raise ObjectNotSeen("the views do not see the object: no goal frame")
    centre = oriented_box(points)[0]
    d = np.asarray(sample["goal"], float)[:2] - centre[:2]
    turned = turn_views(sample, -np.degrees(np.arctan2(d[1], d[0])), centre)
    turned.pop("box", None)  # the given box was the unturned world's: estimate it again
    return turned


def _image_stack(rgb, depth, mask, device=None) -> tuple:
    """[V, 5, H, W] network input (rgb in [0, 1], depth in m, object mask), depth, object mask."""
    rgb_t = torch.as_tensor(np.asarray(rgb), device=device).float().permute(0, 3, 1, 2) / 255.0
    depth_t = torch.as_tensor(np.asarray(depth), device=device).float()
    obj = torch.as_tensor(np.asarray(mask) == MASK_OBJECT, device=device)
    return torch.cat([rgb_t, depth_t[:, None], obj[:, None].float()], 1), depth_t, obj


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
        """(code before normalisation, the last feature grid [B, 128, G/4, G/4, G/4])."""
        h = self.net(x)
        return self.head(h.flatten(1)), h


class SelectorBase(nn.Module):
    """A batch is a list of samples, each a dict of one object's views: rgb [V, H, W, 3] uint8,
    depth [V, H, W] m, mask [V, H, W], K [V, 3, 3], extrinsics [V, 4, 4] camera-to-world
    (OpenCV), optionally box [2, 3] (otherwise estimated from the views)."""

    def __init__(self, cfg: SelectorConfig):
        super().__init__()
        self.cfg = cfg
        self.keys = nn.Parameter(torch.randn(cfg.n_behaviors, cfg.code) * 0.1)

    def codes(self, batch: list[dict]) -> torch.Tensor:
        """[B, code] unit-length object codes."""
        raise NotImplementedError

    @property
    def device(self) -> torch.device:
        return self.keys.device

    def scores(self, code: torch.Tensor) -> torch.Tensor:
        return code @ F.normalize(self.keys, dim=1).T / self.cfg.temperature

    def forward(self, batch: list[dict]) -> torch.Tensor:
        return self.scores(self.codes(batch))


class Selector(SelectorBase):
    """The 3D selector: lifted features on the object's box, 3D CNN, keys."""

    def __init__(self, cfg: SelectorConfig):
        super().__init__(cfg)
        self.enc2d = Encoder2D(cfg.feat2d)
        self.enc3d = Encoder3D(cfg.feat2d + 1, cfg.code, cfg.grid)
        if cfg.aux_occupancy:  # 128 x (G/4)^3 features back up to G^3 occupancy logits
            self.occupancy_head = nn.Sequential(
                nn.ConvTranspose3d(128, 64, 4, stride=2, padding=1), nn.LeakyReLU(0.1),
                nn.ConvTranspose3d(64, 1, 4, stride=2, padding=1))

    def object_box_grid(self, sample: dict) -> tuple:
        """The object-centric Grid (a cube on the box's longest side, grown by the margin) and the box."""
        lo, hi = sample_box(sample)
        centre, half = (lo + hi) / 2, np.full(3, ((hi - lo) / 2).max() * (1 + 2 * self.cfg.margin))
        return Grid(tuple(centre - half), tuple(centre + half), self.cfg.grid), lo, hi

    def object_grid(self, sample: dict) -> torch.Tensor:
        """[C + 1, G, G, G]: lifted features and occupancy on the object's box."""
        c = self.cfg
        if c.goal_frame:
            sample = goal_frame_sample(sample)
        grid, lo, hi = self.object_box_grid(sample)
        if c.scene_grid:
            grid = Grid(SCENE_LO, SCENE_HI, c.scene_grid)
        s = c.image_stride
        x, depth_t, obj = _image_stack(sample["rgb"], sample["depth"], sample["mask"], self.device)
        feats = self.enc2d(x)
        depth_s, obj_s = depth_t[:, ::s, ::s], obj[:, ::s, ::s]
        k = torch.as_tensor(np.asarray(sample["K"])).float().clone()
        k[:, :2] /= s  # pixel (u, v) at 1/s size sees what pixel (s u, s v) did
        f, occ = lift(feats, depth_s, k, sample["extrinsics"], grid, valid=obj_s)
        g = torch.cat([f, occ[None]], 0)
        if c.scene_grid:  # the object-centric crop, resampled from the scene grid
            g = crop(g, grid, lo, hi, c.grid, margin=c.margin)
        return g

    def codes(self, batch: list[dict]) -> torch.Tensor:
        return self.codes_and_features(batch)[0]

    def codes_and_features(self, batch: list[dict]) -> tuple:
        grids = torch.stack([self.object_grid(b) for b in batch])
        code, h = self.enc3d(grids)
        return F.normalize(code, dim=1), h

    def occupancy_loss(self, features: torch.Tensor, batch: list[dict], targets: list[dict]) -> torch.Tensor:
        """Self-supervision: predict, from the features of the views a sample has, the object
        surface that all of the config's observed views see, on the same object-centric grid."""
        occ = []
        for b, t in zip(batch, targets):
            grid, _, _ = self.object_box_grid(b)
            obj = np.asarray(t["mask"]) == MASK_OBJECT
            depth = np.asarray(t["depth"], np.float32)
            _, o = lift(np.zeros((len(depth), 1) + depth.shape[1:], np.float32), depth, t["K"], t["extrinsics"],
                        grid, valid=obj)
            occ.append(o)
        target = torch.stack(occ)[:, None].to(features.device)
        logits = self.occupancy_head(features)
        pos = target.mean().clamp(min=1e-3)  # the surface is a few percent of the grid: balance it
        return F.binary_cross_entropy_with_logits(logits, target, pos_weight=(1 - pos) / pos)


class Selector2D(SelectorBase):
    """The 2D baseline: per-view RGB-D crops around the projected box, 2D CNN, mean over views."""

    def __init__(self, cfg: SelectorConfig):
        super().__init__(cfg)
        self.net = nn.Sequential(
            nn.Conv2d(5, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 64, 3, stride=2, padding=1), nn.BatchNorm2d(64), nn.ReLU(),
            nn.Conv2d(64, 128, 3, stride=2, padding=1), nn.BatchNorm2d(128), nn.ReLU(),
            nn.Conv2d(128, 128, 3, stride=2, padding=1), nn.BatchNorm2d(128), nn.ReLU(),
        )
        self.head = nn.Linear(128 * (cfg.crop2d // 16) ** 2, cfg.code)

    def view_crops(self, sample: dict) -> torch.Tensor:
        """[V, 5, S, S]: each view's square crop around the projected object box (rgb, depth
        relative to the box centre's depth, object mask), bilinear resample."""
        lo, hi = sample_box(sample)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        x, depth_t, _ = _image_stack(sample["rgb"], sample["depth"], sample["mask"], self.device)
        V, _, H, W = x.shape
        S, theta = self.cfg.crop2d, []
        centre_depth = []
        for v in range(V):
            T = np.asarray(sample["extrinsics"][v], float)
            k = np.asarray(sample["K"][v], float)
            cam = (np.vstack([corners, (lo + hi) / 2]) - T[:3, 3]) @ T[:3, :3]  # world -> camera
            z = np.maximum(cam[:, 2], 1e-3)
            u, w = k[0, 0] * cam[:, 0] / z + k[0, 2], k[1, 1] * cam[:, 1] / z + k[1, 2]
            cu, cv = (u[:8].min() + u[:8].max()) / 2, (w[:8].min() + w[:8].max()) / 2
            side = max(u[:8].max() - u[:8].min(), w[:8].max() - w[:8].min()) * (1 + 2 * self.cfg.margin) + 4
            # affine map from the crop's [-1, 1]^2 to the image's normalised coordinates
            theta.append([[side / W, 0, (2 * cu + 1) / W - 1], [0, side / H, (2 * cv + 1) / H - 1]])
            centre_depth.append(z[8])
        theta = torch.tensor(theta, dtype=torch.float32, device=self.device)
        centre_depth = torch.tensor(centre_depth, dtype=torch.float32, device=self.device)
        rel = torch.where(depth_t > 0, depth_t - centre_depth[:, None, None], 0.0)
        x = torch.cat([x[:, :3], rel[:, None] * 10.0, x[:, 4:]], 1)  # decimetres: a unit-scale channel
        g = F.affine_grid(theta, (V, 5, S, S), align_corners=False)
        return F.grid_sample(x, g, mode="bilinear", padding_mode="zeros", align_corners=False)

    def codes(self, batch: list[dict]) -> torch.Tensor:
        out = []
        for b in batch:
            h = self.net(self.view_crops(b)).flatten(1)
            out.append(self.head(h).mean(0))
        return F.normalize(torch.stack(out), dim=1)
