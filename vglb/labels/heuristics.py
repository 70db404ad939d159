"""Supplement F.3's labelling heuristics for transport: pairs labelled failures without a run.

"When asked to pour something, we label failure for all grasping controllers; when grasping
long objects, we label obviously infeasible grasping angles as failures." Ours, precisely:
- a pick-and-place behavior on a granular or free-flowing ingredient: placing the container
  never puts its contents on the plate;
- a top grasp on a rigid food whose extent along the fingers' closing line, as it lies at the
  start, is wider than the hand's 8 cm stroke: the open fingers come down onto it.
Labels so inferred are failures with reason "inferred:<why>" and no rollout; `vglb collect
--heuristics` uses them, and tests/test_transport.py checks on a sample that a run agrees.
"""
from __future__ import annotations

import mujoco
import numpy as np

from vglb.behaviors.base import make_behavior
from vglb.behaviors.transport import TransportBehavior
from vglb.objects.catalogue import Config
from vglb.sim.robot import STROKE
from vglb.tasks.tabletop import initial_quat

INFERRED = "inferred:"


def _closing_axis(yaw_deg: float) -> np.ndarray:
    """The fingers' closing line of a transport top grasp at F.2's wrist yaw (world xy)."""
    t = np.radians(yaw_deg)
    return np.array([np.sin(t), np.cos(t)])


def inferred_failure(cfg: Config, behavior: str) -> str | None:
    """The reason F.3's heuristics label this pair a failure without running it, or None."""
    if cfg.task != "transport":
        return None
    b = make_behavior("transport", behavior)
    if not isinstance(b, TransportBehavior):
        return None
    if cfg.category != "rigid":
        return INFERRED + "place_of_a_portion" if b.action == "place" else None
    if b.family != "top":
        return None
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, initial_quat(cfg))
    xy = (cfg.shape().vertices @ rot.reshape(3, 3).T)[:, :2]
    span = np.ptp(xy @ _closing_axis(float(b.param)))
    return INFERRED + "wider_than_the_stroke" if span > STROKE else None
