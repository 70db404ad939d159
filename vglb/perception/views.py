"""Where cameras are: a View (a camera on a sphere around a look-at point), the paper's and the
original code's layouts, random views on a hemisphere shell, and the view ranges that label
datasets are drawn from and that evaluation holds out. Plain numbers: no simulator here.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from vglb.errors import VglbError
from vglb.world import WORKSPACE_CENTRE

DEFAULT_LOOKAT = tuple(WORKSPACE_CENTRE + np.array([0.0, 0.0, 0.05]))
# The ranges the label datasets' random views come from, and views outside every one of them.
TRAINING_RANGES = {"azimuth": (-90.0, 90.0), "elevation": (20.0, 60.0), "distance": (0.6, 1.0)}
UNSEEN_RANGES = {"azimuth": (95.0, 125.0), "elevation": (65.0, 80.0), "distance": (1.05, 1.25)}


@dataclass(frozen=True)
class View:
    """A camera on a sphere around `lookat`: azimuth 0 looks from the table front (+x) back
    toward the robot, positive azimuth moves toward +y; elevation is above the table plane."""

    azimuth: float = 0.0     # degrees
    elevation: float = 40.0  # degrees
    distance: float = 0.8    # metres
    lookat: tuple = DEFAULT_LOOKAT
    fovy: float = 45.0       # degrees, vertical

    def __post_init__(self):
        if not (0.0 < self.distance < 10.0):
            raise VglbError(f"camera distance must be in (0, 10) m, got {self.distance}")
        if not (-90.0 <= self.elevation <= 90.0):
            raise VglbError(f"camera elevation must be in [-90, 90] deg, got {self.elevation}")
        if not (1.0 <= self.fovy <= 170.0):
            raise VglbError(f"camera fovy must be in [1, 170] deg, got {self.fovy}")
        object.__setattr__(self, "lookat", tuple(float(x) for x in self.lookat))

    @property
    def position(self) -> np.ndarray:
        az, el = np.deg2rad(self.azimuth), np.deg2rad(self.elevation)
        offset = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        return np.asarray(self.lookat) + self.distance * offset

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "View":
        return cls(**{**d, "lookat": tuple(d.get("lookat", DEFAULT_LOOKAT))})


def paper_views(elevation: float = 40.0, distance: float = 0.65) -> list[View]:
    """The paper's 5 views: azimuth -90, -45, 0, 45, 90 deg relative to the table front."""
    return [View(az, elevation, distance) for az in (-90.0, -45.0, 0.0, 45.0, 90.0)]


def original_views() -> list[View]:
    """The original code's layout: radius 0.5 m, pitch 20/40/60 deg, yaw every 36 deg (30 views)."""
    return [View(yaw, pitch, 0.5) for pitch in (20.0, 40.0, 60.0) for yaw in np.arange(0.0, 360.0, 36.0)]


def sample_views(rng: np.random.Generator, n: int, azimuth=(-90.0, 90.0), elevation=(20.0, 60.0),
                 distance=(0.6, 1.0), lookat_jitter: float = 0.0) -> list[View]:
    """n random views on a hemisphere shell, uniform in azimuth, elevation and distance."""
    for name, (lo, hi) in (("azimuth", azimuth), ("elevation", elevation), ("distance", distance)):
        if lo > hi:
            raise VglbError(f"{name} range must be (low, high), got ({lo}, {hi})")
    views = []
    for _ in range(int(n)):
        look = np.asarray(DEFAULT_LOOKAT) + rng.uniform(-lookat_jitter, lookat_jitter, 3) * [1, 1, 0]
        views.append(View(float(rng.uniform(*azimuth)), float(rng.uniform(*elevation)),
                          float(rng.uniform(*distance)), tuple(look)))
    return views
