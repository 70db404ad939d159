"""Lifting 2D image features into a world-aligned 3D grid, and cropping it around the object.

Each view's per-pixel features are carried to the 3D point its depth pixel sees (with K and
the camera-to-world extrinsics) and averaged into the voxel that point falls in; voxels seen
by several views average over those views. The grid lives in the world frame, not in any
camera's, so the same object seen from other cameras fills the same voxels: this is the
geometric basis of the selector's view invariance. Any number of views, arrays only (torch
tensors or numpy), no simulator.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from vglb.errors import VglbError


@dataclass(frozen=True)
class Grid:
    """An axis-aligned voxel grid in the world: `size` voxels per axis over [lo, hi]."""

    lo: tuple
    hi: tuple
    size: int

    @property
    def voxel(self) -> np.ndarray:
        return (np.asarray(self.hi) - np.asarray(self.lo)) / self.size

    def centres(self) -> np.ndarray:
        """(size, size, size, 3) world coordinates of the voxel centres, indexed [x, y, z]."""
        axes = [np.asarray(self.lo)[i] + (np.arange(self.size) + 0.5) * self.voxel[i] for i in range(3)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), -1)


# The table-top workspace the cameras look at: objects start within +-0.08 m (x) and +-0.15 m
# (y) of (0.5, 0), up to ~0.4 m across when augmented and up to ~0.4 m tall when stood on end.
SCENE_LO, SCENE_HI = (0.15, -0.35, 0.39), (0.85, 0.35, 0.85)


def lift(features, depth, K, cam_to_world, grid: Grid, valid=None):
    """Average per-pixel features into the voxels their depth points fall in.

    features [V, C, H, W]; depth [V, H, W] (m, 0 = no point); K [V, 3, 3]; cam_to_world
    [V, 4, 4]; valid [V, H, W] bool (optional: which pixels to lift, e.g. the object mask).
    Returns (grid_features [C, R, R, R], occupancy [R, R, R]), indexed [x, y, z]: features are
    the mean over the views that see a voxel of each view's mean there; occupancy is 1 where
    any view sees a point."""
    features, depth, K, T = (torch.as_tensor(np.asarray(a) if not torch.is_tensor(a) else a)
                             for a in (features, depth, K, cam_to_world))
    if features.dim() != 4 or depth.shape != (features.shape[0],) + features.shape[2:]:
        raise VglbError(f"features must be [V, C, H, W] and depth [V, H, W]; got {tuple(features.shape)} "
                        f"and {tuple(depth.shape)}")
    V, C, H, W = features.shape
    features = features.float()
    R = grid.size
    dev = features.device
    lo = torch.tensor(grid.lo, dtype=torch.float32, device=dev)
    vox = torch.tensor(grid.voxel, dtype=torch.float32, device=dev)
    v_idx, u_idx = torch.meshgrid(torch.arange(H, device=dev), torch.arange(W, device=dev), indexing="ij")
    total = torch.zeros(C, R**3, device=dev)
    seen = torch.zeros(R**3, device=dev)
    for v in range(V):
        d = depth[v].float().to(dev)
        ok = d > 0
        if valid is not None:
            ok &= torch.as_tensor(np.asarray(valid[v]) if not torch.is_tensor(valid[v]) else valid[v]).to(dev).bool()
        z = d[ok]
        k, t = K[v].float().to(dev), T[v].float().to(dev)
        cam = torch.stack([(u_idx[ok] - k[0, 2]) * z / k[0, 0], (v_idx[ok] - k[1, 2]) * z / k[1, 1], z], 1)
        world = cam @ t[:3, :3].T + t[:3, 3]
        ijk = torch.floor((world - lo) / vox).long()
        inside = ((ijk >= 0) & (ijk < R)).all(1)
        flat = (ijk[inside, 0] * R + ijk[inside, 1]) * R + ijk[inside, 2]
        feats = features[v][:, ok][:, inside]
        view_sum = torch.zeros(C, R**3, device=dev).index_add_(1, flat, feats)
        view_cnt = torch.zeros(R**3, device=dev).index_add_(0, flat, torch.ones_like(flat, dtype=torch.float32))
        hit = view_cnt > 0
        total[:, hit] += view_sum[:, hit] / view_cnt[hit]
        seen += hit.float()
    occupancy = (seen > 0).float()
    grid_features = total / seen.clamp(min=1.0)
    return grid_features.view(C, R, R, R), occupancy.view(R, R, R)


def crop(grid_features, grid: Grid, box_lo, box_hi, size: int, margin: float = 0.1, cube: bool = True):
    """Resample the grid (trilinear) over the object's box to a fixed [C, size, size, size] grid.

    The crop spans the box grown by `margin` (a fraction of its size) on each side; with
    `cube` the crop is a cube on the box's longest side, so shapes keep their proportions."""
    g = torch.as_tensor(grid_features).float()
    if g.dim() == 3:
        g = g[None]
    lo, hi = np.asarray(box_lo, float), np.asarray(box_hi, float)
    if np.any(hi <= lo):
        raise VglbError(f"object box must have hi > lo, got lo {lo.tolist()} hi {hi.tolist()}")
    centre, half = (lo + hi) / 2, (hi - lo) / 2 * (1 + 2 * margin)
    if cube:
        half = np.full(3, half.max())
    t = (np.arange(size) + 0.5) / size * 2 - 1  # voxel centres in [-1, 1]
    pts = centre + np.stack(np.meshgrid(t, t, t, indexing="ij"), -1) * half  # [S, S, S, 3] world, [x, y, z]
    # grid_sample wants normalised (x, y, z) = (last, middle, first) input axes; our input is [x, y, z].
    norm = (pts - np.asarray(grid.lo)) / (np.asarray(grid.hi) - np.asarray(grid.lo)) * 2 - 1
    sample = torch.as_tensor(norm[..., ::-1].copy(), dtype=torch.float32, device=g.device)[None]
    out = F.grid_sample(g[None], sample, mode="bilinear", padding_mode="zeros", align_corners=False)
    return out[0]
