"""What a real hand would feel, read off the simulator: the finger gap, how far the fingers sink
into the object, the external force on the robot, and the grip force.

HandProbe reads one state (after a control step); PhysicsRecord keeps the extremes of an
episode, which every rollout stores beside its outcome, so that a success a real Franka Hand
could not have had (held wider than its 80 mm stroke, or a fingertip sunk into the object) is
counted as an artefact of the simulator. `step_with_reflex` runs a control step with the arm's
collision reflex. `physics_facts` runs the standard probes of the hand alone.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from vglb.sim.robot import (FINGER_BODIES, FINGER_JOINTS, FINGERTIP_BELOW_TCP, GRIP_FORCE, STROKE, PandaController,
                             top_down_rotation)
from vglb.sim.scene import CONTROL_DT, OBJECT_BODY, SUBSTEPS, _base_spec, add_object_geom
from vglb.world import TABLE_TOP

# A success beyond these is an artefact: the stroke (with 0.5 mm for the solver) and a
# penetration that a real pad's compliance would not show (1.5 mm).
MAX_GAP, MAX_PENETRATION = STROKE + 0.0005, 0.0015
# The arm's collision reflex: Franka's robot stops when the external force on it passes the
# upper collision threshold set with Robot::setCollisionBehavior (include/franka/robot.h).
# libfranka's examples (examples/examples_common.cpp, setDefaultBehavior;
# https://github.com/frankaemika/libfranka) set 20 N on each Cartesian axis while accelerating
# and decelerating and 10 N at constant velocity; we take the 20 N, having no phase signal.
# The reflex acts on an estimate of the external force from the joint torque sensors, which feel
# an impact through the arm's inertia and servos, not as the 2 ms spike a rigid-contact
# simulator gives: our estimate is the robot's net contact force (its contact sensor) averaged
# over the last REFLEX_WINDOW seconds (one control step; our assumption, not a Franka figure),
# tested after every physics step, as the real reflex runs at the 1 kHz control rate.
COLLISION_FORCE = 20.0
REFLEX_WINDOW = CONTROL_DT
# The guarded descent (docs/grasp.md): the last GUARD_DISTANCE of a grasp's approach runs at
# GUARD_SPEED and stops on contact, as frankx (https://github.com/pantor/frankx) does on a real
# Panda: examples/reaction.py moves down with Reaction(Measure.ForceZ < -5.0,
# CartesianPoseStopMotion()), a 5 N force against the motion stopping it where it is; its
# examples/grasping.py runs at set_dynamic_rel(0.03), 3 % of the Panda's 1.7 m/s Cartesian
# limit, 5.1 cm/s (its commented-out reaction there is 7 N). The distance covers the deepest
# fingertip-to-top contact of the library's grasps (2.3 cm deep, 8.9 mm of fingertip) with room
# for perception (the issue 42 audit's 6 cm). The force is the reflex's own estimate (the
# windowed contact force), along the approach only (Guard).
GUARD_FORCE = 5.0      # N
GUARD_SPEED = 0.05     # m/s
GUARD_DISTANCE = 0.06  # m
# After a stop the hand backs off this far along the approach before it closes, as frankx's
# examples/reaction.py reacted to its 5 N before it used CartesianPoseStopMotion (commit
# 20ef154: StopMotion(Affine(0.0, 0.0, 0.002), 0.0), 2 mm back up), so that the fingers do not
# close while pressed on what stopped them.
GUARD_BACKOFF = 0.002  # m


class CollisionReflex:
    """The reflex's estimate: the robot's net contact force, averaged over REFLEX_WINDOW: the
    window's state (its last n forces, their running sum), which step_with_reflex updates.
    Python floats, not numpy: this runs every physics step, where numpy's per-call overhead on
    3-vectors would cost about a tenth of the rollout (the same IEEE arithmetic either way)."""

    def __init__(self, model: mujoco.MjModel):
        self.n = max(1, int(round(REFLEX_WINDOW / model.opt.timestep)))
        self.reset()

    def reset(self) -> None:
        """A new episode: nothing felt yet."""
        self.window = [(0.0, 0.0, 0.0)] * self.n
        self.total, self.i = (0.0, 0.0, 0.0), 0


@dataclass
class Guard:
    """A motion reaction, as frankx's Reaction(Measure.ForceZ < -5.0, CartesianPoseStopMotion()):
    `approach` is the guarded motion's direction (a unit vector); the first physics step the
    reflex's force estimate against it (what the surface in the way pushes the hand back with)
    passes `force` (N), the arm stops where it is, as the reflex stops it but with no failure.
    Forces across the approach (a side grasp's sweep, a finger brushing a wall) do not count.
    `stopped`: that force (N), once it fired; a fired guard stays fired (its motion has ended)."""

    approach: tuple
    force: float = GUARD_FORCE
    stopped: float | None = None


def step_with_reflex(model: mujoco.MjModel, data: mujoco.MjData, ctrl: PandaController, reflex: CollisionReflex,
                     substeps: int, armed: bool = True, guard: Guard | None = None) -> float | None:
    """Run one control step of `substeps` physics steps. The arm's servo targets the controller
    set for this step are reached by linear interpolation from the last step's, physics step by
    physics step, as the Panda's 1 kHz motion generator interpolates (a target that jumped once
    per control step would slam the arm into what it touches); the hand's drive runs every
    physics step too. The first time the robot's windowed contact force passes COLLISION_FORCE
    on an axis (when `armed`) the arm stops where it is (ctrl.stop) for the rest of the step.
    Returns that force (N, the largest axis), or None when the reflex did not fire. A `guard`
    not yet fired (with `armed`) is tested in the same physics steps, after the reflex: when
    it fires the arm stops the same way and guard.stopped says with what force."""
    # Every physics step's Python is here, so it is kept to Python floats and one read of the
    # sensors per step; the arithmetic is that of the plain loop (tests/test_step_speed.py):
    # the targets row k is start + step * (k + 1), and the reflex's window that of the plain running sum.
    sd, u, fired = data.sensordata, data.ctrl, None
    a = ctrl.contact_adr.start
    goal, start = data.ctrl.copy(), ctrl.applied
    step = (goal - start) / substeps
    targets = start + step * _step_numbers(substeps)
    window, n, i = reflex.window, reflex.n, reflex.i
    tx, ty, tz = reflex.total
    drive, mj_step = ctrl.drive_fingers, mujoco.mj_step
    sensors = sd.tolist()
    moving = True
    watch = armed and guard is not None and guard.stopped is None
    if watch:
        # The contact sensor reads the force the robot exerts on what it touches: the push back
        # against the approach is that force's component along it.
        gx, gy, gz = guard.approach
        limit = guard.force
    for k in range(substeps):
        if moving:
            u[:] = targets[k]
        drive(sensors)
        mj_step(model, data)
        sensors = sd.tolist()
        x, y, z = sensors[a], sensors[a + 1], sensors[a + 2]
        ox, oy, oz = window[i]
        tx, ty, tz = tx + (x - ox), ty + (y - oy), tz + (z - oz)
        window[i] = (x, y, z)
        i = (i + 1) % n
        if armed and fired is None:
            peak = max(abs(tx), abs(ty), abs(tz)) / n
            if peak > COLLISION_FORCE:
                ctrl.stop()
                fired, moving = float(peak), False
            elif watch and (tx * gx + ty * gy + tz * gz) / n > limit:
                ctrl.stop_motion()
                moving = watch = False
                guard.stopped = float((tx * gx + ty * gy + tz * gz) / n)
    reflex.total, reflex.i = (tx, ty, tz), i
    ctrl.applied = data.ctrl.copy()
    return fired


_STEP_NUMBERS: dict[int, np.ndarray] = {}


def _step_numbers(substeps: int) -> np.ndarray:
    """The column 1, 2, ..., substeps (floats): the interpolation's multipliers."""
    col = _STEP_NUMBERS.get(substeps)
    if col is None:
        col = _STEP_NUMBERS[substeps] = np.arange(1, substeps + 1, dtype=float)[:, None]
    return col


@dataclass
class PhysicsRecord:
    """The extremes of one episode (SI units). `max_finger_gap`: the widest the fingers were
    while one of them touched the object (0: never touched; an open hand alone is no grasp);
    `grip_force_lifted`: the median, over the steps the object was lifted, of the smaller
    finger's normal force on it (None: never lifted)."""

    max_finger_gap: float = 0.0
    max_mirror_error: float = 0.0
    max_penetration: float = 0.0
    max_external_force: float = 0.0
    grip_force_lifted: float | None = None

    def artefact(self) -> bool:
        """Whether the hand broke a real Franka Hand's limits: held the object wider than it
        opens, or sank a fingertip deeper into it than a pad's compliance allows. (The third
        limit, the arm's contact force, the collision reflex enforces: it ends the episode.)"""
        return self.max_finger_gap > MAX_GAP or self.max_penetration > MAX_PENETRATION

    def to_dict(self) -> dict:
        return {k: (None if v is None else round(float(v), 6)) for k, v in asdict(self).items()}


class HandProbe:
    """Reads the hand's physics from a scene built by vglb.sim.scene (or one like it)."""

    def __init__(self, model: mujoco.MjModel, object_body: str = OBJECT_BODY):
        self.model = model
        names = [model.body(i).name for i in range(model.nbody)]
        self.robot = np.array([n.startswith("panda_") for n in names])
        self.fingers = {model.body(n).id: k for k, n in enumerate(FINGER_BODIES)}
        self.object = model.body(object_body).id if object_body in names else -1
        self.finger_qadr = [model.jnt_qposadr[model.joint(n).id] for n in FINGER_JOINTS]
        # Per geom, once per compiled model: whether it is the robot's, and which finger (0, 1)
        # it belongs to (-1: none); whether it is the object's.
        body = model.geom_bodyid
        self.geom_robot = self.robot[body]
        self.geom_finger = np.full(model.ngeom, -1, int)
        for b, k in self.fingers.items():
            self.geom_finger[body == b] = k
        self.geom_object = body == self.object
        # The same as Python lists, for the few contacts picked at each read.
        self._robot, self._finger, self._object = (a.tolist() for a in (self.geom_robot, self.geom_finger,
                                                                         self.geom_object))
        self._f = np.zeros(6)
        self._f3 = self._f[:3]
        self.reflex = CollisionReflex(model)  # the standard probes' reflex (envs keep their own)

    def read(self, data: mujoco.MjData) -> dict:
        """gap, mirror error, penetration (m), external force on the robot and each finger's
        normal force on the object (N), at this state. The contacts between the robot and the
        rest are picked with numpy over data.contact; each one's force is then taken in
        contact order, with the arithmetic of the plain loop (tests/test_step_speed.py)."""
        m, f, f3 = self.model, self._f, self._f3
        q1, q2 = data.qpos[self.finger_qadr[0]], data.qpos[self.finger_qadr[1]]
        # The sum is kept in Python floats, in contact order: x + y and x - y (for x + (-y))
        # are the same IEEE operations numpy's += does on each element.
        ex = ey = ez = 0.0
        finger_force = [0.0, 0.0]
        penetration = 0.0
        hits = None
        if data.ncon:
            con = data.contact
            g1, g2 = con.geom1, con.geom2
            hits = np.flatnonzero(self.geom_robot[g1] != self.geom_robot[g2]).tolist()
            if hits:
                frames, dist = con.frame.reshape(-1, 3, 3), con.dist
                g1, g2 = g1.tolist(), g2.tolist()
                robot, finger, on_object = self._robot, self._finger, self._object
                for i in hits:
                    a, b = g1[i], g2[i]
                    mujoco.mj_contactForce(m, data, i, f)
                    wx, wy, wz = (frames[i].T @ f3).tolist()  # force on geom2, in the world frame
                    if robot[a]:
                        ex, ey, ez = ex - wx, ey - wy, ez - wz
                        k, o = finger[a], on_object[b]
                    else:
                        ex, ey, ez = ex + wx, ey + wy, ez + wz
                        k, o = finger[b], on_object[a]
                    if k >= 0 and o:
                        finger_force[k] += f[0]
                        penetration = max(penetration, -float(dist[i]))
        if hits:
            external = np.array([ex, ey, ez])
            # np.linalg.norm of a vector is sqrt(x.dot(x)), both correctly rounded; np.max's NaN kept.
            norm = math.sqrt(external.dot(external))
            axis = math.nan if math.isnan(ex) or math.isnan(ey) or math.isnan(ez) else max(abs(ex), abs(ey), abs(ez))
        else:
            norm = axis = 0.0  # no force on the robot
        return {"gap": float(q1 + q2), "mirror_error": float(abs(q1 - q2)), "penetration": float(penetration),
                "external_force": norm, "external_axis_max": axis, "finger_forces": finger_force}


class EpisodeMonitor:
    """The HandProbe readings of every control step of an episode, kept as a PhysicsRecord."""

    def __init__(self):
        self._record, self._lifted, self._median_of = PhysicsRecord(), [], 0

    @property
    def record(self) -> PhysicsRecord:
        """The record so far (the median grip force taken when it is read, not every step)."""
        if self._median_of != len(self._lifted):
            self._record.grip_force_lifted = float(np.median(self._lifted))
            self._median_of = len(self._lifted)
        return self._record

    def update(self, r: dict, lifted: bool) -> None:
        """Take this step's reading (HandProbe.read) into the record."""
        rec = self._record
        if max(r["finger_forces"]) > 0:
            rec.max_finger_gap = max(rec.max_finger_gap, r["gap"])
        rec.max_mirror_error = max(rec.max_mirror_error, r["mirror_error"])
        rec.max_penetration = max(rec.max_penetration, r["penetration"])
        rec.max_external_force = max(rec.max_external_force, r["external_force"])
        if lifted:
            self._lifted.append(min(r["finger_forces"]))


# -- the standard probes of the hand (`vglb physics-facts`) ------------------------------------

PROBE_RIM, PROBE_BLOCK = 0.003, 0.06  # m: a thin rim and a block, clamped across their thickness
TARGETS = {"max_finger_gap_mm": (None, 80.5), "finger_mirror_error_mm": (None, 1.0), "max_penetration_mm": (None, 1.5),
           "grip_force_thin_n": (63.0, 77.0), "grip_force_wide_n": (63.0, 77.0)}


def _scene(block_thickness: float | None):
    """The Panda at home over the table, with (optionally) a fixed block between its fingertips,
    `block_thickness` across the closing axis (world y at home), 4 x 4 cm otherwise."""
    spec = _base_spec().copy()
    model, data, ctrl = _at_home(spec)
    tcp = data.site_xpos[ctrl.site].copy()
    if block_thickness is not None:
        body = spec.worldbody.add_body(name=OBJECT_BODY, pos=list(tcp))
        add_object_geom(spec, body.add_geom(name="probe_block", type=mujoco.mjtGeom.mjGEOM_BOX,
                                            size=[0.02, block_thickness / 2, 0.02]), "steel")
        model, data, ctrl = _at_home(spec)
    return model, data, ctrl, tcp


def _at_home(spec):
    """`spec` compiled, the Panda at home with the gripper open, kinematics computed: (model, data, controller)."""
    model = spec.compile()
    data = mujoco.MjData(model)
    ctrl = PandaController(model, data, CONTROL_DT)
    ctrl.reset()
    mujoco.mj_forward(model, data)
    return model, data, ctrl


def _run(model, data, ctrl, probe, steps: int, target, gripper: float, push=None) -> list:
    """Hold the hand at `target` (top-down) for `steps` control steps, gripper command in [0, 1];
    `push(data)` applies external loads each step. The probe's readings, one per step, each
    with "reflex": the force that fired the collision reflex in that step (or None). The
    reflex's window lives on the probe, so successive calls on one scene continue it."""
    readings, reflex = [], probe.reflex
    for _ in range(steps):
        ctrl.command(target, top_down_rotation(0.0), gripper)
        if push is not None:
            push(data)
        fired = step_with_reflex(model, data, ctrl, reflex, SUBSTEPS, armed=push is None)
        readings.append({**probe.read(data), "reflex": fired})
    return readings


def _finger_axis(model, data, finger: int) -> np.ndarray:
    """Unit vector from the hand's centre out through one finger (along the closing axis)."""
    hand = model.body("panda_hand").id
    approach = data.xmat[hand].reshape(3, 3)[:, 2]
    d = data.xpos[model.body(FINGER_BODIES[finger]).id] - data.xpos[hand]
    d -= (d @ approach) * approach
    return d / np.linalg.norm(d)


def physics_facts(settle_s: float = 1.5) -> dict:
    """The hand's standard probes, on the simulated Panda as it is:

    max_finger_gap_mm       fingers at the open limit, each pushed outward by the grasp force
    finger_mirror_error_mm  fingers half open, one pushed inward by the grasp force: |q1 - q2|
    max_penetration_mm      the deepest finger-block penetration in the two grasps below
    grip_force_thin_n       the weaker finger's steady normal force, closed on a fixed 3 mm rim
    grip_force_wide_n       the same on a fixed 6 cm block
    collision_threshold_n   the threshold of the collision reflex that stopped the arm pressing
                            the closed hand down into the table (None: it never stopped);
                            force_at_stop_n, the force in the physics step it fired (an impact
                            at speed passes the threshold within one 2 ms step), and
                            press_force_peak_n, the largest force over the 3 s
    guard_force_n, guard_speed_mm_s, guard_distance_mm, guard_backoff_mm
                            the guarded descent's setting (GUARD_FORCE, GUARD_SPEED,
                            GUARD_DISTANCE, GUARD_BACKOFF)
    guard_stop_n            the open hand's guarded descent onto a fixed block wider than the
                            stroke (12 cm): the reflex estimate against the approach in the
                            physics step the guard stopped the arm (None: it never stopped);
                            guard_reflex_fired, whether the collision reflex (armed throughout,
                            every physics step) fired in that descent or the 1 s held after it
    """
    steps = int(round(settle_s / CONTROL_DT))
    out = {}
    # Spread: both fingers pushed outward while commanded open.
    model, data, ctrl, tcp = _scene(None)
    probe = HandProbe(model)
    axes = [_finger_axis(model, data, k) for k in (0, 1)]
    ids = [model.body(n).id for n in FINGER_BODIES]

    def spread(d):
        for k in (0, 1):
            d.xfrc_applied[ids[k], :3] = GRIP_FORCE * axes[k]
    out["max_finger_gap_mm"] = 1e3 * max(r["gap"] for r in _run(model, data, ctrl, probe, steps, tcp, 1.0, spread))
    # Mirror: half open, finger 2 (the coupled one) pushed inward.
    model, data, ctrl, tcp = _scene(None)
    probe = HandProbe(model)

    def squeeze(d):
        d.xfrc_applied[ids[1], :3] = -GRIP_FORCE * axes[1]
    out["finger_mirror_error_mm"] = 1e3 * max(r["mirror_error"] for r in
                                              _run(model, data, ctrl, probe, steps, tcp, 0.5, squeeze))
    # Grasps of a thin rim and a wide block: steady force over the last quarter, deepest penetration.
    pen = 0.0
    for key, t in (("grip_force_thin_n", PROBE_RIM), ("grip_force_wide_n", PROBE_BLOCK)):
        model, data, ctrl, tcp = _scene(t)
        readings = _run(model, data, ctrl, HandProbe(model), steps, tcp, 0.0)
        tail = readings[-max(1, steps // 4):]
        out[key] = float(np.mean([min(r["finger_forces"]) for r in tail]))  # a grasp is its weaker finger
        pen = max(pen, max(r["penetration"] for r in readings))
    out["max_penetration_mm"] = 1e3 * pen
    # Press the closed hand down into the table, with the collision reflex on.
    model, data, ctrl, tcp = _scene(None)
    probe = HandProbe(model)
    start = np.array([0.5, 0.0, TABLE_TOP + 0.06])
    below = np.array([0.5, 0.0, TABLE_TOP - 0.05])
    peak, fired = 0.0, None
    n = int(round(3.0 / CONTROL_DT))
    for k in range(n):
        if fired is None:
            r = _run(model, data, ctrl, probe, 1, start + (below - start) * min(1.0, k / (n / 3)), 0.0)[-1]
            fired = r["reflex"]
        else:  # stopped: the arm holds where the reflex left it
            mujoco.mj_step(model, data, SUBSTEPS)
            r = probe.read(data)
        peak = max(peak, r["external_force"])
    out["collision_threshold_n"] = COLLISION_FORCE if fired is not None else None
    out["force_at_stop_n"] = fired
    out["press_force_peak_n"] = peak
    out["guard_force_n"], out["guard_speed_mm_s"] = GUARD_FORCE, 1e3 * GUARD_SPEED
    out["guard_distance_mm"], out["guard_backoff_mm"] = 1e3 * GUARD_DISTANCE, 1e3 * GUARD_BACKOFF
    out["guard_stop_n"], reflex_fired = _guarded_descent()
    out = {k: (None if v is None else round(float(v), 2)) for k, v in out.items()}
    out["guard_reflex_fired"] = reflex_fired
    out["targets"] = {k: {"min": lo, "max": hi, "met": out[k] is not None and (lo is None or out[k] >= lo)
                          and (hi is None or out[k] <= hi)} for k, (lo, hi) in TARGETS.items()}
    out["targets"]["collision_threshold_n"] = {"met": out["collision_threshold_n"] is not None}
    out["targets"]["guard_stop_n"] = {"met": out["guard_stop_n"] is not None and not reflex_fired}
    return out


def _guarded_descent() -> tuple:
    """The open hand coming straight down at GUARD_SPEED, guarded, onto a fixed 12 x 12 cm steel
    block whose top is 3 cm below the fingertips, then held 1 s where it stopped: (the guard's
    stop force or None, whether the collision reflex fired)."""
    spec = _base_spec().copy()
    model, data, ctrl = _at_home(spec)
    tcp = data.site_xpos[ctrl.site].copy()
    top = tcp[2] - FINGERTIP_BELOW_TCP - 0.03
    body = spec.worldbody.add_body(name=OBJECT_BODY, pos=[tcp[0], tcp[1], top - 0.02])
    add_object_geom(spec, body.add_geom(name="probe_block", type=mujoco.mjtGeom.mjGEOM_BOX,
                                        size=[0.06, 0.06, 0.02]), "steel")
    model, data, ctrl = _at_home(spec)
    reflex, guard, target, fired, held = CollisionReflex(model), Guard((0.0, 0.0, -1.0)), tcp.copy(), None, None
    step = GUARD_SPEED * CONTROL_DT
    for _ in range(int(round(0.05 / step + 1.0 / CONTROL_DT))):  # down to 2 cm into the block, 1 s more
        if guard.stopped is None:
            target[2] = max(target[2] - step, top - 0.02)
        elif held is None:  # stopped: the command backs off from where the hand is, as the grasp behaviors' does
            held = target = data.site_xpos[ctrl.site] + np.array([0.0, 0.0, GUARD_BACKOFF])
        ctrl.command(target, top_down_rotation(0.0), 1.0)
        fired = fired or step_with_reflex(model, data, ctrl, reflex, SUBSTEPS, guard=guard)
    return guard.stopped, fired is not None
