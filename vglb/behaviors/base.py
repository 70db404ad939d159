"""The Behavior contract (and VisualPolicy's, for policies that read pixels), the per-task
registry, the abstract state behaviors act on, and the state sources that produce it.

A behavior never sees pixels: it gets an AbstractState (object position, orientation,
world-aligned 3D box, gripper state, goal) and returns an env action in `control="pose"`
form, [x, y, z, qw, qx, qy, qz, grip]. Where the object part of the state comes from is the
state source's business: the simulator's ground truth, or an estimate from the multi-view
masks and depth (as the paper's real robot does with 5 views).
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np

from vglb.errors import VglbError
from vglb.perception.geometry import box_on_table, object_cloud, oriented_box
from vglb.settings import STATE_SOURCES
from vglb.tasks import task_spec
from vglb.world import TABLE_TOP


@dataclass(frozen=True)
class AbstractState:
    object_pos: np.ndarray    # (3,) m, world
    object_quat: np.ndarray   # (4,) wxyz; identity when the source cannot tell
    box_lo: np.ndarray        # (3,) world-aligned box of the object
    box_hi: np.ndarray
    gripper_pos: np.ndarray   # (3,) TCP position
    gripper_rot: np.ndarray   # (3, 3) TCP orientation (z: approach direction)
    finger_widths: np.ndarray  # (2,) each finger's opening, 0 .. 0.04 m
    goal: np.ndarray          # (3,)
    object_points: np.ndarray | None = None  # (N, 3) the object's surface points the source has
    live: bool = True  # the object fields are observed now (False: once, at the episode's start)

    @cached_property
    def oriented_box(self) -> tuple:
        """(centre (3,), half extents (3,), yaw rad) of the object's smallest rectangle in the
        table plane (vglb.perception.geometry.oriented_box): half extent 0 along yaw, the longer
        side. Table 2's controllers keep the world-aligned box; new behaviors may use this."""
        if self.object_points is None:
            raise VglbError("this state has no object points: its source gives the world-aligned box only")
        return oriented_box(self.object_points, table_z=TABLE_TOP)

    @property
    def oriented_axes(self) -> np.ndarray:
        """(3, 3) columns u, v, z of the oriented box's frame in the world (u along its yaw)."""
        yaw = self.oriented_box[2]
        c, s = np.cos(yaw), np.sin(yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    @property
    def box_centre(self) -> np.ndarray:
        return (self.box_lo + self.box_hi) / 2

    @property
    def half_extents(self) -> np.ndarray:
        return (self.box_hi - self.box_lo) / 2


class Behavior(ABC):
    """A named, parameterised closed-loop policy over the abstract state (it never sees pixels).

    The contract: `reset(state)` once at the start of an episode, then `act(state)` every
    control step with the state of that step, returning a pose action [x, y, z, qw, qx, qy,
    qz, grip]. A behavior keeps no reference to the env. `notes["unreached"]`, when a behavior
    keeps it, lists the targets the arm could not bring the hand to, `notes["blocked"]` the
    moves that stopped short of their target (both read when an episode fails)."""

    name: str = ""
    task: str = ""

    @abstractmethod
    def params(self) -> dict:
        """The parameters that make this behavior what it is (JSON-able; stored with the labels)."""

    def reset(self, state: AbstractState) -> None:
        """Called once at the start of an episode, with the first state."""

    @abstractmethod
    def act(self, state: AbstractState) -> np.ndarray:
        """The pose action for this step."""

    def turned(self, degrees: float) -> str | None:
        """The library behavior that does to the object as it is what this one does to the object
        turned by `degrees` about the vertical through its box centre; None when no behavior of
        the library is known to (the selector's turn augmentation masks those labels)."""
        return None


class VisualPolicy(ABC):
    """A policy that reads pixels as well as the state (the single-policy baselines): each call
    gets `cameras`, a callable that renders the episode's cameras now: `cameras(size, count)`
    -> the first `count` (default all) views at `size` px, as env.observe_views gives them.
    Same pose actions as a Behavior."""

    name: str = ""
    task: str = ""

    def params(self) -> dict:
        return {}

    @abstractmethod
    def reset(self, state: AbstractState, cameras) -> None:
        """Called once at the start of an episode."""

    @abstractmethod
    def act(self, state: AbstractState, cameras) -> np.ndarray:
        """The pose action for this step."""


def goto(cmd: np.ndarray, hand: np.ndarray, waypoint, speed: float, tolerance: float) -> tuple:
    """One step of a commanded point toward `waypoint` at `speed` (m per step): (the new
    command, whether both it and the hand have arrived, the hand within `tolerance`)."""
    delta = waypoint - cmd
    dist = np.linalg.norm(delta)
    new = waypoint.copy() if dist <= speed else cmd + delta * (speed / dist)
    return new, bool(dist <= speed and np.linalg.norm(hand - waypoint) < tolerance)


_REGISTRY: dict[str, dict[str, Callable[[], Behavior]]] = {}


def register(task: str, name: str, factory: Callable[[], Behavior]) -> None:
    """Add a behavior to a task's library; names are unique per task and never reused."""
    lib = _REGISTRY.setdefault(task, {})
    if name in lib:
        raise ValueError(f"behavior {name!r} is already registered for {task}")
    lib[name] = factory


def behavior_names(task: str) -> list[str]:
    task_spec(task)  # a clear error for an unknown task
    if task not in _REGISTRY:
        raise VglbError(f"no behaviors for task {task!r}; tasks with behaviors: {', '.join(sorted(_REGISTRY))}")
    return list(_REGISTRY[task])


def make_behavior(task: str, name: str) -> Behavior:
    names = behavior_names(task)
    if name not in names:
        raise VglbError(f"unknown {task} behavior {name!r}; see 'vglb behaviors --task {task}'")
    return _REGISTRY[task][name]()


# -- state sources ----------------------------------------------------------------------------

class StateSource:
    """Builds the AbstractState from an env. `noise_rng` adds a per-rollout perception error:
    one constant offset of the object's estimated position and box, drawn at reset (standard
    deviation `noise` metres), as a miscalibrated camera would give."""

    def __init__(self, kind: str = "ground_truth", noise: float = 0.0, noise_rng=None, views=None):
        if kind not in STATE_SOURCES:
            raise VglbError(f"unknown state source {kind!r}; choose one of: {', '.join(STATE_SOURCES)}")
        self.kind, self.noise, self.rng, self.views = kind, float(noise), noise_rng, views
        self._offset = np.zeros(3)
        self._estimate = self._points = None

    def reset(self, env) -> AbstractState:
        self._offset = self.rng.normal(0.0, self.noise, 3) if (self.rng is not None and self.noise > 0) else np.zeros(3)
        self._estimate = self._points = None
        if self.kind == "multiview":
            self._points, lo, hi = object_cloud(env.observe_views(self.views))  # unprojected once
            self._estimate = box_on_table(lo, hi, TABLE_TOP)
        return self.state(env)

    def state(self, env) -> AbstractState:
        d, c = env.data, env.controller
        if self._estimate is None:
            points = env.object_points()
            lo, hi = points.min(0), points.max(0)
            pos, quat = env.object_pos().copy(), d.xquat[env.obj_body].copy()
        else:  # observed once, at the start: the grasp is open-loop on the object, as on the real robot
            (lo, hi), points = self._estimate, self._points
            pos, quat = (lo + hi) / 2, np.array([1.0, 0.0, 0.0, 0.0])
        o = self._offset
        return AbstractState(pos + o, quat, lo + o, hi + o, d.site_xpos[c.site].copy(),
                             d.site_xmat[c.site].reshape(3, 3).copy(), d.qpos[c.finger_qadr].copy(),
                             env.goal.copy(), points + o, self._estimate is None)
