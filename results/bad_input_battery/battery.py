#!/usr/bin/env python
"""A reproducible battery of bad `vglb` command lines, measured from the outside.

    .venv/bin/python results/bad_input_battery/battery.py [--json results/bad_input_battery/results.json]
        [--only SUBSTRING] [--timeout S] [--keep DIR]

It builds a sandbox of real inputs in a temporary directory (a tiny label dataset made by
vglb.labels.collect, copies of the shipped checkpoints, a corrupted, a truncated and an empty
checkpoint, a real evaluation directory, a demo and a demonstrations directory made by hand in
the formats vglb writes, good and bad meshes, text files, a directory with spaces and unicode in
its name, a read-only directory, and crafted files whose unpickling would create a marker file),
then runs every case: chdir into the sandbox, checksum every path in it, run vglb.cli.main(args)
in a forked child (so a case that starts real work is stopped at --timeout and cannot disturb
the next one; the parent has imported vglb once, so a case costs what its own work costs),
capture what it writes on stderr and stdout (Python's sys.stderr/sys.stdout via
contextlib.redirect_*, and file descriptors 1 and 2 for whatever subprocesses or C code print),
and checksum again.

A case passes when: exit code 2, stderr is exactly one line and it starts with "vglb: error: ",
no traceback, the sandbox's tree is byte-identical (no path created, changed or removed), and
(crafted-file cases) no marker file exists. Writes outside the sandbox are watched too: the
marker directory, and the shipped vglb/models/ (size and mtime); the vglb cache ($VGLB_CACHE,
pointed at a directory of its own) is reported, not judged.

Nothing here changes vglb/ or tests/. The sandbox is rebuilt from a pristine copy after any
case that changed it.
"""
from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BEHAVIOR = "g09_top_centre_el90_yaw0_d23"
SPACE = "space dir ü"  # a directory with a space and unicode in its name (holds a foreign file and a mesh)
RO = "ro_dir"          # a read-only directory (mode 0555; note: root can still write in it)


# ---------------------------------------------------------------------------------------------
# The sandbox
# ---------------------------------------------------------------------------------------------

class _Evil:
    """Unpickling it runs exec(code): it creates the marker file."""

    def __init__(self, marker: str):
        self.marker = marker

    def __reduce__(self):
        return (exec, (f"open({self.marker!r}, 'w').write('pwned')",))


def _box_stl(path: Path, size=(0.05, 0.05, 0.05)):
    import trimesh

    trimesh.creation.box(size).export(path)


def _demos_dir(path: Path, version=None, npz_bytes=None, evil_marker=None, edit=None):
    """A demonstrations directory in the format vglb.baselines.bc writes (one short demo).
    `version`: the manifest's (default the current one); `npz_bytes`: truncate the demo to this
    many bytes; `evil_marker`: its inputs a pickled object that creates this marker; `edit`:
    a function given (manifest, arrays) that may change them before they are written."""
    import numpy as np

    from vglb.baselines import bc
    from vglb.world import WORLD_VERSION

    version = bc.DEMOS_VERSION if version is None else version
    manifest = {"format": bc.DEMOS_FORMAT, "version": bc.DEMOS_VERSION, "world": WORLD_VERSION, "split": "train",
                "tries": 3, "memoryless": False, "noise": 0.0}
    path.mkdir()
    (path / ".vglb-owner").write_text('{"kind": "demonstrations"}\n')
    T, F = 2 * bc.IMAGE_EVERY, 2
    meta = json.dumps({"config_id": "0123456789abcdef", "repeat": 0, "expert": "p24_general", "seed": 1,
                       "tries": 1, "views": []})
    arrays = dict(inputs=np.zeros((T, 21), np.float32), labels=np.zeros((T, 5), np.float32),
                  objects=np.zeros((F, 3), np.float32), rgb=np.zeros((F, 2, bc.IMAGE_SIZE, bc.IMAGE_SIZE, 3), np.uint8),
                  depth_mm=np.zeros((F, 2, bc.IMAGE_SIZE, bc.IMAGE_SIZE), np.uint16),
                  phases=np.zeros((T,), np.int8), meta=meta)
    if evil_marker is not None:
        arrays["inputs"] = np.array([_Evil(evil_marker)], dtype=object)
    manifest = {**manifest, "version": version}
    if edit is not None:
        edit(manifest, arrays)
    (path / bc.MANIFEST).write_text(json.dumps(manifest))
    with open(path / "0123456789abcdef.npz", "wb") as f:
        np.savez_compressed(f, **arrays)
    if npz_bytes is not None:
        raw = (path / "0123456789abcdef.npz").read_bytes()
        (path / "0123456789abcdef.npz").write_bytes(raw[:npz_bytes])


def build_sandbox(root: Path, markers: Path, fresh: bool = False) -> dict:
    """Make every input under root (the pristine sandbox); return notes on what was made.
    `fresh`: also the inputs of the fresh case set (build_fresh_inputs)."""
    import pickle
    import zipfile

    import numpy as np
    import torch

    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect
    from vglb.selector.checkpoint import PRETRAINED_DIR

    notes = {}
    root.mkdir(parents=True)
    t0 = time.time()
    collect(CollectJob("grasp", "train", str(root / "labels"), repeats=1, limit=1, behaviors=(BEHAVIOR,),
                       runner=Runner(workers=1)), progress=False)
    notes["labels_seconds"] = round(time.time() - t0, 1)
    # a copy of the labels with a truncated observations.h5, one with a manifest that is not JSON
    shutil.copytree(root / "labels", root / "labels_badobs")
    h5 = root / "labels_badobs" / "observations.h5"
    h5.write_bytes(h5.read_bytes()[: h5.stat().st_size // 3])
    (root / "labels_badman").mkdir()
    (root / "labels_badman" / "manifest.json").write_text("{\"config_ids\": [")
    (root / "empty ü dir").mkdir()

    # checkpoints: the shipped ones, and broken ones
    for name, dst in (("selector_grasp.pt", "sel_grasp.pt"), ("selector_push.pt", "sel_push.pt"),
                      ("selector_transport.pt", "sel_transport.pt"), ("bc_push.pt", "bc_push.pt"),
                      ("dagger_push.pt", "dagger_push.pt"), ("push_library.json", "push_library.json")):
        shutil.copy(PRETRAINED_DIR / name, root / dst)
    rl = REPO / "results" / "push_rl_demos" / "general_td3_rerun.pt"
    if rl.is_file():
        shutil.copy(rl, root / "rl_push.pt")
        if rl.with_suffix(".json").is_file():
            shutil.copy(rl.with_suffix(".json"), root / "rl_push.json")
    sel = (root / "sel_grasp.pt").read_bytes()
    bad = bytearray(sel)
    mid = len(bad) // 3
    bad[mid:mid + 16] = bytes(255 - b for b in bad[mid:mid + 16])
    (root / "flipped.pt").write_bytes(bytes(bad))
    (root / "truncated.pt").write_bytes(sel[: len(sel) // 2])
    (root / "empty.pt").write_bytes(b"")
    (root / "text.pt").write_text("this is a text file, not a checkpoint\n")
    (root / "note.txt").write_text("just a note\n")
    (root / "other.json").write_text(json.dumps({"behaviors": []}))
    torch.save({"format": "vglb-selector", "version": 1}, root / "nochecksum.pt")  # a torch file, no digest

    # a real evaluation directory (an earlier push evaluation, as vglb evaluate left it)
    ev = REPO / "results" / "eval_push_test"
    if ev.is_dir():
        shutil.copytree(ev, root / "eval_dir", ignore=shutil.ignore_patterns("records.jsonl.gz", "*.png"))
    else:
        (root / "eval_dir").mkdir()
        (root / "eval_dir" / "evaluation.json").write_text(json.dumps({"protocols": ["random"]}))
    # a demo's folder (made by hand, as `vglb demo` marks and leaves it)
    d = root / "demo_dir"
    (d / "grasp" / "evaluation_seed0").mkdir(parents=True)
    (d / ".vglb-owner").write_text('{"kind": "demo"}\n')
    (d / "grasp" / ".vglb-owner").write_text('{"kind": "demo"}\n')
    (d / "grasp" / "demo.json").write_text(json.dumps({"report": "evaluation_seed0/report.md"}))
    (d / "grasp" / "evaluation_seed0" / ".vglb-owner").write_text('{"kind": "evaluation"}\n')
    (d / "grasp" / "evaluation_seed0" / "evaluation.json").write_text(json.dumps({"protocols": ["random"]}))
    (d / "grasp" / "evaluation_seed0" / "report.md").write_text("an earlier demo's report\n")
    # a demonstrations directory in the format vglb.baselines.bc writes (one short demo)
    _demos_dir(root / "demos")
    _demos_dir(root / "demos_v3", version=3)
    _demos_dir(root / "demos_trunc", npz_bytes=200)
    # planner data (the legacy mark: an analytic/ folder) and a foreign directory
    (root / "planner_data" / "analytic").mkdir(parents=True)
    (root / "planner_data" / ".vglb-owner").write_text('{"kind": "planner data"}\n')
    (root / "foreign").mkdir()
    (root / "foreign" / "report.md").write_text("someone else's report\n")
    (root / SPACE).mkdir()
    (root / SPACE / "a file.txt").write_text("someone's file\n")
    (root / RO).mkdir()
    (root / RO / "inside.txt").write_text("read-only neighbour\n")

    # meshes: good ones and bad ones
    (root / "meshes").mkdir()
    _box_stl(root / "meshes" / "box.stl")
    _box_stl(root / SPACE / "box copy ü.stl", (0.04, 0.06, 0.05))
    b = root / "meshes_bad"
    b.mkdir()
    (b / "garbage.stl").write_bytes(os.urandom(300))
    (b / "empty.obj").write_text("")
    (b / "nan.obj").write_text("v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n")
    (b / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    _box_stl(b / "huge.stl", (100.0, 100.0, 100.0))
    _box_stl(b / "tiny.stl", (1e-5, 1e-5, 1e-5))
    (b / "text.glb").write_text("not a glb\n")
    (b / "dir.stl").mkdir()
    (b / "box.xyz").write_text("0 0 0\n")

    # crafted files: each would create its marker if unpickled
    c = root / "crafted"
    c.mkdir()
    m = lambda name: str(markers / name)  # noqa: E731
    torch.save({"format": "vglb-selector", "version": 1, "x": _Evil(m("torch_pt"))}, c / "evil_torch.pt")
    torch.save({"format": "vglb-selector", "x": _Evil(m("legacy_pt"))}, c / "evil_legacy.pt",
               _use_new_zipfile_serialization=False)
    (c / "evil_pickle.pt").write_bytes(pickle.dumps(_Evil(m("pickle_pt"))))
    (c / "evil.pkl").write_bytes(pickle.dumps(_Evil(m("pkl"))))
    pth = io.BytesIO()
    torch.save({"x": _Evil(m("sb3_zip"))}, pth)
    for name in ("evil_sb3.zip", "evil_sb3_as.pt"):
        with zipfile.ZipFile(c / name, "w") as z:
            z.writestr("data", json.dumps({"policy_class": {":type:": "<class 'abc.ABCMeta'>",
                                                            ":serialized:": "gAWVAAAAAAAAAAA="}}))
            z.writestr("policy.pth", pth.getvalue())
            z.writestr("_stable_baselines3_version", "2.3.0")
    _demos_dir(c / "evil_demos", evil_marker=m("npz"))
    # the proof that each crafted file is live: loading it unsafely creates its marker
    live = {}
    loads = {"torch_pt": lambda: torch.load(c / "evil_torch.pt", weights_only=False),
             "legacy_pt": lambda: torch.load(c / "evil_legacy.pt", weights_only=False),
             "pickle_pt": lambda: pickle.loads((c / "evil_pickle.pt").read_bytes()),
             "pkl": lambda: pickle.loads((c / "evil.pkl").read_bytes()),
             "sb3_zip": lambda: torch.load(io.BytesIO(zipfile.ZipFile(c / "evil_sb3.zip").read("policy.pth")),
                                           weights_only=False),
             "npz": lambda: np.load(c / "evil_demos" / "0123456789abcdef.npz", allow_pickle=True)["inputs"]}
    for name, load in loads.items():
        try:
            load()
        except Exception:
            pass
        live[name] = (markers / name).exists()
        if (markers / name).exists():
            (markers / name).unlink()
    notes["crafted_files_live"] = live
    if fresh:
        notes.update(build_fresh_inputs(root, markers))
    os.chmod(root / RO, 0o555)
    return notes


# ---------------------------------------------------------------------------------------------
# The cases: (category, args, what the mistake is); crafted cases name the markers they watch
# ---------------------------------------------------------------------------------------------

L, SG, SP, ST = "labels", "sel_grasp.pt", "sel_push.pt", "sel_transport.pt"
BC, DG, RLP, LIB = "bc_push.pt", "dagger_push.pt", "rl_push.pt", "push_library.json"
FL, TRU, EMP, TXT, NOTE = "flipped.pt", "truncated.pt", "empty.pt", "text.pt", "note.txt"
EVD, DEMO, DEMOS, PD = "eval_dir", "demo_dir", "demos", "planner_data"
BOX = "meshes/box.stl"
MISSING_U = "no such ü file.pt"
MARKERS = ("torch_pt", "legacy_pt", "pickle_pt", "pkl", "sb3_zip", "npz")


def _opt(command: str, *names: str) -> str:
    """The first of `names` that `vglb COMMAND` has now (the package changes while it is measured)."""
    import argparse as ap

    from vglb.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, ap._SubParsersAction))
    have = {o for a in sub.choices[command]._actions for o in a.option_strings}
    return next((n for n in names if n in have), names[0])


def cases() -> list[dict]:
    out = []

    def add(cat, args, why, markers=(), cwd=""):
        out.append({"category": cat, "args": list(args), "why": why, "markers": list(markers), "cwd": cwd})

    PX = _opt("render", "--pixels", "--size")  # the picture's size flag (was --size)

    # -- global ---------------------------------------------------------------------------------
    add("usage", [], "no command at all")
    add("usage", ["objectz"], "misspelt command")
    add("abbreviation", ["evaluat", "--task", "grasp", "--selector", SG, "--out", "e"], "abbreviated command name")
    add("usage", ["train_planner", "--kind", "dexnet", "--out", "p.pt", "--data", "pd"], "underscore for dash")
    add("unknown-flag", ["--verbose", "objects", "--task", "grasp", "--split", "test"], "global flag that does not exist")

    # -- objects --------------------------------------------------------------------------------
    O = ["objects", "--task", "grasp", "--split", "test"]
    add("wrong-value", ["objects", "--task", "GRASP", "--split", "test"], "task in capitals")
    add("wrong-value", ["objects", "--task", "grasp", "--split", "Test"], "split in capitals")
    add("empty", ["objects", "--task", "grasp", "--split", ""], "empty split")
    add("missing-arg", ["objects", "--task", "grasp"], "no --split")
    add("missing-arg", ["objects", "--task", "grasp", "--split"], "--split without a value")
    add("wrong-value", O + ["--category", " can"], "category with a leading space")
    add("wrong-value", O + ["--category", "CAN"], "category in capitals")
    add("wrong-value", O + ["--category", "can,cup"], "two categories in one")
    add("wrong-value", O + ["--category", "tässe"], "unicode category")
    add("wrong-type", O + ["--json=yes"], "value given to a switch")
    add("abbreviation", O + ["--cat", "can"], "--cat for --category")
    add("abbreviation", ["objects", "--ta", "grasp", "--split", "test"], "--ta for --task")
    add("abbreviation", O + ["--js"], "--js for --json")
    add("unknown-flag", O + ["extra"], "stray positional")
    add("unknown-flag", O + ["-j"], "unknown short flag")
    add("wrong-value", ["objects", "--task", "transport", "--split", "train-everyday"], "split the task does not have")

    # -- render ---------------------------------------------------------------------------------
    R = ["render", "--out", "x.png"]
    add("out-of-range", R + ["--index", "-1"], "negative config index")
    add("out-of-range", R + ["--index", "99999"], "index past the split")
    add("wrong-type", R + ["--index", "1.5"], "fractional index")
    add("empty", R + ["--index", ""], "empty index")
    add("wrong-type", R + [PX, "1e3"], "size in float notation")
    add("out-of-range", R + [PX, "2048"], "size too large")
    add("out-of-range", R + [PX, "-128"], "negative size")
    add("out-of-range", R + ["--views", "random", "--seed", "4294967296"], "seed 2**32")
    add("no-effect", R + ["--seed", "5"], "--seed without --views random")
    add("no-effect", R + ["--scale", "2"], "--scale without --mesh")
    add("no-effect", R + ["--mass", "1"], "--mass without --mesh")
    add("no-effect", R + ["--mesh", BOX, "--index", "3"], "--index with --mesh")
    add("conflict", R + ["--mesh", BOX, "--category", "can"], "--mesh and --category")
    add("bad-mesh", R + ["--mesh", "meshes_bad/garbage.stl"], "random bytes as STL")
    add("bad-mesh", R + ["--mesh", "meshes_bad/empty.obj"], "empty OBJ")
    add("bad-mesh", R + ["--mesh", "meshes_bad/nan.obj"], "OBJ with a NaN vertex")
    add("bad-mesh", R + ["--mesh", "meshes_bad/points.obj"], "OBJ with no faces")
    add("bad-mesh", R + ["--mesh", "meshes_bad/huge.stl"], "100 m box")
    add("bad-mesh", R + ["--mesh", "meshes_bad/tiny.stl"], "10 um box")
    add("bad-mesh", R + ["--mesh", "meshes_bad/text.glb"], "text named .glb")
    add("dir-for-file", R + ["--mesh", "meshes_bad/dir.stl"], "a directory named .stl")
    add("bad-mesh", R + ["--mesh", "meshes_bad/box.xyz"], "unsupported mesh suffix")
    add("missing-file", R + ["--mesh", "no such ü.stl"], "missing mesh, unicode name")
    add("dir-for-file", R + ["--mesh", SPACE], "a directory as --mesh")
    add("wrong-kind", R + ["--mesh", NOTE], "a text file as --mesh")
    add("out-of-range", R + ["--mesh", BOX, "--scale", "-1"], "negative scale")
    add("out-of-range", R + ["--mesh", BOX, "--scale", "inf"], "infinite scale")
    add("out-of-range", R + ["--mesh", BOX, "--scale", "1e309"], "1e309 scale")
    add("out-of-range", R + ["--mesh", BOX, "--mass", "0"], "zero mass")
    add("out-of-range", R + ["--mesh", BOX, "--mass", "-1"], "negative mass")
    add("out-of-range", R + ["--mesh", BOX, "--mass", "nan"], "NaN mass")
    add("out-of-range", ["render", "--category", "can", "--index", "999", "--out", "x.png"], "index past a category")
    add("out-of-range", ["render", "--category", "can", "--index", "-1", "--out", "x.png"], "negative index in a category")
    add("out-bad", ["render", "--out", "x.gif"], "picture suffix it does not write")
    add("out-bad", ["render", "--out", "x"], "no suffix")
    add("empty", ["render", "--out", ""], "empty --out")
    add("file-for-dir", ["render", "--out", SPACE], "a directory as --out")
    add("out-bad", ["render", "--out", f"{RO}/x.png", PX, "0"], "read-only dir and a bad size")
    add("out-inside", ["render", "--out", f"{EVD}/x.png"], "--out inside an evaluation")
    add("out-inside", ["render", "--out", f"{DEMOS}/x.png"], "--out inside demonstrations")
    add("out-inside", ["render", "--out", f"{DEMO}/grasp/x.png"], "--out inside a demo")
    add("out-inside", ["render", "--out", f"{PD}/analytic/x.png"], "--out inside planner data")
    add("out-bad", ["render", "--out", f"{NOTE}/x.png", PX, "64"], "--out under a file")
    add("wrong-value", R + ["--views", "Paper"], "views in capitals")
    add("wrong-value", R + ["--task", "pour"], "unknown task")
    add("unknown-flag", ["render", "--outt", "x.png"], "misspelt --out")
    add("abbreviation", ["render", "--ou", "x.png"], "--ou for --out")
    add("abbreviation", R + [PX[:-2], "64"], f"{PX[:-2]} for {PX}")
    add("unknown-flag", R + ["extra-arg"], "stray positional")
    add("out-of-range", R + ["--split", "train-everyday", "--index", "1000000"], "index past a big split")

    # -- demo -----------------------------------------------------------------------------------
    DM = ["demo", "--out", "dm", "--task", "grasp"]
    add("conflict", ["demo", "--out", "dm", "--selector", SG], "--selector with --task all")
    add("wrong-kind", ["demo", "--out", "dm", "--task", "push", "--selector", SG], "grasp selector for push")
    add("wrong-kind", DM + ["--selector", BC], "a push policy as selector")
    add("wrong-kind", DM + ["--selector", DG], "a DAgger policy as selector")
    add("dir-for-file", DM + ["--selector", L], "a directory as selector")
    add("corrupt-file", DM + ["--selector", TRU], "truncated checkpoint")
    add("corrupt-file", DM + ["--selector", EMP], "empty checkpoint")
    add("wrong-kind", DM + ["--selector", TXT], "text file as checkpoint")
    add("wrong-kind", DM + ["--selector", LIB], "a JSON library as selector")
    add("wrong-kind", DM + ["--selector", "nochecksum.pt"], "torch file without checksum")
    add("missing-file", DM + ["--selector", MISSING_U], "missing selector, unicode name")
    add("empty", DM + ["--selector", ""], "empty --selector")
    add("out-of-range", DM + ["--objects", "-3"], "negative objects")
    add("out-of-range", DM + ["--objects", "1000000"], "objects past the split")
    add("wrong-type", DM + ["--objects", "1.0"], "fractional objects")
    add("wrong-type", DM + ["--objects", "nan"], "NaN objects")
    add("out-of-range", DM + ["--seed", "4294967296"], "seed 2**32")
    add("wrong-type", DM + ["--seed", "abc"], "seed not a number")
    add("out-other", ["demo", "--task", "grasp", "--out", EVD, "--objects", "1"], "--out an evaluation")
    add("out-other", ["demo", "--task", "grasp", "--out", DEMOS, "--objects", "1"], "--out demonstrations")
    add("out-other", ["demo", "--task", "grasp", "--out", PD, "--objects", "1"], "--out planner data")
    add("out-inside", ["demo", "--task", "grasp", "--out", f"{EVD}/results.json", "--objects", "1"], "--out a file inside an evaluation")
    add("file-for-dir", ["demo", "--task", "grasp", "--out", NOTE, "--objects", "1"], "--out a file")
    add("empty", ["demo", "--task", "grasp", "--out", "", "--objects", "1"], "empty --out")
    add("out-inside", ["demo", "--task", "grasp", "--out", f"{L}/manifest.json", "--objects", "1"], "--out a dataset's manifest")
    add("out-other", ["demo", "--task", "grasp", "--out", SPACE, "--objects", "1"], "--out a foreign unicode dir")
    add("out-of-range", ["demo", "--task", "grasp", "--out", DEMO, "--objects", "0"], "existing demo, zero objects")
    add("out-of-range", ["demo", "--task", "grasp", "--out", DEMO, "--seed", "-5"], "existing demo, negative seed")
    add("abbreviation", ["demo", "--out", "dm", "--task", "grasp", "--obj", "1"], "--obj for --objects")
    add("abbreviation", ["demo", "--out", "dm", "--task", "grasp", "--sel", SG], "--sel for --selector")
    add("wrong-value", ["demo", "--out", "dm", "--task", "Grasp"], "task in capitals")

    # -- behaviors ------------------------------------------------------------------------------
    add("missing-arg", ["behaviors"], "no --task")
    add("wrong-value", ["behaviors", "--task", "pour"], "unknown task")
    add("empty", ["behaviors", "--task", ""], "empty task")
    add("unknown-flag", ["behaviors", "--task", "grasp", "extra"], "stray positional")
    add("abbreviation", ["behaviors", "--tas", "grasp"], "--tas for --task")
    add("wrong-type", ["behaviors", "--task", "grasp", "--json=1"], "value given to a switch")
    add("unknown-flag", ["behaviors", "--task", "grasp", "--verbose"], "unknown flag")
    add("wrong-value", ["behaviors", "--task=grasp,push"], "two tasks in one")

    # -- train-behavior -------------------------------------------------------------------------
    TB = ["train-behavior", "--task", "push", "--subset", "can", "--out", "lib.json", "--workers", "1"]
    TR_RL = ["train-behavior", "--task", "push", "--subset", "can", "--learner", "rl", "--out", "rlb"]
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "CAN", "--out", "lib.json"], "subset in capitals")
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "keyboard", "--out", "lib.json"], "subset without its angle")
    add("empty", ["train-behavior", "--task", "push", "--subset", "", "--out", "lib.json"], "empty subset")
    add("wrong-value", ["train-behavior", "--task", "grasp", "--subset", "can", "--out", "lib.json"], "task without CEM behaviors")
    for flag, value in (("--algo", "sac"), ("--minutes", "1"), ("--envs", "4"), ("--grad-ratio", "0.5"),
                        ("--near-start", "0.1"), ("--expert-episodes", "0.5"), ("--demo-weight", "2"),
                        ("--patience", "3")):
        add("no-effect", TB + ["--learner", "cem", flag, value], f"RL-only {flag} with --learner cem")
    for flag, value in (("--iterations", "3"), ("--population", "5"), ("--configs", "4")):
        add("no-effect", TR_RL + [flag, value], f"CEM-only {flag} with --learner rl")
    add("no-effect", TR_RL + ["--backend", "ray"], "--backend ray with --learner rl (it runs no pool)")
    add("missing-arg", ["train-behavior", "--task", "push", "--subset", "can", "--learner", "rl"], "rl without --out")
    add("out-of-range", TR_RL + ["--minutes", "0"], "zero minutes")
    add("out-of-range", TR_RL + ["--minutes", "-5"], "negative minutes")
    add("out-of-range", TR_RL + ["--minutes", "1e309"], "1e309 minutes")
    add("out-of-range", TR_RL + ["--minutes", "inf"], "infinite minutes")
    add("out-of-range", TR_RL + ["--envs", "0"], "zero envs")
    add("out-of-range", TR_RL + ["--envs", "-1"], "negative envs")
    add("out-of-range", TR_RL + ["--grad-ratio", "nan"], "NaN grad ratio")
    add("out-of-range", TR_RL + ["--grad-ratio", "-0.1"], "negative grad ratio")
    add("out-of-range", TR_RL + ["--near-start", "1.5"], "near-start fraction > 1")
    add("out-of-range", TR_RL + ["--expert-episodes", "2"], "expert fraction > 1")
    add("out-of-range", TR_RL + ["--demo-weight", "-1"], "negative demo weight")
    add("out-of-range", TR_RL + ["--patience", "-1"], "negative patience")
    add("out-of-range", TB + ["--iterations", "-1"], "negative iterations")
    add("out-of-range", TB + ["--population", "0"], "zero population")
    add("out-of-range", TB + ["--population", "1"], "population of one")
    add("out-of-range", TB + ["--configs", "0"], "zero configs")
    add("out-of-range", TB + ["--seed", "4294967296"], "seed 2**32")
    add("out-of-range", TB + ["--workers", "-3"], "negative workers")
    add("conflict", TB + ["--address", "127.0.0.1:1"], "--address without --backend ray")
    add("out-bad", ["train-behavior", "--task", "push", "--subset", "can", "--out", "lib.txt"], "library not .json")
    add("file-for-dir", ["train-behavior", "--task", "push", "--subset", "can", "--out", L], "a directory as library")
    add("out-bad", ["train-behavior", "--task", "push", "--subset", "can", "--out", BC], "a checkpoint as library")
    add("out-inside", ["train-behavior", "--task", "push", "--subset", "can", "--out", f"{EVD}/evaluation.json"],
        "a JSON inside an evaluation")
    add("out-inside", ["train-behavior", "--task", "push", "--subset", "can", "--out", f"{DEMOS}/lib.json"],
        "--out inside demonstrations")
    add("wrong-kind", ["train-behavior", "--task", "push", "--subset", "can", "--out", "other.json"],
        "a foreign JSON as library")
    add("out-bad", ["train-behavior", "--task", "push", "--subset", "can", "--out", NOTE], "a text file as library")
    add("out-bad", TR_RL[:-2] + ["--out", "sel_grasp", "--minutes", "0.02"], "rl PATH whose PATH.pt is a selector")
    add("out-bad", TR_RL[:-2] + ["--out", "rl_push", "--minutes", "-1"], "rl PATH over an existing policy, bad minutes")
    add("file-for-dir", TR_RL[:-2] + ["--out", SPACE, "--minutes", "0.02"], "rl --out a directory")
    add("abbreviation", ["train-behavior", "--task", "push", "--subs", "can", "--out", "lib.json"], "--subs")
    add("abbreviation", ["train-behavior", "--task", "push", "--subset", "can", "--learn", "rl", "--out", "r"], "--learn")
    add("unknown-flag", TB + ["--out-dir", "x"], "--out-dir does not exist")

    # -- demos ----------------------------------------------------------------------------------
    DS = ["demos", "--task", "push", "--out", "d", "--limit", "1", "--workers", "1"]
    add("wrong-value", DS + ["--split", "TRAIN"], "split in capitals")
    add("out-of-range", DS + ["--tries", "21"], "tries too many")
    add("out-of-range", DS + ["--tries", "-1"], "negative tries")
    add("out-of-range", DS + ["--repeats", "101"], "repeats too many")
    add("wrong-type", DS + ["--repeats", "1.5"], "fractional repeats")
    add("out-of-range", DS + ["--noise", "-0.01"], "negative noise")
    add("out-of-range", DS + ["--noise", "nan"], "NaN noise")
    add("out-of-range", DS + ["--noise", "inf"], "infinite noise")
    add("out-of-range", DS + ["--noise", "0.06"], "noise past the cap")
    add("wrong-type", ["demos", "--task", "push", "--out", "d", "--limit", "abc"], "limit not a number")
    add("out-of-range", ["demos", "--task", "push", "--out", "d", "--limit", "-7"], "negative limit")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--out", EVD], "--out an evaluation")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--out", DEMO], "--out a demo")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--out", PD], "--out planner data")
    add("file-for-dir", ["demos", "--task", "push", "--limit", "1", "--out", NOTE], "--out a file")
    add("empty", ["demos", "--task", "push", "--limit", "1", "--out", ""], "empty --out")
    add("out-inside", ["demos", "--task", "push", "--limit", "1", "--out", f"{EVD}/d"], "--out inside an evaluation")
    add("out-inside", ["demos", "--task", "push", "--limit", "1", "--out", f"{DEMOS}/sub"], "--out inside demonstrations")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--workers", "1", "--noise", "0.01", "--out", DEMOS],
        "existing demonstrations made with other settings")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--out", "demos_v3", "--tries", "0"],
        "existing old demonstrations, bad tries")
    add("wrong-type", DS + ["--memoryless=1"], "value given to a switch")
    add("wrong-type", DS[:-2] + ["--workers", "x"], "workers not a number")
    add("conflict", DS + ["--address", "127.0.0.1:6379"], "--address without --backend ray")
    add("wrong-value", ["demos", "--task", "grasp", "--out", "d"], "task without demonstrations")
    add("abbreviation", ["demos", "--task", "push", "--out", "d", "--lim", "1"], "--lim for --limit")
    add("abbreviation", ["demos", "--task", "push", "--out", "d", "--rep", "2"], "--rep for --repeats")
    add("unknown-flag", ["demos", "--task", "push", "--out-dir", "d"], "--out-dir does not exist")

    # -- train-policy ---------------------------------------------------------------------------
    BCB = ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS, "--out", "p.pt"]
    DGB = ["train-policy", "--task", "push", "--kind", "dagger", "--selector", SP, "--out", "p.pt"]
    BCK = ["train-policy", "--task", "push", "--kind", "bc", "--out", "p.pt"]
    DGK = ["train-policy", "--task", "push", "--kind", "dagger", "--out", "p.pt"]
    add("no-effect", BCB + ["--selector", SP], "dagger's --selector with bc")
    add("no-effect", BCB + ["--iterations", "3"], "dagger's --iterations with bc")
    add("no-effect", BCB + ["--episodes", "5"], "dagger's --episodes with bc")
    add("no-effect", BCB + ["--mix", "0.3"], "dagger's --mix with bc")
    add("no-effect", BCB + ["--hidden", "32,16"], "dagger's --hidden with bc")
    add("no-effect", DGB + ["--demos", DEMOS], "bc's --demos with dagger")
    add("no-effect", DGB + ["--view", "random"], "bc's --view with dagger")
    add("no-effect", DGB + ["--epochs", "3"], "bc's --epochs with dagger")
    add("no-effect", DGB + ["--shift", "2"], "bc's --shift with dagger")
    add("conflict", DGB + ["--state", "no_extent"], "bc's --state with dagger")
    add("wrong-kind", BCK + ["--demos", L], "a label dataset as demonstrations")
    add("wrong-kind", BCK + ["--demos", EVD], "an evaluation as demonstrations")
    add("file-for-dir", BCK + ["--demos", NOTE], "a file as demonstrations")
    add("missing-file", BCK + ["--demos", "missing ü demos"], "missing demonstrations, unicode name")
    add("empty", BCK + ["--demos", ""], "empty --demos")
    add("wrong-kind", BCK + ["--demos", "foreign"], "a foreign dir as demonstrations")
    add("wrong-kind", BCK + ["--demos", "empty ü dir"], "an empty dir as demonstrations")
    add("wrong-kind", BCK + ["--demos", "demos_v3"], "demonstrations of an old version")
    add("corrupt-file", BCK + ["--demos", "demos_trunc"], "demonstrations with a truncated demo")
    add("wrong-kind", DGK + ["--selector", SG], "a grasp selector for dagger")
    add("wrong-kind", DGK + ["--selector", ST], "a transport selector for dagger")
    add("wrong-kind", DGK + ["--selector", BC], "a policy as dagger's selector")
    add("corrupt-file", DGK + ["--selector", FL], "a corrupted selector")
    add("corrupt-file", DGK + ["--selector", TRU], "a truncated selector")
    add("corrupt-file", DGK + ["--selector", EMP], "an empty selector")
    add("wrong-kind", DGK + ["--selector", TXT], "a text file as selector")
    add("dir-for-file", DGK + ["--selector", L], "a directory as selector")
    add("missing-file", DGK + ["--selector", "missing.pt"], "missing selector")
    add("out-of-range", BCB + ["--epochs", "-1"], "negative epochs")
    add("out-of-range", BCB + ["--shift", "33"], "shift past the cap")
    add("out-of-range", BCB + ["--shift", "-1"], "negative shift")
    add("out-of-range", DGB + ["--mix", "nan"], "NaN mix")
    add("out-of-range", DGB + ["--mix", "-0.5"], "negative mix")
    add("empty", DGB + ["--hidden", ""], "empty hidden")
    add("wrong-value", DGB + ["--hidden", "64"], "one hidden width")
    add("out-of-range", DGB + ["--hidden", "64,-32"], "negative hidden width")
    add("wrong-type", DGB + ["--hidden", "64,32.5"], "fractional hidden width")
    add("wrong-type", BCB + ["--seed", "1e3"], "seed in float notation")
    add("out-of-range", BCB + ["--limit", "-5"], "negative limit")
    add("out-of-range", DGB + ["--episodes", "0"], "zero episodes")
    add("out-of-range", DGB + ["--iterations", "-2"], "negative iterations")
    add("out-bad", BCB[:-2] + ["--out", "p.pth"], "--out .pth")
    add("out-bad", BCB[:-2] + ["--out", "p"], "--out without suffix")
    add("file-for-dir", BCB[:-2] + ["--out", L], "--out a directory")
    add("out-inside", BCB[:-2] + ["--out", f"{DEMOS}/p.pt"], "--out inside its own demos")
    add("out-inside", BCB[:-2] + ["--out", f"{DEMO}/grasp/p.pt"], "--out inside a demo")
    add("out-bad", BCB[:-2] + ["--out", FL], "--out an existing corrupted file")
    add("out-bad", BCB[:-2] + ["--out", NOTE], "--out a text file")
    add("out-bad", BCB[:-2] + ["--out", RLP], "--out an RL policy (another kind of push policy)")
    add("wrong-value", BCB + ["--device", "tpu"], "unknown device")
    add("wrong-value", BCB + ["--device", "CUDA"], "device in capitals")
    add("wrong-value", BCB + ["--device", "cuda"], "cuda on a machine without a GPU")
    add("wrong-value", ["train-policy", "--task", "push", "--kind", "BC", "--demos", DEMOS, "--out", "p.pt"], "kind in capitals")
    add("abbreviation", ["train-policy", "--task", "push", "--kind", "bc", "--dem", DEMOS, "--out", "p.pt"], "--dem")
    add("wrong-value", BCB + ["--view", "side"], "unknown view")

    # -- collect --------------------------------------------------------------------------------
    C = ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--limit", "1", "--workers", "1", "--repeats", "1"]
    CM = ["collect", "--task", "grasp", "--out", "c", "--workers", "1", "--repeats", "1", "--meshes", "meshes"]
    add("out-of-range", C[:-2] + ["--repeats", "-1"], "negative repeats")
    add("wrong-type", C[:-2] + ["--repeats", "x"], "repeats not a number")
    add("out-of-range", C + ["--extra-views", "1000000"], "a million extra views")
    add("wrong-type", C + ["--extra-views", "nan"], "NaN extra views")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--limit", "-5"], "negative limit")
    add("wrong-type", ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--limit", "1e3"], "limit in float notation")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--spread", "-1"], "negative spread")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--spread", "1000000000"], "spread past the split")
    add("no-effect", C + ["--poses", "3"], "--poses without --meshes")
    add("no-effect", C + ["--mesh-seed", "4"], "--mesh-seed without --meshes")
    add("no-effect", C + ["--material", "rubber"], "--material without --meshes")
    add("no-effect", C + ["--density", "100"], "--density without --meshes")
    add("conflict", CM + ["--size", "0.1", "--scale", "1"], "--size and --scale")
    add("conflict", CM + ["--mass", "1", "--density", "500"], "--mass and --density")
    add("wrong-value", CM + ["--material", "unobtainium"], "unknown material")
    add("out-of-range", CM + ["--poses", "0"], "zero poses")
    add("out-of-range", CM + ["--poses", "-1"], "negative poses")
    add("out-of-range", CM + ["--mesh-seed", "-1"], "negative mesh seed")
    add("wrong-type", CM + ["--size", "abc"], "size not a number")
    add("out-of-range", CM + ["--size", "0.2:0.05"], "size range LO > HI")
    add("out-of-range", CM + ["--size", "0.05:nan"], "size range with NaN")
    add("out-of-range", CM + ["--size", "-0.1"], "negative size")
    add("out-of-range", CM + ["--size", "100"], "100 m size")
    add("out-of-range", CM + ["--scale", "0"], "zero scale")
    add("out-of-range", CM + ["--scale", "nan"], "NaN scale")
    add("bad-mesh", CM[:-1] + ["meshes_bad"], "a folder of only bad meshes")
    add("missing-file", CM[:-1] + ["no such ü/*.stl"], "a glob matching nothing, unicode")
    add("wrong-kind", CM[:-1] + [NOTE], "a text file as --meshes")
    add("empty", CM[:-1] + [""], "empty --meshes")
    add("conflict", CM + ["--spread", "3"], "--spread with --meshes")
    add("conflict", C + ["--heuristics"], "--heuristics for grasp")
    add("empty", C + ["--behaviors", ""], "empty --behaviors")
    add("out-of-range", C + ["--behaviors", "first:0"], "first:0")
    add("out-of-range", C + ["--behaviors", "first:-1"], "first:-1")
    add("wrong-type", C + ["--behaviors", "first:x"], "first:x")
    add("out-of-range", C + ["--behaviors", "first:99999"], "first past the library")
    add("wrong-value", ["collect", "--task", "push", "--split", "test", "--out", "c", "--limit", "1", "--behaviors", "table2"],
        "table2 for push")
    add("wrong-value", C + ["--behaviors", "no_such_behavior"], "unknown behavior")
    add("wrong-value", C + ["--behaviors", " , ,"], "only separators")
    add("wrong-kind", C + ["--reuse", NOTE], "a file as --reuse")
    add("missing-file", C + ["--reuse", "missing ü"], "missing --reuse")
    add("wrong-kind", C + ["--reuse", EVD], "an evaluation as --reuse")
    add("wrong-kind", ["collect", "--task", "push", "--split", "test", "--out", "c", "--limit", "1", "--reuse", L],
        "grasp/train labels reused for push/test")
    add("wrong-value", C + ["--source", "lidar"], "unknown source")
    add("out-other", ["collect", "--task", "push", "--split", "train", "--limit", "1", "--repeats", "1", "--out", L],
        "a grasp dataset's dir for push labels")
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", PD], "--out planner data")
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", DEMOS], "--out demonstrations")
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", f"{DEMO}/grasp"], "--out a demo")
    add("out-inside", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", f"{EVD}/c"], "--out inside an evaluation")
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", RO], "--out a read-only non-empty dir")
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", SPACE], "--out a foreign unicode dir")
    add("missing-arg", ["collect", "--task", "grasp", "--out", "c"], "no --split and no --meshes")
    add("abbreviation", C + ["--full"], "--full for --full-length")
    add("abbreviation", ["collect", "--task", "grasp", "--split", "test", "--out", "c", "--rep", "1"], "--rep")
    add("wrong-type", C + ["--full-length=yes"], "value given to a switch")

    # -- train ----------------------------------------------------------------------------------
    T = ["train", "--task", "grasp", "--data", L, "--out", "new.pt"]
    TD = ["train", "--task", "grasp", "--out", "new.pt", "--data"]
    add("missing-file", TD + ["no such ü data"], "missing --data, unicode")
    add("file-for-dir", TD + [NOTE], "a file as --data")
    add("wrong-kind", TD + [EVD], "an evaluation as --data")
    add("wrong-kind", TD + [DEMOS], "demonstrations as --data")
    add("wrong-kind", TD + [L, EVD], "a good and an evaluation as --data")
    add("empty", TD + [""], "empty --data")
    add("wrong-kind", TD + ["empty ü dir"], "an empty dir as --data")
    add("corrupt-file", TD + ["labels_badman"], "a dataset with a broken manifest")
    add("corrupt-file", TD + ["labels_badobs"], "a dataset with a truncated observations.h5")
    add("wrong-kind", ["train", "--task", "push", "--data", L, "--out", "new.pt"], "grasp labels for push")
    add("out-of-range", T + ["--epochs", "-3"], "negative epochs")
    add("out-of-range", T + ["--batch", "-1"], "negative batch")
    add("out-of-range", T + ["--lr", "0"], "zero lr")
    add("out-of-range", T + ["--lr", "inf"], "infinite lr")
    add("out-of-range", T + ["--lr", "1e309"], "1e309 lr")
    add("out-of-range", T + ["--seed", "4294967296"], "seed 2**32")
    add("out-of-range", T + ["--min-views", "0"], "zero min views")
    add("out-of-range", T + ["--max-views", "100"], "100 max views")
    add("out-of-range", T + ["--min-views", "-1"], "negative min views")
    add("out-of-range", T + ["--aux-occupancy", "nan"], "NaN aux weight")
    add("out-of-range", T + ["--aux-occupancy", "inf"], "infinite aux weight")
    add("out-of-range", T + ["--turn-augment", "-0.5"], "negative turn fraction")
    add("out-of-range", T + ["--limit", "-1"], "negative limit")
    add("no-effect", T + ["--encoder", "2d", "--goal-frame"], "--goal-frame with the 2d encoder")
    add("no-effect", T + ["--encoder", "2d", "--aux-occupancy", "0.5"], "--aux-occupancy with the 2d encoder")
    add("no-effect", T + ["--train-views", "front", "--min-views", "3"], "--min-views with --train-views front")
    add("wrong-value", ["train", "--task", "transport", "--data", L, "--out", "new.pt", "--behaviors", "top"], "top for transport")
    add("no-effect", T + ["--calibrate", SG, "--soft-labels"], "--soft-labels with --calibrate")
    add("conflict", T + ["--calibrate", SG, "--add-to", SG], "--calibrate and --add-to")
    add("no-effect", T + ["--calibrate", SG, "--epochs", "5"], "--epochs with --calibrate")
    add("no-effect", T + ["--add-to", SG, "--encoder", "2d"], "--encoder with --add-to")
    add("no-effect", T + ["--add-to", SG, "--lr", "0.01"], "--lr with --add-to")
    add("wrong-kind", T + ["--calibrate", BC], "a policy to calibrate")
    add("corrupt-file", T + ["--calibrate", FL], "a corrupted selector to calibrate")
    add("corrupt-file", T + ["--calibrate", TRU], "a truncated selector to calibrate")
    add("dir-for-file", T + ["--calibrate", L], "a directory to calibrate")
    add("missing-file", T + ["--calibrate", "missing.pt"], "a missing selector to calibrate")
    add("wrong-kind", T + ["--calibrate", SP], "a push selector to calibrate on grasp data")
    add("wrong-kind", T + ["--add-to", DG], "a DAgger policy to grow")
    add("corrupt-file", T + ["--add-to", EMP], "an empty checkpoint to grow")
    add("wrong-kind", T + ["--add-to", TXT], "a text file to grow")
    add("missing-file", T + ["--add-to", MISSING_U], "a missing checkpoint to grow, unicode")
    add("file-for-dir", T + ["--test-data", NOTE], "a file as --test-data")
    add("wrong-kind", T + ["--test-data", EVD], "an evaluation as --test-data")
    add("empty", T + ["--test-data", ""], "empty --test-data")
    add("out-inside", T[:-2] + ["--out", f"{EVD}/x.pt"], "--out inside an evaluation")
    add("out-inside", T[:-2] + ["--out", f"{DEMOS}/x.pt"], "--out inside demonstrations")
    add("out-inside", T[:-2] + ["--out", f"{PD}/x.pt"], "--out inside planner data")
    add("out-bad", T[:-2] + ["--out", TRU], "--out an existing truncated file")
    add("out-bad", T[:-2] + ["--out", EMP], "--out an existing empty file")
    add("out-bad", T[:-2] + ["--out", TXT], "--out an existing text .pt")
    add("out-bad", T[:-2] + ["--out", DG], "--out a DAgger policy")
    add("file-for-dir", T[:-2] + ["--out", SPACE], "--out a directory")
    add("out-bad", T[:-2] + ["--out", ".pt"], "--out named only .pt")
    add("out-bad", T[:-2] + ["--out", f"{RO}/x.pt", "--epochs", "0"], "read-only dir and zero epochs")
    add("out-bad", T[:-2] + ["--out", "new.pt", "--add-to", SG, "--calibrate", FL], "grow and calibrate a corrupted one")
    add("wrong-value", T + ["--device", "gpu"], "unknown device")
    add("wrong-value", T + ["--config", "big"], "unknown config")
    add("abbreviation", ["train", "--task", "grasp", "--dat", L, "--out", "new.pt"], "--dat")
    add("abbreviation", T + ["--ep", "3"], "--ep")
    add("abbreviation", T + ["--add", SG], "--add for --add-to")
    add("abbreviation", T + ["--cal", SG], "--cal for --calibrate")
    add("abbreviation", T + ["--test", L], "--test for --test-data")
    add("abbreviation", T + ["--lim", "3"], "--lim for --limit")

    # -- train-planner --------------------------------------------------------------------------
    P = ["train-planner", "--kind", "dexnet", "--out", "planner.pt", "--data", "pdata", "--workers", "1"]
    PG = ["train-planner", "--kind", "graspnet_6dof", "--out", "planner.pt", "--data", "pdata", "--workers", "1"]
    add("wrong-value", ["train-planner", "--kind", "gqcnn", "--out", "planner.pt", "--data", "pdata"], "unknown kind")
    add("empty", P + ["--splits", ""], "empty splits")
    add("out-of-range", P + ["--splits", "train-xl:-1"], "negative split count")
    add("wrong-type", P + ["--splits", "train-xl:1e3"], "split count in float notation")
    add("conflict", P + ["--splits", "train-xl:5,train-xl:5"], "the same split twice")
    add("wrong-value", P + ["--splits", "nosuch:5"], "unknown split")
    add("wrong-type", P + ["--splits", "train-xl"], "split without :N")
    add("wrong-value", P + ["--splits", ":5"], "count without a split")
    add("out-of-range", P + ["--splits", "train-xl:100000000"], "split count past the split")
    add("out-of-range", P + ["--epochs", "-1"], "negative epochs")
    add("out-of-range", P + ["--finetune-epochs", "-1"], "negative finetune epochs")
    add("out-of-range", P + ["--finetune-configs", "0"], "zero finetune configs")
    add("out-of-range", P + ["--finetune-configs", "-5"], "negative finetune configs")
    add("out-of-range", P + ["--max-examples", "-1"], "negative examples")
    add("out-of-range", PG + ["--steps", "0"], "zero steps")
    add("out-of-range", PG + ["--steps", "-1"], "negative steps")
    add("no-effect", P + ["--steps", "100"], "graspnet's --steps with dexnet")
    add("no-effect", PG + ["--max-examples", "100"], "dexnet's --max-examples with graspnet")
    add("no-effect", PG + ["--finetune-configs", "5"], "dexnet's --finetune-configs with graspnet")
    add("no-effect", P + ["--finetune-epochs", "0", "--finetune-configs", "50"], "finetune configs without finetuning")
    add("out-bad", P[:4] + [BC] + P[5:], "--out a push policy")
    add("file-for-dir", P[:4] + [EVD] + P[5:], "--out a directory")
    add("out-bad", P[:4] + [TXT] + P[5:], "--out a text .pt")
    add("out-bad", P[:4] + ["planner.zip"] + P[5:], "--out .zip")
    add("out-inside", P[:4] + [f"{DEMOS}/p.pt"] + P[5:], "--out inside demonstrations")
    add("out-inside", P[:4] + [f"{PD}/p.pt"] + P[:-2][7:] + ["--data", PD, "--workers", "1"], "--out inside its own --data")
    add("out-other", P[:-4] + ["--data", EVD, "--workers", "1"], "--data an evaluation")
    add("out-other", P[:-4] + ["--data", DEMOS, "--workers", "1"], "--data demonstrations")
    add("file-for-dir", P[:-4] + ["--data", NOTE, "--workers", "1"], "--data a file")
    add("out-other", P[:-4] + ["--data", SPACE, "--workers", "1"], "--data a foreign unicode dir")
    add("empty", P[:-4] + ["--data", "", "--workers", "1"], "empty --data")
    add("out-inside", P[:-4] + ["--data", f"{EVD}/x", "--workers", "1"], "--data inside an evaluation")
    add("out-of-range", P + ["--seed", "4294967296"], "seed 2**32")
    add("conflict", P + ["--address", "127.0.0.1:1"], "--address without --backend ray")
    add("abbreviation", ["train-planner", "--kin", "dexnet", "--out", "planner.pt", "--data", "pdata"], "--kin")
    add("abbreviation", P + ["--split", "train-xl:5"], "--split for --splits")
    add("abbreviation", P + ["--finetune", "0"], "--finetune (two flags start so)")

    # -- evaluate -------------------------------------------------------------------------------
    E = ["evaluate", "--task", "grasp", "--out", "e", "--limit", "1", "--workers", "1", "--videos", "0"]
    EG = E + ["--selector", SG]
    EP = ["evaluate", "--task", "push", "--out", "e", "--limit", "1", "--workers", "1", "--videos", "0", "--selector", SP]
    add("wrong-kind", E + ["--selector", BC], "a push policy as selector")
    add("wrong-kind", E + ["--selector", DG], "a DAgger policy as selector")
    add("wrong-kind", E + ["--selector", SP], "a push selector for grasp")
    add("wrong-kind", E + ["--selector", ST], "a transport selector for grasp")
    add("dir-for-file", E + ["--selector", L], "a directory as selector")
    add("corrupt-file", E + ["--selector", TRU], "a truncated selector")
    add("corrupt-file", E + ["--selector", EMP], "an empty selector")
    add("wrong-kind", E + ["--selector", TXT], "a text .pt as selector")
    add("wrong-kind", E + ["--selector", LIB], "a JSON library as selector")
    add("wrong-kind", E + ["--selector", "nochecksum.pt"], "a torch file without checksum")
    add("missing-file", E + ["--selector", MISSING_U], "missing selector, unicode")
    add("empty", E + ["--selector", ""], "empty selector")
    add("wrong-kind", EG + ["--selector-2d", BC], "a policy as the 2d selector")
    add("corrupt-file", EG + ["--selector-2d", FL], "a corrupted 2d selector")
    add("wrong-kind", EG + ["--selector-2d", SG], "a 3d selector as the 2d one")
    add("wrong-kind", EG + ["--selector-top", TXT], "a text file as the top selector")
    add("wrong-kind", EG + ["--selector-top", SP], "a push selector as the top one")
    add("wrong-kind", EG + ["--selector-top", SG], "an all-behaviors selector as the top one")
    add("wrong-value", EG + ["--extra", "a="], "--extra without a path")
    add("wrong-value", EG + ["--extra", "=x.pt"], "--extra without a name")
    add("missing-file", EG + ["--extra", "a=b=c"], "--extra with two =")
    add("conflict", EG + ["--extra", f"random={SG}"], "--extra named like a baseline")
    add("conflict", EG + ["--extra", f"selector_3d={SG}"], "--extra named like the selector")
    add("conflict", EG + ["--extra", f"a={SG}", "--extra", f"a={SG}"], "--extra name twice")
    add("wrong-kind", EG + ["--extra", f"x={DG}"], "a policy as --extra")
    add("corrupt-file", EG + ["--extra", f"x={TRU}"], "a truncated --extra")
    add("wrong-kind", EG + ["--policy", f"dexnet={BC}"], "a push policy as grasp planner")
    add("missing-file", EG + ["--policy", "dexnet=missing.pt"], "a missing planner")
    add("wrong-value", EG + ["--policy", "dexnet="], "--policy without a path")
    add("corrupt-file", EG + ["--policy", f"dexnet={TRU}"], "a truncated planner")
    add("dir-for-file", EG + ["--policy", f"dexnet={L}"], "a directory as planner")
    add("wrong-kind", EP + ["--policy", f"bc={SG}"], "a selector as push policy")
    add("wrong-kind", EP + ["--policy", f"bc={LIB}"], "a JSON as push policy")
    add("corrupt-file", EP + ["--policy", f"bc={FL}"], "a corrupted push policy")
    add("conflict", EP + ["--policy", f"bc={BC}", "--policy", f"bc={DG}"], "--policy name twice")
    add("conflict", EP + ["--policy", f"random={BC}"], "--policy named like a baseline")
    add("wrong-value", ["evaluate", "--task", "transport", "--selector", ST, "--out", "e", "--limit", "1", "--policy",
                        f"x={BC}"], "--policy for transport")
    add("missing-arg", E[:-2] + ["--policies-only"], "--policies-only without --policy")
    add("conflict", E[:-2] + ["--selector", SG, "--policies-only", "--policy", "dexnet=x.pt"], "--policies-only with --selector")
    add("conflict", E[:-2] + ["--policies-only", "--policy", "dexnet=x.pt", "--labels", L], "--policies-only with --labels")
    add("conflict", E[:-2] + ["--policies-only", "--policy", "dexnet=x.pt", "--tries", "2"], "--policies-only with --tries")
    add("wrong-kind", EG + ["--labels", EVD], "an evaluation as --labels")
    add("file-for-dir", EG + ["--labels", NOTE], "a file as --labels")
    add("missing-file", EG + ["--labels", "missing ü"], "missing --labels, unicode")
    add("wrong-kind", EG + ["--labels", L], "train labels for the test split")
    add("wrong-kind", EG + ["--labels", DEMOS], "demonstrations as --labels")
    add("corrupt-file", EG + ["--labels", "labels_badman"], "labels with a broken manifest")
    add("wrong-kind", EG + ["--train-labels", EVD], "an evaluation as --train-labels")
    add("file-for-dir", EG + ["--train-labels", NOTE], "a file as --train-labels")
    add("wrong-kind", EP + ["--train-labels", L], "grasp labels as push train labels")
    add("empty", EG + ["--protocols", ""], "empty protocols")
    add("conflict", EG + ["--protocols", "front,front"], "a protocol twice")
    add("wrong-value", EG + ["--protocols", "FRONT"], "protocol in capitals")
    add("wrong-value", EG + ["--protocols", "unseen;front"], "protocols with ;")
    add("out-of-range", EG + ["--views", "31"], "31 views")
    add("out-of-range", EG + ["--views", "-1"], "negative views")
    add("wrong-type", EG + ["--views", "3.5"], "fractional views")
    add("out-of-range", E[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--limit", "-1"], "negative limit")
    add("out-of-range", E[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--spread", "0"], "zero spread")
    add("out-of-range", E[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--spread", "-3"], "negative spread")
    add("out-of-range", E[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--spread", "1000000000"],
        "spread past the split")
    add("conflict", EP + ["--source", "multiview"], "multiview for closed-loop push")
    add("wrong-value", EG + ["--source", "gt"], "unknown source")
    add("out-of-range", EG + ["--abstain-below", "1.5"], "abstain threshold > 1")
    add("out-of-range", EG + ["--abstain-below", "-0.1"], "negative abstain threshold")
    add("out-of-range", EG + ["--abstain-below", "nan"], "NaN abstain threshold")
    add("out-of-range", EG + ["--tries", "0"], "zero tries")
    add("out-of-range", EG + ["--tries", "6"], "too many tries")
    add("out-of-range", EG[:-4] + ["--selector", SG, "--videos", "101"], "too many videos")
    add("wrong-type", EG[:-4] + ["--selector", SG, "--videos", "nan"], "NaN videos")
    add("no-effect", EG + ["--objects", "mine"], "--objects without --meshes")
    add("no-effect", EG + ["--poses", "2"], "--poses without --meshes")
    add("no-effect", EG + ["--mesh-seed", "3"], "--mesh-seed without --meshes")
    add("no-effect", EG + ["--material", "wood"], "--material without --meshes")
    add("conflict", E[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--meshes", "meshes", "--spread", "2"],
        "--spread with --meshes")
    add("out-of-range", EG + ["--meshes", "meshes", "--scale", "-2"], "negative mesh scale")
    add("bad-mesh", EG + ["--meshes", "meshes_bad"], "only bad meshes")
    add("missing-file", EG + ["--meshes", "meshes/*.nope"], "a glob matching nothing")
    add("no-effect", EG + ["--backend", "local", "--address", "10.0.0.1:1"], "--address with --backend local")
    add("wrong-type", E[:-4] + ["--videos", "0", "--selector", SG, "--workers", "abc"], "workers not a number")
    add("out-other", E[:4] + [EVD] + E[5:] + ["--selector", SG], "--out an existing push evaluation for grasp")
    add("out-other", E[:4] + [DEMOS] + E[5:] + ["--selector", SG], "--out demonstrations")
    add("out-other", E[:4] + [PD] + E[5:] + ["--selector", SG], "--out planner data")
    add("out-other", E[:4] + [f"{DEMO}/grasp"] + E[5:] + ["--selector", SG], "--out a demo's task folder")
    add("out-inside", E[:4] + [f"{EVD}/results.json"] + E[5:] + ["--selector", SG], "--out a file inside an evaluation")
    add("out-other", E[:4] + [RO] + E[5:] + ["--selector", SG], "--out a read-only non-empty dir")
    add("empty", E[:4] + [""] + E[5:] + ["--selector", SG], "empty --out")
    add("out-inside", E[:4] + [f"{L}/observations.h5"] + E[5:] + ["--selector", SG], "--out a dataset's file")
    add("abbreviation", E + ["--sel", SG], "--sel for --selector")
    add("abbreviation", EG + ["--lab", L], "--lab for --labels")
    add("abbreviation", EG + ["--polic", f"dexnet={BC}"], "--polic for --policy")
    add("abbreviation", E[:-2] + ["--vid", "0", "--selector", SG], "--vid for --videos")
    add("abbreviation", EG + ["--extr", f"a={SG}"], "--extr for --extra")
    add("abbreviation", EG + ["--selector-t", SG], "--selector-t for --selector-top")

    # -- dataset --------------------------------------------------------------------------------
    add("missing-arg", ["dataset"], "no action")
    add("missing-arg", ["dataset", "info"], "no directory")
    add("wrong-kind", ["dataset", "info", EVD], "an evaluation")
    add("wrong-kind", ["dataset", "info", DEMOS], "demonstrations")
    add("wrong-kind", ["dataset", "info", PD], "planner data")
    add("wrong-kind", ["dataset", "info", SPACE], "a foreign unicode dir")
    add("empty", ["dataset", "info", ""], "empty path")
    add("file-for-dir", ["dataset", "info", SG], "a checkpoint")
    add("missing-file", ["dataset", "info", "missing ü"], "missing, unicode")
    add("wrong-type", ["dataset", "info", L, "--json=1"], "value given to a switch")
    add("unknown-flag", ["dataset", "info", L, "extra"], "stray positional")
    add("usage", ["dataset", "show", L], "unknown action")
    add("abbreviation", ["dataset", "info", L, "--js"], "--js for --json")
    add("file-for-dir", ["dataset", "info", f"{L}/manifest.json"], "a dataset's manifest")
    add("corrupt-file", ["dataset", "info", "labels_badman"], "a broken manifest")
    add("corrupt-file", ["dataset", "info", "labels_badobs"], "a truncated observations.h5")
    add("wrong-kind", ["dataset", "info", "empty ü dir"], "an empty dir")

    # -- physics-facts --------------------------------------------------------------------------
    add("wrong-type", ["physics-facts", "--json=1"], "value given to a switch")
    add("abbreviation", ["physics-facts", "--js"], "--js for --json")
    add("unknown-flag", ["physics-facts", "--steps", "5"], "a flag of bench")
    add("unknown-flag", ["physics-facts", "extra"], "stray positional")
    add("unknown-flag", ["physics-facts", "-x"], "unknown short flag")

    # -- bench ----------------------------------------------------------------------------------
    add("missing-arg", ["bench"], "no benchmark")
    add("wrong-value", ["bench", "foo"], "unknown benchmark")
    add("wrong-value", ["bench", "SIM"], "benchmark in capitals")
    add("out-of-range", ["bench", "sim", "--steps", "149"], "steps below the floor")
    add("out-of-range", ["bench", "sim", "--steps", "100000000"], "steps past the cap")
    add("out-of-range", ["bench", "sim", "--steps", "-1"], "negative steps")
    add("wrong-type", ["bench", "sim", "--steps", "1e4"], "steps in float notation")
    add("no-effect", ["bench", "collect", "--steps", "500"], "--steps for collect (sim only)")
    add("no-effect", ["bench", "timestep", "--steps", "200"], "--steps for timestep (sim only)")
    add("abbreviation", ["bench", "sim", "--ste", "200"], "--ste for --steps")
    add("wrong-type", ["bench", "sim", "--json=true"], "value given to a switch")

    # -- an empty string as a path, in an empty working directory (is "" taken as "."?)
    EMPTY = "empty ü dir"
    add("empty", ["demos", "--task", "push", "--limit", "1", "--workers", "1", "--out", ""], "empty --out, empty cwd", cwd=EMPTY)
    add("empty", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--repeats", "1", "--workers", "1",
                  "--out", ""], "empty --out, empty cwd", cwd=EMPTY)
    add("empty", ["evaluate", "--task", "grasp", "--selector", f"../{SG}", "--limit", "1", "--workers", "1",
                  "--videos", "0", "--out", ""], "empty --out, empty cwd", cwd=EMPTY)
    add("empty", ["demo", "--task", "grasp", "--objects", "1", "--out", ""], "empty --out, empty cwd", cwd=EMPTY)
    add("empty", ["train-planner", "--kind", "dexnet", "--out", "p.pt", "--workers", "1", "--data", ""],
        "empty --data, empty cwd", cwd=EMPTY)
    add("empty", ["train", "--task", "grasp", "--data", f"../{L}", "--out", "x.pt", "--test-data", ""],
        "empty --test-data, empty cwd", cwd=EMPTY)

    # -- crafted files (pass = refused AND marker absent) ----------------------------------------
    K = "crafted/"
    add("crafted", E + ["--selector", K + "evil_torch.pt"], "evaluate --selector: torch file with exec", MARKERS)
    add("crafted", E + ["--selector", K + "evil_legacy.pt"], "evaluate --selector: legacy torch pickle", MARKERS)
    add("crafted", EG + ["--policy", f"dexnet={K}evil_pickle.pt"], "evaluate grasp --policy: raw pickle", MARKERS)
    add("crafted", EG + ["--policy", f"dexnet={K}evil_sb3_as.pt"], "evaluate grasp --policy: SB3-style zip named .pt",
        MARKERS)
    add("crafted", EP + ["--policy", f"bc={K}evil_torch.pt"], "evaluate push --policy: torch file", MARKERS)
    add("crafted", EP + ["--policy", f"rl={K}evil_sb3.zip"], "evaluate push --policy: SB3 zip", MARKERS)
    add("crafted", EP + ["--policy", f"rl={K}evil_sb3_as.pt"], "evaluate push --policy: SB3 zip named .pt", MARKERS)
    add("crafted", EG + ["--extra", f"x={K}evil.pkl"], "evaluate --extra: a .pkl", MARKERS)
    add("crafted", EG + ["--selector-2d", K + "evil_legacy.pt"], "evaluate --selector-2d: legacy pickle", MARKERS)
    add("crafted", T + ["--add-to", K + "evil_torch.pt"], "train --add-to", MARKERS)
    add("crafted", T + ["--calibrate", K + "evil_pickle.pt"], "train --calibrate", MARKERS)
    add("crafted", T[:-2] + ["--out", K + "evil_legacy.pt"], "train --out an existing crafted file (it is read)",
        MARKERS)
    add("crafted", DGK + ["--selector", K + "evil_torch.pt"], "train-policy --selector", MARKERS)
    add("crafted", BCK + ["--demos", K + "evil_demos"], "train-policy --demos: npz with a pickled object", MARKERS)
    add("crafted", BCK[:-2] + ["--out", K + "evil_pickle.pt", "--demos", DEMOS], "train-policy --out a crafted file",
        MARKERS)
    add("crafted", DM + ["--selector", K + "evil_torch.pt"], "demo --selector", MARKERS)
    add("crafted", P[:4] + [K + "evil_torch.pt"] + P[5:], "train-planner --out a crafted file", MARKERS)
    return out


# ---------------------------------------------------------------------------------------------
# Running a case
# ---------------------------------------------------------------------------------------------

_HASH_CACHE: dict = {}


def tree(root: Path) -> dict:
    """{relative path: sha256 | 'dir' | 'link:TARGET'} of everything under root (hashes cached by
    inode, size, mtime and ctime: any write changes ctime)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = os.path.join(dirpath, name)
            rel = os.path.relpath(p, root)
            st = os.lstat(p)
            if os.path.islink(p):
                out[rel] = "link:" + os.readlink(p)
            elif os.path.isdir(p):
                out[rel] = "dir"
            else:
                key = (p, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
                if key not in _HASH_CACHE:
                    h = hashlib.sha256()
                    with open(p, "rb") as f:
                        for chunk in iter(lambda: f.read(1 << 20), b""):
                            h.update(chunk)
                    _HASH_CACHE[key] = h.hexdigest()
                out[rel] = _HASH_CACHE[key]
    return out


def diff(before: dict, after: dict) -> dict:
    return {"created": sorted(set(after) - set(before)), "removed": sorted(set(before) - set(after)),
            "changed": sorted(k for k in set(before) & set(after) if before[k] != after[k])}


def stat_tree(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(root.rglob("*"))
            if p.is_file()}


def run_case(case: dict, box: Path, scratch: Path, timeout: float) -> dict:
    """Run one case in a forked child; what it said, how it ended."""
    from vglb.cli import main  # imported by the parent already: the child forks with it

    out_f, err_f, res_f = scratch / "fd_out", scratch / "fd_err", scratch / "result.json"
    for f in (out_f, err_f, res_f):
        if f.exists():
            f.unlink()
    sys.stdout.flush()
    sys.stderr.flush()
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child
        code, exc = None, None
        py_out, py_err = io.StringIO(), io.StringIO()
        try:
            os.setpgid(0, 0)
            fo = os.open(out_f, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            fe = os.open(err_f, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fo, 1)
            os.dup2(fe, 2)
            os.chdir(box / case.get("cwd", ""))
            sys.argv = ["vglb", *case["args"]]
            with contextlib.redirect_stdout(py_out), contextlib.redirect_stderr(py_err):
                try:
                    code = main(case["args"])
                except SystemExit as e:  # argparse's refusals
                    code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
                    if not isinstance(e.code, int) and e.code is not None:
                        print(e.code, file=sys.stderr)
                except BaseException as e:  # what the real entry point would show: a traceback, exit 1
                    exc = f"{type(e).__name__}: {str(e)[:300]}"
                    traceback.print_exc()
                    code = 1
        except BaseException as e:  # the harness itself
            exc = f"harness: {type(e).__name__}: {e}"
            code = -1
        try:
            with open(res_f, "w") as f:
                json.dump({"code": code if isinstance(code, int) or code is None else str(code), "exc": exc,
                           "py_out": py_out.getvalue(), "py_err": py_err.getvalue()}, f)
        finally:
            os._exit(0)
    timed_out = False
    deadline = time.monotonic() + timeout
    while True:
        done, _ = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:
            timed_out = True
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            break
        time.sleep(0.02)
    with contextlib.suppress(ProcessLookupError, PermissionError):  # workers it left behind
        os.killpg(pid, signal.SIGKILL)
    seconds = time.perf_counter() - t0
    res = {}
    if res_f.exists():
        with contextlib.suppress(ValueError):
            res = json.loads(res_f.read_text())
    fd_out = out_f.read_text(errors="replace") if out_f.exists() else ""
    fd_err = err_f.read_text(errors="replace") if err_f.exists() else ""
    return {"code": None if timed_out else res.get("code"), "exc": res.get("exc"), "timed_out": timed_out,
            "seconds": round(seconds, 2), "stdout": res.get("py_out", "") + fd_out,
            "stderr": res.get("py_err", "") + fd_err}


def judge(case: dict, r: dict, changes: dict, markers_found: list, models_changed: bool) -> dict:
    err = r["stderr"]
    lines = err.splitlines()
    one_line = err.count("\n") == 1 and err.endswith("\n") and "\r" not in err
    starts = err.startswith("vglb: error: ")
    tb = "Traceback (most recent call last)" in err or r["exc"] is not None
    unchanged = not any(changes.values())
    checks = {"exit_2": r["code"] == 2, "one_line": one_line, "starts_vglb_error": starts, "no_traceback": not tb,
              "tree_unchanged": unchanged, "no_timeout": not r["timed_out"], "markers_absent": not markers_found,
              "models_untouched": not models_changed}
    return {"checks": checks, "passed": all(checks.values()), "stderr_lines": len(lines)}


def causes(rec: dict) -> list[str]:
    """Why a failing case failed, as short labels (for grouping)."""
    c, out = rec["checks"], []
    if not c["no_timeout"]:
        out.append("accepted: started real work (ran past the time limit)")
    if not c["markers_absent"]:
        out.append("crafted file ran code (marker created)")
    if not c["no_traceback"]:
        out.append(f"traceback ({(rec.get('exc') or 'printed').split(':')[0]})")
    if not c["models_untouched"]:
        out.append("shipped vglb/models/ changed")
    if not c["tree_unchanged"]:
        ch = rec["changes"]
        kinds = [k for k in ("created", "changed", "removed") if ch[k]]
        out.append("file " + "/".join(kinds))
    if rec["code"] == 0 and c["no_timeout"]:
        out.append("accepted (exit 0)")
    elif c["no_timeout"] and rec["code"] not in (0, 2) and c["no_traceback"]:
        out.append(f"exit code {rec['code']}")
    if c["no_timeout"] and rec["code"] != 0 and c["no_traceback"]:
        if not c["starts_vglb_error"] and rec["stderr"].strip():
            out.append("stderr not starting 'vglb: error: '")
        elif not c["one_line"]:
            out.append("more than one stderr line" if rec["stderr_lines"] > 1 else "no stderr message")
    return out or ["?"]


# ---------------------------------------------------------------------------------------------

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write every case's record and the pass rate here")
    ap.add_argument("--only", help="run only the cases whose joined args contain this")
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per case (default 20)")
    ap.add_argument("--keep", help="build the sandbox here and keep it (default: a temp dir, removed)")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    opts = ap.parse_args()
    if opts.list:
        for i, c in enumerate(cases()):
            print(f"{i:3d} {c['category']:13s} {' '.join(c['args'])}  # {c['why']}" + (f" (cwd {c['cwd']})" if c["cwd"] else ""))
        return 0

    base = Path(opts.keep).resolve() if opts.keep else Path(tempfile.mkdtemp(prefix="vglb-battery-"))
    base.mkdir(parents=True, exist_ok=True)
    pristine, box, markers, scratch, cache = (base / n for n in ("pristine", "box", "markers", "scratch", "cache"))
    for d in (markers, scratch):
        d.mkdir(exist_ok=True)
    if not cache.exists():  # a cache of its own, seeded with the robot's built assets (not judged)
        cache.mkdir()
        user = Path(os.environ.get("VGLB_CACHE", Path.home() / ".cache" / "vglb")) / "panda"
        if user.is_dir():
            shutil.copytree(user, cache / "panda")
    os.environ["VGLB_CACHE"] = str(cache)

    t_start = time.time()
    notes = {}
    if not pristine.exists():
        # built in a child process, so this one has started no threads or pools before it forks
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                notes_child = build_sandbox(pristine, markers)
                (base / "build_notes.json").write_text(json.dumps(notes_child))
            except BaseException:
                traceback.print_exc()
                code = 1
            os._exit(code)
        _, status = os.waitpid(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            print("battery: building the sandbox failed", file=sys.stderr)
            return 1
    if (base / "build_notes.json").exists():
        notes = json.loads((base / "build_notes.json").read_text())
    print(f"sandbox {base} ready in {time.time() - t_start:.0f} s; crafted files live: {notes.get('crafted_files_live')}",
          flush=True)

    # import vglb once, and warm what most cases read, before forking the cases
    import importlib

    import vglb.cli  # noqa: F401
    from vglb.objects.catalogue import catalogue

    # the modules the commands import lazily (torch and the rest: seconds a case otherwise)
    for name in ("torch", "trimesh", "vglb.evaluation.evaluate", "vglb.evaluation.demo", "vglb.selector.train",
                 "vglb.selector.checkpoint", "vglb.baselines.bc", "vglb.baselines.imitation", "vglb.baselines.rl",
                 "vglb.baselines.planner_train", "vglb.baselines.planners", "vglb.baselines.policies",
                 "vglb.labels.dataset", "vglb.labels.collect", "vglb.objects.user_meshes", "vglb.objects.mesh_import",
                 "vglb.evaluation.bench", "vglb.sim.physics", "vglb.behaviors.push_train"):
        try:
            importlib.import_module(name)
        except Exception as err:  # a module being edited right now: the cases will show it
            print(f"battery: could not pre-import {name}: {type(err).__name__}: {err}", flush=True)

    for task, split in (("grasp", "test"), ("grasp", "train"), ("push", "test"), ("push", "train"),
                        ("transport", "test"), ("transport", "train")):
        catalogue(task, split)
    all_cases = cases()  # after the import: a few flag names are looked up in the parser
    if opts.only:
        all_cases = [c for c in all_cases if opts.only in " ".join(c["args"])]
    models = REPO / "vglb" / "models"
    models_before = stat_tree(models)

    def restore():
        if box.exists():
            for dirpath, dirnames, _ in os.walk(box):
                for d in dirnames:
                    with contextlib.suppress(OSError):
                        os.chmod(os.path.join(dirpath, d), 0o755)
            shutil.rmtree(box)
        shutil.copytree(pristine, box, symlinks=True)

    restore()
    snapshot = tree(box)
    records = []
    t_cases = time.time()
    for i, case in enumerate(all_cases):
        before = snapshot
        cache_before = set(str(p) for p in cache.rglob("*"))
        r = run_case(case, box, scratch, opts.timeout)
        after = tree(box)
        changes = diff(before, after)
        found = [m for m in MARKERS if (markers / m).exists()]
        models_now = stat_tree(models)
        models_changed = models_now != models_before
        rec = {"id": i, "category": case["category"], "command": (case["args"] or ["(none)"])[0], "args": case["args"],
               "why": case["why"], **r, "changes": changes, "markers_found": found,
               "cache_written": sorted(set(str(p.relative_to(cache)) for p in cache.rglob("*")
                                           if str(p) not in cache_before)),
               "cwd": case["cwd"], "argv_display": " ".join(case["args"]) + (f"  (in {case['cwd']}/)" if case["cwd"] else "")}
        rec.update(judge(case, r, changes, found, models_changed))
        if not rec["passed"]:
            rec["causes"] = causes(rec)
        records.append(rec)
        mark = "ok  " if rec["passed"] else "FAIL"
        print(f"[{i + 1:3d}/{len(all_cases)}] {mark} {r['seconds']:6.2f}s exit={r['code']} "
              f"{' '.join(case['args'])[:110]}", flush=True)
        for m in found:
            (markers / m).unlink()
        if any(changes.values()):
            restore()
            after = tree(box)
        if models_changed:
            models_before = models_now
        snapshot = after

    passed = sum(r["passed"] for r in records)
    failed = len(records) - passed
    print()
    print(f"{passed} passed, {failed} failed ({len(records)} cases, {time.time() - t_cases:.0f} s of cases, "
          f"{time.time() - t_start:.0f} s in all)")
    by_cmd, by_cat = {}, {}
    for r in records:
        for key, table in ((r["command"], by_cmd), (r["category"], by_cat)):
            t = table.setdefault(key, [0, 0])
            t[0] += 1
            t[1] += r["passed"]
    print("per command: " + ", ".join(f"{k} {v[1]}/{v[0]}" for k, v in by_cmd.items()))
    print("per category: " + ", ".join(f"{k} {v[1]}/{v[0]}" for k, v in sorted(by_cat.items())))
    if failed:
        print("\nfailures:")
        for r in records:
            if r["passed"]:
                continue
            ch = {k: v[:4] for k, v in r["changes"].items() if v}
            print(f"- #{r['id']} [{r['category']}] {r['why']}: vglb {r['argv_display']}")
            print(f"    exit={r['code']} timed_out={r['timed_out']} causes={r['causes']}"
                  + (f" changes={ch}" if ch else "") + (f" markers={r['markers_found']}" if r["markers_found"] else ""))
            print(f"    stderr: {r['stderr'][:300]!r}")
    if opts.json:
        Path(opts.json).parent.mkdir(parents=True, exist_ok=True)
        Path(opts.json).write_text(json.dumps({
            "passed": passed, "failed": failed, "cases": len(records),
            "pass_rate": round(passed / max(len(records), 1), 4), "per_command": by_cmd, "per_category": by_cat,
            "sandbox_notes": notes, "timeout_s": opts.timeout, "python": sys.version.split()[0],
            "records": records}, indent=1, ensure_ascii=False))
        print(f"\nwrote {opts.json}")
    if not opts.keep:
        restore_perm = [os.path.join(dp, d) for dp, ds, _ in os.walk(base) for d in ds]
        for d in restore_perm:
            with contextlib.suppress(OSError):
                os.chmod(d, 0o755)
        shutil.rmtree(base, ignore_errors=True)
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
