"""The camera protocols of an evaluation, and which configs of a split it runs on.

    random  hemisphere views inside the training ranges (azimuth -90..90 deg, elevation
            20..60 deg, distance 0.6..1.0 m: the ranges the label datasets' views come from)
    unseen  views outside every training range: azimuth 95..125 deg to either side,
            elevation 65..80 deg, distance 1.05..1.25 m
    front   one camera, the paper's 0-degree view (supplement Table 3's single view)
"""
from __future__ import annotations

import numpy as np

from vglb.errors import VglbError
from vglb.objects.catalogue import catalogue
from vglb.perception.views import TRAINING_RANGES, UNSEEN_RANGES, View, paper_views, sample_views

PROTOCOLS = ("random", "unseen", "front")


def protocol_views(protocol: str, config_id: str, n_views: int) -> list:
    """The cameras of one config under one protocol: a pure function of its arguments."""
    if protocol not in PROTOCOLS:
        raise VglbError(f"unknown view protocol {protocol!r}; choose from: {', '.join(PROTOCOLS)}")
    if protocol == "front":
        return [paper_views()[2]]
    rng = np.random.default_rng([int(config_id, 16) % 2**32, PROTOCOLS.index(protocol)])
    if protocol == "random":
        return sample_views(rng, n_views, **TRAINING_RANGES)
    if protocol == "unseen":
        views = sample_views(rng, n_views, **UNSEEN_RANGES)
        signs = rng.choice([-1.0, 1.0], n_views)
        return [View(s * v.azimuth, v.elevation, v.distance, v.lookat) for s, v in zip(signs, views)]


def spread_indices(task: str, split: str, n: int) -> list[int]:
    """n config indices evenly spaced through a split (the catalogue is ordered by category)."""
    total = len(catalogue(task, split))
    if not 1 <= n <= total:
        raise VglbError(f"--spread must be 1..{total} for {task}/{split}, got {n}")
    return sorted({int(i) for i in np.linspace(0, total - 1, n).round()})
