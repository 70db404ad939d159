import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from vglb.errors import VglbError

BEHAVIORS = ["g00_top_centre_el90_yaw-90_d10", "g09_top_centre_el90_yaw0_d23", "g16_top_+y_el90_yaw0_d23",
             "g24_side_+y_el45_yaw0_d23"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect

    out = tmp_path_factory.mktemp("tiny") / "labels"
    collect(CollectJob("grasp", "train", str(out), repeats=1, limit=6, behaviors=BEHAVIORS, runner=Runner(workers=1)),
            progress=False)
    return out


@pytest.fixture(scope="module")
def trained(tiny, tmp_path_factory):
    from vglb.selector.train import TrainJob, train

    ckpt = tmp_path_factory.mktemp("ckpt") / "selector.pt"
    result = train(TrainJob(tiny, ckpt, epochs=40, batch=6, lr=3e-3, seed=0, views=(5, 5)), log=lambda _: None)
    return ckpt, result


def test_training_overfits_a_tiny_label_set(tiny, trained):
    from vglb.labels.dataset import LabelDataset

    ckpt, result = trained
    hist = result["history"]
    assert hist[-1]["train_loss"] < 0.5 * hist[0]["train_loss"]
    data = LabelDataset(tiny)
    model = result["model"].eval()
    with torch.no_grad():
        logits = model([{k: data[i][k] for k in ("rgb", "depth", "mask", "K", "extrinsics")} for i in range(len(data))])
    accuracy = ((logits > 0).float().numpy() == data.labels).mean()
    assert accuracy >= 0.95, accuracy
    assert hist[-1]["train_selected_success"] >= hist[0]["train_selected_success"]


def test_selector_runs_on_saved_arrays_without_the_simulator(tiny, trained):
    ckpt, _ = trained
    script = f"""
import sys
from vglb.labels.dataset import LabelDataset
from vglb.selector.checkpoint import load_checkpoint
model, meta = load_checkpoint({str(ckpt)!r}, task="grasp", behaviors={BEHAVIORS!r})
item = LabelDataset({str(tiny)!r})[0]
scores = model([{{k: item[k][:3] for k in ("rgb", "depth", "mask", "K", "extrinsics")}}])
assert scores.shape == (1, {len(BEHAVIORS)})
loaded = [m for m in sys.modules if m == "mujoco" or m.startswith(("mujoco.", "vglb.sim", "vglb.tasks.tabletop"))]
assert not loaded, loaded
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_bad_checkpoints_get_clear_errors(trained, tmp_path):
    from vglb.selector.checkpoint import load_checkpoint

    ckpt, _ = trained
    with pytest.raises(VglbError, match="behaviors"):
        load_checkpoint(ckpt, task="grasp", behaviors=BEHAVIORS[:3])
    with pytest.raises(VglbError, match="not push"):
        load_checkpoint(ckpt, task="push")
    broken = tmp_path / "broken.pt"
    broken.write_bytes(ckpt.read_bytes()[:1000])
    with pytest.raises(VglbError, match="not a readable checkpoint"):
        load_checkpoint(broken)
    other = tmp_path / "other.pt"
    torch.save({"weights": np.zeros(3).tolist()}, other)
    with pytest.raises(VglbError, match="not a vglb selector"):
        load_checkpoint(other)
    with pytest.raises(VglbError, match="not found"):
        load_checkpoint(tmp_path / "missing.pt")


def test_original_size_configuration_scores_from_a_scene_grid(tiny):
    from vglb.labels.dataset import LabelDataset
    from vglb.selector.model import Selector, preset

    cfg = preset("original", len(BEHAVIORS))
    assert (cfg.scene_grid, cfg.grid) == (64, 32)
    model = Selector(cfg).eval()
    item = LabelDataset(tiny)[0]
    views = {k: item[k] for k in ("rgb", "depth", "mask", "K", "extrinsics")}
    grid = model.object_grid(views)
    assert grid.shape == (cfg.feat2d + 1, 32, 32, 32) and grid[-1].sum() > 20  # occupancy on the object
    with torch.no_grad():
        assert model([views]).shape == (1, len(BEHAVIORS))
    with pytest.raises(VglbError, match="unknown selector configuration"):
        preset("huge", 3)


def test_2d_baseline_and_occupancy_self_supervision_train_on_a_tiny_set(tiny, tmp_path):
    from vglb.selector.model import Selector2D, preset
    from vglb.selector.checkpoint import load_checkpoint
    from vglb.selector.train import TrainJob, train

    r2 = train(TrainJob(tiny, tmp_path / "s2d.pt", epochs=15, batch=6, lr=3e-3, seed=0, views=(5, 5), encoder="2d"),
               log=lambda _: None)
    assert r2["history"][-1]["train_loss"] < 0.6 * r2["history"][0]["train_loss"]
    model, meta = load_checkpoint(tmp_path / "s2d.pt", task="grasp")
    assert isinstance(model, Selector2D) and meta["config"]["encoder"] == "2d"
    ra = train(TrainJob(tiny, tmp_path / "aux.pt", epochs=8, batch=6, lr=3e-3, seed=0, views=(2, 2),
                        aux_occupancy=0.5), log=lambda _: None)
    occ = [h["train_occupancy_loss"] for h in ra["history"]]
    assert occ[-1] < 0.8 * occ[0], occ  # it learns to complete the surface seen by all views from two
    with pytest.raises(VglbError, match="3d encoder"):
        preset("default", 3, encoder="2d", aux_occupancy=0.5)
    with pytest.raises(VglbError, match="unknown encoder"):
        preset("default", 3, encoder="4d")


def test_a_selector_over_a_subset_of_behaviors_loads_against_the_full_library(tiny, tmp_path):
    from vglb.behaviors.base import behavior_names
    from vglb.selector.checkpoint import load_checkpoint
    from vglb.selector.train import TrainJob, train

    sub = BEHAVIORS[:2]
    result = train(TrainJob(tiny, tmp_path / "sub.pt", epochs=1, batch=6, seed=0, behaviors=sub), log=lambda _: None)
    assert result["behaviors"] == sub and result["best_fixed"] in sub
    model, meta = load_checkpoint(tmp_path / "sub.pt", task="grasp", behaviors=behavior_names("grasp"))
    assert meta["behaviors"] == sub and model.keys.shape[0] == 2
    with pytest.raises(VglbError, match="no labels for behaviors"):
        train(TrainJob(tiny, tmp_path / "bad.pt", epochs=1, behaviors=["g99_nothing"]), log=lambda _: None)
    few = train(TrainJob(tiny, tmp_path / "few.pt", epochs=1, batch=6, seed=0, behaviors=sub, limit=3),
                log=lambda _: None)  # a learning curve's point: the first 3 configs only
    assert few["train_configs"] + few["val_configs"] == 3


def test_calibrating_needs_the_held_out_meshes_a_checkpoint_was_trained_with(trained, tmp_path):
    from vglb.selector.train import calibrate

    ckpt, result = trained
    assert result["val_configs"] == 0  # 6 configs: fewer than the 10 meshes a validation split needs
    with pytest.raises(VglbError, match="without held-out meshes"):
        calibrate(ckpt, tmp_path / "cal.pt", log=lambda _: None)
    assert not (tmp_path / "cal.pt").exists()


def test_a_key_only_addition_keeps_the_encoder_and_old_keys_and_the_choices_where_it_is_no_better(tiny, tmp_path):
    from vglb.selector.checkpoint import load_checkpoint
    from vglb.selector.train import TrainJob, add_keys, growth_test, train

    train(TrainJob(tiny, tmp_path / "three.pt", epochs=10, batch=6, lr=3e-3, seed=0, behaviors=BEHAVIORS[:3]),
          log=lambda _: None)
    grown = add_keys(tmp_path / "three.pt", tiny, tmp_path / "four.pt", log=lambda _: None)
    assert grown["added"] == BEHAVIORS[3:] and grown["behaviors"] == BEHAVIORS
    base, _ = load_checkpoint(tmp_path / "three.pt")
    model, meta = load_checkpoint(tmp_path / "four.pt")
    old, now = base.state_dict(), model.state_dict()
    assert set(old) == set(now) and all(torch.equal(old[k], now[k]) for k in old if k != "keys")
    assert torch.equal(now["keys"][:3], old["keys"]) and now["keys"].shape[0] == 4
    assert meta["train_args"]["added_keys"]["behaviors"] == BEHAVIORS[3:]
    assert grown["choice_kept_where_not_better"] == 1.0  # on its small set: no choice changed where no better
    g = growth_test(tmp_path / "three.pt", tmp_path / "four.pt", tiny)  # the same labels, fresh view draws
    assert g["added"] == BEHAVIORS[3:]
    assert g["configs"] == g["configs_where_added_not_better"] + g["configs_where_added_better"]
    assert g["oracle_grown"] >= g["oracle_base_behaviors"] and 0.0 <= g["choice_kept_where_added_not_better"] <= 1.0
    assert g["changed_to_another_old_behavior"] == 0
    with pytest.raises(VglbError, match="not .* grown by keys"):
        growth_test(tmp_path / "four.pt", tmp_path / "three.pt", tiny)
    with pytest.raises(VglbError, match="does not already score"):
        add_keys(tmp_path / "four.pt", tiny, tmp_path / "five.pt", log=lambda _: None)
    # Several label folders read as one: the codes of all their configs, the same frozen parts.
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect

    other = tmp_path / "other"
    collect(CollectJob("grasp", "test", str(other), repeats=1, limit=2, behaviors=BEHAVIORS, runner=Runner(workers=1)),
            progress=False)
    both = add_keys(tmp_path / "three.pt", [tiny, other], tmp_path / "four_both.pt", log=lambda _: None)
    model2, meta2 = load_checkpoint(tmp_path / "four_both.pt")
    assert both["added"] == BEHAVIORS[3:] and meta2["train_args"]["added_keys"]["data"] == f"{tiny} + {other}"
    assert torch.equal(model2.state_dict()["keys"][:3], old["keys"])
    assert not torch.equal(model2.state_dict()["keys"][3], now["keys"][3])  # fitted on more configs


def test_the_consistency_term_is_zero_for_identical_view_draws_and_positive_otherwise():
    from vglb.selector.train import consistency_loss

    torch.manual_seed(0)
    a = torch.nn.functional.normalize(torch.randn(5, 8), dim=1)
    b = torch.nn.functional.normalize(a + 0.1 * torch.randn(5, 8), dim=1)
    assert float(consistency_loss(a, a)) == 0.0
    assert float(consistency_loss(a, b)) > 0.0
    assert float(consistency_loss(a[:1], b[:1])) > 0.0  # one config: the plain distance
    # the ratio: moving every code twice as far from its twin doubles it, whatever the scale
    assert float(consistency_loss(3 * a, 3 * b)) == pytest.approx(float(consistency_loss(a, b)), rel=1e-5)


def test_training_with_the_consistency_term_pulls_one_configs_codes_together(tiny, tmp_path):
    from vglb.selector.train import TrainJob, train

    def run(weight):
        return train(TrainJob(tiny, tmp_path / f"c{weight}.pt", epochs=6, batch=6, lr=3e-3, seed=0, views=(1, 2),
                              val_fraction=0.0, consistency=weight), log=lambda _: None)["history"]

    plain, pulled = run(0.0), run(5.0)
    assert "train_consistency_loss" not in plain[-1]
    cons = [h["train_consistency_loss"] for h in pulled]
    assert cons[-1] < cons[0], cons
    with pytest.raises(VglbError, match="--consistency"):
        TrainJob(tiny, tmp_path / "bad.pt", consistency=-1.0)


def test_the_offline_evaluation_draws_the_views_twice_for_the_code_ratio_and_the_same_choice(tiny, trained):
    from vglb.labels.dataset import open_labels
    from vglb.selector.checkpoint import load_checkpoint
    from vglb.selector.train import evaluate_offline

    model, _ = load_checkpoint(trained[0], task="grasp")
    data = open_labels(tiny)
    idx = np.arange(len(data))
    one = evaluate_offline(model, data, idx, np.random.default_rng(0), (5, 5))
    assert one["val_view_ratio"] < 1e-6 and one["val_same_choice"] == 1.0  # every view, both draws: the same
    few = evaluate_offline(model, data, idx, np.random.default_rng(0), (1, 2))
    assert few["val_view_ratio"] > 0.0 and 0.0 <= few["val_same_choice"] <= 1.0


# Measured on these six test configs with the shipped checkpoints (2026-12-24): the code
# distance between the random and unseen rigs over that between different configs (grasp 0.22,
# push 0.24), the same choice (grasp 4 of 6, push 3), the two choices' test label rates agreeing
# (both at least 0.8 or both below: grasp 6, push 5). Held with a margin: another CPU's floats
# may turn a near-tie.
SHIPPED_INVARIANCE = {"grasp": (0.3, 3, 5), "push": (0.3, 2, 4)}  # most ratio, fewest same, fewest agreeing


@pytest.mark.parametrize("task", sorted(SHIPPED_INVARIANCE))
def test_the_shipped_selectors_code_is_view_invariant(task):
    """For fixed objects, the shipped selector's code distance between two camera rigs is small
    against its distance between different objects, and its two choices mostly are the same or
    as good (the evaluations report all three on the test split). Push's sample carries the
    goal, as the evaluation's does: the goal-frame selector turns its grid with it."""
    from vglb.evaluation.protocols import protocol_views
    from vglb.labels.dataset import LabelDataset
    from vglb.objects.catalogue import Config, catalogue
    from vglb.selector.checkpoint import load_checkpoint, pretrained_selector
    from vglb.selector.model import views_sample
    from vglb.tasks import make_env

    model, meta = load_checkpoint(pretrained_selector(task), task=task)
    configs = catalogue(task, "test")[::37][:6]  # six objects of several categories
    env = make_env(task, split="test", control="pose", render_views=False)
    codes, choices = {"random": [], "unseen": []}, {"random": [], "unseen": []}
    for cfg in configs:
        env.reset(seed=0, options={"config": cfg})
        for rig in codes:
            sample = views_sample(env.observe_views(protocol_views(rig, cfg.id, 3)), goal=env.goal)
            with torch.no_grad():
                code = model.codes([sample])
                choices[rig].append(meta["behaviors"][int(model.scores(code)[0].argmax())])
            codes[rig].append(code[0].numpy())
    env.close()
    a, b = np.array(codes["random"]), np.array(codes["unseen"])
    d = np.linalg.norm(a[:, None] - b[None], axis=-1)
    same, other = np.diag(d).mean(), d[~np.eye(len(d), dtype=bool)].mean()
    labels = Path(__file__).resolve().parents[1] / "labels" / task / "test"
    table = LabelDataset(labels, observations=False)  # the committed test labels, by key
    row = {Config.from_dict(c).key: i for i, c in enumerate(table.configs)}
    rate = [[table.success_rate[row[cfg.key], table.behaviors.index(choices[rig][k])] for rig in choices]
            for k, cfg in enumerate(configs)]
    most_ratio, fewest_same, fewest_agreeing = SHIPPED_INVARIANCE[task]
    assert same < most_ratio * other, (same, other)
    assert sum(x == y for x, y in zip(choices["random"], choices["unseen"])) >= fewest_same, choices
    assert sum((x >= 0.8) == (y >= 0.8) for x, y in rate) >= fewest_agreeing, rate


def test_turning_the_world_turns_the_lifted_points_and_the_centre_grasp_labels():
    from vglb.behaviors.base import behavior_names, make_behavior
    from vglb.selector.train import yaw_relabelling

    names = behavior_names("grasp")
    library = [make_behavior("grasp", n) for n in names]
    src, known = yaw_relabelling(library, 90.0)
    assert known[:30].sum() == 12 and names[src[names.index("g06_top_centre_el90_yaw-90_d23")]].startswith("g09")
    back, _ = yaw_relabelling(library, -90.0)
    assert all(src[back[j]] == j for j in range(len(names)) if known[j])
    g35 = names.index("g35_obox_top_centre_el90_yaw0_d23")  # the oriented centre grasp turns with the object
    assert known[g35] and src[g35] == g35 and not known[names.index("g31_obox_top_+u_el90_yaw90_d23")]
    assert not known[names.index("g24_side_+y_el45_yaw0_d23")]


def test_turned_views_see_the_object_turned(tiny):
    from vglb.labels.dataset import LabelDataset
    from vglb.perception.geometry import MASK_OBJECT, unproject
    from vglb.selector.model import turn_views

    item = LabelDataset(tiny)[0]
    centre = np.array([0.5, 0.0, 0.4])
    turned = turn_views(item, 30.0, centre)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    for v in range(len(item["rgb"])):
        obj = item["mask"][v] == MASK_OBJECT
        a = unproject(item["depth"][v], item["K"][v], item["extrinsics"][v], obj)
        b = unproject(item["depth"][v], item["K"][v], turned["extrinsics"][v], obj)
        assert np.allclose((a - centre) @ R.T + centre, b, atol=1e-6)


def test_the_goal_frame_undoes_a_turn_of_the_whole_scene(tiny):
    """Object, goal and cameras turned together about the object: the goal-frame selector
    lifts onto the same grid, so its code is the same; the world-frame one's is not."""
    import torch

    from vglb.labels.dataset import LabelDataset
    from vglb.selector.model import SelectorConfig, build_selector, goal_frame_sample, turn_views

    item = LabelDataset(tiny)[0]
    sample = {k: item[k] for k in ("rgb", "depth", "mask", "K", "extrinsics")}
    from vglb.perception.geometry import MASK_OBJECT, oriented_box, unproject

    centre = oriented_box(np.concatenate([unproject(d, k, e, m == MASK_OBJECT) for d, m, k, e in
                                          zip(sample["depth"], sample["mask"], sample["K"], sample["extrinsics"])]))[0]
    sample["goal"] = centre + np.array([0.1, 0.15, 0.0])
    c, s = np.cos(np.deg2rad(50)), np.sin(np.deg2rad(50))
    turned = turn_views(sample, 50.0, centre)
    turned["goal"] = centre + np.array([c * 0.1 - s * 0.15, s * 0.1 + c * 0.15, 0.0])
    a, b = goal_frame_sample(sample), goal_frame_sample(turned)
    np.testing.assert_allclose(a["extrinsics"], b["extrinsics"], atol=1e-9)
    torch.manual_seed(0)
    model = build_selector(SelectorConfig(n_behaviors=3, goal_frame=True)).eval()
    with torch.no_grad():
        assert torch.allclose(model.codes([sample]), model.codes([turned]), atol=1e-5)
    with pytest.raises(VglbError, match="needs the task's goal"):
        goal_frame_sample({k: v for k, v in sample.items() if k != "goal"})


def test_training_calibrates_on_held_out_meshes_as_calibrate_does_afterwards(tiny, tmp_path, monkeypatch):
    """train() fits the temperature on its held-out meshes (here one of the tiny set's two: the
    10-mesh minimum is lowered); `vglb train --calibrate` on the saved checkpoint finds the same
    held-out configs and the same temperature."""
    from vglb.selector import train as train_module
    from vglb.selector.checkpoint import load_checkpoint
    from vglb.selector.train import TrainJob, calibrate, train

    monkeypatch.setattr(train_module, "MIN_MESHES_FOR_VALIDATION", 2)

    result = train(TrainJob(tiny, tmp_path / "sel.pt", epochs=3, batch=6, seed=0, val_fraction=0.5,
                            behaviors=BEHAVIORS[:3]), log=lambda _: None)
    assert result["val_configs"] > 0 and result["train_configs"] > 0
    _, meta = load_checkpoint(tmp_path / "sel.pt")
    c = meta["train_args"]["calibration"]
    assert c["temperature"] > 0 and c["val_configs"] == result["val_configs"]
    assert 0.0 <= c["val_ece_chosen_after"] <= 1.0 and 0.0 <= c["val_ece_chosen_before"] <= 1.0
    again = calibrate(tmp_path / "sel.pt", tmp_path / "again.pt", tiny, log=lambda _: None)
    assert again["temperature"] == pytest.approx(c["temperature"], rel=1e-6)
    assert again["val_configs"] == c["val_configs"] and again["isotonic"] == c["isotonic"]
    # The chosen behavior's map: increasing knots, non-decreasing values, probabilities.
    xs, ys = np.array(c["isotonic"]["x"]), np.array(c["isotonic"]["y"])
    assert np.all(np.diff(xs) > 0) and np.all(np.diff(ys) >= 0) and 0.0 <= ys.min() <= ys.max() <= 1.0


def test_validation_holds_out_user_meshes_by_content():
    """User meshes share category "custom" and shape seed 0: their content tells them apart."""
    from vglb.selector.train import split_by_mesh

    configs = [{"category": "custom", "shape_seed": 0, "mesh": {"sha1": f"{m:016x}"}} for m in range(20) for _ in (0, 1)]
    train, val = split_by_mesh(configs, 0.1, np.random.default_rng(0))
    assert len(val) == 4 and len(train) == 36  # 2 of the 20 meshes, both configs of each
    held = {configs[i]["mesh"]["sha1"] for i in val}
    assert len(held) == 2 and not held & {configs[i]["mesh"]["sha1"] for i in train}


def test_several_label_datasets_train_as_one(tiny, tmp_path):
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.labels.dataset import CombinedLabels, LabelDataset
    from vglb.selector.train import TrainJob, train

    other = tmp_path / "other"
    collect(CollectJob("grasp", "test", str(other), repeats=1, limit=2, behaviors=BEHAVIORS, runner=Runner(workers=1)),
            progress=False)
    a, b = LabelDataset(tiny), LabelDataset(other)
    both = CombinedLabels([tiny, other])
    assert len(both) == len(a) + len(b) and both.config_ids == a.config_ids + b.config_ids
    assert np.array_equal(both.success_rate, np.concatenate([a.success_rate, b.success_rate]))
    last = both[len(a) + 1]  # the second dataset's second config, counted over both
    assert last["index"] == len(a) + 1 and np.array_equal(last["rgb"], b[1]["rgb"])
    with pytest.raises(VglbError, match="share configs"):
        CombinedLabels([tiny, tiny])
    result = train(TrainJob((tiny, other), tmp_path / "both.pt", epochs=1, batch=4, seed=0), log=lambda _: None)
    assert result["train_configs"] + result["val_configs"] == len(both)
    from vglb.selector.checkpoint import load_checkpoint

    assert load_checkpoint(tmp_path / "both.pt")[1]["train_args"]["data"] == [str(tiny), str(other)]
