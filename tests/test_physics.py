"""The hand's physics as measured (vglb.sim.physics): the probe's readings, every rollout's
record, the dataset's artefact counts and `vglb physics-facts`."""
import json

import numpy as np
import pytest


def test_the_fingers_reactions_on_a_fixed_block_cancel_in_the_robots_external_force():
    """The sign conventions of the probe: the fingers press a fixed block from opposite sides,
    so the external force on the robot is their difference, not their sum; pressing the table
    is an external force with no finger force."""
    from vglb.sim.physics import PROBE_BLOCK, HandProbe, _run, _scene

    model, data, ctrl, tcp = _scene(PROBE_BLOCK)
    last = _run(model, data, ctrl, HandProbe(model), 40, tcp, 0.0)[-1]
    f1, f2 = last["finger_forces"]
    assert min(f1, f2) > 10 and abs(last["external_force"] - abs(f1 - f2)) < 10, last
    assert abs(last["gap"] - PROBE_BLOCK) < 0.01 and last["penetration"] > 0
    model, data, ctrl, tcp = _scene(None)
    probe = HandProbe(model)
    below = tcp.copy()
    below[2] = 0.35  # under the table top (0.4 m)
    pressed = _run(model, data, ctrl, probe, 60, below, 0.0)
    assert any(r["reflex"] for r in pressed) and all(r["finger_forces"] == [0.0, 0.0] for r in pressed)


def test_when_the_held_block_vanishes_the_fingers_close_at_the_hands_speed_not_faster():
    """The hand's drive (world 3): closed on a block with 70 N, then the block is taken away;
    the fingers go on closing, never faster than the Franka Hand's 0.05 m/s per finger (a force
    servo on free fingers slammed them shut at up to 1.5 m/s), until they meet."""
    import mujoco

    from vglb.sim.physics import PROBE_BLOCK, HandProbe, _run, _scene
    from vglb.sim.robot import FINGER_SPEED, GRIP_FORCE
    from vglb.sim.scene import CONTROL_DT

    model, data, ctrl, tcp = _scene(PROBE_BLOCK)
    held = _run(model, data, ctrl, HandProbe(model), 40, tcp, 0.0)[-1]
    assert min(held["finger_forces"]) > 0.9 * GRIP_FORCE and abs(held["gap"] - PROBE_BLOCK) < 0.001, held
    model.body_pos[model.body("object").id] += [0.0, 0.0, 1.0]  # the block is gone
    mujoco.mj_forward(model, data)
    speeds, gaps = [], [held["gap"]]
    for _ in range(50):
        gaps.append(_run(model, data, ctrl, HandProbe(model), 1, tcp, 0.0)[-1]["gap"])
        speeds.append(np.abs(data.qvel[ctrl.finger_qadr]).max())
    assert max(speeds) <= 1.1 * FINGER_SPEED and min(speeds) < 0.01, max(speeds)
    # the speed read at step ends misses a slam inside a step; the gap's drop per step does not
    drops = -np.diff(gaps)
    assert drops.max() <= 1.1 * 2 * FINGER_SPEED * CONTROL_DT, drops.max()
    assert gaps[-1] < 0.002 and drops.min() > -1e-6, gaps[-1]  # closing all the way, never back


def test_pressing_the_hand_into_the_table_stops_at_the_collision_threshold_and_says_collision():
    """The reflex stops the arm when its windowed contact force passes 20 N, and the episode
    ends as a `collision`; after the stop the arm no longer presses."""
    from vglb.behaviors.base import Behavior
    from vglb.behaviors.rollout import run_rollout
    from vglb.objects.catalogue import get_config
    from vglb.sim.physics import COLLISION_FORCE
    from vglb.tasks.tabletop import GraspEnv
    from vglb.world import TABLE_TOP

    class PressDown(Behavior):
        task, name = "grasp", "press"

        def params(self):
            return {}

        def reset(self, state):
            self.z = state.gripper_pos[2]

        def act(self, state):  # straight down at 1 cm per step, off to the side of the object
            self.z = max(self.z - 0.01, TABLE_TOP - 0.05)
            return np.array([0.6, -0.25, self.z, 0.0, 1.0, 0.0, 0.0, -1.0])

    env = GraspEnv(split="test", control="pose", render_views=False)
    r = run_rollout(env, PressDown(), get_config("grasp", "test", 0), seed=0)
    assert r.reason == "collision" and r.steps < 60, r
    assert COLLISION_FORCE == 20.0 and env.hand["external_axis_max"] < 3 * COLLISION_FORCE, env.hand
    env.close()


def test_physics_facts_reports_every_probe_against_its_target():
    from vglb.sim.physics import TARGETS, physics_facts

    facts = physics_facts()
    for key, (lo, hi) in TARGETS.items():
        v = facts[key]
        assert np.isfinite(v) and v >= 0
        assert facts["targets"][key]["met"] == ((lo is None or v >= lo) and (hi is None or v <= hi))
    assert facts["max_finger_gap_mm"] >= 79.0  # the fingers open (at least) to the stroke
    # The Franka Hand's limits hold under its 70 N: the stroke, mirrored fingers, stiff pads, and
    # the same force on a 3 mm rim as on a 6 cm block.
    assert facts["max_finger_gap_mm"] <= 80.5 and facts["finger_mirror_error_mm"] <= 1.0, facts
    assert facts["max_penetration_mm"] <= 1.5, facts
    assert 63 <= facts["grip_force_thin_n"] <= 77 and 63 <= facts["grip_force_wide_n"] <= 77, facts
    assert all(t["met"] for t in facts["targets"].values()), facts["targets"]
    assert facts["collision_threshold_n"] == 20.0 and facts["press_force_peak_n"] < 100, facts
    # The guarded descent onto a block wider than the stroke stops above the guard's 5 N without
    # the reflex (which would have fired at 20 N in any physics step).
    setting = ("guard_force_n", "guard_speed_mm_s", "guard_distance_mm", "guard_backoff_mm")
    assert tuple(facts[k] for k in setting) == (5.0, 50.0, 60.0, 2.0), facts
    assert facts["guard_stop_n"] >= 5.0 and facts["guard_reflex_fired"] is False, facts


def test_every_rollout_records_its_physics_and_an_artefact_only_beyond_the_hands_limits():
    from vglb.behaviors.base import make_behavior
    from vglb.behaviors.rollout import run_rollout
    from vglb.objects.catalogue import catalogue
    from vglb.sim.physics import MAX_GAP, MAX_PENETRATION
    from vglb.tasks import cached_env

    env = cached_env("grasp", "test", 128)
    cfg = catalogue("grasp", "test")[0]
    r = run_rollout(env, make_behavior("grasp", "g09_top_centre_el90_yaw0_d23"), cfg, seed=0)
    p = r.physics
    assert set(p) == {"max_finger_gap", "max_mirror_error", "max_penetration", "max_external_force",
                      "grip_force_lifted"}
    if r.max_lift > 0.03:  # held off the table: the fingers gripped it
        assert p["grip_force_lifted"] > 0 and 0 < p["max_finger_gap"]
    assert r.artefact == (r.success and (p["max_finger_gap"] > MAX_GAP or p["max_penetration"] > MAX_PENETRATION))
    push = run_rollout(cached_env("push", "test", 128), make_behavior("push", "p24_general"),
                       catalogue("push", "test")[0], seed=0)
    assert push.physics["grip_force_lifted"] is None and not push.artefact


def test_dataset_info_counts_artefacts_and_reads_schema_1(tmp_path):
    import pyarrow.parquet as pq

    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.labels.dataset import LABELS, MANIFEST, info

    out = tmp_path / "l"
    s = collect(CollectJob("grasp", "test", str(out), repeats=1, limit=2,
                           behaviors=("g09_top_centre_el90_yaw0_d23", "g03_top_centre_el90_yaw0_d10"),
                           runner=Runner(workers=1)), progress=False)
    assert s["schema_version"] == 2 and 0 <= s["artefact_successes"] <= s["successes"]
    assert s["oracle_clean"]["success_rate"] <= s["oracle"]["success_rate"]
    # the same dataset as schema 1 wrote it: no physics columns, no artefact counts, still read
    pq.write_table(pq.read_table(out / LABELS).drop(["physics", "artefacts"]), out / LABELS)
    m = json.loads((out / MANIFEST).read_text())
    (out / MANIFEST).write_text(json.dumps({**m, "schema_version": 1}))
    old = info(out)
    assert old["oracle"] == s["oracle"] and "artefact_successes" not in old


def test_physics_facts_command_prints_json():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "vglb.cli", "physics-facts", "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert {"max_finger_gap_mm", "grip_force_thin_n", "collision_threshold_n", "targets"} <= set(json.loads(out.stdout))


def test_early_ended_rollouts_give_the_labels_of_full_length_ones():
    """On a sample spread over the categories: same successes and reasons, fewer steps."""
    from vglb.behaviors.base import behavior_names
    from vglb.labels.collect import label_config
    from vglb.objects.catalogue import catalogue

    configs = catalogue("grasp", "train")[::160][:4]
    names = behavior_names("grasp")[::3]
    runs = {}
    for early in (False, True):
        out = [label_config({"config": c.to_dict(), "behaviors": names, "repeats": 1, "source": "ground_truth",
                             "observe": False, "extra_views": 0, "image_size": 128, "early_end": early})
               for c in configs]
        runs[early] = [p for r in out for p in r["pairs"]]
    full, early = runs[False], runs[True]
    assert [(p["successes"], p["reasons"]) for p in early] == [(p["successes"], p["reasons"]) for p in full]
    assert sum(p["steps"] for p in early) < 0.9 * sum(p["steps"] for p in full)
    assert any(p["successes"] for p in full) and any(not p["successes"] for p in full)  # both kinds in the sample


def _mesh_in_world(model, data, g):
    """A mesh geom's vertices in the world frame."""
    mesh = model.geom_dataid[g]
    v = model.mesh_vert[model.mesh_vertadr[mesh]:model.mesh_vertadr[mesh] + model.mesh_vertnum[mesh]]
    return v @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]


def test_the_fingertips_reach_below_the_tcp_as_the_controllers_assume():
    """FINGERTIP_BELOW_TCP (the top-grasp clamp's margin) is the finger collision mesh's lowest
    point below the TCP, with the hand pointing down at home."""
    import mujoco

    from vglb.sim.physics import _scene
    from vglb.sim.robot import FINGERTIP_BELOW_TCP, PAD_GEOMS

    model, data, ctrl, tcp = _scene(None)
    for name in PAD_GEOMS:
        world = _mesh_in_world(model, data, model.geom(name).id)
        assert abs((tcp[2] - world[:, 2].min()) - FINGERTIP_BELOW_TCP) < 3e-4
    assert model.geom(PAD_GEOMS[0]).type == mujoco.mjtGeom.mjGEOM_MESH


def test_the_palm_stays_above_the_tcp_as_the_transport_top_grasps_assume():
    """PALM_ABOVE_TCP (the transport top grasps' depth limit) is the lowest point of the hand's
    body (not its fingers) above the TCP, with the hand pointing down at home."""
    from vglb.sim.physics import _scene
    from vglb.sim.robot import PALM_ABOVE_TCP

    model, data, ctrl, tcp = _scene(None)
    hand = model.body("panda_hand").id
    lowest = []
    for g in range(model.ngeom):
        if model.geom_bodyid[g] == hand and model.geom_contype[g] | model.geom_conaffinity[g]:
            lowest.append(_mesh_in_world(model, data, g)[:, 2].min())
    assert lowest and abs((min(lowest) - tcp[2]) - PALM_ABOVE_TCP) < 3e-4
