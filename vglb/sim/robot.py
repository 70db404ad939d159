"""The Franka Panda: assets from pybullet's URDF, actuation, and a Cartesian controller.

The URDF and meshes ship in the `pybullet` package. We patch the URDF for MuJoCo, decimate
its visual meshes (software rendering cost grows with triangles) and cache the result.
The arm is driven at the joints by position servos with the Panda's torque limits, and a
damped-least-squares differential IK turns end-effector targets into joint targets, so
joint limits and reach are real: an unreachable target is tracked as closely as the arm
can and reported as unreachable.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from vglb.paths import cache_dir

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
FINGER_BODIES = ("panda_leftfinger", "panda_rightfinger")
PAD_GEOMS = ("left_pad", "right_pad")
CONTACT_SENSOR = "robot_contact"
# The force each of the spindle's two stops bears (MuJoCo's tendon-limit force sensors, the
# efc_force of the stop's limit row): what the hand's drive reads every physics step.
STOP_SENSORS = ("gap_max_force", "gap_min_force")
# How far the fingertips reach below the TCP along the approach (the finger collision mesh's
# lowest point, 8.85 mm; tests/test_physics.py measures it on the model).
FINGERTIP_BELOW_TCP = 0.0089
# How far the hand's body (its collision hull, the palm's flat underside across its whole 20 cm
# length) stays above the TCP along the approach: 37.4 mm; a surface higher than this above the
# TCP, under the hand, meets the palm (tests/test_physics.py measures it on the model).
PALM_ABOVE_TCP = 0.0374
# Collision bits (contype, conaffinity). Two geoms touch when either's contype meets the
# other's conaffinity: the table touches links and pads; objects touch links and the floor;
# pads and the table meet objects through explicit pairs only.
TABLE_BITS, FLOOR_BITS = (1, 2 | 16), (1, 2 | 4 | 16)
LINK_BITS, PAD_BITS, OBJECT_BITS = (2, 1), (16, 0), (4, 2)
# The standard "ready" posture: elbow up, hand pointing down, fingers along world y.
HOME_Q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
# Servo gains (N m/rad, N m s/rad); forces are clipped to the URDF effort limits (87 / 12 N m).
ARM_KP = np.array([4500, 4500, 3500, 3500, 2000, 2000, 2000], float)
ARM_KV = np.array([450, 450, 350, 350, 200, 200, 200], float)
# Franka Hand (Franka Emika's Panda datasheet): 70 N continuous grasp force (140 N peak), 80 mm
# stroke (0.04 m per finger); 0.05 m/s per finger (frankx's Gripper caps the width rate at
# 0.1 m/s: https://pantor.github.io/frankx/classfrankx_1_1_gripper.html). The two fingers are
# geared to one motor: a stiff joint equality keeps them mirrored as the gear does.
GRIP_FORCE = 70.0
FINGER_OPEN = 0.04
STROKE = 2 * FINGER_OPEN
FINGER_SPEED = 0.05  # m/s per finger
# The drive (PandaController.drive_fingers), as libfranka's grasp(width, speed, force) behaves:
# the fingers move at the hand's speed and, closed on something, hold it with GRIP_FORCE. It is
# modelled as a spindle that nothing but the motor moves (our assumption: the datasheet gives
# force and speed only): two stops on the gap q1 + q2 at the spindle's position, one the fingers
# cannot open past, one they cannot close past. The motor moves the spindle at most
# FINGER_SPEED per finger and, once the fingers press on something, by GRIP_GAIN per newton of
# grip error per physics step, about the inverse of the stiffest pad contact (70 N sinks a pad
# about 0.05 mm: `vglb physics-facts`), so the force settles without overshoot. A force servo
# on free fingers (worlds 1-2) slammed them shut at up to 1.5 m/s whenever a pinch slipped.
GAP_MAX, GAP_MIN = "gap_max", "gap_min"
GRIP_GAIN = 8e-7  # m/N per physics step
LIMIT_TENDON = int(mujoco.mjtConstraint.mjCNSTR_LIMIT_TENDON)
# The hand's stops and coupling are stiff: MuJoCo's default constraint softness (solref 0.02 s)
# let 70 N spread the fingers 1 cm past their limits. 4 ms is the stiffest a 2 ms step allows.
STIFF_SOLREF = [0.004, 1.0]
STIFF_SOLIMP = [0.99, 0.999, 0.0005, 0.5, 2.0]
VISUAL_FACES_PER_MESH = 1200
ASSET_VERSION = "4"


def _pybullet_panda_dir() -> Path:
    try:
        import pybullet_data
    except ImportError as err:  # pragma: no cover - pybullet is a hard dependency
        raise RuntimeError("pybullet is required for the Panda model: pip install pybullet") from err
    return Path(pybullet_data.getDataPath()) / "franka_panda"


def panda_urdf() -> Path:
    """Path of the MuJoCo-ready Panda URDF in the cache, building it on first use."""
    src = _pybullet_panda_dir()
    urdf = (src / "panda.urdf").read_text()
    key = hashlib.sha1((urdf + ASSET_VERSION + str(VISUAL_FACES_PER_MESH)).encode()).hexdigest()[:12]
    out = cache_dir("panda") / key
    if (out / "panda.urdf").exists():
        return out / "panda.urdf"
    # Build in a temporary folder and rename, so a killed build never leaves a half cache.
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=".build-"))
    try:
        _build_assets(src, urdf, tmp)
        try:
            os.rename(tmp, out)
        except OSError:  # another process finished first
            shutil.rmtree(tmp, ignore_errors=True)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return out / "panda.urdf"


def _build_assets(src: Path, urdf: str, dst: Path) -> None:
    (dst / "visual").mkdir()
    (dst / "collision").mkdir()
    for f in (src / "meshes" / "collision").glob("*.obj"):
        shutil.copy(f, dst / "collision" / f.name)
    for f in (src / "meshes" / "visual").glob("*.obj"):
        _decimate(f, dst / "visual" / f.name, VISUAL_FACES_PER_MESH)
    urdf = urdf.replace("package://meshes/", "")
    # Mesh paths stay relative to the URDF, so the cache folder can be renamed into place.
    compiler = '<mujoco><compiler discardvisual="false" fusestatic="false" strippath="false"/></mujoco>'
    urdf = re.sub(r"(<robot [^>]*>)", r"\1" + compiler, urdf, count=1)
    (dst / "panda.urdf").write_text(urdf)


def _decimate(src: Path, dst: Path, budget: int) -> None:
    """Simplify a visual mesh to about `budget` faces, each connected shell on its own
    (simplifying the links' several shells together collapses the thin ones)."""
    import fast_simplification
    import trimesh

    raw = trimesh.load(src, force="mesh", process=False)
    mesh = trimesh.Trimesh(raw.vertices, raw.faces, process=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    labels = trimesh.graph.connected_component_labels(mesh.face_adjacency, node_count=len(mesh.faces))
    shells = []
    for label in np.unique(labels):
        shell = mesh.submesh([np.nonzero(labels == label)[0]], append=True)
        target = max(16, int(budget * len(shell.faces) / len(mesh.faces)))
        if len(shell.faces) > target:
            v, fc = fast_simplification.simplify(np.asarray(shell.vertices), np.asarray(shell.faces),
                                                 target_reduction=1.0 - target / len(shell.faces))
            shell = trimesh.Trimesh(v, fc, process=False)
        shells.append(shell)
    trimesh.util.concatenate(shells).export(dst)


def _mesh_inertia(path: Path, mass: float, pos, quat):
    """Centre of mass and principal inertia of a link, from its collision hull and URDF mass.

    The URDF's inertias are placeholders (0.1 kg m^2 for every link, fingers included);
    a uniform-density hull of the link is the better physical guess."""
    import trimesh

    hull = trimesh.load(path, force="mesh").convex_hull
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, float))
    tf = np.eye(4)
    tf[:3, :3] = rot.reshape(3, 3)
    tf[:3, 3] = pos
    hull.apply_transform(tf)
    hull.density = mass / hull.volume
    comps, vecs = trimesh.inertia.principal_axis(hull.moment_inertia)
    frame = vecs.T.copy()  # columns are principal axes
    if np.linalg.det(frame) < 0:
        frame[:, 2] *= -1
    iquat = np.zeros(4)
    mujoco.mju_mat2Quat(iquat, frame.flatten())
    return hull.center_mass, np.maximum(comps, 1e-6), iquat


def load_panda_spec(base_pos=(0.0, 0.0, 0.0)) -> mujoco.MjSpec:
    """An MjSpec of the Panda with servos, gravity compensation, a TCP site and collision bits.

    The arm's geoms (LINK_BITS) touch the table and objects but not each other, so the arm's
    self-contacts never jam the simulation. The fingertip pads (PAD_BITS, geoms PAD_GEOMS)
    touch the table dynamically and objects only through explicit contact pairs, which carry
    the pad-on-material friction (vglb.sim.scene.add_object)."""
    path = panda_urdf()
    spec = mujoco.MjSpec.from_file(str(path))
    meshdir = path.parent
    mesh_files = {m.name: meshdir / m.file for m in spec.meshes}
    spec.body("panda_link0").pos = list(base_pos)
    for geom in spec.geoms:
        if geom.contype:  # collision geom: hidden group, carries no mass (inertia set below)
            geom.contype, geom.conaffinity = LINK_BITS
            # No friction of its own: a contact takes the larger of its two geoms' values, so
            # the table's and the object's (vglb.sim.scene) rule the robot's contacts.
            geom.friction = [0.0, 0.0, 0.0]
            geom.group = 3
            if "finger" in geom.parent.name:
                geom.name = PAD_GEOMS[FINGER_BODIES.index(geom.parent.name)]
                geom.contype, geom.conaffinity = PAD_BITS
                # Finger pads are soft and finite: they resist twisting (torsional friction,
                # MuJoCo's default coefficient), which a point contact would not.
                geom.condim = 4
                # Stiff fingertips: at 70 N a pad's contact may not sink more than 1.5 mm. The
                # large solmix makes a contact with any other geom take the pad's softness.
                geom.solref, geom.solimp, geom.solmix = STIFF_SOLREF, STIFF_SOLIMP, 1e3
            geom.density = 0.0
            body = geom.parent
            if body.mass > 0 and geom.meshname in mesh_files:
                ipos, inertia, iquat = _mesh_inertia(mesh_files[geom.meshname], body.mass,
                                                     geom.pos, geom.quat)
                body.ipos, body.inertia, body.iquat = ipos, inertia, iquat
                body.fullinertia = [np.nan] * 6
        else:
            geom.group = 2
            finger = "finger" in geom.parent.name
            geom.rgba = [0.25, 0.25, 0.27, 1] if finger else [0.93, 0.93, 0.93, 1]
    for i, name in enumerate(ARM_JOINTS):
        joint = spec.joint(name)
        joint.actgravcomp = True
        joint.armature = 0.1  # reflected rotor inertia of the Panda's harmonic drives
        act = spec.add_actuator(name=f"act_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=ARM_KP[i], kv=ARM_KV[i])
        act.ctrlrange = joint.range
        act.forcerange = joint.actfrcrange
    for body in spec.bodies:
        if body.name.startswith("panda_"):
            body.gravcomp = 1.0
        if body.mass == 0:  # frame-only links (link8, grasptarget): the URDF gives them inertia
            body.inertia, body.fullinertia = [0, 0, 0], [np.nan] * 6
    for name in FINGER_JOINTS:
        joint = spec.joint(name)
        joint.damping = [10.0, 0.0, 0.0]
        joint.solref_limit, joint.solimp_limit = STIFF_SOLREF, STIFF_SOLIMP
    # The spindle's two stops on the gap (moved by PandaController.drive_fingers).
    for name, limits in ((GAP_MAX, [-1.0, STROKE]), (GAP_MIN, [STROKE, 1.0])):
        stop = spec.add_tendon(name=name)
        for joint in FINGER_JOINTS:
            stop.wrap_joint(joint, 1.0)
        stop.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        stop.range = limits
        stop.solref_limit, stop.solimp_limit = STIFF_SOLREF, STIFF_SOLIMP
    # The URDF's mimic, imported as a joint equality: made as stiff as the gear it stands for.
    for eq in spec.equalities:
        eq.solref, eq.solimp = STIFF_SOLREF, STIFF_SOLIMP
    # The net contact force on the whole robot (world frame), every physics step: what the
    # collision reflex watches (vglb.sim.physics.step_with_reflex).
    sensor = spec.add_sensor(name=CONTACT_SENSOR, type=mujoco.mjtSensor.mjSENS_CONTACT,
                             objtype=mujoco.mjtObj.mjOBJ_XBODY, objname="panda_link0")
    sensor.intprm[0] = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
    sensor.intprm[1] = 3  # reduce: the net force of all the robot's contacts
    sensor.intprm[2] = 1
    # What each stop bears (PandaController.drive_fingers). A stop has one limit row at most: the
    # far ends of its range (-1 m, 1 m) are never within reach of a gap of 0-80 mm.
    for name, tendon in zip(STOP_SENSORS, (GAP_MAX, GAP_MIN)):
        spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_TENDONLIMITFRC, objtype=mujoco.mjtObj.mjOBJ_TENDON,
                        objname=tendon)
    # Tool centre point between the fingertips, z along the approach direction.
    spec.body("panda_hand").add_site(name="tcp", pos=[0, 0, 0.1034], size=[0.005, 0, 0],
                                     rgba=[1, 0, 0, 0], group=4)
    return spec


@dataclass
class IKResult:
    q: np.ndarray
    pos_error: float  # m
    rot_error: float  # rad
    reachable: bool


class PandaController:
    """Cartesian control of the Panda: end-effector pose targets in, joint servo targets out.

    Differential IK (damped least squares, with a null-space pull toward HOME_Q) is solved on
    a scratch copy of the kinematics, warm-started from the last solution, with joint limits
    enforced at every iteration. Joint targets move at most the Panda's joint speed per
    control step, so the arm cannot jump."""

    POS_TOL = 0.005  # m: a target is reachable if IK gets within this
    ROT_TOL = np.deg2rad(3.0)
    MAX_JOINT_SPEED = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])  # rad/s
    ITERS_PER_STEP = 1

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, control_dt: float):
        self.model, self.data, self.dt = model, data, control_dt
        self.scratch = mujoco.MjData(model)
        jids = [model.joint(n).id for n in ARM_JOINTS]
        # The arm's joints, dofs and servos are consecutive (the URDF's chain order): slices,
        # not index arrays, keep the per-step copies cheap.
        self.qadr = _as_slice([model.jnt_qposadr[j] for j in jids])
        self.dofadr = _as_slice([model.jnt_dofadr[j] for j in jids])
        self.finger_qadr = _as_slice([model.jnt_qposadr[model.joint(n).id] for n in FINGER_JOINTS])
        self.lo = model.jnt_range[jids, 0] + 1e-3
        self.hi = model.jnt_range[jids, 1] - 1e-3
        self.arm_act = _as_slice([model.actuator(f"act_{n}").id for n in ARM_JOINTS])
        self.gap_max, self.gap_min = model.tendon(GAP_MAX).id, model.tendon(GAP_MIN).id
        self._spindle_step = 2 * FINGER_SPEED * model.opt.timestep  # m of gap per physics step
        self.spindle = self.grip_goal = STROKE
        sensor = model.sensor(CONTACT_SENSOR).id
        self.contact_adr = slice(model.sensor_adr[sensor], model.sensor_adr[sensor] + 3)
        self.stop_adr = tuple(int(model.sensor_adr[model.sensor(n).id]) for n in STOP_SENSORS)
        # Views kept for the per-physics-step drive (an attribute read makes a new numpy view).
        self._sensordata, self._tendon_range = data.sensordata, model.tendon_range
        self.site = model.site("tcp").id
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._tq, self._cq, self._err, self._jac = np.zeros(4), np.zeros(4), np.zeros(6), np.zeros((6, 7))
        self._damp = {r: (0.02**2 * np.eye(r)).reshape(-1) for r in (3, 6)}
        self._A = {r: np.zeros((r, r)) for r in (3, 6)}
        self._sol, self._tmp, self._erot = np.zeros(6), np.zeros(6), np.zeros(3)
        self._q, self._posture, self._dq = np.zeros(7), np.zeros(7), np.zeros(7)
        self.q_target = HOME_Q.copy()
        self._q_ik = HOME_Q.copy()
        self._max_step = self.MAX_JOINT_SPEED * control_dt
        self.last_ik: IKResult | None = None
        self.applied = data.ctrl.copy()

    # -- state -----------------------------------------------------------------------------
    def reset(self, q=HOME_Q) -> None:
        """Put the arm at joint configuration q (at rest) with the gripper open."""
        self.data.qpos[self.qadr] = q
        self.data.qvel[self.dofadr] = 0.0
        self.data.qpos[self.finger_qadr] = FINGER_OPEN
        self.q_target = np.array(q, float)
        self._q_ik = self.q_target.copy()
        self.data.ctrl[self.arm_act] = q
        self.grip_goal = STROKE
        self.set_spindle(STROKE)
        # The servo targets in force at the end of the last control step: the next step's
        # targets are interpolated from them (vglb.sim.physics.step_with_reflex).
        self.applied = self.data.ctrl.copy()
        self.last_ik = None

    def stop(self) -> None:
        """The collision reflex: hold the arm where it is now (the gripper keeps its goal)."""
        self.q_target = self.data.qpos[self.qadr].copy()
        self.data.ctrl[self.arm_act] = self.q_target

    def stop_motion(self) -> None:
        """A guard's stop (frankx's CartesianPoseStopMotion): the arm held where it is, as the
        reflex holds it (stop), after which the arm goes on: the IK's next solve starts from
        the arm as it is, as a real robot's next motion starts from the measured state (its
        last solution, for the pose the stop cut short, is not where the arm is)."""
        self.stop()
        self._q_ik = self.q_target.copy()

    def hold_gripper(self, command: float) -> None:
        """Put the gripper's goal at `command` and the spindle at the fingers (no motion), as
        at a reset."""
        self.grip_goal = gripper_target(command)
        q = self.data.qpos[self.finger_qadr]
        self.set_spindle(float(q[0] + q[1]))

    def set_spindle(self, gap: float) -> None:
        """Move both stops to `gap` (m)."""
        self.spindle = gap
        tr = self._tendon_range
        tr[self.gap_max, 1] = gap
        tr[self.gap_min, 0] = gap

    def stop_forces(self) -> tuple[float, float]:
        """The forces (N) the two stops (gap_max, gap_min) bore in the last physics step: their
        STOP_SENSORS, MuJoCo's copy of each stop's constraint force (0 when it was slack)."""
        sd = self._sensordata
        return float(sd[self.stop_adr[0]]), float(sd[self.stop_adr[1]])

    def drive_fingers(self, sensors: list | None = None) -> None:
        """One physics step of the hand's motor: the spindle moves toward the goal at the hand's
        speed; closing, once the fingers press on something with more than half the grasp
        force, it regulates that force to GRIP_FORCE (giving way, at the same speed at most,
        to a pull of more). Run before every mj_step (vglb.sim.physics.step_with_reflex).
        `sensors`: data.sensordata.tolist() as it is now, if the caller has it (this runs every
        physics step). Python floats throughout: numpy scalars would cost more than the logic."""
        s, goal, top = self.spindle, self.grip_goal, self._spindle_step
        if goal < s or goal == 0.0:
            adr = self.stop_adr[0]
            load = self._sensordata[adr].item() if sensors is None else sensors[adr]
            step = -top if load < 0.5 * GRIP_FORCE else min(max(GRIP_GAIN * (load - GRIP_FORCE), -top), top)
            s = min(max(s + step, goal), STROKE)
        elif goal > s:
            adr = self.stop_adr[1]
            if (self._sensordata[adr].item() if sensors is None else sensors[adr]) < GRIP_FORCE:
                s = min(s + top, goal)
        if s != self.spindle:
            self.set_spindle(s)

    def tcp_pose(self, data: mujoco.MjData | None = None):
        d = self.data if data is None else data
        return d.site_xpos[self.site].copy(), d.site_xmat[self.site].reshape(3, 3).copy()

    def finger_widths(self) -> np.ndarray:
        return self.data.qpos[self.finger_qadr].copy()

    # -- IK --------------------------------------------------------------------------------
    def solve_ik(self, pos, rot=None, q0=None, iters: int = 100,
                 final_check: bool = True) -> IKResult:
        """Joint angles that put the TCP at pos (and rotation matrix rot, if given).

        Damped least squares with a null-space pull toward HOME_Q (keeps the elbow where a
        person would put it), joint limits enforced at every iteration. Starts from q0
        (default: the last solution), stops early within 0.1 mm / 0.06 deg. With final_check
        False the reported error is the one before the last update (one kinematics pass less).
        The arithmetic uses MuJoCo's mju_* routines on preallocated buffers: at 7 joints,
        numpy's per-call overhead would cost more than the physics step."""
        m, d, site = self.model, self.scratch, self.site
        q = self._q
        q[:] = self._q_ik if q0 is None else q0
        pos = np.asarray(pos, float)
        rows = 3 if rot is None else 6
        tq, cq, err, erot, J = self._tq, self._cq, self._err[:rows], self._erot, self._jac[:rows]
        A, sol, tmp, posture, dq = self._A[rows], self._sol[:rows], self._tmp[:rows], self._posture, self._dq
        self._err[:] = 0.0
        epos, erw = self._err[:3], self._err[3:]
        if rot is not None:
            mujoco.mju_mat2Quat(tq, np.asarray(rot, float).reshape(9))
        xpos, xmat = d.site_xpos[site], d.site_xmat[site]
        for it in range(iters + (1 if final_check else 0)):
            d.qpos[self.qadr] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mju_sub3(epos, pos, xpos)
            if rot is not None:
                mujoco.mju_mat2Quat(cq, xmat)
                mujoco.mju_subQuat(erot, tq, cq)  # in the TCP frame; the Jacobian is in world
                mujoco.mju_mulMatVec3(erw, xmat, erot)
            if it == iters or (mujoco.mju_dot3(epos, epos) < 1e-8 and mujoco.mju_dot3(erw, erw) < 1e-6):
                break
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, site)
            self._jac[:3] = self._jacp[:, self.dofadr]
            self._jac[3:] = self._jacr[:, self.dofadr]
            mujoco.mju_sub(posture, HOME_Q, q)
            mujoco.mju_scl(posture, posture, 0.05)
            mujoco.mju_mulMatMatT(A, J, J)
            mujoco.mju_addTo(A.reshape(-1), self._damp[rows])
            mujoco.mju_cholFactor(A, 0.0)
            mujoco.mju_mulMatVec(tmp, J, posture)
            mujoco.mju_sub(tmp, err, tmp)
            mujoco.mju_cholSolve(sol, A, tmp)
            mujoco.mju_mulMatTVec(dq, J, sol)
            mujoco.mju_addTo(dq, posture)
            clip(dq, -0.3, 0.3, out=dq)
            mujoco.mju_addTo(q, dq)
            clip(q, self.lo, self.hi, out=q)
        self._q_ik = q.copy()
        pe, re_ = float(np.sqrt(epos @ epos)), float(np.sqrt(erw @ erw))
        return IKResult(self._q_ik, pe, re_, pe <= self.POS_TOL and (rot is None or re_ <= self.ROT_TOL))

    def command(self, pos, rot=None, gripper: float | None = None) -> IKResult:
        """Set servo targets for a TCP pose target; gripper in [0, 1] (0 closed, 1 open)."""
        # One iteration per control step suffices: the solve is warm-started from the last
        # one and keeps converging over the following steps while the servos move.
        ik = self.solve_ik(pos, rot, iters=self.ITERS_PER_STEP, final_check=False)
        step = self._max_step
        self.q_target = clip(ik.q, self.q_target - step, self.q_target + step)
        self.data.ctrl[self.arm_act] = self.q_target
        if gripper is not None:
            self.grip_goal = gripper_target(gripper)
        self.last_ik = ik
        return ik


def gripper_target(command: float) -> float:
    """The gap (m) the hand's drive goes to for a gripper command in [0, 1]: c opens the gap to
    c x 80 mm (as Franka's move(width)); 0 closes until the fingers hold something with
    GRIP_FORCE, or shut (as grasp(force=70 N))."""
    return min(max(float(command), 0.0), 1.0) * STROKE


def clip(x, lo, hi, out=None) -> np.ndarray:
    """np.clip(x, lo, hi, out=out), the same values (its kernel is max then min, NaN kept),
    without np.clip's Python wrapper: a few microseconds a call, at every control step."""
    return np.minimum(np.maximum(x, lo, out=out), hi, out=out)


def _as_slice(indices) -> slice:
    idx = [int(i) for i in indices]
    if idx != list(range(idx[0], idx[0] + len(idx))):
        raise ValueError(f"expected consecutive indices, got {idx}")
    return slice(idx[0], idx[0] + len(idx))


def top_down_rotation(yaw: float = 0.0) -> np.ndarray:
    """Hand rotation pointing straight down, fingers closing along world y rotated by yaw."""
    c, s = np.cos(yaw), np.sin(yaw)
    x = np.array([c, s, 0.0])       # hand x
    z = np.array([0.0, 0.0, -1.0])  # approach direction
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def _cross(a, b) -> np.ndarray:
    """np.cross of two 3-vectors, term for term (so the same floats), without its overhead
    (4x faster: the push controller turns its wrist every step)."""
    a0, a1, a2 = (float(v) for v in a)
    b0, b1, b2 = (float(v) for v in b)
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def hand_rotation(d: np.ndarray, gamma_deg: float, eta_deg: float) -> np.ndarray:
    """TCP orientation (columns: hand x, finger-closing y, approach z) for approach azimuth d
    (unit, horizontal), elevation gamma and wrist yaw eta."""
    eta = np.deg2rad(eta_deg)
    y = np.array([-np.sin(eta), np.cos(eta), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    top = np.column_stack([_cross(y, z), y, z])
    tilt = np.deg2rad(90.0 - gamma_deg)
    axis = _cross((0.0, 0.0, 1.0), d)
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, axis / np.linalg.norm(axis), tilt)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot.reshape(3, 3) @ top
