"""`vglb evaluate --check-against DIR`: a committed evaluation's first N configs evaluated again
with its settings and seeds (its evaluation.json), and the outcomes compared with its records,
config for config, protocol for protocol and method for method.

An outcome is what a method chose and what the rollout gave: OUTCOME's fields of a record's
method (the behavior, success, failure reason, rollout seed and steps, and the 3D selector's
tries). The camera views of each config are compared too. Not compared: what only measures or
scores (decision times, calibrated probabilities, selector codes, the labels' offline rates).

A method whose checkpoint is not here (a planner trained into out/, an old selector) is not run
again and is said so; so is the oracle when the run's labels are not here (a fresh clone has no
data/). Checkpoints are known by content: the one the run recorded (path and sha1), found at its
recorded path, among the shipped models (vglb/models/), or given on the command line."""
from __future__ import annotations

import gzip
import json
import zlib
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.evaluation.evaluate import RECORDS, SETTINGS, EvaluateJob, _checkpoint_id
from vglb.objects.catalogue import catalogue
from vglb.selector.checkpoint import PRETRAINED_DIR
from vglb.world import WORLD_VERSION

OUTCOME = ("behavior", "success", "reason", "seed", "steps", "tries")
# the flag that gives each recorded selector row's checkpoint (others: --extra NAME=CKPT)
SELECTOR_FLAGS = {"selector_3d": "--selector", "selector_2d": "--selector-2d", "top_grasps_only": "--selector-top"}
_NEEDED = ("task", "split", "protocols", "n_views", "source", "config_ids", "selectors")


def read_run(run) -> tuple[dict, list[dict]]:
    """(settings, records) of an evaluation's output DIR (records.jsonl, or records.jsonl.gz as committed)."""
    run = Path(run)
    if not run.is_dir():
        raise VglbError(f"--check-against {run}: {'not a directory' if run.exists() else 'no such directory'}")
    f = run / SETTINGS
    if not f.is_file():
        raise VglbError(f"--check-against {run} has no {SETTINGS}: not an evaluation's output")
    try:
        settings = json.loads(f.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise VglbError(f"{f} is corrupted ({err})") from None
    rows = [settings.get(k) or {} for k in ("selectors", "policies")] if isinstance(settings, dict) else []
    if (not isinstance(settings, dict) or any(k not in settings for k in _NEEDED) or not all(
            isinstance(r, dict) and all(isinstance(c, dict) and {"path", "sha1"} <= set(c) for c in r.values())
            for r in rows) or not isinstance(settings["config_ids"], list)):
        raise VglbError(f"{f} is not an evaluation's settings file")
    plain, packed = run / RECORDS, run / (RECORDS + ".gz")
    if not plain.is_file() and not packed.is_file():
        raise VglbError(f"--check-against {run} has no {RECORDS} or {RECORDS}.gz: nothing to compare with")
    try:
        text = plain.read_text() if plain.is_file() else gzip.decompress(packed.read_bytes()).decode()
    except (OSError, EOFError, zlib.error, UnicodeDecodeError) as err:
        raise VglbError(f"the records of {run} cannot be read ({err})") from None
    records = []
    for i, line in enumerate(text.splitlines()):
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            r = None
        if not (isinstance(r, dict) and all(k in r for k in ("config_id", "protocol", "methods"))):
            raise VglbError(f"the records of {run}: line {i + 1} is not an evaluation record")
        records.append(r)
    last = {(r["config_id"], r["protocol"]): r for r in records}  # a config cut between protocols ran again: its last
    return settings, list(last.values())


def _found(name: str, recorded: dict, given, flag: str) -> str | None:
    """The checkpoint with `recorded`'s sha1: `given` (which must be it), else its recorded path or a
    shipped model that is it; None when none is here."""
    if given is not None:
        if not Path(given).is_file():
            raise VglbError(f"{flag} {given}: no such file")
        if _checkpoint_id(given)["sha1"] != recorded["sha1"]:
            raise VglbError(f"{flag} {given} is not the checkpoint the run's {name} row was run with "
                            f"(sha1 {_checkpoint_id(given)['sha1']}; the run's: {recorded['sha1']} at {recorded['path']})")
        return str(given)
    for candidate in [Path(recorded["path"])] + sorted(PRETRAINED_DIR.glob("*.pt")):
        if candidate.is_file() and _checkpoint_id(candidate)["sha1"] == recorded["sha1"]:
            return str(candidate)
    return None


def check_job(run, out, limit: int | None = None, checkpoints: dict | None = None, labels=None,
              spread: int | None = None, **fields) -> tuple[EvaluateJob, list[dict], dict, int]:
    """(the evaluation of `run`'s first `limit` configs (all: None), or `spread` of them evenly spaced
    through it (every category), with its settings into `out`, the run's records of those configs,
    {method: why it is not run again}, the run's number of configs). `checkpoints`: method name
    -> (checkpoint path, the flag that gave it), for rows whose checkpoint is not found by itself;
    `labels`: the run's label dataset where it is not at its recorded path; `fields`: more
    EvaluateJob fields (runner, videos, command)."""
    settings, records = read_run(run)
    if settings.get("objects", "catalogue") != "catalogue":
        raise VglbError(f"{run} evaluated user meshes ({settings['objects']}), not the catalogue's configs: "
                        "--check-against runs catalogue evaluations again")
    if Path(out).resolve() == Path(run).resolve():
        raise VglbError(f"--out {out} is the evaluation checked against; give a new directory")
    # evaluation.json records its world since world 4; a run without it is of world 3 or before.
    world = settings.get("world", 3)
    if world != WORLD_VERSION:
        raise VglbError(f"{run} ran in world {world}{'' if 'world' in settings else ' or before'}, this is world "
                        f"{WORLD_VERSION} (vglb/world.py): its outcomes are not this world's to reproduce")
    ids = list(settings["config_ids"])
    if limit is not None and spread is not None:
        raise VglbError("give either --limit or --spread, not both")
    n = limit if limit is not None else spread if spread is not None else len(ids)
    if not 1 <= n <= len(ids):
        raise VglbError(f"{'--limit' if spread is None else '--spread'} {n}: {run} evaluated {len(ids)} configs; "
                        f"give 1..{len(ids)}")
    chosen_ids = ids[:n] if spread is None else [ids[int(i)] for i in np.linspace(0, len(ids) - 1, n).round()]
    task, split = settings["task"], settings["split"]
    index = {c.id: i for i, c in enumerate(catalogue(task, split))}
    gone = [c for c in chosen_ids if c not in index]
    if gone:
        raise VglbError(f"config {gone[0]} of {run} is not in today's {task}/{split} catalogue "
                        f"({len(gone)} of the {n}): its configs are made differently now")
    checkpoints = dict(checkpoints or {})
    names = set(settings["selectors"]) | set(settings.get("policies") or {})
    for name, (_, flag) in checkpoints.items():
        if name not in names:
            raise VglbError(f"{flag}: {run} has no {name} row (its checkpoint rows: {', '.join(sorted(names))})")
    skipped, chosen = {}, {"selectors": {}, "policies": {}}
    for kind, flag_of in (("selectors", lambda n: SELECTOR_FLAGS.get(n, f"--extra {n}=CKPT")),
                          ("policies", lambda n: f"--policy {n}=CKPT")):
        for name, recorded in sorted((settings.get(kind) or {}).items()):
            given, flag = checkpoints.get(name, (None, flag_of(name)))
            path = _found(name, recorded, given, flag)
            if path is not None:
                chosen[kind][name] = path
            elif name == "selector_3d":  # the random baseline draws from its behaviors, its tries are its own
                raise VglbError(f"the run's 3D selector {recorded['path']} (sha1 {recorded['sha1']}) is not here "
                                f"and is none of the shipped models: give it with --selector CKPT")
            else:
                skipped[name] = (f"its checkpoint {recorded['path']} (sha1 {recorded['sha1']}) is not here: "
                                 f"give it with {flag}")
    recorded_labels = settings.get("labels")
    if labels is not None and recorded_labels is None:
        raise VglbError(f"--labels: {run} was run without labels (no oracle row)")
    if labels is not None and not Path(labels).exists():
        raise VglbError(f"--labels {labels}: no such directory")
    labels = labels if labels is not None else recorded_labels
    if labels is not None and not Path(labels).exists():
        skipped["oracle"] = f"it needs the run's labels {recorded_labels}, not here: give them with --labels DIR"
        labels = None
    train_labels = settings.get("train_labels")
    if train_labels is not None and not Path(train_labels).exists():
        train_labels = None  # the best fixed behavior then comes from the 3D selector's checkpoint: compared below
    job = EvaluateJob(out=str(out), selectors=chosen["selectors"], task=task, split=split, labels=labels,
                      train_labels=train_labels, protocols=tuple(settings["protocols"]), n_views=settings["n_views"],
                      indices=tuple(index[c] for c in chosen_ids), source=settings["source"],
                      policies=chosen["policies"], image_size=settings.get("image_size", 128),
                      tries=settings.get("tries", 1), policies_only=settings.get("policies_only", False), **fields)
    order = {c: i for i, c in enumerate(chosen_ids)}
    protocols = list(settings["protocols"])
    old = sorted((r for r in records if r["config_id"] in order and r["protocol"] in protocols),
                 key=lambda r: (order[r["config_id"]], protocols.index(r["protocol"])))
    have = {(r["config_id"], r["protocol"]) for r in old}
    missing = [(c, p) for c in chosen_ids for p in protocols if (c, p) not in have]
    if missing:
        raise VglbError(f"{run} has no record of config {missing[0][0]} under {missing[0][1]} views ({len(missing)} "
                        f"missing of the {n} configs' {n * len(protocols)}): the run did not finish them")
    return job, old, skipped, len(ids)


def outcome(method: dict) -> dict:
    return {k: method[k] for k in OUTCOME if k in method}


def compare(old: list[dict], new: list[dict], skipped: dict | None = None) -> list[dict]:
    """One row per record of `old` (a config under a protocol) and method: {config_id, category,
    protocol, method, same (None: not run again), diff (the fields that differ), old, new}."""
    skipped = skipped or {}
    again = {(r["config_id"], r["protocol"]): r for r in new}
    rows = []
    for r in old:
        n = again.get((r["config_id"], r["protocol"]))
        for method, m in r["methods"].items():
            row = {"config_id": r["config_id"], "category": r.get("category"), "protocol": r["protocol"],
                   "method": method, "old": outcome(m), "new": None, "same": None, "diff": []}
            if method not in skipped:
                if n is None or method not in n["methods"]:
                    row["diff"] = ["not run again" if n is None else "no such method in the new run"]
                else:
                    row["new"] = outcome(n["methods"][method])
                    row["diff"] = [k for k in OUTCOME if row["old"].get(k) != row["new"].get(k)]
                    if r.get("views") != n.get("views"):
                        row["diff"].insert(0, "views")
                row["same"] = not row["diff"]
            rows.append(row)
    return rows


def _short(o: dict | None) -> str:
    """An outcome in a table cell: the failure reason (or success), one per try."""
    if not o:
        return "-"
    tries = o.get("tries")
    return ">".join(str(t.get("reason")) for t in tries) if tries and len(tries) > 1 else str(o.get("reason"))


def report(rows: list[dict], run, n_run: int, skipped: dict) -> tuple[list[str], bool]:
    """(the lines to print, whether every outcome run again is identical)."""
    methods = list(dict.fromkeys(row["method"] for row in rows))
    table, detail = {}, []
    for row in rows:
        key = (row["config_id"], row["category"], row["protocol"])
        if row["same"] is None:
            cell = "not run"
        elif row["same"]:
            cell = "= " + _short(row["new"])
        else:
            cell = "DIFF " + _short(row["new"])
            what = "; ".join(f"{k} {row['old'].get(k)!r} -> {(row['new'] or {}).get(k)!r}" if k in OUTCOME else k
                             for k in row["diff"])
            detail.append(f"  {row['config_id']} {row['protocol']} {row['method']}: {what}")
        table.setdefault(key, {})[row["method"]] = cell
    configs = list(dict.fromkeys(k[0] for k in table))
    head = ["config", "category", "protocol"] + methods
    body = [[*k, *(cells.get(m, "") for m in methods)] for k, cells in table.items()]
    width = [max(len(str(x)) for x in col) for col in zip(head, *body)]
    lines = [f"checked against {run}: {len(configs)} of its {n_run} configs again, with its settings and seeds "
             "(= identical outcome, DIFF differs; the cell: the failure reason or success, one per try)"]
    lines += ["  ".join(str(x).ljust(w) for x, w in zip(line, width)).rstrip() for line in [head] + body]
    if detail:
        lines += ["differences:"] + detail
    for name, why in skipped.items():
        lines.append(f"not run again: {name}: {why}")
    checked = [row for row in rows if row["same"] is not None]
    same = sum(row["same"] for row in checked)
    ok = bool(checked) and same == len(checked)
    lines.append(f"{'IDENTICAL' if ok else 'DIFFERENT'}: {same} of {len(checked)} outcomes identical "
                 f"({len(configs)} configs x {len({k[2] for k in table})} protocols x "
                 f"{len([m for m in methods if m not in skipped])} methods run again); "
                 f"{len(checked) - same} differ")
    return lines, ok
