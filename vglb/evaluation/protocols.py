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
from vglb.settings import PROTOCOLS


def protocol_views(protocol: str, config_id: str, n_views: int, lookat=None) -> list:
    """The cameras of one config under one protocol: a pure function of its arguments. `lookat`:
    the point they are centred on (default the workspace centre, where the grasp and push
    configs' own views look; a transport config's look at where its ingredient starts)."""
    if protocol not in PROTOCOLS:
        raise VglbError(f"unknown view protocol {protocol!r}; choose from: {', '.join(PROTOCOLS)}")
    look = {} if lookat is None else {"lookat": tuple(float(x) for x in lookat)}
    if protocol == "front":
        v = paper_views()[2]
        return [View(v.azimuth, v.elevation, v.distance, **look)]
    rng = np.random.default_rng([int(config_id, 16) % 2**32, PROTOCOLS.index(protocol)])
    ranges = TRAINING_RANGES if protocol == "random" else UNSEEN_RANGES
    views = [View(v.azimuth, v.elevation, v.distance, **look) for v in sample_views(rng, n_views, **ranges)]
    if protocol == "unseen":
        signs = rng.choice([-1.0, 1.0], n_views)
        return [View(s * v.azimuth, v.elevation, v.distance, v.lookat) for s, v in zip(signs, views)]
    return views


def spread_indices(task: str, split: str, n: int) -> list[int]:
    """n config indices evenly spaced through a split (the catalogue is ordered by category)."""
    total = len(catalogue(task, split))
    if not 1 <= n <= total:
        raise VglbError(f"--spread must be 1..{total} for {task}/{split}, got {n}")
    return sorted({int(i) for i in np.linspace(0, total - 1, n).round()})
