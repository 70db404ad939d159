"""`vglb evaluate`: observe each test config, select a behavior, run it in the simulator.

Every method is executed, on the same configs and the same cameras in one run:

    selector_3d      the visually grounded selector (the checkpoint given with --selector)
    selector_2d      the 2D baseline (per-view crops), if a checkpoint is given
    top_grasps_only  a 3D selector over the 18 top grasps only, if a checkpoint is given
    oracle           the best behavior per config in hindsight, from the test labels
    best_fixed       one behavior for every config: the best on the training labels
    random           a uniformly random behavior per config (seeded)

plus any further selector checkpoints named on the command line (e.g. the occupancy
self-supervised or the single-view-trained one). Pushing adds its single policies:

    abstract_3d          the library's general behavior (state only: supplement E.3's baseline)
    abstract_3d_image    behavior cloning on a camera frame + state (--policy, vglb train-policy
                         --kind bc); it sees the first of the protocol's cameras, every 4 steps
    contextual_3d        DAgger on the 3D selector code of all the protocol's cameras + state
                         (--policy, vglb train-policy --kind dagger)

Each method's choice is also scored offline (its labelled success rate in the test labels)
beside the executed result.

View protocols (3 cameras per config unless told otherwise, drawn per config and protocol
from a seed, so every method sees the same ones):

    random  hemisphere views inside the training ranges (azimuth -90..90 deg, elevation
            20..60 deg, distance 0.6..1.0 m: the ranges the label datasets' views come from)
    unseen  views outside every training range: azimuth 95..125 deg to either side,
            elevation 65..80 deg, distance 1.05..1.25 m
    front   one camera, the paper's 0-degree view (supplement Table 3's single view)

Grasp behaviors get the object's state from the same cameras (mask + depth box estimate,
`--source multiview`, observed once: a grasp is open loop on the object), as on a real robot.
Push behaviors and policies are closed loop on the object (the paper's E.3 state, every
step), which the cameras are not re-read for: pushing runs with `--source ground_truth` (the
simulator's object state, with the labels' perception offset); selectors and the image and
3D policies still see only the cameras. The sim is deterministic given the rollout seed,
so when two methods choose the same behavior on a config, that rollout is run once and
counted for both.

Records are appended to DIR/records.jsonl one config at a time: an interrupted evaluation
resumes where it stopped when run again with the same arguments.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.paths import atomic_path

PROTOCOLS = ("random", "unseen", "front")
TRAINING_RANGES = {"azimuth": (-90.0, 90.0), "elevation": (20.0, 60.0), "distance": (0.6, 1.0)}
UNSEEN_RANGES = {"azimuth": (95.0, 125.0), "elevation": (65.0, 80.0), "distance": (1.05, 1.25)}
BASELINES = ("oracle", "best_fixed", "random")
FIXED = {"push": {"abstract_3d": "p24_general"}}  # library behaviors that are a baseline on their own
EVAL_REPEAT = 1000  # rollout seeds of evaluations: repeat indices no label collection uses
RECORDS, SETTINGS = "records.jsonl", "evaluation.json"


def protocol_views(protocol: str, config_id: str, n_views: int) -> list:
    """The cameras of one config under one protocol: a pure function of its arguments."""
    from vglb.sim.camera import View, paper_views, sample_views

    if protocol not in PROTOCOLS:
        raise VglbError(f"unknown view protocol {protocol!r}; choose from: {', '.join(PROTOCOLS)}")
    if protocol == "front":
        return [paper_views()[2]]
    rng = np.random.default_rng([int(config_id, 16) % 2**32, PROTOCOLS.index(protocol)])
    if protocol == "random":
        return sample_views(rng, n_views, **TRAINING_RANGES)
    if protocol == "unseen":
        views = sample_views(rng, n_views, **UNSEEN_RANGES)
        signs = rng.choice([-1.0, 1.0], n_views)
        return [View(s * v.azimuth, v.elevation, v.distance, v.lookat) for s, v in zip(signs, views)]


def spread_indices(task: str, split: str, n: int) -> list[int]:
    """n config indices evenly spaced through a split (the catalogue is ordered by category)."""
    from vglb.objects.catalogue import catalogue

    total = len(catalogue(task, split))
    if not 1 <= n <= total:
        raise VglbError(f"--spread must be 1..{total} for {task}/{split}, got {n}")
    return sorted({int(i) for i in np.linspace(0, total - 1, n).round()})


# -- one config (runs in a worker) --------------------------------------------------------------

_CACHE: dict = {}


def _selectors(paths: dict, task: str) -> dict:
    from vglb.behaviors.base import behavior_names
    from vglb.selector.train import load_checkpoint

    key = ("selectors", task, tuple(sorted(paths.items())))
    if key not in _CACHE:
        _CACHE[key] = {name: load_checkpoint(p, task=task, behaviors=behavior_names(task)) for name, p in paths.items()}
    return _CACHE[key]


def _policies(paths: dict) -> dict:
    from vglb.baselines.imitation import load_policy

    key = ("policies", tuple(sorted(paths.items())))
    if key not in _CACHE:
        _CACHE[key] = {name: load_policy(p) for name, p in paths.items()}
    return _CACHE[key]


def evaluate_config(job: dict) -> dict:
    """Every method on one config under every protocol. Pure function of the job."""
    import torch

    from vglb.baselines.imitation import PolicyBehavior
    from vglb.behaviors.base import behavior_names, make_behavior
    from vglb.behaviors.rollout import rollout_seed, run_rollout
    from vglb.labels.collect import cached_env
    from vglb.objects.catalogue import Config
    from vglb.selector.model import views_sample

    cfg = Config.from_dict(job["config"])
    env = cached_env(cfg.task, cfg.split, job["image_size"])
    selectors = _selectors(job["selectors"], cfg.task)
    policies = _policies(job["policies"])
    library = behavior_names(cfg.task)
    rates = job["rates"]  # {behavior: labelled success rate} or None
    records = []
    for protocol in job["protocols"]:
        views = protocol_views(protocol, cfg.id, job["n_views"])
        env.reset(seed=0, options={"config": cfg})
        sample = views_sample(env.observe_views(views), goal=env.goal)  # the goal is the task's, known to the robot
        choices, codes, decide_ms = {}, {}, {}
        for name, (model, meta) in selectors.items():
            t0 = time.perf_counter()
            try:
                with torch.no_grad():
                    code = model.codes([sample])
                    choices[name] = meta["behaviors"][int(model.scores(code).argmax())]
                codes[name] = [round(float(x), 5) for x in code[0]]
            except VglbError:  # the cameras do not see the object: nothing to select from
                choices[name] = None
            decide_ms[name] = (time.perf_counter() - t0) * 1e3
        if rates is not None:  # first of the best on ties
            choices["oracle"] = max((n for n in library if n in rates), key=lambda n: rates[n])
        if job["best_fixed"]:
            choices["best_fixed"] = job["best_fixed"]
        choices.update(job["fixed"])
        rng = np.random.default_rng([int(cfg.id, 16) % 2**32, 7, PROTOCOLS.index(protocol)])
        choices["random"] = library[int(rng.integers(len(library)))]
        done, methods = {}, {}
        for method, behavior in choices.items():
            if behavior is None:
                methods[method] = {"behavior": None, "success": False, "reason": "object_not_seen"}
                continue
            if behavior not in done:
                seed = rollout_seed(cfg.id, behavior, EVAL_REPEAT + PROTOCOLS.index(protocol))
                try:
                    r = run_rollout(env, make_behavior(cfg.task, behavior), cfg, seed, source=job["source"],
                                    views=views)
                    done[behavior] = {"success": r.success, "reason": r.reason, "seed": seed, "steps": r.steps}
                except VglbError:  # multiview state: the object is not visible to these cameras
                    done[behavior] = {"success": False, "reason": "object_not_seen", "seed": seed, "steps": 0}
            methods[method] = {"behavior": behavior, **done[behavior]}
            if rates is not None:
                methods[method]["offline"] = rates.get(behavior)  # None: not labelled
        for method, loaded in policies.items():
            seed = rollout_seed(cfg.id, method, EVAL_REPEAT + PROTOCOLS.index(protocol))
            r = run_rollout(env, PolicyBehavior(loaded, env, views, method), cfg, seed, source=job["source"])
            methods[method] = {"behavior": method, "success": r.success, "reason": r.reason, "seed": seed,
                               "steps": r.steps}
        records.append({"config_id": cfg.id, "category": cfg.category, "protocol": protocol,
                        "views": [v.to_dict() for v in views], "methods": methods, "codes": codes,
                        "decision_ms": decide_ms, "rollouts_run": len(done)})
    return {"config_id": cfg.id, "records": records}


# -- the evaluation -------------------------------------------------------------------------------

def evaluate(out, selectors: dict, task: str = "grasp", split: str = "test", labels=None, train_labels=None,
             protocols=PROTOCOLS, n_views: int = 3, limit: int | None = None, indices=None,
             source: str | None = None, policies: dict | None = None, workers: int | None = None, videos: int = 2,
             image_size: int = 128, progress: bool = True, command: str | None = None) -> dict:
    """Run (or finish) an evaluation into `out`; returns the results (also DIR/results.json).
    `selectors`: method name -> checkpoint path ("selector_3d" required); `labels`: the split's
    label dataset (for the oracle and the offline metric); `train_labels`: the training split's,
    to choose the best fixed behavior on (default: the one the 3D selector's checkpoint
    recorded from its training labels); `indices`: configs of the split to use (default all,
    or the first `limit`); `policies`: method name -> push policy checkpoint (vglb train-policy);
    `source`: default multiview for grasping, ground_truth for pushing (see the module's notes)."""
    from vglb.behaviors.base import STATE_SOURCES, behavior_names
    from vglb.labels.collect import run_jobs
    from vglb.objects.catalogue import catalogue

    out = Path(out)
    if "selector_3d" not in selectors:
        raise VglbError("an evaluation needs the 3D selector's checkpoint (--selector)")
    source = source or ("ground_truth" if task == "push" else "multiview")
    if source not in STATE_SOURCES:
        raise VglbError(f"unknown state source {source!r}; choose one of: {', '.join(STATE_SOURCES)}")
    if task == "push" and source == "multiview":
        raise VglbError("push behaviors are closed loop on the object, and the multiview source observes it once "
                        "(grasping's open-loop setting): evaluate pushing with --source ground_truth")
    policies = {k: str(Path(v).resolve()) for k, v in (policies or {}).items()}
    if policies and task != "push":
        raise VglbError("single-policy baselines (--policy) exist for pushing only")
    clash = set(policies) & (set(selectors) | set(BASELINES) | set(FIXED.get(task, {})))
    if clash:
        raise VglbError(f"method name(s) {sorted(clash)} used twice")
    _policies(policies)  # fails early, clearly
    bad = [p for p in protocols if p not in PROTOCOLS]
    if bad or not protocols:
        raise VglbError(f"unknown view protocol(s) {bad}; choose from: {', '.join(PROTOCOLS)}")
    if not 1 <= n_views <= 30:
        raise VglbError(f"--views must be 1..30, got {n_views}")
    loaded = _selectors({k: str(Path(v).resolve()) for k, v in selectors.items()}, task)  # fails early, clearly
    if train_labels:
        train_rates = _label_rates(train_labels, task, "train", behavior_names(task))
        names = list(next(iter(train_rates.values())))
        best_fixed = max(names, key=lambda n: np.mean([r[n] for r in train_rates.values()]))
    else:
        best_fixed = loaded["selector_3d"][1]["train_args"].get("best_fixed")
    configs = catalogue(task, split)
    if indices is None:
        indices = range(len(configs) if limit is None else min(limit, len(configs)))
    configs = [configs[int(i)] for i in indices]
    rates = _label_rates(labels, task, split, behavior_names(task)) if labels else None  # {config: {behavior: rate}}
    if rates is not None:
        missing = [c.id for c in configs if c.id not in rates]
        if missing:
            raise VglbError(f"{labels} has no labels for {len(missing)} of the configs (e.g. {missing[0]})")
    settings = {"task": task, "split": split, "protocols": list(protocols), "n_views": n_views, "source": source,
                "image_size": image_size, "config_ids": [c.id for c in configs], "labels": str(labels) if labels else None,
                "train_labels": str(train_labels) if train_labels else None,
                "selectors": {k: _checkpoint_id(v) for k, v in sorted(selectors.items())}, "best_fixed": best_fixed}
    if task in FIXED or policies:  # only then: earlier grasp evaluations keep resuming
        settings.update(policies={k: _checkpoint_id(v) for k, v in sorted(policies.items())}, fixed=FIXED.get(task, {}))
    done = _prepare(out, settings)
    jobs = [{"config": c.to_dict(), "selectors": {k: str(Path(v).resolve()) for k, v in selectors.items()},
             "protocols": list(protocols), "n_views": n_views, "source": source, "image_size": image_size,
             "rates": rates[c.id] if rates else None, "best_fixed": best_fixed, "policies": policies,
             "fixed": FIXED.get(task, {})}
            for c in configs if c.id not in done]
    from tqdm import tqdm

    bar = tqdm(total=len(configs), initial=len(configs) - len(jobs), unit="config", disable=not progress,
               dynamic_ncols=True)
    with open(out / RECORDS, "a") as f:
        for result in run_jobs(evaluate_config, jobs, "local", workers):
            for r in result["records"]:
                f.write(json.dumps(r) + "\n")
            f.flush()
            bar.update(1)
    bar.close()
    records = _read_records(out)
    results = summarise(records, settings, loaded, command=command)
    from vglb.evaluation.report import write_report

    write_report(out, results, records, configs, videos=videos, image_size=image_size)
    with atomic_path(out / "results.json") as tmp:
        Path(tmp).write_text(json.dumps(results, indent=1))
    return results


def _checkpoint_id(path) -> dict:
    import hashlib

    p = Path(path)
    return {"path": str(p), "sha1": hashlib.sha1(p.read_bytes()).hexdigest()[:16]}


def _label_rates(labels, task: str, split: str, library: list[str]) -> dict:
    from vglb.labels.dataset import LabelDataset

    data = LabelDataset(labels)
    m = data.manifest
    if (m["task"], m["split"]) != (task, split):
        raise VglbError(f"{labels} labels {m['task']}/{m['split']}, not {task}/{split}")
    foreign = [n for n in data.behaviors if n not in library]
    if foreign:  # labels of a subset are fine (the oracle is then the best of that subset)
        raise VglbError(f"{labels} labels behaviors the {task} library does not have: {foreign[:3]}")
    return {cid: {n: float(data.success_rate[i, j]) for j, n in enumerate(data.behaviors)}
            for i, cid in enumerate(data.config_ids)}


def _prepare(out: Path, settings: dict) -> set:
    """Create `out`, or check it holds this same evaluation; the config ids already done."""
    out.mkdir(parents=True, exist_ok=True)
    f = out / SETTINGS
    if f.exists():
        old = json.loads(f.read_text())
        diff = [k for k in settings if old.get(k) != settings[k]]
        if diff:
            raise VglbError(f"{out} holds another evaluation (differs in: {', '.join(diff)}); use a new --out")
    else:
        with atomic_path(f) as tmp:
            Path(tmp).write_text(json.dumps(settings, indent=1))
    recs = _read_records(out)
    f = out / RECORDS
    if f.exists() and len(f.read_text().splitlines()) != len(recs):  # a cut or repeated line: write it clean
        with atomic_path(f) as tmp:
            Path(tmp).write_text("".join(json.dumps(r) + "\n" for r in recs))
    per = {}
    for r in recs:
        per.setdefault(r["config_id"], set()).add(r["protocol"])
    return {c for c, ps in per.items() if ps >= set(settings["protocols"])}


def _read_records(out: Path) -> list[dict]:
    f = out / RECORDS
    if not f.exists():
        return []
    recs = []
    for line in f.read_text().splitlines():
        try:
            recs.append(json.loads(line))
        except json.JSONDecodeError:  # a line cut by a kill: its config is run again
            continue
    last: dict = {}
    for r in recs:  # a config interrupted between protocols is rerun whole: keep its last records
        key = (r["config_id"], r["protocol"])
        last.pop(key, None)
        last[key] = r
    return list(last.values())


def wilson(successes: int, n: int, z: float = 1.96) -> list:
    """95% Wilson score interval of a success rate."""
    if n == 0:
        return [0.0, 0.0]
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return [round(float(centre - half), 4), round(float(centre + half), 4)]


def _method_summary(rows: list[dict], name: str, oracle_rate: float | None) -> dict:
    hits = [r["methods"][name]["success"] for r in rows]
    cats: dict = {}
    for r, h in zip(rows, hits):
        cats.setdefault(r["category"], []).append(h)
    s = {"success_rate": round(float(np.mean(hits)), 4), "ci95": wilson(int(sum(hits)), len(hits)),
         "n_configs": len(hits), "successes": int(sum(hits)),
         "per_category": {c: {"success_rate": round(float(np.mean(v)), 4), "n_configs": len(v)}
                          for c, v in sorted(cats.items())}}
    if oracle_rate:
        s["fraction_of_oracle"] = round(float(np.mean(hits)) / oracle_rate, 4)
    offline = [r["methods"][name].get("offline") for r in rows]
    if all(o is not None for o in offline):
        s["offline_success"] = round(float(np.mean(offline)), 4)
    reasons: dict = {}
    for r in rows:
        reasons[r["methods"][name]["reason"]] = reasons.get(r["methods"][name]["reason"], 0) + 1
    s["outcomes"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1]))
    ms = [r["decision_ms"][name] for r in rows if name in r.get("decision_ms", {})]
    if ms:
        s["decision_ms_median"] = round(float(np.median(ms)), 2)
    return s


def mcnemar(rows: list[dict], a: str, b: str) -> dict:
    """Paired comparison of two methods on the same configs: configs only a solves, only b
    solves, and the exact two-sided McNemar p-value."""
    from math import comb

    x = sum(r["methods"][a]["success"] and not r["methods"][b]["success"] for r in rows)
    y = sum(r["methods"][b]["success"] and not r["methods"][a]["success"] for r in rows)
    n, k = x + y, min(x, y)
    p = min(1.0, 2 * sum(comb(n, i) for i in range(k + 1)) / 2**n) if n else 1.0
    return {f"only_{a}": x, f"only_{b}": y, "p_value": round(p, 4)}


def code_invariance(rows_a: list[dict], rows_b: list[dict], name: str) -> dict | None:
    """How view-invariant a selector's object code is: the mean distance between one config's
    codes under two camera protocols, over the mean distance between different configs' codes."""
    a = {r["config_id"]: r["codes"].get(name) for r in rows_a}
    b = {r["config_id"]: r["codes"].get(name) for r in rows_b}
    ids = [i for i in a if a[i] is not None and b.get(i) is not None]
    if len(ids) < 2:
        return None
    x, y = np.array([a[i] for i in ids]), np.array([b[i] for i in ids])
    d = np.linalg.norm(x[:, None] - y[None], axis=-1)
    same, other = float(np.diag(d).mean()), float(d[~np.eye(len(ids), dtype=bool)].mean())
    return {"same_object": round(same, 4), "different_objects": round(other, 4), "ratio": round(same / other, 4),
            "n_configs": len(ids)}


def summarise(records: list[dict], settings: dict, loaded: dict, command: str | None = None) -> dict:
    by_protocol: dict = {}
    for r in records:
        if r["config_id"] in settings["config_ids"] and r["protocol"] in settings["protocols"]:
            by_protocol.setdefault(r["protocol"], []).append(r)
    protocols = {}
    for p, rows in by_protocol.items():
        names = list(rows[0]["methods"])
        oracle = float(np.mean([r["methods"]["oracle"]["success"] for r in rows])) if "oracle" in names else None
        protocols[p] = {"n_configs": len(rows), "methods": {n: _method_summary(rows, n, oracle) for n in names},
                        "paired_vs_selector_3d": {n: mcnemar(rows, "selector_3d", n) for n in names if n != "selector_3d"}}
    main = "random" if "random" in protocols else next(iter(protocols))
    views = {"n_views": settings["n_views"], "main_protocol": main,
             "protocols": {"random": {"ranges": TRAINING_RANGES, "n_views": settings["n_views"]},
                           "unseen": {"ranges": UNSEEN_RANGES, "azimuth_sides": "both",
                                      "n_views": settings["n_views"]},
                           "front": {"views": [{"azimuth": 0.0, "elevation": 40.0, "distance": 0.65}]}}}
    views["protocols"] = {k: v for k, v in views["protocols"].items() if k in protocols}
    results = {"task": settings["task"], "split": settings["split"], "n_configs": len(settings["config_ids"]),
               "state_source": settings["source"], "best_fixed_behavior": settings["best_fixed"],
               "methods": protocols[main]["methods"], "views": views, "protocols": protocols,
               "selectors": {k: {**settings["selectors"][k], "config": m[1]["config"],
                                 "train_args": m[1]["train_args"]} for k, m in loaded.items()},
               "policies": settings.get("policies", {}), "labels": settings["labels"], "command": command}
    inv = {}
    for name in ("selector_3d", "selector_2d"):
        for other in protocols:
            if other != main and name in loaded:
                ratio = code_invariance(by_protocol[main], by_protocol[other], name)
                if ratio:
                    inv[f"{name}:{main}_vs_{other}"] = ratio
    for name in ("selector_3d", "selector_2d"):
        for other in protocols:
            if other != main and name in loaded:
                choice = {r["config_id"]: r["methods"][name]["behavior"] for r in by_protocol[other]}
                same = [choice.get(r["config_id"]) == r["methods"][name]["behavior"] for r in by_protocol[main]]
                inv.setdefault(f"{name}:{main}_vs_{other}", {})["same_choice"] = round(float(np.mean(same)), 4)
    if inv:
        results["view_invariance"] = inv
    t3 = {}
    for family, multi, single in (("selector", "selector_3d", "selector_3d_front"),
                                  ("abstract_3d_image", "abstract_3d_image", "abstract_3d_image_front")):
        for trained, name in (("multi", multi), ("single", single)):
            for tested, p in (("multi", "random"), ("single", "front")):
                m = protocols.get(p, {}).get("methods", {}).get(name)
                if m:
                    t3[f"{family}:train_{trained}_test_{tested}"] = {
                        "method": name, "protocol": p, "success_rate": m["success_rate"], "ci95": m["ci95"]}
    if t3:
        results["table3"] = t3
    return results
