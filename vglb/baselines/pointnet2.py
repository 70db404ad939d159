"""PointNet++'s point operations in plain PyTorch (the CUDA ops of the original do not build
here): farthest-point sampling, ball query, grouping, and a set-abstraction layer.

Semantics follow PointNet++ (Qi et al. 2017): sampling starts from point 0 of each cloud and
adds the point farthest from those chosen; a ball query lists, for each centre, the first
`k` points (in index order) within `radius`, padding with the first one it found (the centre
itself is always found when centres are points of the cloud)."""
from __future__ import annotations

import torch
from torch import nn


def farthest_point_sample(xyz: torch.Tensor, m: int) -> torch.Tensor:
    """(B, m) indices into xyz (B, N, 3) of m points, each the farthest from those before it."""
    b, n, _ = xyz.shape
    if not 1 <= m <= n:
        raise ValueError(f"cannot sample {m} of {n} points")
    idx = torch.zeros(b, m, dtype=torch.long, device=xyz.device)
    nearest = torch.full((b, n), float("inf"), device=xyz.device)
    rows = torch.arange(b, device=xyz.device)
    last = torch.zeros(b, dtype=torch.long, device=xyz.device)
    for i in range(1, m):
        d = ((xyz - xyz[rows, last][:, None]) ** 2).sum(-1)
        nearest = torch.minimum(nearest, d)
        last = nearest.argmax(1)
        idx[:, i] = last
    return idx


def ball_query(xyz: torch.Tensor, centres: torch.Tensor, radius: float, k: int) -> torch.Tensor:
    """(B, M, k) indices into xyz (B, N, 3): for each centre (B, M, 3) the first k points within
    `radius`, the first found repeated where fewer are; a centre with none gets point 0."""
    n = xyz.shape[1]
    d = ((centres[:, :, None] - xyz[:, None]) ** 2).sum(-1)  # (B, M, N)
    order = torch.arange(n, device=xyz.device).expand_as(d)
    key = torch.where(d <= radius ** 2, order, torch.full_like(order, n))
    first = torch.topk(key, min(k, n), dim=-1, largest=False, sorted=True).values  # in index order, misses (n) last
    if first.shape[-1] < k:
        first = torch.cat([first, torch.full((*first.shape[:-1], k - first.shape[-1]), n, device=xyz.device)], -1)
    pad = first[..., :1].clone()
    pad[pad == n] = 0
    return torch.where(first == n, pad, first)


def gather(points: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """points (B, N, C) at idx (B, ...) -> (B, ..., C)."""
    b = points.shape[0]
    flat = idx.reshape(b, -1)
    out = points[torch.arange(b, device=points.device)[:, None], flat]
    return out.reshape(*idx.shape, points.shape[-1])


class SetAbstraction(nn.Module):
    """Sample `m` centres (FPS), group `k` neighbours within `radius` in centre-local coordinates
    with their features, a shared MLP, max-pool: (centres (B, m, 3), features (B, m, C_out)).
    m None: one group of every point about the origin (the global layer)."""

    def __init__(self, m: int | None, radius: float, k: int, c_in: int, widths: tuple):
        super().__init__()
        self.m, self.radius, self.k = m, radius, k
        layers, c = [], c_in + 3
        for w in widths:
            layers += [nn.Conv2d(c, w, 1), nn.BatchNorm2d(w), nn.ReLU()]
            c = w
        self.mlp = nn.Sequential(*layers)

    def forward(self, xyz: torch.Tensor, features: torch.Tensor | None) -> tuple:
        if self.m is None:
            centres = torch.zeros(xyz.shape[0], 1, 3, device=xyz.device)
            local = xyz[:, None]
            grouped = None if features is None else features[:, None]
        else:
            centres = gather(xyz, farthest_point_sample(xyz, self.m))
            idx = ball_query(xyz, centres, self.radius, self.k)
            local = gather(xyz, idx) - centres[:, :, None]
            grouped = None if features is None else gather(features, idx)
        x = local if grouped is None else torch.cat([local, grouped], -1)  # (B, M, K, C)
        x = self.mlp(x.permute(0, 3, 1, 2))  # (B, C, M, K)
        return centres, x.max(-1).values.permute(0, 2, 1)
