"""The 26 transport behaviors of supplement F.2: 13 grasps, each followed by a place or a pour.

The grasps (F.2's three families; "front" is the object's side that faces the robot, -x, and
left is the robot's left, +y):
- top, wrist yaw 0 / 45 / 90 / 135 / 180 deg (turning clockwise seen from above, so that all five
  are within the last joint's range; 0 and 180 close along the same line, the hand turned about):
  straight down at the centre of the object's box, the TCP at the box's mid-height (pads across
  its widest part: a pinch above it presses a round food into the table, and the arm's collision
  reflex stops it) but at most TOP_MAX_DEPTH below its top: the palm's underside, flat across
  the hand's 20 cm, is PALM_ABOVE_TCP above the TCP and must stay TOP_PALM_CLEARANCE above the
  top (a container's rim or a box's lid under it trips the reflex on closing), fingers closing
  along world y turned by the yaw (Table 2's convention, vglb.behaviors.grasp);
- rim, at the left / front-left / front / front-right / right: straight down onto the object's
  outer edge in that direction (where its points reach farthest), fingers straddling it RIM_INSET
  inside that edge, RIM_DEPTH below the edge's top, closing across it, opened RIM_OPENING (the
  inner finger goes 3.6 cm in: into a container clear of its far wall, past a narrow food or into
  a bagel's hole);
- side, from the left / front-left / front: the hand horizontal, coming in from that side, fingers
  closing horizontally across the object SIDE_REACH deep from its near face (at its centre if it is
  smaller), at its centre height but never lower than SIDE_MIN_HEIGHT (the hand's body stays clear
  of the table). Before a pour whose tilt turns the hand about its own axis by more than
  PRE_ROLL_ABOVE (from the front), the hand first turns half a turn the other way
  about that axis, TURN_RAISE above the pre-grasp point (the hand's body swings 10 cm about its
  axis: lower, it meets the table) and then goes down to it: the fingers close on the same line,
  and the last joint (+-166 deg), which the grasp leaves 1.4-2.3 rad short of its limit in the
  sense the pour turns it (measured), has the room for the pour's turn.
Every grasp runs vglb.behaviors.grasp's phase machine (pre-grasp 8 cm back, descend, close, lift
8 cm), on the object's centroid and box, observed once from the 5 views as F.2 does.

Then, the choices F.2 leaves open (ours):
- place: carry the object's centre (closed loop, as the grasp's carry) PLACE_ABOVE over the plate's
  well centre, lower it until its bottom is PLACE_DROP above the well, open, retreat RETREAT up;
- pour: carry the container so that its lip on the plate's side (the box's -y edge at its top) is
  POUR_LIP_OFFSET short of the plate centre (on the start side), POUR_HEIGHT above the plate's
  base (a side pour from the front-left turns the container on the way by CARRY_YAW about its
  vertical axis, at POUR_SPEED, so that the hand points along -y as from the left: with the hand
  still pointing in from the front-left, the tilt drives joint 5 into its limit on every arm
  branch the carry can reach, pre-rolled or not, measured); tilt hand and container about the
  horizontal axis through the lip across the container-to-plate direction (world x) at POUR_SPEED
  to POUR_ANGLE, mouth toward the plate; hold POUR_HOLD steps; turn back upright at the same speed
  and hold the container there.
"""
from __future__ import annotations

import mujoco
import numpy as np

from vglb.behaviors.base import AbstractState, register
from vglb.behaviors.grasp import EDGE_BAND, PlannedGrasp, _above_table
from vglb.errors import VglbError
from vglb.objects import ingredients
from vglb.objects.catalogue import TRANSPORT_PLATE
from vglb.sim.robot import FINGERTIP_BELOW_TCP, PALM_ABOVE_TCP, hand_rotation
from vglb.world import TABLE_TOP

TOP_YAWS = (0, 45, 90, 135, 180)
SIDES = {"left": 90.0, "front-left": 135.0, "front": 180.0, "front-right": 225.0, "right": 270.0}
RIM_SIDES = ("left", "front-left", "front", "front-right", "right")
SIDE_SIDES = ("left", "front-left", "front")
GRASPS = ([("top", y) for y in TOP_YAWS] + [("rim", s) for s in RIM_SIDES] + [("side", s) for s in SIDE_SIDES])

TOP_PALM_CLEARANCE = 0.01  # m: covers the 3 mm perception noise and the hand's 2-5 mm lag on the descent (measured)
TOP_MAX_DEPTH = PALM_ABOVE_TCP - TOP_PALM_CLEARANCE  # m: a top grasp's TCP below the object's top, at most
RIM_INSET = 0.006      # m: the fingers' centre inside the edge (a 2-6 mm wall's middle, or a food's edge)
RIM_DEPTH = 0.015      # m: the fingertips below the edge's top
RIM_OPENING = 0.75     # of each finger's 4 cm
SIDE_REACH = 0.035     # m: how deep from the near face a side grasp takes the object
SIDE_MIN_HEIGHT = 0.06  # m: a side grasp's TCP above the table (ours, measured: at 4 cm the hand meets the table)

PLATE_WELL = np.array([TRANSPORT_PLATE[0], TRANSPORT_PLATE[1], TRANSPORT_PLATE[2] + ingredients.PLATE_T])
PLACE_ABOVE, PLACE_DROP, RETREAT = 0.06, 0.01, 0.1  # m
POUR_HEIGHT, POUR_LIP_OFFSET = 0.16, 0.03  # m
POUR_ANGLE, POUR_SPEED = np.radians(110.0), np.radians(4.0)  # rad, rad per control step (100 deg/s)
POUR_HOLD = 25  # control steps (1 s)
PRE_ROLL_ABOVE = np.radians(45.0)  # rad: the pour's turn of the hand about its own axis beyond which it pre-rolls
TURN_RAISE = 0.12  # m above the pre-grasp point where the hand pre-rolls
CARRY_YAW = {"front-left": np.radians(-45.0)}  # rad: side pours that turn the container about its vertical axis on the carry
TIMEOUT = {"carry": 60, "lower": 25, "open": 20, "down": 30}  # control steps
SPEED = {"carry": 0.015, "lower": 0.01, "retreat": 0.015}  # m per control step


def behavior_name(index: int) -> str:
    action = "place" if index < len(GRASPS) else "pour"
    family, param = GRASPS[index % len(GRASPS)]
    return f"t{index:02d}_{action}_{family}_{'yaw' + str(param) if family == 'top' else param}"


def _wrist(eta: float) -> float:
    """Of the two wrist yaws that close the fingers along the same line, the one in [-135, 45)
    deg: the Panda's last joint (+-166 deg) then stays within 135 deg of the middle of its range."""
    return (eta + 135.0) % 180.0 - 135.0


def _rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat(rot: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rot).reshape(9))
    return q


class TransportBehavior(PlannedGrasp):
    """One of F.2's grasps (`family`, `param`) then a place or a pour (`action`)."""

    task = "transport"

    def __init__(self, index: int):
        if not 0 <= index < 2 * len(GRASPS):
            raise VglbError(f"transport behavior index {index} out of range 0..{2 * len(GRASPS) - 1}")
        self.index = index
        self.action = "place" if index < len(GRASPS) else "pour"
        self.family, self.param = GRASPS[index % len(GRASPS)]
        self.name = behavior_name(index)
        self.plate_well = PLATE_WELL.copy()  # where it places or pours (a test moves it off the plate)

    def params(self) -> dict:
        p = {"action": self.action, "grasp": self.family, ("yaw" if self.family == "top" else "side"): self.param,
             "top_grasp": self.family != "side"}
        if self.family == "top":
            p["max_depth"] = round(TOP_MAX_DEPTH, 4)
        if self._pre_roll_sense():
            p["pre_roll_deg"] = 180
        if self._carry_yaw():
            p["carry_yaw_deg"] = round(float(np.degrees(self._carry_yaw())), 1)
        return p

    def _pre_roll_sense(self) -> float:
        """-1 or +1: the sense (about the approach) the hand turns half a turn in before the
        grasp, opposite to the pour's turn about it; 0: no pre-roll. The pour turns the hand by
        POUR_ANGLE about world x, of which (x . approach) about its own axis."""
        if self.action != "pour" or self.family != "side":
            return 0.0
        along = -np.cos(np.radians(SIDES[self.param]) + self._carry_yaw())  # x . approach at the pour (the approach is -d)
        return -float(np.sign(along)) if abs(along) * POUR_ANGLE > PRE_ROLL_ABOVE else 0.0

    def _carry_yaw(self) -> float:
        return CARRY_YAW.get(self.param, 0.0) if self.action == "pour" and self.family == "side" else 0.0

    # -- the grasp ---------------------------------------------------------------------------
    def plan(self, state: AbstractState):
        centre, lo, hi = state.box_centre, state.box_lo, state.box_hi
        pts = state.object_points if state.object_points is not None and len(state.object_points) else None
        if self.family == "top":
            g = np.array([centre[0], centre[1], _above_table(max(centre[2], hi[2] - TOP_MAX_DEPTH))])
            return g, np.array([0.0, 0.0, -1.0]), hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, -float(self.param))
        phi = np.radians(SIDES[self.param])
        d = np.array([np.cos(phi), np.sin(phi), 0.0])
        reach = self._reach(d, centre, lo, hi, pts)
        if self.family == "rim":
            g = centre + d * (reach - RIM_INSET)
            top = hi[2]
            if pts is not None:
                near = pts[np.linalg.norm(pts[:, :2] - g[:2], axis=1) < EDGE_BAND]
                top = near[:, 2].max() if len(near) else top
            g[2] = _above_table(top - RIM_DEPTH + FINGERTIP_BELOW_TCP)
            eta = _wrist(np.degrees(phi) - 90.0)  # fingers close along d, across the edge
            return g, np.array([0.0, 0.0, -1.0]), hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, eta)
        g = centre + d * max(0.0, reach - SIDE_REACH)
        g[2] = max(centre[2], TABLE_TOP + SIDE_MIN_HEIGHT)
        return g, -d, hand_rotation(d, 0.0, _wrist(np.degrees(phi)))  # fingers close horizontally, across d

    @staticmethod
    def _reach(d, centre, lo, hi, pts) -> float:
        """How far the object reaches from its box centre along the horizontal direction d."""
        if pts is not None:
            return float(((pts[:, :2] - centre[:2]) @ d[:2]).max())
        half = (hi - lo)[:2] / 2
        return float(np.abs(half * d[:2]).sum())

    def reset(self, state: AbstractState) -> None:
        super().reset(state)
        if self.family == "rim":
            self.opening = min(self.opening, RIM_OPENING)
        self.grasp_rot = hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, 0.0)  # replaced at the grasp
        self.tilt = 0.0
        self.pre_roll = self._pre_roll_sense() * np.pi  # rad still to turn before the descent
        if self.pre_roll:
            self.pregrasp_below = self.pregrasp.copy()  # where the hand goes down to after the turn
            self.pregrasp = self.pregrasp + np.array([0.0, 0.0, TURN_RAISE])  # where the approach ends

    def _pre_roll_step(self, state: AbstractState) -> np.ndarray:
        """One step of the pre-roll: "turn" about the hand's axis at POUR_SPEED, then "down" to
        the pre-grasp point; then the grasp's descent."""
        open_ = 2.0 * self.opening - 1.0
        if self.phase == "turn":
            step = float(np.clip(self.pre_roll, -POUR_SPEED, POUR_SPEED))
            self.pre_roll -= step
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, self.quat)
            turn, quat = np.zeros(4), np.zeros(4)
            mujoco.mju_axisAngle2Quat(turn, rot.reshape(3, 3)[:, 2], step)
            mujoco.mju_mulQuat(quat, turn, self.quat)
            self.quat = quat
            if abs(self.pre_roll) < 1e-9:
                self.pre_roll = 0.0
                self.phase, self.phase_steps = "down", 0
        else:
            self.phase_steps += 1
            reached = self._goto(state, self.pregrasp_below, SPEED["carry"])
            if reached or self.phase_steps >= TIMEOUT["down"]:
                self.pregrasp = self.pregrasp_below
                self.phase, self.phase_steps = "descend", 0
        return np.concatenate([self.cmd, self.quat, [open_]])

    # -- after the lift ------------------------------------------------------------------------
    def _begin_transport(self, state: AbstractState) -> None:
        """At the end of the lift: where the hand holds the object, and where it takes it."""
        self.grasp_rot = np.zeros(9)
        mujoco.mju_quat2Mat(self.grasp_rot, self.quat)
        self.grasp_rot = self.grasp_rot.reshape(3, 3)
        hand = state.gripper_pos
        if self.action == "place":
            bottom = state.object_pos[2] - state.box_lo[2]  # object centre above its lowest point
            self.put = self.plate_well + np.array([0.0, 0.0, bottom + PLACE_DROP])
        else:
            self.yaw, self.yawed = self._carry_yaw(), 0.0
            lip = np.array([state.object_pos[0], state.box_lo[1], state.box_hi[2]])
            self.lip_offset = lip - state.object_pos
            self.pivot = self.plate_well + np.array([0.0, POUR_LIP_OFFSET, POUR_HEIGHT - ingredients.PLATE_T])
            # Where the container is now: observed when live; else (observed once, before the
            # grasp) where the hand holds it, not where it stood before the lift.
            held_at = state.object_pos if state.live else hand - self.hold_offset
            if self.yaw:  # hand and box turn with the container about its vertical axis through its centre
                turn, half = _rot_z(self.yaw), (state.box_hi - state.box_lo) / 2
                centre = turn @ (state.box_centre - state.object_pos)
                self.lip_offset[1] = centre[1] - abs(np.sin(self.yaw)) * half[0] - abs(np.cos(self.yaw)) * half[1]
                self.hand_from_pivot = turn @ (hand - held_at) - self.lip_offset
            else:
                self.hand_from_pivot = hand - (held_at + self.lip_offset)
        self.phase, self.phase_steps = "carry", 0

    def _object_offset(self, state: AbstractState) -> np.ndarray:
        """The hand's offset from the object's centre (as observed now when live, else as taken)."""
        return state.gripper_pos - state.object_pos if state.live else self.hold_offset

    def act(self, state: AbstractState) -> np.ndarray:
        if self.phase in ("turn", "down"):
            return self._pre_roll_step(state)
        if self.phase in ("approach", "descend", "close", "lift"):
            action = super().act(state)
            if self.phase == "descend" and self.pre_roll:  # above the pre-grasp point: turn first
                self.phase, self.phase_steps = "turn", 0
            elif self.phase == "carry":  # the grasp machine just finished its lift
                self._begin_transport(state)
            return action
        self.phase_steps += 1
        grip, p = -1.0, self.phase
        if self.action == "place":
            if p == "carry":
                target = self.put + [0.0, 0.0, PLACE_ABOVE] + self._object_offset(state)
                if self._goto(state, target, SPEED["carry"]) or self.phase_steps >= TIMEOUT[p]:
                    self.phase, self.phase_steps = "lower", 0
            elif p == "lower":
                if self._goto(state, self.put + self._object_offset(state), SPEED[p]) or self.phase_steps >= TIMEOUT[p]:
                    self.phase, self.phase_steps = "open", 0
            elif p == "open":
                grip = 1.0
                if self.phase_steps >= TIMEOUT[p]:
                    self.retreat_to = self.cmd + [0.0, 0.0, RETREAT]
                    self.phase, self.phase_steps = "retreat", 0
            else:  # retreat, then stay there open
                grip = 1.0
                self._goto(state, self.retreat_to, SPEED["retreat"])
            return np.concatenate([self.cmd, self.quat, [grip]])
        # pour
        if p == "carry":
            if self.yawed != self.yaw:
                self.yawed = float(np.clip(self.yaw, self.yawed - POUR_SPEED, self.yawed + POUR_SPEED))
                self.quat = _quat(_rot_z(self.yawed) @ self.grasp_rot)
            arrived = self._goto(state, self.pivot + self.hand_from_pivot, SPEED[p])
            if (arrived and self.yawed == self.yaw) or self.phase_steps >= TIMEOUT[p]:
                if self.yaw:
                    self.grasp_rot = _rot_z(self.yaw) @ self.grasp_rot
                self.phase, self.phase_steps = "tilt", 0
        elif p == "tilt":
            self.tilt = min(POUR_ANGLE, self.tilt + POUR_SPEED)
            if self.tilt >= POUR_ANGLE:
                self.phase, self.phase_steps = "hold", 0
        elif p == "hold":
            if self.phase_steps >= POUR_HOLD:
                self.phase, self.phase_steps = "return", 0
        else:  # return upright, then hold there
            self.tilt = max(0.0, self.tilt - POUR_SPEED)
        if p != "carry":
            r = _rot_x(self.tilt)
            self.cmd = self.pivot + r @ self.hand_from_pivot
            self.quat = _quat(r @ self.grasp_rot)
        return np.concatenate([self.cmd, self.quat, [grip]])


for _i in range(2 * len(GRASPS)):
    register("transport", behavior_name(_i), lambda i=_i: TransportBehavior(i))
