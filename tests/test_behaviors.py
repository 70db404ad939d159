import numpy as np
import pytest

from vglb.behaviors.base import StateSource, behavior_names, make_behavior
from vglb.behaviors.grasp import TABLE2, TOP_GRASPS, hand_rotation
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.errors import VglbError
from vglb.objects.catalogue import catalogue, get_config
from vglb.tasks.tabletop import GraspEnv


@pytest.fixture(scope="module")
def env():
    e = GraspEnv(split="train", control="pose", render_views=False)
    yield e
    e.close()


def test_library_is_table2():
    names = behavior_names("grasp")
    assert len(names) == 30 == len(set(names)) == len(TABLE2)
    # Table 2's repeated first row is read as the first of the depth -0.023 block.
    assert TABLE2[6] == ((0, 0, 1), (0, 0, -0.023), 90, -90) and TABLE2[0] != TABLE2[6]
    assert len(set(TABLE2)) == 30
    assert all(TABLE2[i][2] == 90 for i in range(TOP_GRASPS)) and all(t[2] < 90 for t in TABLE2[TOP_GRASPS:])
    with pytest.raises(VglbError, match="unknown grasp behavior"):
        make_behavior("grasp", "g99")


def test_hand_rotation_conventions():
    y, x = np.array([0, 1.0, 0]), np.array([1.0, 0, 0])
    top = hand_rotation(y, 90, 0)
    assert np.allclose(top[:, 2], [0, 0, -1]) and np.allclose(np.abs(top[:, 1]), [0, 1, 0])  # closes along y
    assert np.allclose(np.abs(hand_rotation(y, 90, 90)[:, 1]), [1, 0, 0])                # eta 90: along x
    side = hand_rotation(y, 45, 0)
    s = np.sqrt(0.5)
    assert np.allclose(side[:, 2], [0, -s, -s])  # comes down from the +y side at 45 deg
    assert abs(side[0, 1]) < 1e-9                 # closes in the approach's vertical plane
    assert np.allclose(np.abs(hand_rotation(x, 90, 90)[:, 1]), [1, 0, 0])
    for r in (top, side):
        assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)


def test_multiview_state_source_estimates_the_box():
    env = GraspEnv(split="test", control="pose", render_views=False)
    errors = []
    for i in range(0, 220, 22):
        env.reset(options={"config": get_config("grasp", "test", i)})
        gt = StateSource("ground_truth").reset(env)
        mv = StateSource("multiview").reset(env)
        errors.append(np.abs(np.concatenate([gt.box_lo - mv.box_lo, gt.box_hi - mv.box_hi])).max())
        assert np.allclose(mv.object_quat, [1, 0, 0, 0])  # masks and depth give no orientation
    # The back of the object (toward the robot) is seen by none of the 5 front views.
    assert max(errors) < 0.015 and np.median(errors) < 0.007
    with pytest.raises(VglbError, match="unknown state source"):
        StateSource("lidar")


def test_top_grasp_on_a_flat_plate_fails_for_the_stated_reason(env):
    """A plate is wider than the 8 cm opening and its middle is an open dish: a top grasp at
    the centre closes its fingers on nothing."""
    plates = [c for c in catalogue("grasp", "train") if c.category == "plate" and c.flip == "none"]
    name = "g09_top_centre_el90_yaw0_d23"
    for cfg in plates[:3]:
        r = run_rollout(env, make_behavior("grasp", name), cfg, rollout_seed(cfg.id, name, 0))
        assert not r.success and r.reason == "empty_grasp" and r.max_lift < 0.01, r
