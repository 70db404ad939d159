import numpy as np
import pytest

from vglb.errors import VglbError
from vglb.world import WORLD_VERSION


def test_push_subsets_are_supplement_e2s():
    from vglb.behaviors.push_train import SUBSETS, behavior_name, subset_configs

    assert len(SUBSETS) == len(set(SUBSETS)) == 25 and SUBSETS[-1] == "general"
    assert sum(1 for s in SUBSETS if s.startswith("knife_")) == 4  # the list's repeated knives, read as a set
    counts = {s: len(subset_configs(s)) for s in SUBSETS}
    assert counts["general"] == 615 and sum(v for k, v in counts.items() if k != "general") == 615
    assert all(c.category == "bus" and round(c.yaw) == 45 for c in subset_configs("bus_45"))
    assert behavior_name("camera") == "p00_camera" and behavior_name("general") == "p24_general"
    with pytest.raises(VglbError, match="unknown push subset"):
        subset_configs("spoons")


@pytest.mark.slow  # a CEM training run (92 rollouts): about 26 CPU-s (make test-all runs it)
def test_a_push_behavior_trained_briefly_beats_its_untrained_start():
    from vglb.behaviors.push_train import cem

    entry = cem("bowl", iterations=3, population=6, configs=4, measure=10, seed=0, log=lambda _: None)
    assert entry["success"]["learned"] > entry["success"]["untrained"], entry["success"]
    assert entry["world"] == WORLD_VERSION and entry["measured_on"] == 10 and set(entry["params"]) >= {"height", "speed", "yaw"}


def test_a_cem_run_gives_a_library_entry():
    """The CEM loop's plumbing in 4 rollouts (whether it learns: the slow test above)."""
    from vglb.behaviors.push_train import cem

    entry = cem("bowl", iterations=1, population=2, configs=1, measure=1, seed=0, log=lambda _: None)
    assert entry["world"] == WORLD_VERSION and entry["measured_on"] == 1 and set(entry["params"]) >= {"height", "speed", "yaw"}
    assert len(entry["history"]) == 1 and all(0.0 <= entry["success"][k] <= 1.0 for k in ("learned", "untrained"))


def test_every_shipped_push_behavior_loads_and_beats_the_untrained_controller_on_its_subset():
    """The shipped library is the learned one: on the first 3 training configs of each subset,
    its 25 behaviors succeed far more often than the untrained controller, and every failure
    has a push reason. (Measured: world 1's library in world 1, 64 vs 39 of 75; the same in issue
    11's world, with the collision reflex, 51 vs 17; after retraining the 20 behaviors that lost
    there, 52 vs 17. World 1's absolute bound, 0.7 of the 75, is not met in world 2 (52 < 52.5)
    and was not lowered to fit: the margin over the untrained controller is the test.)"""
    from vglb.behaviors.base import behavior_names, make_behavior
    from vglb.behaviors.push import PushController, default_params
    from vglb.behaviors.push_train import SUBSETS, behavior_name, subset_configs
    from vglb.behaviors.rollout import run_rollout
    from vglb.tasks import make_env, task_spec

    names = behavior_names("push")
    assert names == [behavior_name(s) for s in SUBSETS]  # the whole library ships
    env = make_env("push", split="train", control="pose", render_views=False)
    learned, untrained = [], []
    for name in names:
        for cfg in subset_configs(make_behavior("push", name).subset)[:3]:
            learned.append(run_rollout(env, make_behavior("push", name), cfg, seed=0))
            untrained.append(run_rollout(env, PushController(params=default_params()), cfg, seed=0))
    env.close()
    wins, base = sum(r.success for r in learned), sum(r.success for r in untrained)
    assert wins >= base + 10, (wins, base)
    assert {r.reason for r in learned} <= set(task_spec("push").failure_reasons)


def test_a_push_that_never_touches_the_object_is_not_moved():
    from vglb.behaviors.base import Behavior
    from vglb.behaviors.push_train import subset_configs
    from vglb.behaviors.rollout import run_rollout
    from vglb.tasks.tabletop import PushEnv

    class Still(Behavior):
        task, name = "push", "still"

        def params(self):
            return {}

        def act(self, state):
            return np.concatenate([state.gripper_pos, [0.0, 1.0, 0.0, 0.0], [-1.0]])

    env = PushEnv(split="train", control="pose", render_views=False)
    r = run_rollout(env, Still(), subset_configs("can")[0], seed=0, max_steps=20)
    env.close()
    assert not r.success and r.reason == "not_moved"


def test_push_labels_collect_with_the_shared_engine(tmp_path):
    from vglb.behaviors.base import behavior_names
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.labels.dataset import LabelDataset

    names = behavior_names("push")[:2]
    summary = collect(CollectJob("push", "train", str(tmp_path / "labels"), repeats=2, limit=2, behaviors=names,
                                 runner=Runner(workers=1)), progress=False)
    assert summary["finalised"] and summary["counts"]["pairs_done"] == 4
    data = LabelDataset(tmp_path / "labels")
    assert data.success_rate.shape == (2, 2) and data[0]["rgb"].shape[0] == 5


def test_the_memoryless_push_action_depends_on_the_state_only():
    """DAgger's labeller: the same state gets the same action whatever the controller did before."""
    from vglb.behaviors.base import StateSource, make_behavior
    from vglb.objects.catalogue import catalogue
    from vglb.tasks.tabletop import PushEnv

    env = PushEnv(split="train", control="pose", render_views=False)
    cfg = catalogue("push", "train")[300]
    env.reset(seed=0, options={"config": cfg})
    src = StateSource("ground_truth")
    state = src.reset(env)
    used, fresh = make_behavior("push", "p24_general"), make_behavior("push", "p24_general")
    used.reset(state)
    actions = []
    for t in range(60):
        a = used.act(state)
        if t % 20 == 19:
            fresh.reset(state)
            np.testing.assert_allclose(used.memoryless_act(state), fresh.memoryless_act(state), atol=1e-12)
            actions.append(fresh.memoryless_act(state)[:3])
        env.step(a)
        state = src.state(env)
    assert len({tuple(np.round(x, 4)) for x in actions}) == 3  # and it does change with the state


def test_the_memoryless_push_descends_on_a_cone_behind_the_start_point_only():
    """Within DESCENT_RADIUS of the start point, on its side away from the object, the memoryless
    label sinks toward the push height in proportion to the closeness (a learner a little off
    still comes down); on the object's side, or beyond the radius, it stays at the safe height."""
    from vglb.behaviors.base import AbstractState, make_behavior
    from vglb.behaviors.push import DESCENT_RADIUS

    def state(hand):
        return AbstractState(object_pos=np.array([0.5, 0.0, 0.45]), object_quat=np.array([1.0, 0, 0, 0]),
                             box_lo=np.array([0.46, -0.04, 0.40]), box_hi=np.array([0.54, 0.04, 0.50]),
                             gripper_pos=np.asarray(hand, float), gripper_rot=np.eye(3), finger_widths=np.zeros(2),
                             goal=np.array([0.7, 0.0, 0.4]))  # pushed along +x

    push = make_behavior("push", "p24_general")
    probe = state([0.3, 0.0, 0.6])
    push.reset(probe)
    push.memoryless_act(probe)
    start, z_safe = push.start.copy(), push.z_safe
    targets = {}
    for name, dx in (("behind_far", -(DESCENT_RADIUS + 0.01)), ("behind_mid", -0.035), ("behind_near", -0.021),
                     ("object_side", 0.03)):
        hand = [start[0] + dx, start[1], z_safe]
        cmd = push.memoryless_act(state(hand))[:3]
        targets[name] = (push.phase, cmd[2] - z_safe)
    assert targets["behind_far"][0] == "above" and abs(targets["behind_far"][1]) < 1e-9
    assert targets["object_side"][0] == "above" and abs(targets["object_side"][1]) < 1e-9  # no descent onto the object
    assert targets["behind_mid"][0] == targets["behind_near"][0] == "down"
    assert targets["behind_near"][1] < targets["behind_mid"][1] < 0  # closer: sinks more
