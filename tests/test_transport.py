"""The transport task (supplement F): catalogue, ingredients, the pour's physics and the 26 behaviors."""
import gymnasium as gym
import mujoco
import numpy as np
import pytest

import vglb.behaviors  # noqa: F401  (registers the libraries)
from vglb.behaviors.base import behavior_names, make_behavior
from vglb.behaviors.rollout import run_rollout
from vglb.objects import ingredients
from vglb.objects.catalogue import catalogue, counts, transport_kinds
from vglb.sim import physics
from vglb.tasks.outcomes import EpisodeEnd, transport_reason
from vglb.tasks.transport import TRANSFERRED, TransportEnv

POUR_BEHAVIOR = "t18_pour_rim_left"


def config(split: str, ingredient: str, pose: int = 0):
    """The catalogue's config of this ingredient in this pose."""
    return next(c for c in catalogue("transport", split) if c.ingredient == ingredient and c.copy == pose)


def pour_config():
    return config("train", "chickpeas")  # a narrow jar, poured from the left rim


@pytest.fixture(scope="module")
def train_env():
    env = TransportEnv(split="train", control="pose", render_views=False)
    yield env
    env.close()


def test_the_catalogue_is_supplement_f1s():
    assert len(catalogue("transport", "train")) == 135 and len(catalogue("transport", "test")) == 45
    assert counts("transport", "train") == {"rigid": 45, "granular": 45, "free_flowing": 45}
    for t, (n_train, n_test) in {"rigid": (15, 5), "granular": (15, 5), "free_flowing": (9, 3)}.items():
        train, test = transport_kinds(t, "train"), transport_kinds(t, "test")
        assert (len(train), len(test)) == (n_train, n_test) and not set(train) & set(test)
    ids = [c.id for s in ("train", "test") for c in catalogue("transport", s)]
    assert len(set(ids)) == len(ids)
    assert set(transport_kinds("rigid", "test")) == {"banana", "carrot", "bell_pepper", "cheese_block", "canned_food"}


def test_train_xl_is_new_shapes_of_the_training_kinds_and_any_prefix_spans_them():
    xl, train = catalogue("transport", "train-xl"), catalogue("transport", "train")
    kinds = {c.ingredient for c in train}
    assert len(xl) == 10 * len(kinds) and {c.ingredient for c in xl[:len(kinds)]} == kinds
    assert len({c.shape_seed for c in xl}) == len(xl) and not {c.shape_seed for c in xl} & {c.shape_seed for c in train}
    for kind in ("apple", "kidney_beans"):  # procedural: the variants of a kind differ in size
        sizes = {tuple(np.round(c.shape().extents, 4)) for c in xl if c.ingredient == kind}
        assert len(sizes) == 10


def test_every_portion_fits_its_container_and_starts_inside_it():
    for split in ("train", "test", "train-xl"):
        for c in catalogue("transport", split):
            p = c.portion()
            if c.category == "rigid":
                assert p is None
                continue
            lattice = ingredients.portion_lattice(c.shape().params, p.radius)
            assert ingredients.PORTION_FLOOR <= p.count <= ingredients.PARTICLES_MAX and len(lattice) >= p.count


def test_the_env_is_registered_and_settles_a_portion_in_its_container():
    env = gym.make("vglb/Transport-v0", control="pose", render_views=False).unwrapped
    cfg = pour_config()
    env.reset(seed=0, options={"config": cfg})
    assert env.portion.count == cfg.portion().count
    assert env.in_container().all() and not env.breaches().any()
    assert env.transferred() == 0.0
    env.close()


def test_the_judge_names_the_first_cause():
    base = dict(success=False, failure=None, max_lift=0.1, final_lift=0.1, fingers_empty=False, moved=0.3,
                unreached=False)
    assert transport_reason(EpisodeEnd(**base, on_plate=True, held=True)) == "not_released"
    assert transport_reason(EpisodeEnd(**base, on_plate=False)) == "off_plate"
    assert transport_reason(EpisodeEnd(**base, held=False, transferred=0.9)) == "dropped"
    assert transport_reason(EpisodeEnd(**base, held=True, transferred=0.5)) == "not_transferred"
    assert transport_reason(EpisodeEnd(**{**base, "max_lift": 0.0, "fingers_empty": True})) == "empty_grasp"


def _pour(env, cfg, offset=(0.0, 0.0, 0.0)):
    b = make_behavior("transport", POUR_BEHAVIOR)
    b.plate_well = b.plate_well + np.asarray(offset)
    return run_rollout(env, b, cfg, seed=0)


@pytest.fixture(scope="module")
def watched_pour(train_env):
    """The pour onto the plate, every physics step checked: how many particles were ever inside a
    wall (or under the table), and how many left the container sideways below its rim."""
    env, cfg = train_env, pour_config()
    seen = {"breaches": 0, "through_wall": 0, "steps": 0}
    step = mujoco.mj_step
    state = {"inside": None}

    def checked_step(model, data, *args):
        step(model, data, *args)
        if getattr(env, "data", None) is not data or env.portion is None:
            return
        seen["steps"] += 1
        seen["breaches"] = max(seen["breaches"], int(env.breaches().sum()))
        sp = env.shape.params
        local = (env.particle_positions() - data.xpos[env.obj_body]) @ data.xmat[env.obj_body].reshape(3, 3)
        radial, z = np.linalg.norm(local[:, :2], axis=1), local[:, 2]
        inside = (radial < sp["r_base"] - sp["t"]) & (np.abs(z) < sp["h"] / 2 - env.portion.radius)
        if state["inside"] is not None:  # was well inside, now outside the wall, yet below the rim
            out = state["inside"] & (radial > sp["r_top"] + env.portion.radius) & (z < sp["h"] / 2 - sp["t"])
            seen["through_wall"] += int(out.sum())
        state["inside"] = inside

    physics.mujoco.mj_step = checked_step
    try:
        r = _pour(env, cfg)
    finally:
        physics.mujoco.mj_step = step
    return r, seen


def test_a_pour_over_the_plate_transfers_the_portion(watched_pour):
    r, _ = watched_pour
    assert r.success and r.transferred >= TRANSFERRED, r


def test_no_particle_passes_through_a_wall_or_the_plate_during_a_pour(watched_pour):
    r, seen = watched_pour
    assert seen["steps"] > 4000  # the whole episode was watched, step by step
    assert seen["breaches"] == 0 and seen["through_wall"] == 0, seen


def _container_at_tilt(env, source: str) -> np.ndarray:
    """Where the container is when the pour starts to tilt, the behaviors on `source`'s state."""
    from vglb.behaviors.rollout import StateSource

    env.reset(seed=0, options={"config": pour_config()})
    src = StateSource(source, noise=0.0, noise_rng=np.random.default_rng(0))
    state = src.reset(env)
    b = make_behavior("transport", POUR_BEHAVIOR)
    b.reset(state)
    for _ in range(250):
        env.step(b.act(state))
        if b.phase == "tilt":
            return env.object_pos().copy()
        state = src.state(env)
    raise AssertionError(f"the pour never tilted (phase {b.phase})")


def test_a_pour_on_a_state_observed_once_goes_where_one_on_a_live_state_does():
    """The evaluation's multi-view state is observed before the grasp: the pour must take the
    container from where the hand holds it, not from where it stood (once 8 cm too high)."""
    env = TransportEnv(split="train", control="pose", render_views=True)
    live, once = _container_at_tilt(env, "ground_truth"), _container_at_tilt(env, "multiview")
    env.close()
    assert np.linalg.norm(live - once) < 0.015, (live, once)


def test_a_pour_20_cm_off_the_plate_transfers_almost_nothing(train_env):
    # 20 cm beyond the plate, away from the robot (measured: 2 of 21 chickpeas bounce onto the plate;
    # 20 cm to its right, 8 of 21 do, the pour being toward the plate's side)
    r = _pour(train_env, pour_config(), offset=(0.2, 0.0, 0.0))
    assert not r.success and r.transferred < 0.1, r


# (split, ingredient, pose, rollout seed) where each behavior transfers its ingredient (found by
# running the library on a sample of configs, or in the train labels).
DESIGNED_FOR = {  # behavior: (split, ingredient, pose, rollout seed: 0, or a seed the train labels saw succeed)
    "t00_place_top_yaw0": ("train", "apple", 0, 0),
    "t01_place_top_yaw45": ("train", "apple", 0, 0),
    "t02_place_top_yaw90": ("train", "apple", 0, 0),
    "t03_place_top_yaw135": ("train", "apple", 0, 0),
    "t04_place_top_yaw180": ("train", "apple", 0, 0),
    "t05_place_rim_left": ("train", "bagel", 0, 2183291618),
    "t06_place_rim_front-left": ("train", "bagel", 0, 0),
    "t07_place_rim_front": ("train", "bagel", 0, 0),
    "t08_place_rim_front-right": ("train", "bagel", 0, 0),
    "t09_place_rim_right": ("train", "bagel", 0, 3131790384),
    "t10_place_side_left": ("train", "juice_box", 0, 1073824497),
    "t11_place_side_front-left": ("train", "juice_box", 0, 201705649),
    "t12_place_side_front": ("train", "juice_box", 0, 1076392262),
    "t13_pour_top_yaw0": ("train", "chickpeas", 0, 0),
    "t17_pour_top_yaw180": ("train", "chickpeas", 0, 0),
    "t18_pour_rim_left": ("train", "kidney_beans", 0, 0),
    "t19_pour_rim_front-left": ("train", "kidney_beans", 0, 0),
    "t20_pour_rim_front": ("train", "kidney_beans", 0, 0),
    "t21_pour_rim_front-right": ("train", "kidney_beans", 0, 0),
    "t22_pour_rim_right": ("train", "olive_oil", 0, 0),  # beads
    "t23_pour_side_left": ("train", "kidney_beans", 0, 0),
    "t24_pour_side_front-left": ("train", "kidney_beans", 0, 0),
    # seen to succeed in all 3 train-label rollouts (seed: one of them)
    "t14_pour_top_yaw45": ("train", "chickpeas", 2, 1048515010),
    "t15_pour_top_yaw90": ("train", "penne", 2, 1284248085),
    "t16_pour_top_yaw135": ("train", "chickpeas", 0, 1093052964),
    "t25_pour_side_front": ("train", "kidney_beans", 1, 221368457),
}


@pytest.mark.parametrize("name", sorted(DESIGNED_FOR))
def test_each_behavior_succeeds_on_a_config_it_is_designed_for(name):
    # Within 3 seeded tries (the table's seed, then the next two): one rollout of a pour is a
    # near thing whose outcome changes with the CPU's float arithmetic (seen: seed 0 of t13 and
    # t23 succeeded on the machine that chose it, and fails on an AMD EPYC, where seeds 1 and 2
    # succeed); a broken behavior fails all three.
    split, ingredient, pose, seed = DESIGNED_FOR[name]
    env = TransportEnv(split=split, control="pose", render_views=False)
    tries = []
    for s in (seed, seed + 1, seed + 2):
        r = run_rollout(env, make_behavior("transport", name), config(split, ingredient, pose), seed=s)
        tries.append((s, r.reason, r.transferred))
        if r.success:
            break
    env.close()
    assert r.success, (name, tries)


def test_the_library_has_f2s_26_behaviors():
    names = behavior_names("transport")
    assert len(names) == 26
    assert sum("_place_" in n for n in names) == 13 and sum("_pour_" in n for n in names) == 13


def test_heuristic_labels_equal_the_run_labels_on_a_sample(train_env):
    """F.3's inferred failures, each run (one rollout, the collection's seed, to the point where
    the episode is decided): every top grasp of the train split inferred wider than the stroke
    (132; about 30 s, as most collide at once) and 4 places of a portion drawn with a fixed
    seed: none succeeds. (A sample of 4 stroke pairs once passed a whole-object rule under
    which 17 of 38 pairs it should not have inferred succeed when run.)"""
    from vglb.behaviors.rollout import rollout_seed
    from vglb.labels.heuristics import inferred_failure

    configs = catalogue("transport", "train")
    inferred: dict = {}
    for c in configs:
        for name in behavior_names("transport"):
            why = inferred_failure(c, name)
            if why:
                inferred.setdefault(why, []).append((c, name))
    assert set(inferred) == {"inferred:place_of_a_portion", "inferred:wider_than_the_stroke"}
    assert len(inferred["inferred:place_of_a_portion"]) == 90 * 13  # every place on every portion
    rng = np.random.default_rng(0)
    portions = inferred["inferred:place_of_a_portion"]
    run = [portions[k] for k in rng.choice(len(portions), 4, replace=False)] + inferred["inferred:wider_than_the_stroke"]
    for c, name in run:
        r = run_rollout(train_env, make_behavior("transport", name), c, seed=rollout_seed(c.id, name, 0),
                        early_end=True)
        assert not r.success, (inferred_failure(c, name), c.ingredient, name, r.reason)


def test_the_stroke_heuristic_measures_the_line_the_fingers_close_on():
    """A zucchini whose whole body spans 8.8 cm along the closing line at yaw 45 but whose middle
    fits between the fingers: not inferred, and the grasp and place succeed when run (a run once
    contradicted the whole-object rule here); in its other two poses it is inferred, and collides."""
    from vglb.behaviors.rollout import rollout_seed
    from vglb.labels.heuristics import inferred_failure

    env = TransportEnv(split="train", control="pose", render_views=False)
    name = "t01_place_top_yaw45"
    for pose, fits in ((1, True), (0, False)):
        c = config("train", "zucchini", pose)
        assert (inferred_failure(c, name) is None) == fits
        r = run_rollout(env, make_behavior("transport", name), c, seed=rollout_seed(c.id, name, 0))
        assert r.success == fits, (pose, r.reason)
    env.close()


def test_no_heuristic_labels_a_pour_of_a_portion_or_another_task():
    from vglb.labels.heuristics import inferred_failure

    portion = config("train", "kidney_beans")
    assert portion.category == "granular"
    assert all(inferred_failure(portion, n) is None for n in behavior_names("transport") if "_pour_" in n)
    grasp = catalogue("grasp", "train")[0]
    assert inferred_failure(grasp, behavior_names("grasp")[0]) is None


def test_early_ended_transports_give_the_labels_of_full_length_ones(train_env):
    """A place and a pour whose hand closes on nothing beside a granular portion: ended once
    that is decided, they keep the full episode's success, reason and transferred fraction (the
    place's hand opens again at the plate: still an empty grasp, not 'not_lifted')."""
    from vglb.behaviors.rollout import rollout_seed

    cfg = catalogue("transport", "train")[60]
    runs = {}
    for early in (False, True):
        runs[early] = [run_rollout(train_env, make_behavior("transport", n), cfg, seed=rollout_seed(cfg.id, n, 0),
                                   early_end=early) for n in ("t10_place_side_left", "t25_pour_side_front")]
    assert [(r.success, r.reason, r.transferred) for r in runs[True]] == \
        [(r.success, r.reason, r.transferred) for r in runs[False]]
    assert any(e.steps < f.steps for e, f in zip(runs[True], runs[False]))  # at least one ended early
