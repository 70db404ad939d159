"""Supplement F.3's labelling heuristics for transport: pairs labelled failures without a run.

"When asked to pour something, we label failure for all grasping controllers; when grasping
long objects, we label obviously infeasible grasping angles as failures." Ours, precisely:
- a pick-and-place behavior on a granular or free-flowing ingredient: placing the container
  never puts its contents on the plate;
- a top grasp on a rigid food that, as it lies at the start, reaches farther than half the
  hand's 8 cm stroke plus half a finger from the grasp centre (its box's centre) along the
  fingers' closing line, anywhere across the fingers' width: an open finger comes down on it.
  (Measured along the line through the centre, not over the whole object: a zucchini lying at
  45 deg to the closing line spans 14 cm along it, yet its 5 cm body fits between the fingers.)
Labels so inferred are failures with reason "inferred:<why>" and no rollout; `vglb collect
--heuristics` uses them, and tests/test_transport.py checks that a run agrees (on every train
pair of the stroke rule and a sample of places of a portion).
"""
from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial import ConvexHull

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


# Half a fingertip's width across the closing line, and half its thickness along it: the pad
# meshes' bounds are 2.1 x 2.7 cm. "Obviously infeasible" (F.3): the middle of an open finger
# comes down on the food, FINGER_HALF_WIDTH past the inner face at half the stroke; a food that
# only reaches under a finger's inner edge is pushed aside as often as not (a bread roll 2 mm
# under it succeeded when run).
FINGER_HALF_WIDTH = 0.01


def _reach_along(parts_xy: list, centre: np.ndarray, u: np.ndarray) -> float:
    """How far the object reaches from `centre` along +-u, over the band of the fingers' width:
    each convex part's 2D hull cut by the lines through the band's middle and edges."""
    n = np.array([-u[1], u[0]])
    reach = 0.0
    for xy in parts_xy:
        hull = xy[ConvexHull(xy).vertices] - centre
        edges = np.roll(hull, -1, axis=0) - hull
        cross = edges[:, 0] * u[1] - edges[:, 1] * u[0]
        ok = np.abs(cross) > 1e-12  # edges parallel to the line never cross it
        hull, edges, cross = hull[ok], edges[ok], cross[ok]
        for offset in (-FINGER_HALF_WIDTH, 0.0, FINGER_HALF_WIDTH):
            # The line offset*n + t*u cut by each hull edge: the t of every crossing.
            p = hull - offset * n
            s = (p[:, 1] * u[0] - p[:, 0] * u[1]) / cross
            inside = (s >= 0.0) & (s <= 1.0)
            t = (p[inside] + s[inside, None] * edges[inside]) @ u
            if len(t):
                reach = max(reach, float(np.abs(t).max()))
    return reach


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
    parts = [(p.vertices @ rot.reshape(3, 3).T)[:, :2] for p in cfg.shape().parts]
    every = np.concatenate(parts)
    centre = (every.min(0) + every.max(0)) / 2
    reach = _reach_along(parts, centre, _closing_axis(float(b.param)))
    return INFERRED + "wider_than_the_stroke" if reach > STROKE / 2 + FINGER_HALF_WIDTH else None
