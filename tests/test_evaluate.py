import json

import numpy as np
import pytest

from vglb.errors import VglbError

BEHAVIORS = ["g06_top_centre_el90_yaw-90_d23", "g09_top_centre_el90_yaw0_d23", "g24_side_+y_el45_yaw0_d23"]


def test_view_protocols_are_fixed_per_config_and_unseen_views_lie_outside_the_training_ranges():
    from vglb.evaluation.protocols import protocol_views
    from vglb.perception.views import TRAINING_RANGES

    a, b = protocol_views("random", "ae4120ea1b6d", 3), protocol_views("random", "ae4120ea1b6d", 3)
    assert a == b and protocol_views("random", "a4f9526bc87f", 3) != a
    for cid in ("ae4120ea1b6d", "a4f9526bc87f", "000000000001"):
        for v in protocol_views("random", cid, 4):
            for name, (lo, hi) in TRAINING_RANGES.items():
                assert lo <= getattr(v, name) <= hi
        for v in protocol_views("unseen", cid, 4):
            assert all(not lo <= getattr(v, name) <= hi for name, (lo, hi) in TRAINING_RANGES.items())
    front = protocol_views("front", "ae4120ea1b6d", 3)
    assert len(front) == 1 and front[0].azimuth == 0.0
    with pytest.raises(VglbError, match="unknown view protocol"):
        protocol_views("behind", "ae4120ea1b6d", 3)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.selector.train import TrainJob, train

    root = tmp_path_factory.mktemp("eval")
    one = Runner(workers=1)
    collect(CollectJob("grasp", "train", str(root / "train"), repeats=1, limit=4, behaviors=BEHAVIORS, runner=one),
            progress=False)
    collect(CollectJob("grasp", "test", str(root / "test"), repeats=2, limit=2, behaviors=BEHAVIORS, runner=one),
            progress=False)
    train(TrainJob(root / "train", root / "sel.pt", epochs=2, batch=4, seed=0), log=lambda _: None)
    train(TrainJob(root / "train", root / "top.pt", epochs=2, batch=4, seed=0, behaviors=tuple(BEHAVIORS[:2])),
          log=lambda _: None)  # the top grasps only
    return root


def run(out, selectors, **kwargs):
    from vglb.evaluation.evaluate import EvaluateJob, evaluate
    from vglb.jobs import Runner

    return evaluate(EvaluateJob(str(out), selectors, runner=Runner(workers=1), **kwargs), progress=False)


def test_evaluate_executes_every_method_and_resumes(setup, tmp_path):
    from vglb.evaluation.evaluate import RECORDS

    root = setup
    out = tmp_path / "ev"
    kwargs = dict(labels=root / "test", protocols=("random", "front"), n_views=2, limit=2, videos=1)
    res = run(out, {"selector_3d": root / "sel.pt", "top_grasps_only": root / "top.pt"}, **kwargs)
    assert set(res["methods"]) == {"selector_3d", "top_grasps_only", "oracle", "best_fixed", "random"}
    for name, m in res["methods"].items():
        assert m["n_configs"] == 2 and m["ci95"][0] <= m["success_rate"] <= m["ci95"][1]
        assert sum(c["n_configs"] for c in m["per_category"].values()) == 2 and sum(m["outcomes"].values()) == 2
        # offline: the labelled rate of the choice (random draws from the selector's 3 behaviors, all labelled)
        assert "offline_success" in m
    records = [json.loads(line) for line in (out / RECORDS).read_text().splitlines()]
    assert all(r["methods"]["random"]["behavior"] in BEHAVIORS for r in records)
    assert res["best_fixed_behavior"] in BEHAVIORS and set(res["protocols"]) == {"random", "front"}
    assert res["table3"]["selector:train_multi_test_single"]["protocol"] == "front"
    on_disk = json.loads((out / "results.json").read_text())
    assert on_disk["methods"] == res["methods"]
    report = (out / "report.md").read_text()
    assert "## Views: `random`" in report and "## Views: `front`" in report and "tsne" not in report  # < 10 configs
    assert res["videos"] and all((out / v["video"]).stat().st_size > 1000 for v in res["videos"])
    assert all(v["same_as_evaluated"] for v in res["videos"])  # the videos are the evaluated episodes
    lines = (out / RECORDS).read_text().splitlines()
    assert len(lines) == 4  # 2 configs x 2 protocols
    again = run(out, {"selector_3d": root / "sel.pt", "top_grasps_only": root / "top.pt"},
                     **{**kwargs, "videos": 0})
    assert len((out / RECORDS).read_text().splitlines()) == 4 and again["methods"] == res["methods"]
    import shutil  # the same checkpoint moved elsewhere resumes the same evaluation (known by content)

    shutil.copy(root / "sel.pt", tmp_path / "moved.pt")
    moved = run(out, {"selector_3d": tmp_path / "moved.pt", "top_grasps_only": root / "top.pt"},
                **{**kwargs, "videos": 0})
    assert len((out / RECORDS).read_text().splitlines()) == 4 and moved["methods"] == res["methods"]
    with pytest.raises(VglbError, match="another evaluation"):
        run(out, {"selector_3d": root / "sel.pt"}, **kwargs)
    with pytest.raises(VglbError, match="3D selector"):
        run(tmp_path / "x", {"selector_2d": root / "sel.pt"}, **kwargs)
    with pytest.raises(VglbError, match="scores more than the top grasps"):
        run(tmp_path / "x", {"selector_3d": root / "sel.pt", "top_grasps_only": root / "sel.pt"}, **kwargs)
    with pytest.raises(VglbError, match="--encoder 2d"):
        run(tmp_path / "x", {"selector_3d": root / "sel.pt", "selector_2d": root / "sel.pt"}, **kwargs)


def test_evaluate_resumes_after_an_interruption_with_the_same_records(setup, tmp_path):
    from vglb.evaluation.evaluate import RECORDS
    from vglb.labels.dataset import LabelDataset

    root = setup
    kwargs = dict(labels=root / "test", train_labels=root / "train", protocols=("random",), n_views=2, limit=2,
                  videos=0)
    whole = run(tmp_path / "a", {"selector_3d": root / "sel.pt"}, **kwargs)
    train = LabelDataset(root / "train")
    assert whole["best_fixed_behavior"] == train.behaviors[int(train.success_rate.mean(0).argmax())]
    run(tmp_path / "b", {"selector_3d": root / "sel.pt"}, **kwargs)
    lines = (tmp_path / "b" / RECORDS).read_text().splitlines()
    (tmp_path / "b" / RECORDS).write_text(lines[0] + "\n" + lines[1][:40])  # killed while writing config 2
    resumed = run(tmp_path / "b", {"selector_3d": root / "sel.pt"}, **kwargs)

    def outcomes(res):  # all but the decision timings
        return {n: {k: v for k, v in m.items() if k != "decision_ms_median"} for n, m in res["methods"].items()}

    assert outcomes(resumed) == outcomes(whole)
    records = tmp_path / "b" / RECORDS
    text = records.read_text()
    records.write_text("\x00garbage\n" + text)  # damaged, not cut: refused, and left as it is
    with pytest.raises(VglbError, match="line 1 is not an evaluation record"):
        run(tmp_path / "b", {"selector_3d": root / "sel.pt"}, **kwargs)
    assert records.read_text() == "\x00garbage\n" + text


def test_user_meshes_are_collected_and_evaluated_like_catalogue_objects(setup, tmp_path):
    import trimesh

    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.labels.dataset import CONFIGS, LabelDataset
    from vglb.objects.user_meshes import mesh_configs

    trimesh.creation.box((0.05, 0.04, 0.03)).export(tmp_path / "box.obj")
    configs, _ = mesh_configs("grasp", tmp_path, poses=2)
    labels = tmp_path / "labels"
    job = CollectJob("grasp", "test", str(labels), repeats=1, behaviors=BEHAVIORS, runner=Runner(workers=1),
                     configs=configs)
    collect(job, progress=False)
    data = LabelDataset(labels)
    assert data.config_ids == [c.id for c in configs] and data.success_rate.shape == (2, 3)
    (labels / CONFIGS).unlink()
    collect(job, progress=False)  # finalised: only its configs.jsonl is written again, from the given configs
    assert (labels / CONFIGS).read_text().count('"custom"') == 2
    res = run(tmp_path / "ev", {"selector_3d": setup / "sel.pt"}, labels=labels, protocols=("random",), n_views=2,
              videos=0, configs=configs, objects="boxes", abstain_below=0.5, tries=3)
    assert res["objects"] == "boxes" and res["n_configs"] == 2
    retry = res["methods"]["selector_3d"]["retry"]
    assert list(retry) == ["1", "2", "3"] and retry["1"] == res["methods"]["selector_3d"]["success_rate"]
    assert retry["1"] <= retry["2"] <= retry["3"] and res["methods"]["selector_3d"]["retry_replayed_same"] == 1.0
    records = [json.loads(line) for line in (tmp_path / "ev" / "records.jsonl").read_text().splitlines()]
    assert list(res["methods"]["selector_3d"]["retry_informed"]) == ["1", "2", "3"]  # trained now: it has the evidence
    for r in records:
        for key in ("tries", "tries_informed"):  # the blind retry and the informed one beside it
            tries = r["methods"]["selector_3d"][key]
            assert tries[0]["behavior"] == r["methods"]["selector_3d"]["behavior"] and 1 <= len(tries) <= 3
            assert len({t["behavior"] for t in tries}) == len(tries)  # never the same behavior twice
            assert all(not t["success"] for t in tries[:-1])  # it stops at the first success
    cal, sel = res["methods"]["selector_3d"]["calibration"], res["methods"]["selector_3d"]
    assert cal["risk_coverage"][-1]["coverage"] == 1.0 and cal["risk_coverage"][-1]["success_rate"] == sel["success_rate"]
    assert 0.0 <= cal["ece"] <= 1.0 and cal["abstain"]["below"] == 0.5 and 0.0 <= cal["abstain"]["coverage"] <= 1.0
    assert "## Calibration" in (tmp_path / "ev" / "report.md").read_text()
    assert res["methods"]["oracle"]["success_rate"] == float(np.mean(data.success_rate.max(1) > 0))
    assert set(res["methods"]["selector_3d"]["per_category"]) == {"custom"}
    with pytest.raises(VglbError, match="not of grasp/train"):
        CollectJob("grasp", "train", str(tmp_path / "x"), configs=configs)


def test_a_config_whose_first_choice_fails_and_second_succeeds_is_a_two_try_success():
    from vglb.evaluation.summary import _method_summary

    def row(*outcomes):
        tries = [{"behavior": f"b{i}", "success": o, "reason": "success" if o else "off_goal"}
                 for i, o in enumerate(outcomes)]
        return {"category": "cup", "methods": {"selector_3d": {**tries[0], "tries": tries}}}

    rows = [row(False, True), row(True), row(False, False, False), row(False, False, True)]
    s = _method_summary(rows, "selector_3d", None, tries=3)
    assert s["success_rate"] == 0.25 and s["retry"] == {"1": 0.25, "2": 0.5, "3": 0.75}


def test_wilson_interval():
    from vglb.evaluation.statistics import wilson

    lo, hi = wilson(50, 100)
    assert lo == pytest.approx(0.4038, abs=1e-3) and hi == pytest.approx(0.5962, abs=1e-3)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == pytest.approx(1.0)


def test_tsne_separates_clusters():
    from vglb.evaluation.report import tsne

    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 0.1, (20, 8)), rng.normal(3, 0.1, (20, 8))])
    y = tsne(x, perplexity=8)  # 1,000 iterations, as the report uses: after 400 the clusters were only 2.8-7x apart
    a, b = y[:20], y[20:]
    spread = max(np.linalg.norm(a - a.mean(0), axis=1).mean(), np.linalg.norm(b - b.mean(0), axis=1).mean())
    assert np.linalg.norm(a.mean(0) - b.mean(0)) > 3 * spread



def test_view_invariance_counts_same_choices_and_label_agreement_per_category():
    from vglb.evaluation.summary import view_invariance

    def row(i, cat, behavior, offline, success, code):
        return {"config_id": f"c{i}", "category": cat, "codes": {"sel": code},
                "methods": {"sel": {"behavior": behavior, "offline": offline, "success": success}}}

    main = [row(0, "cup", "g1", 1.0, True, [0.0, 0.0]), row(1, "cup", "g2", 0.9, True, [1.0, 0.0]),
            row(2, "can", "g3", 0.0, False, [0.0, 1.0])]
    # c0 the same choice; c1 another choice as good (labels agree); c2 another, better, choice.
    other = [row(0, "cup", "g1", 1.0, True, [0.0, 0.0]), row(1, "cup", "g5", 0.8, False, [1.0, 0.0]),
             row(2, "can", "g4", 1.0, True, [0.0, 1.2])]
    inv = view_invariance(main, other, "sel", ("random", "unseen"))
    assert inv["same_choice"] == pytest.approx(1 / 3, abs=1e-4)
    assert inv["label_agreement"] == pytest.approx(2 / 3, abs=1e-4)
    assert inv["success"] == {"random": pytest.approx(2 / 3, abs=1e-4), "unseen": pytest.approx(2 / 3, abs=1e-4)}
    assert inv["per_category"]["cup"] == {"n_configs": 2, "same_choice": 0.5, "label_agreement": 1.0}
    assert inv["per_category"]["can"]["label_agreement"] == 0.0
    assert 0 < inv["ratio"] < 0.2  # only c2's code moved, by 0.2, against different objects' 1-1.6
    assert view_invariance(main, main, "sel")["ratio"] == 0.0


def test_the_oracle_breaks_ties_by_robustness_on_the_same_category_then_library_order():
    from vglb.evaluation.evaluate import oracle_choice
    from vglb.selector.train import behavior_prior

    library = ["a", "b", "c"]
    configs = [{"category": "cup"}, {"category": "cup"}, {"category": "can"}]
    rates = np.array([[0.2, 1.0, 0.0], [0.2, 0.6, 0.0], [1.0, 0.0, 0.9]])
    prior = behavior_prior(configs, rates, library)
    assert prior["category"]["cup"] == {"a": 0.2, "b": 0.8, "c": 0.0}
    assert prior["all"]["a"] == pytest.approx(0.4667, abs=1e-4)
    tie = {"a": 1.0, "b": 1.0, "c": 1.0}
    assert oracle_choice(tie, library, prior, "cup") == "b"  # the cups' most robust
    assert oracle_choice(tie, library, prior, "can") == "a"
    assert oracle_choice(tie, library, prior, "bowl") == "b"  # no such category: over all objects (0.53)
    assert oracle_choice(tie, library, None, "cup") == "a"  # no prior: library order, as before
    assert oracle_choice({"a": 0.4, "b": 0.2, "c": 1.0}, library, prior, "cup") == "c"  # the rate first
    assert all(oracle_choice(tie, library, prior, "cup") == "b" for _ in range(5))


def test_the_report_explains_itself_paper_figures_best_fixed_and_an_oracle_below_a_method():
    import copy
    from pathlib import Path

    from vglb.evaluation.report import render_markdown

    committed = json.loads((Path(__file__).resolve().parents[1] / "results/eval_grasp_test_w5/results.json").read_text())
    r = copy.deepcopy(committed)
    r["best_fixed_from"] = "train labels labels/grasp/train-xl"
    text = render_markdown(r)
    assert "| selector_3d | 0.514 [0.45, 0.58] | " in text and "| 0.78 |" in text  # the paper's protocol
    assert "the best on train labels labels/grasp/train-xl" in text
    assert "executed above the oracle" not in text
    r["objects"] = "my_meshes"
    r["protocols"]["random"]["methods"]["random"]["success_rate"] = 0.9
    text = render_markdown(r)
    assert "| 0.78 |" not in text  # a user's meshes are not the paper's protocol
    assert "random executed above the oracle here" in text


def test_a_label_table_joins_the_configs_of_any_machine_by_their_key():
    """An id hashes every bit of a config's numbers, which numpy's vectorised maths changes in the
    last bit from one CPU to another; the key rounds them, so the committed test table (collected
    on another machine) gives the oracle of every config of the catalogue here."""
    import dataclasses

    from vglb.behaviors.base import behavior_names
    from vglb.evaluation.evaluate import _label_rates
    from vglb.objects.catalogue import Config, catalogue

    cfg = catalogue("grasp", "test")[0]
    d = {k: v for k, v in dataclasses.asdict(cfg).items() if k != "id"}
    d["goal"] = (np.nextafter(d["goal"][0], 1.0), *d["goal"][1:])
    other = Config(**d)
    assert other.id != cfg.id and other.key == cfg.key
    d["goal"] = (d["goal"][0] + 1e-6, *d["goal"][1:])
    assert Config(**d).key != cfg.key  # a config that differs is another config
    rates = _label_rates("labels/grasp/test", "grasp", "test", behavior_names("grasp"))
    assert all(c.key in rates for c in catalogue("grasp", "test"))
