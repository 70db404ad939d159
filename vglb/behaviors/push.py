"""Push behaviors: a parameterised closed-loop push controller (gripper closed).

The controller moves the hand above a point behind the object (seen from the goal), lowers
it to a contact height, then pushes: every step it re-aims at the point on the object's
far side from the goal, so the object is steered toward the goal as it slides and turns,
and stops once the object is within `stop` of the goal. What it does with a given object is
set by a handful of parameters (PARAMS); a push behavior of the library is this controller
with parameters learned on its subset of the training configs (vglb.behaviors.push_train).
"""
from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np

from vglb.behaviors.base import AbstractState, Behavior, goto, register
from vglb.sim.robot import hand_rotation
from vglb.world import TABLE_TOP

# name: (default, low, high). The learned range of each parameter.
PARAMS = {
    "height": (0.4, 0.05, 0.9),         # contact height, fraction of the object's box height
    "standoff": (0.03, 0.01, 0.08),     # m behind the object's near face before the push
    "lateral_gain": (8.0, 0.0, 30.0),   # 1/m: how hard the hand steers back onto the line through the object
    "speed": (0.012, 0.004, 0.025),     # m per control step while pushing
    "stop": (0.01, 0.0, 0.04),          # m from the goal at which the push stops
    "yaw": (0.0, -90.0, 90.0),          # hand yaw relative to the push direction, deg
}
TRANSIT_SPEED = 0.02   # m per control step above the table
DESCEND_SPEED = 0.02
ARRIVED = 0.015         # m: the hand is at a waypoint
PHASE_STEPS = {"above": 40, "down": 20}  # control steps a phase may take before the next one starts
LEAD = 0.03            # m the command may run ahead of the hand while pushing (limits the force)
SAFE_ABOVE = 0.05      # m above the object's top while moving over it
MIN_HEIGHT = 0.012     # m above the table: the closed fingertips must clear it
REAPPROACH = 0.05      # m off the push line (beyond the object's side) that starts a new approach
MEMORYLESS_LEAD = 0.06  # m: transit targets of memoryless_act lead the hand by at most this
DESCENT_RADIUS = 0.05   # m from the start point within which memoryless_act starts descending


def default_params() -> dict:
    return {k: v[0] for k, v in PARAMS.items()}


def clip_params(p: dict) -> dict:
    return {k: float(np.clip(p[k], PARAMS[k][1], PARAMS[k][2])) for k in PARAMS}


def wrist_quat(yaw_deg: float) -> np.ndarray:
    """The pushing hand's orientation: pointing down, wrist turned by `yaw_deg` about the vertical."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, yaw_deg).reshape(9))
    return q


def push_direction(state: AbstractState) -> np.ndarray:
    """The horizontal unit vector from the object's box centre to the goal: where it is pushed."""
    d = state.goal[:2] - state.box_centre[:2]
    n = np.linalg.norm(d)
    return d / n if n > 1e-6 else np.array([1.0, 0.0])


class PushController(Behavior):
    task = "push"

    def __init__(self, name: str = "push_default", params: dict | None = None, subset: str | None = None):
        self.name, self.subset = name, subset
        self.p = clip_params({**default_params(), **(params or {})})

    def params(self) -> dict:
        return {**self.p, "subset": self.subset}

    def reset(self, state: AbstractState) -> None:
        self.cmd = state.gripper_pos.copy()
        self.phase, self.phase_steps = "above", 0
        self.notes = {"approaches": 0}
        self._plan(state)

    def _plan(self, state: AbstractState) -> None:
        """Where to start a push from the object's current place."""
        u = push_direction(state)
        lo, hi = state.box_lo, state.box_hi
        self.z_push = max(TABLE_TOP + MIN_HEIGHT, lo[2] + self.p["height"] * (hi[2] - lo[2]))
        self.z_safe = hi[2] + SAFE_ABOVE
        start = state.box_centre[:2] - u * (self._reach(state, u) + self.p["standoff"])
        self.start = np.array([start[0], start[1], self.z_push])
        self.notes["approaches"] += 1

    @staticmethod
    def _reach(state: AbstractState, u: np.ndarray) -> float:
        """Half-width of the object's box along the horizontal direction u."""
        h = state.half_extents
        return float(abs(h[0] * u[0]) + abs(h[1] * u[1]))

    def _quat(self, u: np.ndarray) -> np.ndarray:
        self.wrist_yaw = np.degrees(np.arctan2(u[1], u[0])) + self.p["yaw"]  # read by imitation learners
        return wrist_quat(self.wrist_yaw)

    def _goto(self, state: AbstractState, waypoint, speed) -> bool:
        self.cmd, arrived = goto(self.cmd, state.gripper_pos, waypoint, speed, ARRIVED)
        return arrived

    def act(self, state: AbstractState) -> np.ndarray:
        self.phase_steps += 1
        u = push_direction(state)
        if self.phase == "above":  # over the start point, clear of the object
            over = np.array([self.start[0], self.start[1], self.z_safe])
            if self._goto(state, over, TRANSIT_SPEED) or self.phase_steps > PHASE_STEPS["above"]:
                self.phase, self.phase_steps = "down", 0
        elif self.phase == "down":
            if self._goto(state, self.start, DESCEND_SPEED) or self.phase_steps > PHASE_STEPS["down"]:
                self.phase, self.phase_steps = "push", 0
        elif self.phase == "push":
            to_goal = np.linalg.norm(state.goal[:2] - state.object_pos[:2])
            if to_goal <= self.p["stop"]:
                self.phase = "hold"
            elif not self._on_line(state, u):
                self._plan(state)  # the object got away from the hand, or the hand passed it: go round
                self.phase, self.phase_steps = "above", 0
            else:
                self._push_step(state, u)
        # "hold": stay where the push ended
        return np.concatenate([self.cmd, self._quat(u), [-1.0]])

    def _off_line(self, state: AbstractState, u: np.ndarray) -> tuple:
        """(the hand's offset from the line through the object to the goal, its position along it)."""
        rel = state.gripper_pos[:2] - state.box_centre[:2]
        return rel - (rel @ u) * u, float(rel @ u)

    def _on_line(self, state: AbstractState, u: np.ndarray) -> bool:
        off, along = self._off_line(state, u)
        return np.linalg.norm(off) <= self._reach(state, np.array([-u[1], u[0]])) + REAPPROACH and along <= 0

    def _push_step(self, state: AbstractState, u: np.ndarray) -> None:
        """Forward along the line, steering back onto it."""
        off_line, _ = self._off_line(state, u)
        step = u - self.p["lateral_gain"] * off_line
        xy = self.cmd[:2] + self.p["speed"] * step / np.linalg.norm(step)
        lead = xy - state.gripper_pos[:2]
        if np.linalg.norm(lead) > LEAD:
            xy = state.gripper_pos[:2] + lead * (LEAD / np.linalg.norm(lead))
        self.cmd = np.array([xy[0], xy[1], self.z_push])

    def memoryless_act(self, state: AbstractState) -> np.ndarray:
        """What the controller does from `state` with its phase read off the state instead of
        remembered (DAgger's labeller: a learner can only imitate labels that are a function of
        what it sees). Pushes when the hand is at contact height behind the object on the line
        to the goal, descends when it is near the start point (on a cone over it, from the side
        away from the object), else goes over the start point;
        transit targets lead the hand by at most MEMORYLESS_LEAD; `phase` says which of these it
        did. Overwrites the running controller's command, plan and phase: use one controller
        for one kind of acting."""
        u, g = push_direction(state), state.gripper_pos
        self._plan(state)
        _, along = self._off_line(state, u)
        near = along >= -(self._reach(state, u) + self.p["standoff"] + 0.08)
        self.cmd = g.copy()
        if np.linalg.norm(state.goal[:2] - state.object_pos[:2]) <= self.p["stop"]:
            self.phase = "hold"
        elif abs(g[2] - self.z_push) < 0.03 and near and self._on_line(state, u):
            # the remembered command runs ahead of a lagging hand up to LEAD: start it ahead
            self.phase = "push"
            self.cmd[:2] = g[:2] + min(LEAD, 3 * self.p["speed"]) * u
            self._push_step(state, u)
        else:
            over = np.array([self.start[0], self.start[1], self.z_safe])
            rel = g[:2] - self.start[:2]
            r = np.linalg.norm(rel)
            # Descend on a cone over the start point, from its side away from the object: the
            # target sinks from the safe height at DESCENT_RADIUS to the push height at 2 cm, so
            # the label changes smoothly where the descent begins and a learner that aims a
            # little off the start point still comes down (with a 2 cm disc and no cone, DAgger's
            # rollouts on unseen objects hovered beside it: docs/push.md).
            if r < 0.02 or (r < DESCENT_RADIUS and rel @ u <= 0.01):
                self.phase = "down"
                goal = self.start + max(0.0, r - 0.02) / (DESCENT_RADIUS - 0.02) * (over - self.start)
            else:
                self.phase, goal = "above", over
            d = goal - g
            n = np.linalg.norm(d)
            self.cmd = g + (d if n <= MEMORYLESS_LEAD else d * (MEMORYLESS_LEAD / n))
        return np.concatenate([self.cmd, self._quat(u), [-1.0]])


# -- the library ---------------------------------------------------------------------------------

LIBRARY_FILE = Path(__file__).resolve().parent.parent / "models" / "push_library.json"


def load_library(path: Path = LIBRARY_FILE) -> dict:
    """{behavior name: {"subset": ..., "params": {...}, ...}} of the shipped push library."""
    if not path.is_file():
        return {}
    return json.loads(path.read_text())["behaviors"]


def _register_library() -> None:
    for name, entry in load_library().items():
        register("push", name, lambda n=name, e=entry: PushController(n, e["params"], e["subset"]))


_register_library()
