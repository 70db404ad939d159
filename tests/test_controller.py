import mujoco
import numpy as np

from vglb.objects.catalogue import get_config
from vglb.sim import scene
from vglb.sim.robot import top_down_rotation


def _track(env, target, rot, steps=60):
    c = env.controller
    for _ in range(steps):
        ik = c.command(target, rot, gripper=1.0)
        mujoco.mj_step(env.model, env.data, scene.SUBSTEPS)
    return c, ik


def test_reaches_workspace_targets_within_5mm(grasp_env):
    rng = np.random.default_rng(0)
    grasp_env.reset(options={"config": get_config("grasp", "test", 0)})
    for _ in range(8):
        target = np.array([rng.uniform(0.35, 0.7), rng.uniform(-0.3, 0.3), rng.uniform(0.5, 0.8)])
        rot = top_down_rotation(rng.uniform(-1.5, 1.5))
        c, ik = _track(grasp_env, target, rot)
        pos, R = c.tcp_pose()
        assert np.linalg.norm(pos - target) < 0.005, target
        assert np.degrees(np.arccos(np.clip((np.trace(rot.T @ R) - 1) / 2, -1, 1))) < 3.0
        assert c.solve_ik(target, rot).reachable
        q = grasp_env.data.qpos[c.qadr]
        assert np.all(q >= c.lo - 0.02) and np.all(q <= c.hi + 0.02)  # joint limits hold


def test_side_approach_is_reachable(grasp_env):
    grasp_env.reset(options={"config": get_config("grasp", "test", 0)})
    # Hand pointing along +x (a side grasp), at table height.
    rot = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    c, ik = _track(grasp_env, [0.5, 0.0, 0.45], rot, steps=80)
    assert np.linalg.norm(c.tcp_pose()[0] - [0.5, 0.0, 0.45]) < 0.005


def test_reports_unreachable_targets(grasp_env):
    grasp_env.reset(options={"config": get_config("grasp", "test", 0)})
    for target in ([1.5, 0.0, 0.6], [0.0, 0.0, 1.8], [0.2, 0.0, -0.5]):
        c, ik = _track(grasp_env, target, top_down_rotation(0.0))
        assert not c.solve_ik(target, top_down_rotation(0.0)).reachable
        assert not ik.reachable
        assert np.linalg.norm(c.tcp_pose()[0] - target) > 0.05
        q = grasp_env.data.qpos[c.qadr]
        assert np.all(q >= c.lo - 0.02) and np.all(q <= c.hi + 0.02)
    # The env reports it too.
    grasp_env.reset(options={"config": get_config("grasp", "test", 0)})
    info = {}
    for _ in range(40):
        _, _, _, _, info = grasp_env.step(np.array([1.0, 0.0, 0.0, 1.0]))
    assert not info["ik_converged"] and info["ik_error"] > 0.005


def test_gripper_force_within_panda_limits(grasp_env):
    grasp_env.reset(options={"config": get_config("grasp", "test", 0)})
    m = grasp_env.model
    # No gripper actuator: the hand's drive moves two stops on the gap (PandaController.drive_fingers).
    assert m.nu == 7 and {m.tendon(i).name for i in range(m.ntendon)} == {"gap_max", "gap_min"}
    arm = [m.actuator(f"act_panda_joint{i}").id for i in range(1, 8)]
    assert np.allclose(m.actuator_forcerange[arm, 1], [87, 87, 87, 87, 12, 12, 12])
    assert m.opt.timestep * scene.SUBSTEPS == 0.04  # 25 Hz control
    assert m.nmocap == 0  # no teleported hand
