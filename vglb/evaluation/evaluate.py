"""`vglb evaluate`: observe each test config, select a behavior, run it in the simulator.

Every method is executed, on the same configs and the same cameras in one run:

    selector_3d      the visually grounded selector (the checkpoint given with --selector)
    selector_2d      the 2D baseline (per-view crops), if a checkpoint is given
    top_grasps_only  a 3D selector over the 18 top grasps only, if a checkpoint is given
    oracle           the best behavior per config in hindsight, from the test labels (ties:
                     oracle_choice)
    best_fixed       one behavior for every config: the best on the training labels
    random           a uniformly random behavior per config (seeded)

plus any further selector checkpoints named on the command line (e.g. the occupancy
self-supervised or the single-view-trained one). Pushing adds its single policies:

    abstract_3d          the library's general behavior (state only: supplement E.3's baseline)
    abstract_3d_image    behavior cloning on a camera frame + state (--policy, vglb train-policy
                         --kind bc); it sees the first of the protocol's cameras, every 4 steps
    contextual_3d        DAgger on the 3D selector code of all the protocol's cameras + state
                         (--policy, vglb train-policy --kind dagger)
    abstract_3d_rl       TD3/SAC + HER on the E.3 state (--policy NAME=PATH.pt, vglb
                         train-behavior --learner rl); state only, as abstract_3d

and grasping its grasp planners (--policy NAME=CKPT, vglb train-planner):

    dexnet               a GQ-CNN ranking antipodal top-down grasps by the cross-entropy method
                         (Dex-Net 2.0 / 2.1, vglb.baselines.gqcnn); it sees all the protocol's
                         cameras once; its plan time is its decision_ms
    graspnet_6dof        a variational sampler of 6-DoF hand poses on the object's point cloud,
                         an evaluator and gradient refinement (6-DoF GraspNet,
                         vglb.baselines.graspnet); the same

Each method's choice is also scored offline (its labelled success rate in the test labels)
beside the executed result.

View protocols (vglb.evaluation.protocols: random, unseen, front; 3 cameras per config
unless told otherwise, drawn per config and protocol from a seed, so every method sees the
same ones).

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

import hashlib
import json
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from vglb.baselines.gqcnn import PlannerPolicy
from vglb.baselines.planners import load_grasp_planner, planner_policy
from vglb.baselines.policies import ImitationPolicy, load_policy
from vglb.baselines.rl import RLActor, RLPushBehavior, is_rl_policy, refuse_sb3_zip
from vglb.baselines.rl import load_policy as load_rl_policy
from vglb.behaviors.base import STATE_SOURCES, behavior_names, make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.errors import ObjectNotSeen, VglbError, check_float, check_int
from vglb.evaluation.protocols import PROTOCOLS, protocol_views
from vglb.evaluation.report import write_report
from vglb.evaluation.summary import summarise
from vglb.labels.dataset import LabelDataset
from vglb.objects.catalogue import SPLITS, TRAIN_SPLITS, Config, catalogue, check_configs
from vglb.paths import atomic_path, claim_output_dir, output_lock, read_checkpoint
from vglb.selector.calibration import success_probability
from vglb.selector.model import views_sample
from vglb.selector.checkpoint import load_checkpoint
from vglb.selector.retry import next_behavior
from vglb.settings import EvaluateSettings
from vglb.tasks import cached_env, task_spec
from vglb.world import WORLD_VERSION

BASELINES = ("oracle", "best_fixed", "random")
FIXED = {"push": {"abstract_3d": "p24_general"}}  # library behaviors that are a baseline on their own
POLICY_TASKS = ("push", "grasp")  # tasks with single-policy baselines (train-policy) or planners (train-planner)
EVAL_REPEAT = 1000  # rollout seeds of evaluations: repeat indices no label collection uses
RETRY_REPEAT = 100  # try k's seeds: EVAL_REPEAT + k * RETRY_REPEAT + protocol
RECORDS, SETTINGS = "records.jsonl", "evaluation.json"


@dataclass(frozen=True)
class EvaluateJob(EvaluateSettings):
    """What `vglb evaluate` does. `selectors`: method name -> checkpoint path ("selector_3d"
    required); `labels`: the split's label dataset (for the oracle and the offline metric);
    `train_labels`: the training split's, to choose the best fixed behavior on (default: the one
    the 3D selector's checkpoint recorded from its training labels); `indices`: configs of the
    split to use (default all, or the first `limit`); `configs`: configs to use instead of the
    split's (user meshes: vglb.objects.user_meshes), `indices` and `limit` then index them, and
    `objects` names them in the results; `abstain_below`: also report acting only where a
    selector's calibrated probability of success is at least this; `tries`: after a failure the
    3D selector tries again from where the object lies, up to this many tries; `policies`:
    method name -> push policy checkpoint (vglb train-policy); `policies_only`: run those alone
    (no selector, library or baseline rollouts: a policy's learning curve at a fraction of the
    cost; `selectors` may then be empty); `source`: default the task's (TaskSpec.eval_source).
    Its fields and their defaults: vglb.settings.EvaluateSettings."""

    def __post_init__(self):
        spec = task_spec(self.task)
        if self.configs is not None:
            object.__setattr__(self, "configs", check_configs(self.configs, self.task, self.split))
        check_int("--tries", self.tries, 1, 5)
        if self.abstain_below is not None:
            check_float("--abstain-below", self.abstain_below, 0.0, 1.0)
        if self.split not in SPLITS:
            raise VglbError(f"unknown split {self.split!r}; choose one of: {', '.join(SPLITS)}")
        if self.policies_only and (not self.policies or self.selectors or self.labels or self.tries > 1
                                   or self.abstain_below is not None):
            raise VglbError("--policies-only runs the --policy checkpoints alone: give at least one, and no selector "
                            "(--selector, --extra), --labels, --tries or --abstain-below")
        if "selector_3d" not in self.selectors and not self.policies_only:
            raise VglbError("an evaluation needs the 3D selector's checkpoint (--selector)")
        source = self.source or spec.eval_source
        if source not in STATE_SOURCES:
            raise VglbError(f"unknown state source {source!r}; choose one of: {', '.join(STATE_SOURCES)}")
        if spec.closed_loop and source == "multiview":
            raise VglbError(f"{self.task} behaviors are closed loop on the object, and the multiview source observes "
                            f"it once (grasping's open-loop setting): evaluate {self.task} with --source ground_truth")
        object.__setattr__(self, "source", source)
        if self.policies and self.task not in POLICY_TASKS:
            raise VglbError(f"single-policy baselines and planners (--policy) exist for {', '.join(POLICY_TASKS)} only")
        clash = set(self.policies) & (set(self.selectors) | set(BASELINES) | set(FIXED.get(self.task, {})))
        if clash:
            raise VglbError(f"method name(s) {sorted(clash)} used twice")
        protocols = tuple(self.protocols)
        bad = [p for p in protocols if p not in PROTOCOLS]
        if bad or not protocols or len(set(protocols)) != len(protocols):
            raise VglbError(f"view protocols must be distinct names from: {', '.join(PROTOCOLS)}; got {list(protocols)}")
        object.__setattr__(self, "protocols", protocols)
        check_int("--views", self.n_views, 1, 30)
        check_int("--videos", self.videos, 0, 100)
        if self.limit is not None:
            check_int("--limit", self.limit, 1)
        if self.limit is not None and self.indices is not None:
            raise VglbError("give either --limit or --spread, not both")
        if self.indices is not None:
            object.__setattr__(self, "indices", tuple(int(i) for i in self.indices))


# -- one config (runs in a worker) --------------------------------------------------------------

_CACHE: dict = {}


def _selectors(paths: dict, task: str) -> dict:
    key = ("selectors", task, tuple(sorted(paths.items())))
    if key not in _CACHE:
        _CACHE[key] = {name: load_checkpoint(p, task=task, behaviors=behavior_names(task)) for name, p in paths.items()}
    return _CACHE[key]


def _load_policy(path, task: str):
    if task == "grasp":
        return load_grasp_planner(path)
    refuse_sb3_zip(path)  # SB3's zips unpickle when loaded: refused, with how to convert them
    payload = read_checkpoint(path, "vglb push policy")  # weights only, checksummed
    if is_rl_policy(payload):  # an RL behavior: (its actor, its training summary)
        return load_rl_policy(path, payload)
    return load_policy(path, payload)


def _policies(paths: dict, task: str) -> dict:
    key = ("policies", task, tuple(sorted(paths.items())))
    if key not in _CACHE:
        _CACHE[key] = {name: _load_policy(p, task) for name, p in paths.items()}
    return _CACHE[key]


def _policy(task: str, loaded: tuple, name: str, seed: int):
    if task == "grasp":
        return planner_policy(loaded, name, seed)
    if isinstance(loaded[0], RLActor):  # RL's (actor, training summary); imitation's (model, selector, payload)
        return RLPushBehavior(loaded[0], name)
    return ImitationPolicy(loaded, name)


def evaluate_config(job: dict) -> dict:
    """Every method on one config under every protocol. Pure function of the job."""
    cfg = Config.from_dict(job["config"])
    env = cached_env(cfg.task, cfg.split, job["image_size"])
    selectors = _selectors(job["selectors"], cfg.task)
    policies = _policies(job["policies"], cfg.task)
    library = behavior_names(cfg.task)
    rates = job["rates"]  # {behavior: labelled success rate} or None
    records = []
    for protocol in job["protocols"]:
        views = protocol_views(protocol, cfg.id, job["n_views"], cfg.camera_views()[0].lookat)
        codes, decide_ms, methods, done = {}, {}, {}, {}
        if not job.get("policies_only"):
            codes, decide_ms, methods, done = _library_methods(env, cfg, job, selectors, library, rates, views, protocol)
        for method, loaded in policies.items():
            seed = rollout_seed(cfg.id, method, EVAL_REPEAT + PROTOCOLS.index(protocol))
            policy = _policy(cfg.task, loaded, method, seed)
            try:
                r = run_rollout(env, policy, cfg, seed, source=job["source"], views=views)
            except ObjectNotSeen:
                methods[method] = {"behavior": method, "success": False, "reason": "object_not_seen", "seed": seed,
                                   "steps": 0}
                continue
            methods[method] = {"behavior": method, "success": r.success, "reason": r.reason, "seed": seed,
                               "steps": r.steps}
            if isinstance(policy, PlannerPolicy):  # its decision is its plan
                decide_ms[method] = policy.plan_ms
                methods[method]["p_success"] = round(policy.p_success, 5)
                if policy.grasp is None:
                    methods[method]["reason"] = "no_grasp_found"
        records.append({"config_id": cfg.id, "category": cfg.category, "protocol": protocol,
                        "views": [v.to_dict() for v in views], "methods": methods, "codes": codes,
                        "decision_ms": decide_ms, "rollouts_run": len(done)})
    return {"config_id": cfg.id, "records": records}


def oracle_choice(rates: dict, library: list, prior: dict | None, category: str) -> str:
    """The oracle's behavior: the best test label rate; among equal rates, the one most robust on
    the training objects of the same category (the 3D selector's `behavior_prior`: its mean
    training rate there, then over all training objects), then the first in library order. A
    checkpoint without a prior (trained before 2026-12-24) leaves library order alone."""
    prior = prior or {}
    near = prior.get("category", {}).get(category, {})
    wide = prior.get("all", {})
    names = [n for n in library if n in rates]
    return max(names, key=lambda n: (rates[n], near.get(n, 0.0), wide.get(n, 0.0), -names.index(n)))


def _library_methods(env, cfg: Config, job: dict, selectors: dict, library: list, rates, views, protocol: str) -> tuple:
    """(codes, decision ms, methods, rollouts run) of the selectors and the baselines that run
    library behaviors (oracle, best fixed, fixed, random) on one config under one protocol."""
    env.reset(seed=0, options={"config": cfg})
    sample = views_sample(env.observe_views(views), goal=env.goal)  # the goal is the task's, known to the robot
    choices, codes, decide_ms, p_success = {}, {}, {}, {}
    for name, (model, meta) in selectors.items():
        t0 = time.perf_counter()
        try:
            with torch.no_grad():
                code = model.codes([sample])
                scores = model.scores(code)[0]
                best = int(scores.argmax())
                choices[name] = meta["behaviors"][best]
            codes[name] = [round(float(x), 5) for x in code[0]]
            # calibrated on held-out training meshes when trained (none: the raw sigmoid)
            p_success[name] = round(success_probability(meta["train_args"].get("calibration", {}),
                                                        float(scores[best])), 5)
        except ObjectNotSeen:  # the cameras do not see the object: nothing to select from
            choices[name] = None
        decide_ms[name] = (time.perf_counter() - t0) * 1e3
    if rates is not None:
        choices["oracle"] = oracle_choice(rates, library, selectors["selector_3d"][1]["train_args"].get("behavior_prior")
                                          if "selector_3d" in selectors else None, cfg.category)
    if job["best_fixed"]:
        choices["best_fixed"] = job["best_fixed"]
    choices.update(job["fixed"])
    rng = np.random.default_rng([int(cfg.id, 16) % 2**32, 7, PROTOCOLS.index(protocol)])
    # from the behaviors the 3D selector chooses among (a library grown since does not change it)
    pool = selectors["selector_3d"][1]["behaviors"]
    choices["random"] = pool[int(rng.integers(len(pool)))]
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
            except ObjectNotSeen:  # multiview state: the object is not visible to these cameras
                done[behavior] = {"success": False, "reason": "object_not_seen", "seed": seed, "steps": 0}
        methods[method] = {"behavior": behavior, **done[behavior]}
        if method in p_success:
            methods[method]["p_success"] = p_success[method]
        if rates is not None:
            methods[method]["offline"] = rates.get(behavior)  # None: not labelled
    if job.get("tries", 1) > 1 and "selector_3d" in p_success:
        sel, first = selectors["selector_3d"], methods["selector_3d"]
        first["tries"] = _retries(env, cfg, sel, first, job, views, protocol, informed=False)
        if "failure_evidence" in sel[1]["train_args"]:  # beside it, the informed retry (none before 2026-12-24)
            first["tries_informed"] = _retries(env, cfg, sel, first, job, views, protocol, informed=True)
    return codes, decide_ms, methods, done


def _retries(env, cfg: Config, selector, first: dict, job: dict, views, protocol: str, informed: bool) -> list[dict]:
    """The selector's tries, up to job["tries"]: after a failure the scene is recovered (the hand
    opens, the arm goes home, the object rests where it fell: TableTopEnv.recover), seen again
    by the same cameras, and the selector chooses among the behaviors not yet tried there:
    blind, by its score of the new view; `informed`, with what the failed tries showed added
    (vglb.selector.retry: which behavior failed and how, weighed on its training labels)."""
    tries = [{k: first[k] for k in ("behavior", "success", "reason")}]
    if first["success"] or first["behavior"] is None:
        return tries
    model, meta = selector
    evidence = meta["train_args"].get("failure_evidence") if informed else None
    temperature = meta["train_args"].get("calibration", {}).get("temperature", 1.0)
    # The scene after the first try: that rollout again (same seed; the simulation is deterministic).
    r = run_rollout(env, make_behavior(cfg.task, first["behavior"]), cfg, first["seed"], source=job["source"],
                    views=views)
    tries[0]["replayed_same"] = (r.success, r.reason) == (first["success"], first["reason"])
    failures = [(first["behavior"], r.reason)]  # what the robot saw of the try it replayed
    for k in range(1, job["tries"]):
        if not env.recover():
            tries.append({"behavior": None, "success": False, "reason": "no_retry"})
            break
        try:
            with torch.no_grad():
                scores = model.scores(model.codes([views_sample(env.observe_views(views), goal=env.goal)]))[0]
            behavior = next_behavior(scores.numpy(), meta["behaviors"], failures, evidence, temperature)
            if behavior is None:
                break
            seed = rollout_seed(cfg.id, behavior, EVAL_REPEAT + RETRY_REPEAT * k + PROTOCOLS.index(protocol))
            r = run_rollout(env, make_behavior(cfg.task, behavior), cfg, seed, source=job["source"], views=views,
                            reset=False)
        except ObjectNotSeen:
            tries.append({"behavior": None, "success": False, "reason": "object_not_seen"})
            break
        tries.append({"behavior": behavior, "success": r.success, "reason": r.reason, "seed": seed})
        failures.append((behavior, r.reason))
        if r.success:
            break
    return tries


# -- the evaluation -------------------------------------------------------------------------------

def _resolved(path) -> str:
    try:
        return str(Path(path).resolve())
    except (OSError, RuntimeError) as err:  # a symlink loop
        raise VglbError(f"{path} cannot be resolved ({err})") from None


def check_checkpoints(job: EvaluateJob) -> tuple:
    """Load, and so check, the job's checkpoints and labels (one clear error for a bad one) before
    any work: (policy paths, selector paths, the loaded selectors (once per process), the split's
    label rates, the train split's label rates; None where no labels are given)."""
    policies = {k: _resolved(v) for k, v in job.policies.items()}
    _policies(policies, job.task)
    selectors = {k: _resolved(v) for k, v in job.selectors.items()}
    loaded = _selectors(selectors, job.task)
    _check_roles(loaded, job.selectors)
    rates, train_rates = (_label_rates(labels, job.task, split, behavior_names(job.task)) if labels else None
                          for labels, split in ((job.labels, job.split), (job.train_labels, TRAIN_SPLITS)))
    return policies, selectors, loaded, rates, train_rates


def evaluate(job: EvaluateJob, progress: bool = True) -> dict:
    """Run (or finish) an evaluation into job.out; returns the results (also OUT/results.json)."""
    out, task = Path(job.out), job.task
    policies, selectors, loaded, rates, train_rates = check_checkpoints(job)
    if train_rates is not None:
        names = list(next(iter(train_rates.values())))
        best_fixed = max(names, key=lambda n: np.mean([r[n] for r in train_rates.values()]))
    else:
        best_fixed = loaded["selector_3d"][1]["train_args"].get("best_fixed") if "selector_3d" in loaded else None
    configs = catalogue(task, job.split) if job.configs is None else list(job.configs)
    indices = job.indices
    if indices is None:
        indices = range(len(configs) if job.limit is None else min(job.limit, len(configs)))
    bad = [i for i in indices if not 0 <= i < len(configs)]
    if bad:
        raise VglbError(f"config index {bad[0]} out of range: {task}/{job.split} has {len(configs)} configs")
    configs = [configs[int(i)] for i in indices]
    if rates is not None:
        missing = [c.id for c in configs if c.key not in rates]
        if missing:
            raise VglbError(f"{job.labels} has no labels for {len(missing)} of the configs (e.g. {missing[0]})")
    settings = {"world": WORLD_VERSION, "task": task, "split": job.split, "protocols": list(job.protocols),
                "n_views": job.n_views,
                "source": job.source, "image_size": job.image_size, "config_ids": [c.id for c in configs],
                "labels": str(job.labels) if job.labels else None,
                "train_labels": str(job.train_labels) if job.train_labels else None,
                "selectors": {k: _checkpoint_id(v) for k, v in sorted(job.selectors.items())}, "best_fixed": best_fixed}
    if job.objects != "catalogue":  # only then: catalogue evaluations keep resuming
        settings["objects"] = job.objects
    if job.tries > 1:  # the same
        settings["tries"] = job.tries
    if job.policies_only:  # the same
        settings["policies_only"] = True
    if task in FIXED or policies:  # only then: earlier grasp evaluations keep resuming
        settings.update(policies={k: _checkpoint_id(v) for k, v in sorted(policies.items())}, fixed=FIXED.get(task, {}))
    _check_settings(out, settings)  # before the lock file: a refused run touches nothing
    claim_output_dir(out, "evaluation")
    with output_lock(out, "evaluation"):  # a second run on this --out is refused
        done = _prepare(out, settings)
        jobs = [{"config": c.to_dict(), "selectors": selectors, "protocols": list(job.protocols), "n_views": job.n_views,
                 "source": job.source, "image_size": job.image_size, "rates": rates[c.key] if rates else None,
                 "best_fixed": best_fixed, "policies": policies, "fixed": FIXED.get(task, {}), "tries": job.tries,
                 "policies_only": job.policies_only}
                for c in configs if c.id not in done]
        bar = tqdm(total=len(configs), initial=len(configs) - len(jobs), unit="config", disable=not progress,
                   dynamic_ncols=True)
        with _writing(out / RECORDS):
            f = open(out / RECORDS, "ab", buffering=0)  # unbuffered: a full disk fails the write, not a close
        with f:
            for result in job.runner.map(evaluate_config, jobs):
                data = "".join(json.dumps(r) + "\n" for r in result["records"]).encode()
                with _writing(out / RECORDS):
                    while data:
                        data = data[f.write(data):]
                bar.update(1)
        bar.close()
        records = _read_records(out)
        results = summarise(records, settings, loaded, command=job.command, abstain_below=job.abstain_below,
                            policy_views=_image_policy_views(_policies(policies, task)))
        with _writing(out, f"the report (report.md, videos/) in {out}"):
            write_report(out, results, records, configs, videos=job.videos, image_size=job.image_size)
        with _writing(out / "results.json"), atomic_path(out / "results.json") as tmp:
            Path(tmp).write_text(json.dumps(results, indent=1))
        return results


def _check_roles(loaded: dict, paths: dict) -> None:
    """Each named selector row must be the kind of selector its row reports."""
    for name, (_, payload) in loaded.items():
        encoder = payload["config"].get("encoder", "3d")
        if name == "selector_2d" and encoder != "2d":
            raise VglbError(f"--selector-2d {paths[name]} is a {encoder} selector; give one trained with --encoder 2d")
        if name in ("selector_3d", "top_grasps_only") and encoder != "3d":
            raise VglbError(f"{paths[name]} is a {encoder} selector; the {name} row is a 3d one")
        if name == "top_grasps_only" and not all(
                make_behavior("grasp", b).params().get("top_grasp") for b in payload["behaviors"]):
            raise VglbError(f"--selector-top {paths[name]} scores more than the top grasps; give one trained "
                            "with --behaviors top")


def _image_policy_views(loaded: dict) -> dict:
    """{name: the cameras it was trained on} for the imitation image policies (Table 3's rows)."""
    return {name: m[-1]["train_args"]["view"] for name, m in loaded.items()
            if isinstance(m, tuple) and isinstance(m[-1], dict) and m[-1].get("kind") == "image"
            and "view" in m[-1].get("train_args", {})}


def _checkpoint_id(path) -> dict:
    p = Path(path)
    return {"path": str(p), "sha1": hashlib.sha1(p.read_bytes()).hexdigest()[:16]}


def _label_rates(labels, task: str, split: str, library: list[str]) -> dict:
    data = LabelDataset(labels, observations=False)  # the rates alone: a label table will do
    m = data.manifest
    splits = (split,) if isinstance(split, str) else tuple(split)
    if m["task"] != task or m["split"] not in splits:
        raise VglbError(f"{labels} labels {m['task']}/{m['split']}, not {task}/{' or '.join(splits)}")
    foreign = [n for n in data.behaviors if n not in library]
    if foreign:  # labels of a subset are fine (the oracle is then the best of that subset)
        raise VglbError(f"{labels} labels behaviors the {task} library does not have: {foreign[:3]}")
    # keyed by each config's key, not its id: a table collected on another machine joins (config_hash)
    return {Config(**c).key: {n: float(data.success_rate[i, j]) for j, n in enumerate(data.behaviors)}
            for i, c in enumerate(data.configs)}


def _check_settings(out: Path, settings: dict) -> bool:
    """Whether `out` holds this same evaluation already (False: none yet), or a VglbError."""
    f = out / SETTINGS
    if not f.exists():
        return False
    try:
        old = json.loads(f.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise VglbError(f"{f} is corrupted ({err}); use a new --out or remove {out}") from err
    if not isinstance(old, dict):
        raise VglbError(f"{f} is not an evaluation's settings file; use a new --out")
    diff = [k for k in settings if _same_content(old.get(k)) != _same_content(settings[k])]
    if diff:
        raise VglbError(f"{out} holds another evaluation (differs in: {', '.join(diff)}); use a new --out")
    return True


def _same_content(value):
    """A settings value with its checkpoints known by content: a checkpoint moved or copied
    elsewhere (same sha1, another path) resumes the same evaluation."""
    if isinstance(value, dict) and value and all(isinstance(v, dict) and "sha1" in v for v in value.values()):
        return {k: v["sha1"] for k, v in value.items()}
    return value


@contextmanager
def _writing(path, what: str | None = None):
    """An OSError while writing `path` (a full disk above all) as one VglbError line naming it
    (or `what`): the records written so far are kept and the same command resumes."""
    try:
        yield
    except OSError as err:
        text = (err.strerror or str(err)).strip()
        why = text.splitlines()[0] if text else type(err).__name__
        raise VglbError(f"could not write {what or path}: {why}; the records written so far are kept: "
                        "run the same command again once there is space to resume") from err


def _prepare(out: Path, settings: dict) -> set:
    """Write the settings into `out`, or check it holds this same evaluation; the config ids already done."""
    f = out / SETTINGS
    if not _check_settings(out, settings):
        with _writing(f), atomic_path(f) as tmp:
            Path(tmp).write_text(json.dumps(settings, indent=1))
    recs = _read_records(out)
    f = out / RECORDS
    if f.exists() and len(f.read_text().splitlines()) != len(recs):  # a cut or repeated line: write it clean
        with _writing(f), atomic_path(f) as tmp:
            Path(tmp).write_text("".join(json.dumps(r) + "\n" for r in recs))
    per = {}
    for r in recs:
        per.setdefault(r["config_id"], set()).add(r["protocol"])
    return {c for c, ps in per.items() if ps >= set(settings["protocols"])}


_RECORD_KEYS = ("config_id", "category", "protocol", "methods")


def _read_records(out: Path) -> list[dict]:
    f = out / RECORDS
    if not f.exists():
        return []
    recs = []
    lines = f.read_text(errors="replace").splitlines()
    for i, line in enumerate(lines):
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            r = None
        if isinstance(r, dict) and all(k in r for k in _RECORD_KEYS):
            recs.append(r)
        elif i < len(lines) - 1:  # only the last line can be cut by a kill (its config is run again)
            raise VglbError(f"{f} line {i + 1} is not an evaluation record: the file is damaged; "
                            "use a new --out or remove the directory")
    last: dict = {}
    for r in recs:  # a config interrupted between protocols is rerun whole: keep its last records
        key = (r["config_id"], r["protocol"])
        last.pop(key, None)
        last[key] = r
    return list(last.values())
