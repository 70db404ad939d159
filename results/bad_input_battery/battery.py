#!/usr/bin/env python
"""A reproducible battery of bad `vglb` command lines, measured from the outside.

    .venv/bin/python results/bad_input_battery/battery.py [--json results/bad_input_battery/results.json]
        [--only SUBSTRING] [--timeout S] [--keep DIR] [--set default|fresh|holdout] [--list]

Three case sets share the sandbox, the runner and the pass rule. default: the cases issue 44's
findings were found and mended by (results.json, run.log). fresh: new bad inputs written after
those fixes, differing from every default case and from the cases of tests/test_cli_errors.py,
test_cli_flags.py and test_untrusted_files.py, the honest figure (its sandbox adds the inputs of
build_fresh_inputs):

    .venv/bin/python results/bad_input_battery/battery.py --set fresh \
        --json results/bad_input_battery/results_fresh.json | tee results/bad_input_battery/run_fresh.log

holdout: a third set, written after both were used to mend the code and measured once, untouched by
any fix: new values and combinations of the same kinds (every numeric flag of every command, wrong
types, whitespace, missing, wrong-kind, damaged and crafted files, symlinks, 300-byte names, paths
through a file, --out inside another output, repeated flags, ordering traps), differing from every
default and fresh case and from the tests' (its sandbox adds build_fresh_inputs and build_holdout_inputs):

    .venv/bin/python results/bad_input_battery/battery.py --set holdout \
        --json results/bad_input_battery/results_holdout.json | tee results/bad_input_battery/run_holdout.log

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

def _proven_live(loads: dict, markers: Path) -> dict:
    """{name: whether loading it unsafely (loads[name]()) created its marker}, each marker (a file,
    or a folder for os.mkdir payloads) removed again: the proof that a crafted file is live."""
    live = {}
    for name, load in loads.items():
        try:
            load()
        except Exception:
            pass
        marker = markers / name
        live[name] = marker.exists()
        if marker.is_dir():
            marker.rmdir()
        elif marker.exists():
            marker.unlink()
    return live


class _Planted:
    """A crafted object; each subclass's __reduce__ is what unpickling it runs (creating `marker`)."""

    def __init__(self, marker: str):
        self.marker = marker


class _Evil(_Planted):
    """Unpickling it runs exec(code): it creates the marker file."""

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


def build_sandbox(root: Path, markers: Path, fresh: bool = False, holdout: bool = False, final: bool = False) -> dict:
    """Make every input under root (the pristine sandbox); return notes on what was made.
    `fresh`: also the inputs of the fresh case set (build_fresh_inputs); `holdout`: and those of the
    holdout set (build_holdout_inputs, after build_fresh_inputs: it uses them)."""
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
    loads = {"torch_pt": lambda: torch.load(c / "evil_torch.pt", weights_only=False),
             "legacy_pt": lambda: torch.load(c / "evil_legacy.pt", weights_only=False),
             "pickle_pt": lambda: pickle.loads((c / "evil_pickle.pt").read_bytes()),
             "pkl": lambda: pickle.loads((c / "evil.pkl").read_bytes()),
             "sb3_zip": lambda: torch.load(io.BytesIO(zipfile.ZipFile(c / "evil_sb3.zip").read("policy.pth")),
                                           weights_only=False),
             "npz": lambda: np.load(c / "evil_demos" / "0123456789abcdef.npz", allow_pickle=True)["inputs"]}
    live = _proven_live(loads, markers)
    notes["crafted_files_live"] = live
    if fresh:
        notes.update(build_fresh_inputs(root, markers))
    if holdout:
        notes.update(build_holdout_inputs(root, markers))
    if final:  # after the holdout inputs: it uses them
        notes.update(build_final_inputs(root, markers))
    os.chmod(root / RO, 0o555)
    return notes


# ---------------------------------------------------------------------------------------------
# The fresh set's own inputs (built only for --set fresh, beside the ones above)
# ---------------------------------------------------------------------------------------------

class _EvilOpen(_Planted):
    """Unpickling it calls open(marker, 'w'): the marker is created, no exec needed."""

    def __reduce__(self):
        return (open, (self.marker, "w"))


class _EvilSystem(_Planted):
    """Unpickling it runs a shell command that creates the marker."""

    def __reduce__(self):
        import shlex

        return (os.system, (f"touch {shlex.quote(self.marker)}",))


class _EvilEval(_Planted):
    """Unpickling it evaluates an expression that writes the marker."""

    def __reduce__(self):
        return (eval, (f"__import__('pathlib').Path({self.marker!r}).write_text('pwned')",))


FRESH_MARKERS = ("open_p2", "open_p2_pt", "system_legacy", "sum_pt", "policy_pt", "planner_pt", "rl_pt", "pth",
                 "stl", "sb3_data", "demo_raw", "demo_meta", "pd_raw", "pd_obj", "ckpt_eval")
PLANNER_CONFIG_SPLIT = "train-xl"  # the fresh planner-data dirs hold the first config of this split


def build_fresh_inputs(root: Path, markers: Path) -> dict:
    """The fresh set's inputs under root: symlinks, more broken checkpoints, damaged label datasets,
    evaluations and demonstrations, more bad meshes, directories named like files, and crafted files
    of other kinds (other pickle protocols and callables, vglb-looking payloads with a checksum key,
    an SB3 zip whose JSON carries a live pickle, pickles named .npz/.stl/.pth, object arrays in a
    demo's meta and in planner data). Returns notes: which crafted files are live."""
    import base64
    import gzip
    import pickle
    import zipfile

    import numpy as np
    import torch

    from vglb.baselines.gqcnn import PLANNER_FORMAT
    from vglb.baselines.policies import POLICY_FORMAT
    from vglb.baselines.rl import RL_FORMAT
    from vglb.objects.catalogue import catalogue
    from vglb.paths import CHECKSUM, write_checkpoint
    from vglb.selector.checkpoint import CHECKPOINT_FORMAT

    notes = {}
    m = lambda name: str(markers / name)  # noqa: E731
    # symlinks: to other commands' outputs, to itself, to nowhere
    os.symlink(EVD, root / "sym_eval")
    os.symlink(DEMOS, root / "sym_demos")
    os.symlink("sym_loop", root / "sym_loop")
    os.symlink("nowhere/at/all", root / "sym_dangling")
    # broken checkpoints of new kinds
    sel = (root / SG).read_bytes()
    (root / "zeros.pt").write_bytes(bytes(4096))
    (root / "tailcut.pt").write_bytes(sel[:-64])  # the zip's central directory gone
    (root / "headbad.pt").write_bytes(b"PK\x00\x00" + sel[4:])  # the zip's first signature broken
    payload = torch.load(root / SG, map_location="cpu", weights_only=True)
    tensor_key = next(k for k, v in payload["state_dict"].items() if isinstance(v, torch.Tensor) and v.numel())
    payload["state_dict"][tensor_key] = payload["state_dict"][tensor_key] + 1.0  # checksum kept: it no longer matches
    torch.save(payload, root / "tampered.pt")
    (root / "gz.pt").write_bytes(gzip.compress(sel))
    (root / "png.pt").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(200))
    shutil.copy(root / LIB, root / "json.pt")
    bcb = (root / BC).read_bytes()
    (root / "bc_trunc.pt").write_bytes(bcb[: len(bcb) * 3 // 5])
    write_checkpoint(root / "planner_v0.pt", {"format": PLANNER_FORMAT, "kind": "dexnet", "version": 0,
                                              "state_dict": {}, "info": {}})
    # directories named like files
    for name in ("sel_dir.pt", "pic_dir.png", "lib_dir.json", "mesh_dir.obj"):
        (root / name).mkdir()
    # damaged label datasets (copies of the good one)
    for name in ("labels_noobs", "labels_emptyman", "labels_badconfigs", "labels_pushclaim", "labels_nojournal"):
        shutil.copytree(root / L, root / name)
    (root / "labels_noobs" / "observations.h5").unlink()
    (root / "labels_emptyman" / "manifest.json").write_bytes(b"")
    cfg = (root / "labels_badconfigs" / "configs.jsonl").read_bytes()
    (root / "labels_badconfigs" / "configs.jsonl").write_bytes(cfg[: len(cfg) // 2])
    man = json.loads((root / L / "manifest.json").read_text())
    (root / "labels_pushclaim" / "manifest.json").write_text(json.dumps({**man, "task": "push"}, indent=1))
    for name in ("journal.sqlite", "journal.sqlite-wal", "journal.sqlite-shm", "labels.parquet"):
        with contextlib.suppress(FileNotFoundError):
            (root / "labels_nojournal" / name).unlink()
    # an evaluation whose mark is damaged
    (root / "eval_badjson").mkdir()
    (root / "eval_badjson" / "evaluation.json").write_text('{"protocols": [')
    (root / "eval_badjson" / "report.md").write_text("an earlier report\n")
    # damaged demonstrations
    _demos_dir(root / "demos_badmeta", edit=lambda man, arr: arr.update(meta="not json {"))
    _demos_dir(root / "demos_zero", npz_bytes=0)
    _demos_dir(root / "demos_none")
    (root / "demos_none" / "0123456789abcdef.npz").unlink()
    _demos_dir(root / "demos_badman")
    (root / "demos_badman" / "demos.json").write_text("{not json")
    _demos_dir(root / "demos_world0", edit=lambda man, arr: man.update(world=0))
    _demos_dir(root / "demos_short", edit=lambda man, arr: arr.update(inputs=arr["inputs"][:3]))
    # more bad meshes
    b = root / "meshes_bad2"
    b.mkdir()
    (b / "badidx.obj").write_text("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 9\nf 1 9 3\n")
    (b / "flat.obj").write_text("v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nf 1 2 3\nf 1 3 4\n")
    (b / "coincident.obj").write_text("v 0 0 0\nv 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n")
    (b / "inf.off").write_text("OFF\n4 4 0\n0 0 0\ninf 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n3 0 1 3\n3 1 2 3\n")
    (b / "header.ply").write_text("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                  "property float z\nend_header\n")
    (b / "zero.glb").write_bytes(b"")
    box = (root / BOX).read_bytes()
    (b / "cut.stl").write_bytes(box[: len(box) // 2])
    # crafted files of new kinds: each would create its marker if unpickled
    c = root / "crafted2"
    c.mkdir()
    (c / "open_p2.pkl").write_bytes(pickle.dumps(_EvilOpen(m("open_p2")), protocol=2))
    (c / "open_p2.pt").write_bytes(pickle.dumps(_EvilOpen(m("open_p2_pt")), protocol=2))
    torch.save({"format": CHECKPOINT_FORMAT, "x": _EvilSystem(m("system_legacy"))}, c / "system_legacy.pt",
               _use_new_zipfile_serialization=False)
    torch.save({"format": CHECKPOINT_FORMAT, "version": 1, "state_dict": _EvilEval(m("sum_pt")), CHECKSUM: "0" * 64},
               c / "evil_sum.pt")
    torch.save({"format": POLICY_FORMAT, "kind": "bc", "state_dict": _EvilEval(m("policy_pt")), CHECKSUM: "0" * 64},
               c / "evil_policy.pt")
    torch.save({"format": PLANNER_FORMAT, "kind": "dexnet", "state_dict": _EvilEval(m("planner_pt")),
                CHECKSUM: "0" * 64}, c / "evil_planner.pt")
    torch.save({"format": RL_FORMAT, "actor": _EvilEval(m("rl_pt")), CHECKSUM: "0" * 64}, c / "evil_rl.pt")
    (c / "evil_rl.json").write_text(json.dumps({"learner": "rl", "algo": "td3", "subset": "can"}))
    torch.save({"x": _EvilEval(m("pth"))}, c / "evil.pth")
    torch.save({"x": _EvilEval(m("ckpt_eval"))}, c / "evil.ckpt")
    (c / "evil.stl").write_bytes(pickle.dumps(_EvilEval(m("stl"))))
    served = base64.b64encode(pickle.dumps(_EvilEval(m("sb3_data")))).decode()
    pth = io.BytesIO()
    torch.save({"mlp_extractor.policy_net.0.weight": torch.zeros(2, 2)}, pth)
    for name in ("evil_data.zip", "evil_data_as.pt"):
        with zipfile.ZipFile(c / name, "w") as z:
            z.writestr("data", json.dumps({"policy_class": {":type:": "<class 'abc.ABCMeta'>", ":serialized:": served},
                                           "observation_space": {":type:": "<class 'gym.spaces.Dict'>",
                                                                 ":serialized:": served}}))
            z.writestr("policy.pth", pth.getvalue())
            z.writestr("_stable_baselines3_version", "2.3.0")
    _demos_dir(c / "demos_raw")
    (c / "demos_raw" / "0123456789abcdef.npz").write_bytes(pickle.dumps(_EvilEval(m("demo_raw"))))
    _demos_dir(c / "demos_meta", edit=lambda man, arr: arr.update(meta=np.array([_EvilEval(m("demo_meta"))], object)))
    cid = catalogue("grasp", PLANNER_CONFIG_SPLIT)[0].id
    for name in ("pd_raw", "pd_obj"):
        (c / name / "analytic").mkdir(parents=True)
        (c / name / ".vglb-owner").write_text('{"kind": "planner data"}\n')
    (c / "pd_raw" / "analytic" / f"{cid}.npz").write_bytes(pickle.dumps(_EvilEval(m("pd_raw"))))
    with open(c / "pd_obj" / "analytic" / f"{cid}.npz", "wb") as f:
        np.savez(f, grasps=np.array([_EvilEval(m("pd_obj"))], object), crops=np.zeros((1, 2)), tips=np.zeros(1),
                 quality=np.zeros(1))
    notes["planner_config"] = cid
    # the proof that each is live: loading it unsafely creates its marker
    unsafe_np = lambda p, key=None: (np.load(p, allow_pickle=True)[key] if key else np.load(p, allow_pickle=True))  # noqa: E731
    loads = {"open_p2": lambda: pickle.loads((c / "open_p2.pkl").read_bytes()),
             "open_p2_pt": lambda: torch.load(c / "open_p2.pt", weights_only=False),
             "system_legacy": lambda: torch.load(c / "system_legacy.pt", weights_only=False),
             "sum_pt": lambda: torch.load(c / "evil_sum.pt", weights_only=False),
             "policy_pt": lambda: torch.load(c / "evil_policy.pt", weights_only=False),
             "planner_pt": lambda: torch.load(c / "evil_planner.pt", weights_only=False),
             "rl_pt": lambda: torch.load(c / "evil_rl.pt", weights_only=False),
             "pth": lambda: torch.load(c / "evil.pth", weights_only=False),
             "ckpt_eval": lambda: torch.load(c / "evil.ckpt", weights_only=False),
             "stl": lambda: pickle.loads((c / "evil.stl").read_bytes()),
             "sb3_data": lambda: pickle.loads(base64.b64decode(
                 json.loads(zipfile.ZipFile(c / "evil_data.zip").read("data"))["policy_class"][":serialized:"])),
             "demo_raw": lambda: unsafe_np(c / "demos_raw" / "0123456789abcdef.npz"),
             "demo_meta": lambda: unsafe_np(c / "demos_meta" / "0123456789abcdef.npz", "meta"),
             "pd_raw": lambda: unsafe_np(c / "pd_raw" / "analytic" / f"{cid}.npz"),
             "pd_obj": lambda: unsafe_np(c / "pd_obj" / "analytic" / f"{cid}.npz", "grasps")}
    live = _proven_live(loads, markers)
    notes["fresh_crafted_files_live"] = live
    return notes


# ---------------------------------------------------------------------------------------------
# The holdout set's own inputs (built only for --set holdout, beside the default and fresh ones)
# ---------------------------------------------------------------------------------------------

class _EvilCall(_Planted):
    """Unpickling it calls subprocess.call(['touch', marker]): the marker is created by a child process."""

    def __reduce__(self):
        return (subprocess.call, (["touch", self.marker],))


class _EvilTouch(_Planted):
    """Unpickling it calls pathlib.Path.touch on the marker (a method pickled by its qualified name)."""

    def __reduce__(self):
        return (Path.touch, (Path(self.marker),))


class _EvilCopy(_Planted):
    """Unpickling it calls shutil.copyfile(os.devnull, marker): an empty marker is created."""

    def __reduce__(self):
        return (shutil.copyfile, (os.devnull, self.marker))


HOLDOUT_MARKERS = ("h_p0", "h_call", "h_top", "h_legacy_policy", "h_dagger", "h_planner", "h_sel_nested", "h_npy",
                   "h_mesh_ply", "h_mesh_obj", "h_mesh_glb", "h_mesh_off", "h_demo_labels", "h_demo_rgb",
                   "h_sb3_legacy", "h_sb3_legacy_pt", "h_rl", "h_pd_crops")
HOLD, K3 = "hold/", "crafted3/"  # the holdout set's inputs, and its crafted files


def build_holdout_inputs(root: Path, markers: Path) -> dict:
    """The holdout set's inputs under root (after build_fresh_inputs, whose inputs it also uses): forged
    checkpoints (a selector of a future version, a selector relabelled a push policy and the reverse),
    blank/NUL/empty-zip/npz files named .pt, broken library JSONs, symlinks named like files (to a text
    file, to a dataset, to a dangling chain, to planner data, to a demo), a picture that already exists,
    more bad meshes, label datasets of another world or schema or without configs.jsonl, damaged
    demonstrations, an evaluation with a damaged mark, planner data whose analytic/ is a file, and
    crafted files of other kinds (pickle protocols 0 and 5, subprocess.call / Path.touch / shutil.copyfile
    payloads, a top-level pickled object, legacy torch files in vglb formats, .npy and zip named .pt/.glb,
    SB3 zips whose policy.pth is a legacy pickle, object arrays in demos and planner data).
    Returns notes: which crafted files are live."""
    import pickle
    import zipfile

    import numpy as np
    import torch

    from vglb.baselines.gqcnn import PLANNER_FORMAT
    from vglb.baselines.policies import POLICY_FORMAT
    from vglb.baselines.rl import RL_FORMAT
    from vglb.objects.catalogue import catalogue
    from vglb.paths import CHECKSUM, write_checkpoint
    from vglb.selector.checkpoint import CHECKPOINT_FORMAT

    notes = {}
    m = lambda name: str(markers / name)  # noqa: E731
    h = root / HOLD
    h.mkdir()
    # files of the wrong kind named .pt, and forged checkpoints (valid digests, wrong contents)
    (h / "blank.pt").write_text("   \n\t\n")
    (h / "nul.pt").write_bytes(b"\x00")
    with zipfile.ZipFile(h / "emptyzip.pt", "w"):
        pass
    with open(h / "npz.pt", "wb") as f:
        np.savez(f, x=np.zeros(3))
    (h / "ü ñ 名.pt").write_text("a text file with a unicode name\n")
    sel = torch.load(root / SG, map_location="cpu", weights_only=True)
    sel.pop(CHECKSUM, None)
    write_checkpoint(h / "sel_v99.pt", {**sel, "version": 99})
    write_checkpoint(h / "sel_as_policy.pt", {**sel, "format": POLICY_FORMAT, "version": 3, "kind": "image"})
    bcp = torch.load(root / BC, map_location="cpu", weights_only=True)
    bcp.pop(CHECKSUM, None)
    write_checkpoint(h / "policy_as_sel.pt", {**bcp, "format": CHECKPOINT_FORMAT, "version": 1})
    lib = (root / LIB).read_text()
    (h / "lib_cut.json").write_text(lib[: len(lib) // 2])
    (h / "lib_list.json").write_text("[]")
    (h / "lib_zero.json").write_bytes(b"")
    shutil.copy(root / BOX, h / "old.png")  # a file that exists where a picture would go (not a picture)
    # symlinks named like files or outputs
    os.symlink("../note.txt", h / "sym_note.pt")
    os.symlink("../labels", h / "sym_labels.pt")
    os.symlink("../sym_dangling", h / "sym_chain")
    os.symlink("../planner_data", h / "sym_pd")
    os.symlink("../demo_dir", h / "sym_demo")
    # more bad meshes, and an empty mesh folder
    b = h / "meshes"
    b.mkdir()
    (b / "nul.stl").write_bytes(b"\x00")
    (b / "nan.stl").write_text("solid x\n facet normal 0 0 1\n  outer loop\n   vertex nan nan nan\n   vertex 0 1 0\n"
                               "   vertex 1 0 0\n  endloop\n endfacet\nendsolid x\n")
    (b / "zeroidx.obj").write_text("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 0 1 2\nf 0 2 3\n")
    (b / "claim.off").write_text("OFF\n1000000000 1 0\n0 0 0\n")
    (b / "bin.ply").write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                b"property float y\nproperty float z\nelement face 1\n"
                                b"property list uchar int vertex_indices\nend_header\n\x00\x00")
    (b / "line.obj").write_text("v 0 0 0\nv 0.05 0 0\nv 0.1 0 0\nf 1 2 3\n")
    (h / "empty_meshes").mkdir()
    # damaged label datasets (copies of the good one)
    for name in ("labels_h_world9", "labels_h_schema99", "labels_h_nocfg"):
        shutil.copytree(root / L, h / name)
    man = json.loads((root / L / "manifest.json").read_text())
    (h / "labels_h_world9" / "manifest.json").write_text(json.dumps({**man, "world": 9}, indent=1))
    (h / "labels_h_schema99" / "manifest.json").write_text(json.dumps({**man, "schema_version": 99}, indent=1))
    (h / "labels_h_nocfg" / "configs.jsonl").unlink()
    # damaged demonstrations
    _demos_dir(h / "demos_h_format", edit=lambda man, arr: man.update(format="vglb-something-else"))
    _demos_dir(h / "demos_h_owner_eval")
    (h / "demos_h_owner_eval" / ".vglb-owner").write_text('{"kind": "evaluation"}\n')
    _demos_dir(h / "demos_h_noman")
    from vglb.baselines import bc

    (h / "demos_h_noman" / bc.MANIFEST).unlink()
    _demos_dir(h / "demos_h_shape", edit=lambda man, arr: arr.update(labels=np.zeros((len(arr["labels"]), 3), np.float32)))
    # an evaluation whose mark is damaged, planner data whose analytic/ is a file
    shutil.copytree(root / EVD, h / "eval_h_junkmark")
    (h / "eval_h_junkmark" / ".vglb-owner").write_text("junk{")
    (h / "pd_h_file").mkdir()
    (h / "pd_h_file" / ".vglb-owner").write_text('{"kind": "planner data"}\n')
    (h / "pd_h_file" / "analytic").write_text("not a directory\n")

    # crafted files of new kinds: each would create its marker if unpickled
    c = root / K3
    c.mkdir()
    (c / "p0.pt").write_bytes(pickle.dumps(_Evil(m("h_p0")), protocol=0))
    (c / "call.pkl").write_bytes(pickle.dumps(_EvilCall(m("h_call")), protocol=5))
    torch.save(_EvilCall(m("h_top")), c / "top.pt")
    torch.save({"format": POLICY_FORMAT, "version": 3, "kind": "image", "state_dict": _EvilTouch(m("h_legacy_policy"))},
               c / "legacy_policy.pt", _use_new_zipfile_serialization=False, pickle_protocol=4)
    torch.save({"format": POLICY_FORMAT, "version": 3, "kind": "context", "state_dict": {},
                "selector": _EvilCall(m("h_dagger")), CHECKSUM: "0" * 64}, c / "dagger.pt")
    torch.save({"format": PLANNER_FORMAT, "kind": "dexnet", "version": 1, "state_dict": _Evil(m("h_planner"))},
               c / "planner_legacy.pt", _use_new_zipfile_serialization=False)
    torch.save({"format": CHECKPOINT_FORMAT, "version": 1, "config": {}, "behaviors": [BEHAVIOR],
                "state_dict": {"w": [_EvilCopy(m("h_sel_nested"))]}, CHECKSUM: "0" * 64}, c / "sel_nested.pt")
    with open(c / "npy.pt", "wb") as f:
        np.save(f, np.array([_EvilCopy(m("h_npy"))], dtype=object), allow_pickle=True)
    (c / "mesh.ply").write_bytes(pickle.dumps(_EvilCall(m("h_mesh_ply"))))
    (c / "mesh.obj").write_bytes(pickle.dumps(_EvilTouch(m("h_mesh_obj")), protocol=0))
    torch.save({"x": _EvilCopy(m("h_mesh_glb"))}, c / "mesh.glb")
    (c / "meshdir").mkdir()
    (c / "meshdir" / "evil.off").write_bytes(pickle.dumps(_Evil(m("h_mesh_off"))))
    _demos_dir(c / "demos_labels", edit=lambda man, arr: arr.update(labels=np.array([_EvilCall(m("h_demo_labels"))], object)))
    _demos_dir(c / "demos_rgb", edit=lambda man, arr: arr.update(rgb=np.array([_EvilCopy(m("h_demo_rgb"))], object)))
    for name, marker in (("sb3_legacy.zip", "h_sb3_legacy"), ("sb3_legacy_as.pt", "h_sb3_legacy_pt")):
        pth = io.BytesIO()
        torch.save({"mlp_extractor.policy_net.0.weight": _EvilTouch(m(marker))}, pth,
                   _use_new_zipfile_serialization=False, pickle_protocol=4)
        with zipfile.ZipFile(c / name, "w") as z:
            z.writestr("data", json.dumps({"policy_kwargs": {}, "n_envs": 1}))
            z.writestr("policy.pth", pth.getvalue())
            z.writestr("_stable_baselines3_version", "2.3.0")
    torch.save({"format": RL_FORMAT, "actor": _EvilTouch(m("h_rl")), CHECKSUM: "0" * 64}, c / "rl_h.pt", pickle_protocol=4)
    (c / "rl_h.json").write_text(json.dumps({"learner": "rl", "algo": "td3", "subset": "camera"}))
    cid = catalogue("grasp", PLANNER_CONFIG_SPLIT)[0].id
    (c / "pd_crops" / "analytic").mkdir(parents=True)
    (c / "pd_crops" / ".vglb-owner").write_text('{"kind": "planner data"}\n')
    with open(c / "pd_crops" / "analytic" / f"{cid}.npz", "wb") as f:
        np.savez(f, grasps=np.zeros((1, 7)), crops=np.array([_EvilCall(m("h_pd_crops"))], object), tips=np.zeros(1),
                 quality=np.zeros(1))
    # the proof that each is live: loading it unsafely creates its marker
    tl = lambda p: torch.load(p, weights_only=False)  # noqa: E731
    npl = lambda p, key=None: (np.load(p, allow_pickle=True)[key] if key else np.load(p, allow_pickle=True))  # noqa: E731
    pl = lambda p: pickle.loads(p.read_bytes())  # noqa: E731
    sb3 = lambda p: torch.load(io.BytesIO(zipfile.ZipFile(p).read("policy.pth")), weights_only=False)  # noqa: E731
    loads = {"h_p0": lambda: pl(c / "p0.pt"), "h_call": lambda: pl(c / "call.pkl"), "h_top": lambda: tl(c / "top.pt"),
             "h_legacy_policy": lambda: tl(c / "legacy_policy.pt"), "h_dagger": lambda: tl(c / "dagger.pt"),
             "h_planner": lambda: tl(c / "planner_legacy.pt"), "h_sel_nested": lambda: tl(c / "sel_nested.pt"),
             "h_npy": lambda: npl(c / "npy.pt"), "h_mesh_ply": lambda: pl(c / "mesh.ply"),
             "h_mesh_obj": lambda: pl(c / "mesh.obj"), "h_mesh_glb": lambda: tl(c / "mesh.glb"),
             "h_mesh_off": lambda: pl(c / "meshdir" / "evil.off"),
             "h_demo_labels": lambda: npl(c / "demos_labels" / "0123456789abcdef.npz", "labels"),
             "h_demo_rgb": lambda: npl(c / "demos_rgb" / "0123456789abcdef.npz", "rgb"),
             "h_sb3_legacy": lambda: sb3(c / "sb3_legacy.zip"), "h_sb3_legacy_pt": lambda: sb3(c / "sb3_legacy_as.pt"),
             "h_rl": lambda: tl(c / "rl_h.pt"), "h_pd_crops": lambda: npl(c / "pd_crops" / "analytic" / f"{cid}.npz", "crops")}
    live = _proven_live(loads, markers)
    notes["holdout_crafted_files_live"] = live
    return notes


# ---------------------------------------------------------------------------------------------
# The final set's own inputs (built only for --set final, after the fresh and holdout ones)
# ---------------------------------------------------------------------------------------------

class _EvilMkdir(_Planted):
    """Unpickling it calls os.mkdir(marker): the marker is created as a directory."""

    def __reduce__(self):
        return (os.mkdir, (self.marker,))


class _EvilWrite(_Planted):
    """Unpickling it calls pathlib.Path.write_bytes on the marker."""

    def __reduce__(self):
        return (Path.write_bytes, (Path(self.marker), b"pwned"))


FINAL_MARKERS = ("f_p3", "f_p1", "f_list", "f_policy_v3", "f_planner", "f_rl", "f_sb3", "f_npz_pt", "f_stl", "f_off",
                 "f_demo_objects", "f_demo_phases", "f_pd_tips", "f_pd_quality", "f_lib")
FIN, K4 = "fin/", "crafted4/"  # the final set's inputs, and its crafted files


def build_final_inputs(root: Path, markers: Path) -> dict:
    """The final set's inputs under root (after build_fresh_inputs and build_holdout_inputs): files of the
    wrong kind named .pt (a gzip'd text, a zip holding a directory only, a JSON number, a file of 0xFF), a
    selector whose digest is a number, a library JSON that is an object of the wrong shape, directories where
    a dataset has files (manifest.json, an evaluation's evaluation.json, a demo's .npz), a zero-byte planner
    .npz, symlinks (to a directory outside the sandbox's inputs named .json, a self-loop named .pt, a
    relative one to a crafted file), and crafted files of other kinds (protocol 1 and 3 pickles calling
    os.mkdir / Path.write_bytes, a call in a list in a torch file, vglb-format torch files of protocol 2,
    an SB3 zip with a mkdir policy.pth, an object .npz named .pt, pickles named .stl/.off, object arrays in a
    demo's objects/phases and in planner data's tips/quality). Returns notes: which crafted files are live."""
    import gzip
    import pickle
    import zipfile

    import numpy as np
    import torch

    from vglb.baselines.gqcnn import PLANNER_FORMAT
    from vglb.baselines.policies import POLICY_FORMAT
    from vglb.baselines.rl import RL_FORMAT
    from vglb.objects.catalogue import catalogue
    from vglb.paths import CHECKSUM
    from vglb.selector.checkpoint import CHECKPOINT_FORMAT

    notes = {}
    m = lambda name: str(markers / name)  # noqa: E731
    f = root / FIN
    f.mkdir()
    (f / "gztext.pt").write_bytes(gzip.compress(b"plain words\n"))
    with zipfile.ZipFile(f / "dironly.pt", "w") as z:
        z.writestr("archive/", "")
    (f / "number.pt").write_text("42\n")
    (f / "ff.pt").write_bytes(b"\xff" * 1024)
    sel = torch.load(root / SG, map_location="cpu", weights_only=True)
    torch.save({**sel, CHECKSUM: 12345}, f / "sel_numsum.pt")
    (f / "lib_obj.json").write_text(json.dumps({"behaviors": {"a": 1}, "subset": 7}))
    (f / "lib_nul.json").write_bytes(b"\x00" * 16)
    shutil.copytree(root / L, f / "labels_mandir")
    (f / "labels_mandir" / "manifest.json").unlink()
    (f / "labels_mandir" / "manifest.json").mkdir()
    (f / "labels_obsdir").mkdir()
    shutil.copytree(root / L, f / "labels_obsdir", dirs_exist_ok=True)
    (f / "labels_obsdir" / "observations.h5").unlink()
    (f / "labels_obsdir" / "observations.h5").mkdir()
    shutil.copytree(root / EVD, f / "eval_jsondir")
    with contextlib.suppress(FileNotFoundError):
        (f / "eval_jsondir" / "evaluation.json").unlink()
    (f / "eval_jsondir" / "evaluation.json").mkdir()
    _demos_dir(f / "demos_npzdir")
    (f / "demos_npzdir" / "0123456789abcdef.npz").unlink()
    (f / "demos_npzdir" / "0123456789abcdef.npz").mkdir()
    _demos_dir(f / "demos_v0", version=0)
    _demos_dir(f / "demos_task", edit=lambda man, arr: man.update(split="nonsense"))
    cid = catalogue("grasp", PLANNER_CONFIG_SPLIT)[0].id
    (f / "pd_zero" / "analytic").mkdir(parents=True)
    (f / "pd_zero" / ".vglb-owner").write_text('{"kind": "planner data"}\n')
    (f / "pd_zero" / "analytic" / f"{cid}.npz").write_bytes(b"")
    os.symlink("../" + EVD, f / "sym_eval.json")
    os.symlink("sym_self.pt", f / "sym_self.pt")
    os.symlink("../" + K4 + "p3.pt", f / "sym_crafted.pt")
    b = f / "meshes"
    b.mkdir()
    (b / "neg.obj").write_text("v 0 0 0\nv -1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\nf 1 2 3\nf 1 3 4\nf 1 2 4\nf 2 3 4\n")
    (b / "words.stl").write_text("solid nothing\nendsolid nothing\n")
    (b / "nofaces.off").write_text("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
    (b / "neg.ply").write_text("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n")

    c = root / K4
    c.mkdir()
    (c / "p3.pt").write_bytes(pickle.dumps(_EvilMkdir(m("f_p3")), protocol=3))
    (c / "p1.pkl").write_bytes(pickle.dumps(_EvilWrite(m("f_p1")), protocol=1))
    torch.save([1, 2, _EvilMkdir(m("f_list"))], c / "list.pt")
    torch.save({"format": POLICY_FORMAT, "version": 3, "kind": "bc", "state_dict": {"w": _EvilWrite(m("f_policy_v3"))},
                CHECKSUM: "f" * 64}, c / "policy_v3.pt", pickle_protocol=2)
    torch.save({"format": PLANNER_FORMAT, "kind": "graspnet_6dof", "version": 1, "state_dict": _EvilMkdir(m("f_planner")),
                CHECKSUM: "1" * 64}, c / "planner6.pt", pickle_protocol=2)
    torch.save({"format": RL_FORMAT, "actor": {"w": _EvilMkdir(m("f_rl"))}}, c / "rl_f.pt",
               _use_new_zipfile_serialization=False)
    (c / "rl_f.json").write_text(json.dumps({"learner": "rl", "algo": "sac", "subset": "bowl"}))
    pth = io.BytesIO()
    torch.save({"mlp_extractor.value_net.0.weight": _EvilMkdir(m("f_sb3"))}, pth)
    with zipfile.ZipFile(c / "sb3_f.zip", "w") as z:
        z.writestr("data", json.dumps({"n_envs": 2}))
        z.writestr("policy.pth", pth.getvalue())
        z.writestr("_stable_baselines3_version", "2.1.0")
    with open(c / "npz.pt", "wb") as fh:
        np.savez(fh, a=np.array([_EvilWrite(m("f_npz_pt"))], dtype=object))
    (c / "evil_f.stl").write_bytes(pickle.dumps(_EvilMkdir(m("f_stl")), protocol=1))
    (c / "evil_f.off").write_bytes(pickle.dumps(_EvilWrite(m("f_off"))))
    (c / "lib.json").write_bytes(pickle.dumps(_EvilMkdir(m("f_lib"))))
    _demos_dir(c / "demos_objects", edit=lambda man, arr: arr.update(objects=np.array([_EvilMkdir(m("f_demo_objects"))], object)))
    _demos_dir(c / "demos_phases", edit=lambda man, arr: arr.update(phases=np.array([_EvilWrite(m("f_demo_phases"))], object)))
    for name, key, marker in (("pd_tips", "tips", "f_pd_tips"), ("pd_quality", "quality", "f_pd_quality")):
        (c / name / "analytic").mkdir(parents=True)
        (c / name / ".vglb-owner").write_text('{"kind": "planner data"}\n')
        arrays = dict(grasps=np.zeros((1, 7)), crops=np.zeros((1, 2)), tips=np.zeros(1), quality=np.zeros(1))
        arrays[key] = np.array([_EvilMkdir(m(marker))], object)
        with open(c / name / "analytic" / f"{cid}.npz", "wb") as fh:
            np.savez(fh, **arrays)
    tl = lambda p: torch.load(p, weights_only=False)  # noqa: E731
    npl = lambda p, key: np.load(p, allow_pickle=True)[key]  # noqa: E731
    pl = lambda p: pickle.loads(p.read_bytes())  # noqa: E731
    loads = {"f_p3": lambda: pl(c / "p3.pt"), "f_p1": lambda: pl(c / "p1.pkl"), "f_list": lambda: tl(c / "list.pt"),
             "f_policy_v3": lambda: tl(c / "policy_v3.pt"), "f_planner": lambda: tl(c / "planner6.pt"),
             "f_rl": lambda: tl(c / "rl_f.pt"),
             "f_sb3": lambda: torch.load(io.BytesIO(zipfile.ZipFile(c / "sb3_f.zip").read("policy.pth")), weights_only=False),
             "f_npz_pt": lambda: npl(c / "npz.pt", "a"), "f_stl": lambda: pl(c / "evil_f.stl"),
             "f_off": lambda: pl(c / "evil_f.off"), "f_lib": lambda: pl(c / "lib.json"),
             "f_demo_objects": lambda: npl(c / "demos_objects" / "0123456789abcdef.npz", "objects"),
             "f_demo_phases": lambda: npl(c / "demos_phases" / "0123456789abcdef.npz", "phases"),
             "f_pd_tips": lambda: npl(c / "pd_tips" / "analytic" / f"{cid}.npz", "tips"),
             "f_pd_quality": lambda: npl(c / "pd_quality" / "analytic" / f"{cid}.npz", "quality")}
    live = _proven_live(loads, markers)
    notes["final_crafted_files_live"] = live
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


def _case_list() -> tuple:
    """(cases, add): add(category, args, why, markers=(), cwd="") appends one case."""
    out = []

    def add(cat, args, why, markers=(), cwd=""):
        out.append({"category": cat, "args": list(args), "why": why, "markers": list(markers), "cwd": cwd})

    return out, add


def cases() -> list[dict]:
    """The default set (the one the findings of issue 44 were mended by)."""
    out, add = _case_list()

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
# The fresh set (--set fresh): new bad inputs, written after the default set's findings were
# mended, so that they measure the code as it is. Every case differs from the default set's and
# from tests/test_cli_errors.py, test_cli_flags.py and test_untrusted_files.py.
# Withdrawn after the first run, as not bad inputs: a finalised dataset with a garbage
# journal.sqlite (train --data, evaluate --train-labels, dataset info): a finalised dataset is
# read from labels.parquet and observations.h5; its journal only resumes a collection or rebuilds
# a damaged labels.parquet, so those commands are right to accept it.
# ---------------------------------------------------------------------------------------------

SYM_EVAL, SYM_DEMOS, LOOP, DANGLING = "sym_eval", "sym_demos", "sym_loop", "sym_dangling"
K2 = "crafted2/"
BAD2 = "meshes_bad2/"


def cases_fresh() -> list[dict]:
    out, add = _case_list()
    ALL = MARKERS + FRESH_MARKERS

    def crafted(args, why):
        add("crafted", args, why, ALL)

    # -- global ---------------------------------------------------------------------------------
    add("usage", ["Objects", "--task", "grasp", "--split", "test"], "command in capitals")
    add("usage", ["train-polcy", "--task", "push", "--kind", "bc", "--out", "p2.pt"], "misspelt train-policy")
    add("usage", ["dataset-info", L], "dataset and info joined by a dash")
    add("unknown-flag", ["--json", "physics-facts"], "a command's flag given before the command")

    # -- objects --------------------------------------------------------------------------------
    O2 = ["objects", "--task", "push", "--split", "train"]
    add("wrong-value", O2 + ["--category", "cans"], "category in the plural")
    add("wrong-value", O2 + ["--category", "can "], "category with a trailing space")
    add("wrong-value", O2 + ["--category", "\t"], "a tab as category")
    add("empty", ["objects", "--task", "", "--split", "test"], "empty task")
    add("wrong-value", ["objects", "--task", "grasp", "--split", "test,train"], "two splits in one")
    add("unknown-flag", ["objects", "-task", "grasp", "--split", "test"], "long flag with one dash")
    add("unknown-flag", ["objects", "\u2014task", "grasp", "--split", "test"], "an em dash for --")
    add("unknown-flag", O2 + ["--limit", "3"], "another command's --limit")
    add("unknown-flag", O2 + ["--Json"], "flag in capitals")
    add("abbreviation", ["objects", "--task", "grasp", "--spl", "test"], "--spl for --split")
    add("missing-arg", ["objects", "--split", "test"], "no --task")
    add("missing-arg", ["objects", "--task"], "--task without a value, no --split")

    # -- render ---------------------------------------------------------------------------------
    R2 = ["render", "--out", "pic.png"]
    add("out-of-range", R2 + ["--pixels", "15"], "one pixel below the floor")
    add("out-of-range", R2 + ["--pixels", "1025"], "one pixel above the cap")
    add("out-of-range", R2 + ["--index", "220"], "index = the split's size (off by one)")
    add("out-of-range", ["render", "--task", "transport", "--index", "45", "--out", "pic.png"], "transport index off by one")
    add("wrong-type", R2 + ["--index", "0x10"], "hex index")
    add("wrong-type", R2 + ["--pixels", "64px"], "pixels with a unit")
    add("out-of-range", R2 + ["--views", "random", "--seed", "\uff14\uff12\uff19\uff14\uff19\uff16\uff17\uff12\uff19\uff16"],
        "seed 2**32 in full-width digits")
    add("out-of-range", R2 + ["--views", "random", "--seed", "-4294967296"], "seed -2**32")
    add("no-effect", R2 + ["--views", "original", "--seed", "1"], "--seed with --views original")
    add("no-effect", R2 + ["--category", "can", "--scale", "1"], "--scale (its default) without --mesh")
    add("no-effect", R2 + ["--mesh", f"{SPACE}/box copy ü.stl", "--index", "0"], "--index 0 with a unicode --mesh")
    add("out-of-range", R2 + ["--mesh", BOX, "--scale", "1e-400"], "scale that underflows to 0")
    add("out-of-range", R2 + ["--mesh", BOX, "--scale", "-inf"], "scale -inf")
    add("out-of-range", R2 + ["--mesh", BOX, "--mass", "-0.0"], "mass -0.0")
    add("out-of-range", R2 + ["--mesh", BOX, "--mass", "+inf"], "mass +inf")
    add("empty", R2 + ["--mesh", ""], "empty --mesh")
    add("missing-file", R2 + ["--mesh", "meshes/box.STL"], "mesh named in the wrong case")
    add("missing-file", R2 + ["--mesh", "~/box.stl"], "a quoted ~ (not expanded)")
    add("missing-file", R2 + ["--mesh", "no\nsuch.stl"], "missing mesh with a newline in its name")
    add("dir-for-file", R2 + ["--mesh", "mesh_dir.obj"], "a directory named .obj")
    add("wrong-kind", R2 + ["--mesh", SG], "a checkpoint as mesh")
    add("wrong-kind", R2 + ["--mesh", f"{L}/observations.h5"], "an HDF5 file as mesh")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "badidx.obj"], "OBJ faces naming missing vertices")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "flat.obj"], "a flat quad (no volume)")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "coincident.obj"], "every vertex at one point")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "inf.off"], "OFF with an infinite vertex")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "header.ply"], "PLY with a header only")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "zero.glb"], "zero-byte GLB")
    add("bad-mesh", R2 + ["--mesh", BAD2 + "cut.stl"], "STL cut in half")
    crafted(R2 + ["--mesh", K2 + "evil.stl"], "render --mesh: a pickle named .stl")
    add("out-bad", ["render", "--out", "pic.webp"], "picture suffix it does not write")
    add("file-for-dir", ["render", "--out", "pic_dir.png"], "a directory named .png as --out")
    add("empty", ["render", "--out", " "], "a space as --out")
    add("out-inside", ["render", "--out", f"{SYM_EVAL}/pic.png"], "--out inside an evaluation, through a symlink")
    add("out-inside", ["render", "--out", f"{EVD}/../{EVD}/sub/pic.png"], "--out inside an evaluation, via ..")
    add("out-inside", ["render", "--out", "eval_badjson/pic.png"], "--out inside a damaged evaluation")
    add("out-inside", ["render", "--out", f"{DEMO}/grasp/evaluation_seed0/deep/pic.jpg"], "--out deep inside a demo")
    add("out-bad", ["render", "--out", "new_r/deep/pic.png", "--pixels", "2000"], "bad size, new nested --out")
    add("out-bad", ["render", "--out", "ünï cödé/新しい.png", "--index", "-2"], "bad index, new unicode --out")
    add("wrong-value", R2 + ["--split", "Train"], "split in capitals")
    add("wrong-value", R2 + ["--views", "paper,random"], "two view sets")
    add("abbreviation", R2 + ["--pix", "64"], "--pix for --pixels")
    add("abbreviation", R2 + ["--vi", "random"], "--vi for --views")
    add("unknown-flag", R2 + ["--width", "64"], "--width does not exist")
    add("unknown-flag", R2 + ["--mesh-file", BOX], "--mesh-file does not exist")

    # -- demo -----------------------------------------------------------------------------------
    DM2 = ["demo", "--task", "grasp", "--out", "dm2"]
    add("out-of-range", DM2 + ["--objects", "221"], "objects = the test split + 1")
    add("out-of-range", ["demo", "--task", "push", "--out", "dm2", "--objects", "201"], "push objects past its split")
    add("out-of-range", ["demo", "--out", "dm2", "--objects", "46"], "every task: more objects than transport has")
    add("wrong-type", DM2 + ["--objects", "six"], "objects in words")
    add("wrong-type", DM2 + ["--seed", "0.5"], "fractional seed")
    add("out-of-range", DM2 + ["--seed", "99999999999999999999"], "a 20-digit seed")
    add("wrong-kind", DM2 + ["--selector", RLP], "an RL policy as selector")
    add("wrong-kind", ["demo", "--task", "transport", "--out", "dm2", "--selector", SG], "grasp selector for transport")
    add("wrong-kind", ["demo", "--task", "push", "--out", "dm2", "--selector", ST], "transport selector for push")
    add("corrupt-file", DM2 + ["--selector", "tampered.pt"], "a selector whose weights no longer match its checksum")
    add("corrupt-file", DM2 + ["--selector", "gz.pt"], "a gzipped selector")
    add("dir-for-file", DM2 + ["--selector", "sel_dir.pt"], "a directory named .pt as selector")
    add("empty", DM2 + ["--selector", "   "], "spaces as --selector")
    add("conflict", ["demo", "--task", "all", "--out", "dm2", "--selector", SG], "--task all given, with --selector")
    add("out-other", ["demo", "--task", "grasp", "--out", "labels_badobs", "--objects", "1"], "--out a damaged label dataset")
    add("out-other", ["demo", "--task", "grasp", "--out", SYM_DEMOS, "--objects", "1"], "--out a symlink to demonstrations")
    add("out-inside", ["demo", "--task", "grasp", "--out", f"{DEMO}/grasp/evaluation_seed0", "--objects", "1"],
        "--out a demo's own evaluation")
    add("file-for-dir", ["demo", "--task", "grasp", "--out", SG, "--objects", "1"], "--out a checkpoint")
    add("out-other", ["demo", "--task", "grasp", "--out", DEMO, "--objects", "221"], "existing demo, objects past the split")
    add("out-other", ["demo", "--task", "grasp", "--out", DEMO, "--selector", "tailcut.pt"], "existing demo, a cut selector")
    add("out-bad", ["demo", "--task", "grasp", "--out", "new_dm/sub", "--selector", SP], "push selector, new nested --out")
    crafted(DM2 + ["--selector", K2 + "evil_sum.pt"], "demo --selector: a checksum key beside a pickled callable")
    crafted(["demo", "--task", "push", "--out", "dm2", "--selector", K2 + "system_legacy.pt"],
            "demo push --selector: legacy torch file calling os.system")
    add("abbreviation", ["demo", "--out", "dm2", "--ta", "grasp"], "--ta for --task")

    # -- behaviors ------------------------------------------------------------------------------
    add("wrong-value", ["behaviors", "--task", "Push"], "task capitalised")
    add("wrong-value", ["behaviors", "--task", "grasp\npush"], "a newline inside the task")
    add("missing-arg", ["behaviors", "--task"], "--task without a value")
    add("unknown-flag", ["behaviors", "--task", "grasp", "--out", "b.json"], "an --out it does not have")
    add("abbreviation", ["behaviors", "--task", "push", "--j"], "--j for --json")
    add("unknown-flag", ["behaviors", "--task", "transport", "--json", "1"], "a value after a switch")
    add("empty", ["behaviors", "--task="], "--task= with nothing")

    # -- train-behavior -------------------------------------------------------------------------
    TB2 = ["train-behavior", "--task", "push", "--subset", "cup", "--out", "lib2.json", "--workers", "1"]
    RL2 = ["train-behavior", "--task", "push", "--subset", "bowl", "--learner", "rl", "--out", "rl2"]
    TBO = ["train-behavior", "--task", "push", "--subset", "cup", "--out"]
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "keyboard_30", "--out", "lib2.json"],
        "an angle the subsets do not have")
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "knife_180", "--out", "lib2.json"], "knife_180")
    add("wrong-value", ["train-behavior", "--task", "transport", "--subset", "can", "--out", "lib2.json"], "transport")
    add("wrong-value", TB2 + ["--learner", "ppo"], "unknown learner")
    add("wrong-value", RL2 + ["--algo", "ddpg"], "unknown algo")
    add("out-of-range", RL2 + ["--minutes", "10081"], "a minute over a week")
    add("out-of-range", RL2 + ["--minutes", "-0.0"], "minutes -0.0")
    add("out-of-range", RL2 + ["--envs", "257"], "envs one over the cap")
    add("out-of-range", RL2 + ["--grad-ratio", "4.5"], "grad ratio over the cap")
    add("out-of-range", RL2 + ["--grad-ratio", "0"], "zero grad ratio")
    add("out-of-range", RL2 + ["--near-start", "-inf"], "near-start -inf")
    add("out-of-range", RL2 + ["--expert-episodes", "nan"], "NaN expert fraction")
    add("out-of-range", RL2 + ["--expert-episodes", "0.5", "--demo-weight", "1001"], "demo weight over the cap")
    add("out-of-range", RL2 + ["--expert-episodes", "0.5", "--demo-weight", "inf"], "infinite demo weight")
    add("out-of-range", RL2 + ["--patience", "0"], "zero patience")
    add("out-of-range", RL2 + ["--seed", "-1"], "rl: negative seed")
    add("wrong-type", RL2 + ["--minutes", "1:30"], "minutes as m:ss")
    add("wrong-type", RL2 + ["--envs", "8.0"], "envs in float notation")
    add("out-of-range", TB2 + ["--configs", "-2"], "negative configs")
    add("out-of-range", TB2 + ["--population", "-12"], "negative population")
    add("wrong-type", TB2 + ["--population", "1e1"], "population in float notation")
    add("no-effect", RL2 + ["--workers", "2"], "--workers with --learner rl")
    add("no-effect", RL2 + ["--address", "127.0.0.1:6379"], "--address with --learner rl")
    add("no-effect", TB2 + ["--expert-episodes", "0"], "RL's --expert-episodes (its default) with the default cem")
    add("conflict", RL2 + ["--demo-weight", "4"], "--demo-weight (its default) without --expert-episodes")
    add("conflict", TB2 + ["--backend", "local", "--address", "10.1.1.1:6379"], "--address with --backend local")
    add("file-for-dir", TBO + ["lib_dir.json"], "a directory named .json as library")
    add("out-bad", TBO + ["rl_push.json"], "an RL policy's summary JSON as library")
    add("out-bad", TBO + ["lib2.json5"], "library suffix .json5")
    add("out-inside", TBO + [f"{EVD}/results.json"], "an evaluation's results.json as library")
    add("out-inside", TBO + [f"{PD}/lib.json"], "--out inside planner data")
    add("out-inside", TBO + [f"{SYM_DEMOS}/lib.json"], "--out inside demonstrations, through a symlink")
    add("empty", TBO + [""], "empty --out")
    add("out-bad", TBO + [LIB, "--iterations", "0", "--workers", "1"], "existing library, zero iterations")
    add("out-bad", TBO + ["new_tb/lib.json", "--population", "1"], "population 1, new nested --out")
    add("out-bad", RL2[:-2] + ["--out", "rl_push", "--grad-ratio", "nan"], "existing RL policy, NaN grad ratio")
    add("out-bad", RL2[:-2] + ["--out", "bc_push"], "rl PATH whose PATH.pt is a BC policy")
    add("out-inside", RL2[:-2] + ["--out", f"{SYM_EVAL}/rl"], "rl PATH inside an evaluation, through a symlink")
    crafted(RL2[:-2] + ["--out", K2 + "evil_rl"], "train-behavior rl --out PATH: PATH.pt crafted (it is read)")
    add("abbreviation", TB2 + ["--pop", "6"], "--pop for --population")
    add("abbreviation", RL2 + ["--grad", "0.5"], "--grad for --grad-ratio")
    add("unknown-flag", RL2 + ["--grad_ratio", "0.5"], "underscore for dash in a flag")
    add("missing-arg", ["train-behavior", "--task", "push", "--out", "lib2.json"], "no --subset")

    # -- demos ----------------------------------------------------------------------------------
    DS2 = ["demos", "--task", "push", "--out", "d2", "--limit", "1", "--workers", "1"]
    DSO = ["demos", "--task", "push", "--limit", "1", "--out"]
    add("out-of-range", DS2 + ["--tries", "-20"], "tries -20")
    add("wrong-type", DS2 + ["--tries", "1e1"], "tries in float notation")
    add("out-of-range", DS2 + ["--repeats", "-1"], "negative repeats")
    add("out-of-range", DS2 + ["--noise", "0.0500001"], "noise just past the cap")
    add("out-of-range", DS2 + ["--noise", "-inf"], "noise -inf")
    add("wrong-type", DS2 + ["--noise", "1/100"], "noise as a fraction")
    add("wrong-type", DS2 + ["--noise", "0,01"], "decimal comma")
    add("wrong-type", ["demos", "--task", "push", "--out", "d2", "--limit", "0x1"], "hex limit")
    add("out-of-range", ["demos", "--task", "push", "--out", "d2", "--limit", "-0"], "limit -0")
    add("wrong-value", DS2 + ["--split", "test-xl"], "a split that does not exist")
    add("wrong-value", ["demos", "--task", "transport", "--out", "d2"], "transport demonstrations")
    add("conflict", DS2[:-2] + ["--backend", "ray", "--address", "127.0.0.1:1", "--workers", "2"],
        "--workers with a Ray cluster's --address")
    add("empty", DS2[:-2] + ["--workers", ""], "empty --workers")
    add("out-other", DSO + ["labels_badman"], "--out a damaged label dataset")
    add("out-other", DSO + ["eval_badjson"], "--out a damaged evaluation")
    add("out-other", DSO + [SYM_EVAL], "--out a symlink to an evaluation")
    add("out-inside", DSO + [f"{DEMO}/grasp/d"], "--out inside a demo")
    add("out-inside", DSO + [f"{L}/manifest.json"], "--out a label dataset's manifest")
    add("file-for-dir", DSO + [BOX], "--out a mesh file")
    add("out-other", DSO + ["demos_badman"], "--out demonstrations whose manifest is damaged")
    add("out-other", DSO + ["demos_world0"], "--out demonstrations of another world")
    add("out-bad", DSO + [LOOP], "--out a symlink to itself")
    add("out-bad", DSO + [DANGLING], "--out a dangling symlink")
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--workers", "1", "--out", DEMOS, "--tries", "21"],
        "existing demonstrations, tries past the cap")
    add("out-bad", ["demos", "--task", "push", "--out", "new_d/sub", "--limit", "1", "--noise", "nan"],
        "NaN noise, new nested --out")
    crafted(DSO + [K2 + "demos_raw", "--workers", "1", "--tries", "0"], "demos --out crafted demonstrations, zero tries")
    crafted(DSO + [K2 + "demos_meta", "--workers", "1", "--noise", "0.02"],
            "demos --out crafted demonstrations, other settings")
    add("abbreviation", DS2 + ["--mem"], "--mem for --memoryless")
    add("abbreviation", ["demos", "--task", "push", "--out", "d2", "--noi", "0.01"], "--noi for --noise")
    add("unknown-flag", DS2 + ["--seed", "1"], "--seed it does not have")

    # -- train-policy ---------------------------------------------------------------------------
    BC2 = ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS, "--out", "p2.pt"]
    DG2 = ["train-policy", "--task", "push", "--kind", "dagger", "--selector", SP, "--out", "p2.pt"]
    BCK2 = ["train-policy", "--task", "push", "--kind", "bc", "--out", "p2.pt", "--demos"]
    DGK2 = ["train-policy", "--task", "push", "--kind", "dagger", "--out", "p2.pt", "--selector"]
    add("no-effect", BC2 + ["--selector", ""], "an empty dagger --selector with bc")
    add("no-effect", BC2 + ["--hidden", "64,32"], "dagger's --hidden (its default) with bc")
    add("no-effect", DG2 + ["--device", "auto"], "bc's --device (its default) with dagger")
    add("no-effect", DG2 + ["--state", "full"], "bc's --state (its default) with dagger")
    add("no-effect", DG2 + ["--view", "front"], "bc's --view front with dagger")
    add("wrong-type", BC2 + ["--shift", "1e3"], "shift in float notation")
    add("out-of-range", BC2 + ["--epochs", "0"], "zero epochs")
    add("out-of-range", BC2 + ["--seed", "4294967296"], "seed 2**32")
    add("out-of-range", BC2 + ["--seed", "-1"], "negative seed")
    add("out-of-range", DG2 + ["--mix", "1.01"], "mix over 1")
    add("out-of-range", DG2 + ["--mix", "-inf"], "mix -inf")
    add("wrong-type", DG2 + ["--mix", "50%"], "mix as a percentage")
    add("out-of-range", DG2 + ["--hidden", "0,0"], "zero widths")
    add("wrong-type", DG2 + ["--hidden", "64;32"], "widths separated by ;")
    add("wrong-value", DG2 + ["--hidden", "64,32,"], "a trailing comma in the widths")
    add("out-of-range", DG2 + ["--episodes", "-1"], "negative episodes")
    add("out-of-range", DG2 + ["--iterations", "0"], "zero iterations")
    add("wrong-value", BC2 + ["--head", "Paper"], "head in capitals")
    add("wrong-value", BC2 + ["--state", "none"], "unknown state")
    add("wrong-value", BC2 + ["--view", "multi"], "unknown view")
    add("wrong-value", ["train-policy", "--task", "grasp", "--kind", "bc", "--demos", DEMOS, "--out", "p2.pt"], "grasp")
    add("missing-arg", ["train-policy", "--task", "push", "--kind", "bc", "--out", "p2.pt"], "bc without --demos")
    add("missing-arg", ["train-policy", "--task", "push", "--kind", "dagger", "--out", "p2.pt"], "dagger without --selector")
    add("wrong-kind", BCK2 + [DEMO], "a demo as demonstrations")
    add("wrong-kind", BCK2 + [PD], "planner data as demonstrations")
    add("wrong-kind", BCK2 + ["labels_badman"], "a damaged label dataset as demonstrations")
    add("file-for-dir", BCK2 + [f"{DEMOS}/0123456789abcdef.npz"], "one demo file instead of its directory")
    add("corrupt-file", BCK2 + ["demos_badmeta"], "a demo whose meta is not JSON")
    add("corrupt-file", BCK2 + ["demos_zero"], "a zero-byte demo")
    add("wrong-kind", BCK2 + ["demos_none"], "demonstrations with no demo")
    add("corrupt-file", BCK2 + ["demos_badman"], "demonstrations whose manifest is damaged")
    add("wrong-kind", BCK2 + ["demos_world0"], "demonstrations of another world")
    add("corrupt-file", BCK2 + ["demos_short"], "a demo whose arrays disagree in length")
    add("missing-file", BCK2 + [LOOP], "a symlink to itself as demonstrations")
    add("missing-file", BCK2 + ["demos "], "demonstrations named with a trailing space")
    add("wrong-kind", DGK2 + [RLP], "an RL policy as dagger's selector")
    add("wrong-kind", DGK2 + ["nochecksum.pt"], "a torch file without checksum as selector")
    add("corrupt-file", DGK2 + ["tampered.pt"], "a selector whose weights no longer match its checksum")
    add("corrupt-file", DGK2 + ["zeros.pt"], "4 KiB of zeros as selector")
    add("dir-for-file", DGK2 + ["sel_dir.pt"], "a directory named .pt as selector")
    add("wrong-kind", DGK2 + [DG], "a DAgger policy as its own selector")
    add("empty", DGK2 + [""], "empty --selector")
    add("out-bad", BC2[:-2] + ["--out", "tailcut.pt"], "--out an existing cut selector")
    add("out-bad", BC2[:-2] + ["--out", "bc_trunc.pt"], "--out an existing truncated push policy")
    add("out-bad", BC2[:-2] + ["--out", "planner_v0.pt"], "--out a grasp planner checkpoint")
    add("file-for-dir", BC2[:-2] + ["--out", "sel_dir.pt"], "--out a directory named .pt")
    add("out-bad", BC2[:-2] + ["--out", "p2.pt.bak"], "--out .pt.bak")
    add("out-inside", BC2[:-2] + ["--out", f"{SYM_DEMOS}/p.pt"], "--out inside its demos, through a symlink")
    add("out-inside", BC2[:-2] + ["--out", "labels_noobs/p.pt"], "--out inside a damaged label dataset")
    add("out-inside", BC2[:-2] + ["--out", f"{PD}/analytic/p.pt"], "--out deep inside planner data")
    add("empty", BC2[:-2] + ["--out", ""], "empty --out")
    add("out-bad", BC2[:-2] + ["--out", BC, "--epochs", "0"], "existing push policy, zero epochs")
    add("out-bad", DG2[:-2] + ["--out", DG, "--mix", "2"], "existing DAgger policy, mix 2")
    add("out-bad", BC2[:-2] + ["--out", "new_tp/sub/p.pt", "--shift", "-2"], "negative shift, new nested --out")
    crafted(BCK2 + [K2 + "demos_raw"], "train-policy --demos: a pickle named .npz")
    crafted(BCK2 + [K2 + "demos_meta"], "train-policy --demos: a pickled object as the demo's meta")
    crafted(DGK2 + [K2 + "open_p2.pt"], "train-policy --selector: protocol-2 pickle calling open")
    crafted(DGK2 + [K2 + "evil.ckpt"], "train-policy --selector: torch file named .ckpt")
    crafted(BC2[:-2] + ["--out", K2 + "evil_policy.pt"], "train-policy --out: a push-policy-looking crafted file")
    add("abbreviation", ["train-policy", "--task", "push", "--ki", "bc", "--demos", DEMOS, "--out", "p2.pt"], "--ki")
    add("abbreviation", BC2 + ["--epo", "2"], "--epo for --epochs")
    add("unknown-flag", BC2 + ["--lr", "0.001"], "train's --lr")

    # -- collect --------------------------------------------------------------------------------
    C2 = ["collect", "--task", "grasp", "--split", "test", "--out", "c2", "--limit", "1", "--workers", "1", "--repeats", "1"]
    CM2 = ["collect", "--task", "grasp", "--out", "c2", "--workers", "1", "--repeats", "1", "--meshes", BOX]
    CR = ["collect", "--task", "grasp", "--split", "train", "--out", "c2", "--limit", "1", "--repeats", "1",
          "--workers", "1", "--reuse"]
    CO = ["collect", "--task", "grasp", "--split", "train", "--limit", "1", "--repeats", "1", "--workers", "1", "--out"]
    add("out-of-range", C2[:-2] + ["--repeats", "21"], "repeats one past the cap")
    add("out-of-range", C2 + ["--extra-views", "31"], "extra views one past the cap")
    add("wrong-type", C2 + ["--extra-views", "1.5"], "fractional extra views")
    add("out-of-range", ["collect", "--task", "push", "--split", "train", "--out", "c2", "--spread", "616"],
        "spread one past the split")
    add("wrong-type", ["collect", "--task", "grasp", "--split", "test", "--out", "c2", "--spread", "ten"], "spread in words")
    add("no-effect", C2 + ["--scale", "1"], "--scale without --meshes")
    add("no-effect", C2 + ["--mass", "0.5"], "--mass without --meshes")
    add("conflict", ["collect", "--task", "push", "--split", "test", "--out", "c2", "--limit", "1", "--heuristics"],
        "--heuristics for push")
    for value, cat, why in (("0.1:", "wrong-type", "size range without HI"), ("0:0.1", "out-of-range", "size range from 0"),
                            ("0.05:0.08:0.1", "wrong-type", "three-part size"), ("inf", "out-of-range", "infinite size"),
                            ("0.1:inf", "out-of-range", "range to inf"), ("nan:0.2", "out-of-range", "range from NaN"),
                            ("-0.1:0.2", "out-of-range", "range from a negative"), ("0.1 m", "wrong-type", "size with a unit")):
        add(cat, CM2 + ["--size", value], why)
    add("out-of-range", CM2 + ["--density", "0"], "zero density")
    add("out-of-range", CM2 + ["--density", "nan"], "NaN density")
    add("out-of-range", CM2 + ["--mass", "-inf"], "mass -inf")
    add("out-of-range", CM2 + ["--scale", "-0.5"], "negative scale")
    add("out-of-range", CM2 + ["--poses", "101"], "poses one past the cap")
    add("out-of-range", CM2 + ["--mesh-seed", "4294967296"], "mesh seed 2**32")
    add("empty", CM2 + ["--material", ""], "empty material")
    add("wrong-value", CM2 + ["--material", "Rubber"], "material in capitals")
    add("bad-mesh", CM2[:-1] + [BAD2[:-1]], "a folder of other bad meshes")
    add("bad-mesh", CM2[:-1] + [BAD2 + "*.obj"], "a glob of only bad OBJs")
    add("wrong-kind", CM2[:-1] + [SG], "a checkpoint as --meshes")
    add("wrong-kind", CM2[:-1] + [L], "a label dataset as the mesh folder")
    add("missing-file", CM2[:-1] + ["meshes/*.STL"], "a glob in the wrong case")
    add("missing-file", CM2[:-1] + ["pybullet"], "near the pybullet_data keyword")
    crafted(CM2[:-1] + [K2 + "evil.stl"], "collect --meshes: a pickle named .stl")
    add("wrong-type", C2 + ["--behaviors", "first:3.5"], "first:3.5")
    add("wrong-value", C2 + ["--behaviors", "first:"], "first: without N")
    add("wrong-value", C2 + ["--behaviors", "FIRST:3"], "FIRST:3")
    add("wrong-value", C2 + ["--behaviors", "table2,first:3"], "table2 and first:3 in one")
    add("conflict", C2 + ["--behaviors", f"{BEHAVIOR},{BEHAVIOR}"], "one behavior twice")
    add("wrong-value", C2 + ["--behaviors", "table3"], "table3 does not exist")
    add("wrong-value", ["collect", "--task", "transport", "--split", "test", "--out", "c2", "--limit", "1",
                        "--behaviors", "table2"], "table2 for transport")
    add("corrupt-file", CR + ["labels_badobs"], "--reuse a dataset with a truncated observations.h5")
    add("corrupt-file", CR + ["labels_badman"], "--reuse a dataset with a broken manifest")
    add("wrong-kind", CR + [DEMOS], "--reuse demonstrations")
    add("wrong-kind", CR + [PD], "--reuse planner data")
    add("file-for-dir", CR + [SG], "--reuse a checkpoint")
    add("empty", CR + [""], "empty --reuse")
    add("missing-file", CR + ["labels "], "--reuse with a trailing space")
    add("corrupt-file", CR + ["labels_noobs"], "--reuse a dataset without observations.h5")
    add("missing-file", CR + [LOOP], "--reuse a symlink to itself")
    add("wrong-kind", ["collect", "--task", "grasp", "--split", "test", "--out", "c2", "--limit", "1", "--reuse", L],
        "grasp/train labels reused for grasp/test")
    add("out-other", CO + ["eval_badjson"], "--out a damaged evaluation")
    add("out-other", CO + [SYM_DEMOS], "--out a symlink to demonstrations")
    add("out-other", CO + ["demos_none"], "--out demonstrations without a demo")
    add("out-inside", CO + [f"{EVD}/report.md"], "--out an evaluation's report")
    add("out-bad", CO + [f"{LOOP}/c"], "--out under a symlink to itself")
    add("out-bad", CO + [DANGLING], "--out a dangling symlink")
    add("out-other", CO + [L, "--extra-views", "31"], "existing labels, extra views past the cap")
    add("out-other", CO + [L, "--behaviors", "first:0"], "existing labels, first:0")
    add("out-other", CO + [L, "--source", "multiview"], "existing labels, another state source")
    add("out-bad", CO + ["new_c/sub", "--reuse", "labels_badman"], "a broken --reuse, new nested --out")
    add("out-bad", ["collect", "--task", "grasp", "--out", "new_c2", "--meshes", BAD2[:-1], "--workers", "1"],
        "only bad meshes, new --out")
    add("abbreviation", C2 + ["--heur"], "--heur for --heuristics")
    add("abbreviation", C2 + ["--beh", "table2"], "--beh for --behaviors")
    add("abbreviation", ["collect", "--task", "grasp", "--split", "test", "--out", "c2", "--extra", "1"],
        "--extra for --extra-views")
    add("unknown-flag", C2 + ["--seed", "1"], "--seed it does not have")
    add("wrong-value", C2 + ["--source", "Multiview"], "source in capitals")
    add("missing-arg", ["collect", "--task", "grasp", "--split", "test"], "no --out")

    # -- train ----------------------------------------------------------------------------------
    T2 = ["train", "--task", "grasp", "--data", L, "--out", "new2.pt"]
    TD2 = ["train", "--task", "grasp", "--out", "new2.pt", "--data"]
    for flag, value, why in (("--batch", "4097", "batch one past the cap"), ("--lr", "10.5", "lr past the cap"),
                             ("--lr", "-0.0", "lr -0.0"), ("--lr", "1e-400", "lr that underflows to 0"),
                             ("--min-views", "31", "min views past the cap"), ("--max-views", "0", "zero max views"),
                             ("--aux-occupancy", "100.5", "aux weight past the cap"),
                             ("--turn-augment", "1.0001", "turn fraction just over 1"),
                             ("--turn-augment", "-inf", "turn fraction -inf"), ("--limit", "0", "zero limit"),
                             ("--epochs", "-0", "epochs -0"), ("--seed", "-4294967296", "seed -2**32")):
        add("out-of-range", T2 + [flag, value], why)
    for flag, value, why in (("--lr", "0,001", "decimal comma"), ("--batch", "8.0", "batch in float notation"),
                             ("--epochs", "1e1", "epochs in float notation"), ("--seed", "True", "seed True")):
        add("wrong-type", T2 + [flag, value], why)
    for flag, value, why in (("--encoder", "3D", "encoder in capitals"), ("--config", "Original", "config capitalised"),
                             ("--train-views", "back", "unknown train views"), ("--behaviors", "bottom", "unknown behaviors"),
                             ("--device", "cuda:0", "device with an index")):
        add("wrong-value", T2 + [flag, value], why)
    add("no-effect", T2 + ["--add-to", SG, "--soft-labels"], "--soft-labels with --add-to")
    add("no-effect", T2 + ["--add-to", SG, "--goal-frame"], "--goal-frame with --add-to")
    add("no-effect", T2 + ["--add-to", SG, "--config", "original"], "--config with --add-to")
    add("no-effect", T2 + ["--add-to", SG, "--train-views", "front"], "--train-views with --add-to")
    add("no-effect", T2 + ["--calibrate", SG, "--turn-augment", "0.5"], "--turn-augment with --calibrate")
    add("no-effect", T2 + ["--calibrate", SG, "--limit", "1"], "--limit with --calibrate")
    add("no-effect", T2 + ["--calibrate", SG, "--behaviors", "top"], "--behaviors with --calibrate")
    add("no-effect", T2 + ["--calibrate", SG, "--device", "cpu"], "--device with --calibrate")
    add("no-effect", T2 + ["--train-views", "front", "--min-views", "1", "--max-views", "1"],
        "--min/max-views 1 with --train-views front")
    add("empty", T2 + ["--add-to", ""], "empty --add-to")
    add("empty", T2 + ["--calibrate", ""], "empty --calibrate")
    add("empty", T2[:-2] + ["--out", ""], "empty --out")
    add("empty", T2 + ["--test-data", "   "], "spaces as --test-data")
    add("conflict", ["train", "--task", "grasp", "--data", L, L, "--out", "new2.pt"], "one dataset twice")
    add("conflict", ["train", "--task", "grasp", "--data", L, f"./{L}/", "--out", "new2.pt"], "one dataset spelt two ways")
    add("wrong-kind", TD2 + [PD], "planner data as --data")
    add("wrong-kind", TD2 + [DEMO], "a demo as --data")
    add("file-for-dir", TD2 + [f"{L}/observations.h5"], "a dataset's observations.h5 as --data")
    add("corrupt-file", TD2 + ["labels_noobs"], "a dataset without observations.h5")
    add("corrupt-file", TD2 + ["labels_emptyman"], "a dataset with an empty manifest")
    add("corrupt-file", TD2 + ["labels_badconfigs"], "a dataset with a cut configs.jsonl")
    add("corrupt-file", TD2 + ["labels_nojournal"], "a dataset without its journal and labels")
    add("corrupt-file", TD2 + [L, "labels_badobs"], "a good dataset and a damaged one")
    add("missing-file", TD2 + [LOOP], "a symlink to itself as --data")
    add("missing-file", TD2 + ["labels "], "--data with a trailing space")
    add("wrong-kind", ["train", "--task", "push", "--data", "labels_pushclaim", "--out", "new2.pt"],
        "a dataset claiming push but labelling grasp behaviors")
    add("corrupt-file", T2 + ["--test-data", "labels_badobs"], "a damaged --test-data")
    add("wrong-kind", T2 + ["--test-data", DEMOS], "demonstrations as --test-data")
    add("wrong-kind", T2 + ["--test-data", "labels_pushclaim"], "push-claiming --test-data for grasp")
    add("wrong-kind", T2 + ["--add-to", ST], "a transport selector to grow on grasp data")
    add("wrong-kind", T2 + ["--add-to", RLP], "an RL policy to grow")
    add("corrupt-file", T2 + ["--add-to", "tampered.pt"], "a tampered selector to grow")
    add("dir-for-file", T2 + ["--add-to", "sel_dir.pt"], "a directory named .pt to grow")
    add("wrong-kind", T2 + ["--calibrate", "nochecksum.pt"], "a torch file without checksum to calibrate")
    add("wrong-kind", T2 + ["--calibrate", ST], "a transport selector to calibrate on grasp data")
    add("corrupt-file", T2 + ["--calibrate", "headbad.pt"], "a selector with a broken zip signature")
    add("wrong-kind", T2 + ["--calibrate", "json.pt"], "JSON named .pt to calibrate")
    add("dir-for-file", T2 + ["--add-to", "meshes"], "a mesh folder to grow")
    add("out-bad", T2[:-2] + ["--out", "zeros.pt"], "--out an existing file of zeros")
    add("file-for-dir", T2[:-2] + ["--out", "sel_dir.pt"], "--out a directory named .pt")
    add("out-inside", T2[:-2] + ["--out", f"{SYM_EVAL}/x.pt"], "--out inside an evaluation, through a symlink")
    add("out-inside", T2[:-2] + ["--out", "labels_badman/x.pt"], "--out inside a damaged label dataset")
    add("out-inside", T2[:-2] + ["--out", "demos_v3/x.pt"], "--out inside old demonstrations")
    add("out-bad", T2[:-2] + ["--out", "new2.ckpt"], "--out .ckpt")
    add("out-bad", T2[:-2] + ["--out", RLP], "--out an RL policy")
    add("out-bad", T2[:-2] + ["--out", SG, "--epochs", "0"], "existing selector, zero epochs")
    add("out-bad", T2[:-2] + ["--out", SG, "--min-views", "9", "--max-views", "3"], "existing selector, min > max views")
    add("out-bad", T2[:-2] + ["--out", "new_t/sub/x.pt", "--turn-augment", "2.5"], "bad turn fraction, new nested --out")
    add("corrupt-file", T2 + ["--add-to", SG, "--test-data", "labels_badobs"], "--add-to with a damaged --test-data")
    crafted(T2 + ["--add-to", K2 + "evil_sum.pt"], "train --add-to: a checksum key beside a pickled callable")
    crafted(T2 + ["--calibrate", K2 + "system_legacy.pt"], "train --calibrate: legacy torch file calling os.system")
    crafted(T2[:-2] + ["--out", K2 + "open_p2.pt"], "train --out: an existing protocol-2 pickle (it is read)")
    crafted(T2 + ["--add-to", K2 + "evil_data_as.pt"], "train --add-to: an SB3 zip with a live pickle, named .pt")
    add("abbreviation", T2 + ["--soft"], "--soft for --soft-labels")
    add("abbreviation", T2 + ["--enc", "2d"], "--enc for --encoder")
    add("abbreviation", T2 + ["--turn", "0.5"], "--turn for --turn-augment")
    add("abbreviation", T2 + ["--min", "2"], "--min for --min-views")
    add("unknown-flag", T2 + ["--aux_occupancy", "0.1"], "underscore for dash in a flag")
    add("unknown-flag", T2 + ["--views", "3"], "evaluate's --views")

    # -- train-planner --------------------------------------------------------------------------
    P2 = ["train-planner", "--kind", "dexnet", "--out", "planner2.pt", "--data", "pdata2", "--workers", "1",
          "--splits", "train-xl:1"]
    PG2 = ["train-planner", "--kind", "graspnet_6dof", "--out", "planner2.pt", "--data", "pdata2", "--workers", "1",
           "--splits", "train-xl:1"]
    P3 = P2[:-2]
    for value, why in (("train-xl:5;train-everyday:5", "pairs separated by ;"), ("train-xl=5", "= for :"),
                       ("train-xl:0x5", "hex count"), ("train-xl:1.0", "count in float notation")):
        add("wrong-type", P3 + ["--splits", value], why)
    for value, why in (("train-xl:-0", "count -0"), ("train-everyday:801", "count one past the split"),
                       ("train-xl:2601", "count one past train-xl")):
        add("out-of-range", P3 + ["--splits", value], why)
    add("empty", P3 + ["--splits", ",,,"], "only separators")
    add("wrong-value", P3 + ["--splits", "Train-XL:5"], "split in capitals")
    add("conflict", P3 + ["--splits", "train-xl:5,train-everyday:5,train-xl:1"], "a split twice, apart")
    add("wrong-type", P2 + ["--epochs", "1.5"], "fractional epochs")
    add("out-of-range", P2 + ["--max-examples", "0"], "zero examples")
    add("wrong-type", P2 + ["--finetune-epochs", "1e2"], "finetune epochs in float notation")
    add("out-of-range", P2 + ["--finetune-configs", "-0"], "finetune configs -0")
    add("wrong-type", P2 + ["--seed", "1e9"], "seed in float notation")
    add("wrong-type", PG2 + ["--steps", "1.5"], "fractional steps")
    add("wrong-type", PG2 + ["--steps", "nan"], "NaN steps")
    add("no-effect", PG2 + ["--epochs", "3"], "dexnet's --epochs with graspnet")
    add("no-effect", PG2 + ["--finetune-epochs", "0"], "dexnet's --finetune-epochs 0 with graspnet")
    add("no-effect", P2 + ["--steps", "1"], "graspnet's --steps 1 with dexnet")
    add("no-effect", P2 + ["--finetune-epochs", "0", "--finetune-configs", "1"], "finetune configs 1 without finetuning")
    add("conflict", P2 + ["--backend", "ray", "--address", "127.0.0.1:1"], "--workers with a Ray cluster's --address")
    PO = ["train-planner", "--kind", "dexnet", "--data", "pdata2", "--workers", "1", "--out"]
    PD2 = ["train-planner", "--kind", "dexnet", "--out", "planner2.pt", "--workers", "1", "--splits", "train-xl:1",
           "--data"]
    add("out-bad", PO + ["bc_trunc.pt"], "--out a truncated push policy")
    add("file-for-dir", PO + ["sel_dir.pt"], "--out a directory named .pt")
    add("out-bad", PO + ["tampered.pt"], "--out a tampered selector")
    add("out-inside", PO + [f"{SYM_DEMOS}/p.pt"], "--out inside demonstrations, through a symlink")
    add("out-inside", PO + ["labels_noobs/p.pt"], "--out inside a damaged label dataset")
    add("empty", PO + [""], "empty --out")
    add("out-bad", PO + ["planner2.onnx"], "--out .onnx")
    add("out-other", PD2 + ["labels_badman"], "--data a damaged label dataset")
    add("out-other", PD2 + ["demos_v3"], "--data old demonstrations")
    add("out-other", PD2 + [SYM_EVAL], "--data a symlink to an evaluation")
    add("out-bad", PD2 + [LOOP], "--data a symlink to itself")
    add("out-other", PD2 + [f"{DEMO}/grasp"], "--data a demo's task folder")
    add("file-for-dir", PD2 + [BOX], "--data a mesh file")
    add("out-other", PD2 + ["eval_badjson"], "--data a damaged evaluation")
    crafted(PD2 + [K2 + "pd_raw"], "train-planner --data: a pickle named as its analytic .npz")
    crafted(PD2 + [K2 + "pd_obj"], "train-planner --data: an analytic .npz holding an object array")
    crafted(PO + [K2 + "evil_planner.pt"], "train-planner --out: a planner-looking crafted file (it is read)")
    add("out-other", ["train-planner", "--kind", "dexnet", "--out", "planner2.pt", "--data", PD, "--workers", "1",
                      "--finetune-configs", "0"], "existing planner data, zero finetune configs")
    add("out-bad", ["train-planner", "--kind", "dexnet", "--out", "new_p/sub/planner.pt", "--data", "new_pd/sub",
                    "--splits", "train-xl:0"], "zero count, new nested --out and --data")
    add("abbreviation", P2 + ["--max", "10"], "--max for --max-examples")
    add("abbreviation", P2 + ["--finetune-e", "0"], "--finetune-e for --finetune-epochs")
    add("unknown-flag", P2 + ["--finetune_epochs", "0"], "underscore for dash in a flag")
    add("missing-arg", ["train-planner", "--kind", "dexnet", "--out", "planner2.pt"], "no --data")

    # -- evaluate -------------------------------------------------------------------------------
    E2 = ["evaluate", "--task", "grasp", "--out", "e2", "--limit", "1", "--workers", "1", "--videos", "0"]
    EG2 = E2 + ["--selector", SG]
    EP2 = ["evaluate", "--task", "push", "--out", "e2", "--limit", "1", "--workers", "1", "--videos", "0", "--selector", SP]
    EPO = ["evaluate", "--task", "push", "--out", "e2", "--limit", "1", "--workers", "1", "--videos", "0",
           "--policies-only", "--policy", f"bc={BC}"]
    for value, cat, why in ((RLP, "wrong-kind", "an RL policy"), ("tampered.pt", "corrupt-file", "a tampered selector"),
                            ("zeros.pt", "corrupt-file", "4 KiB of zeros"), ("gz.pt", "corrupt-file", "a gzipped selector"),
                            ("png.pt", "wrong-kind", "a PNG named .pt"), ("sel_dir.pt", "dir-for-file", "a directory named .pt"),
                            (f"{L}/labels.parquet", "wrong-kind", "a parquet file"),
                            (DANGLING, "missing-file", "a dangling symlink"), ("   ", "empty", "spaces")):
        add(cat, E2 + ["--selector", value], f"{why} as --selector")
    add("empty", EG2 + ["--selector-2d", ""], "empty --selector-2d")
    add("empty", EG2 + ["--selector-top", ""], "empty --selector-top")
    add("corrupt-file", EG2 + ["--selector-2d", "tailcut.pt"], "a cut 2d selector")
    add("wrong-kind", EG2 + ["--selector-top", ST], "a transport selector as the top one")
    add("wrong-kind", EG2 + ["--selector-2d", RLP], "an RL policy as the 2d selector")
    add("wrong-value", EG2 + ["--extra", ""], "empty --extra")
    add("wrong-kind", EG2 + ["--extra", f"x={RLP}"], "an RL policy as --extra")
    add("dir-for-file", EG2 + ["--extra", "x=sel_dir.pt"], "a directory as --extra")
    add("conflict", EG2 + ["--extra", f"top_grasps_only={SG}"], "--extra named like the top selector")
    add("corrupt-file", EG2 + ["--extra", "x=headbad.pt"], "a broken zip as --extra")
    add("wrong-kind", EG2 + ["--policy", f"dexnet={RLP}"], "an RL policy as grasp planner")
    add("wrong-kind", EG2 + ["--policy", "dexnet=planner_v0.pt"], "a planner of an old version")
    add("wrong-kind", EG2 + ["--policy", f"graspnet_6dof={BC}"], "a push policy as graspnet")
    add("corrupt-file", EG2 + ["--policy", "x=zeros.pt"], "zeros as a planner")
    add("wrong-value", EG2 + ["--policy", ""], "empty --policy")
    add("conflict", EG2 + ["--policy", f"selector_3d={BC}"], "--policy named like the selector")
    add("wrong-kind", EP2 + ["--policy", "rl=rl_push.json"], "an RL policy's summary JSON as the policy")
    add("corrupt-file", EP2 + ["--policy", "bc=bc_trunc.pt"], "a truncated push policy")
    add("dir-for-file", EP2 + ["--policy", f"bc={DEMOS}"], "a directory as push policy")
    add("no-effect", EPO + ["--abstain-below", "0.5"], "--abstain-below with --policies-only")
    add("no-effect", EPO + ["--extra", f"x={SP}"], "--extra with --policies-only")
    add("no-effect", EPO + ["--selector-top", SP], "--selector-top with --policies-only")
    add("empty", EG2 + ["--labels", ""], "empty --labels")
    add("corrupt-file", EG2 + ["--labels", "labels_badobs"], "labels with a truncated observations.h5")
    add("corrupt-file", EG2 + ["--labels", "labels_noobs"], "labels without observations.h5")
    add("wrong-kind", EG2 + ["--labels", PD], "planner data as --labels")
    add("missing-file", EG2 + ["--labels", LOOP], "a symlink to itself as --labels")
    add("empty", EG2 + ["--train-labels", ""], "empty --train-labels")
    add("wrong-kind", EG2 + ["--train-labels", "labels_pushclaim"], "push-claiming train labels for grasp")
    add("wrong-kind", EP2 + ["--labels", "labels_pushclaim"], "push-claiming train labels as push test labels")
    add("wrong-type", EG2 + ["--views", "30.0"], "views in float notation")
    add("wrong-type", EG2 + ["--views", "0x3"], "hex views")
    add("out-of-range", EG2 + ["--tries", "-1"], "negative tries")
    add("wrong-type", EG2 + ["--tries", "5.5"], "fractional tries")
    add("out-of-range", EG2 + ["--abstain-below", "1.0000001"], "threshold just over 1")
    add("out-of-range", EG2 + ["--abstain-below", "-inf"], "threshold -inf")
    add("wrong-type", EG2 + ["--abstain-below", "50%"], "threshold as a percentage")
    add("wrong-type", E2[:-2] + ["--videos", "1e2", "--selector", SG], "videos in float notation")
    add("wrong-type", E2[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--limit", "0x1"], "hex limit")
    add("wrong-type", E2[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--spread", "1.5"], "fractional spread")
    add("out-of-range", E2[:5] + ["--workers", "1", "--videos", "0", "--selector", SG, "--spread", "221"],
        "spread one past the split")
    add("wrong-value", EG2 + ["--protocols", "random unseen"], "protocols separated by a space")
    add("empty", EG2 + ["--protocols", ","], "only a separator")
    add("wrong-value", EG2 + ["--protocols", "all"], "protocols all")
    add("no-effect", EG2 + ["--protocols", "front", "--views", "3"], "--views (its default) with --protocols front")
    add("no-effect", EG2 + ["--size", "0.1"], "--size without --meshes")
    add("no-effect", EG2 + ["--mass", "0.3"], "--mass without --meshes")
    add("no-effect", EG2 + ["--scale", "2"], "--scale without --meshes")
    add("empty", EG2 + ["--backend", "local", "--address", ""], "empty --address")
    add("out-of-range", EG2 + ["--meshes", BOX, "--mass", "0"], "zero mesh mass")
    add("out-of-range", EG2 + ["--meshes", BOX, "--density", "inf"], "infinite density")
    add("out-of-range", EG2 + ["--meshes", BOX, "--poses", "0"], "zero poses")
    add("out-of-range", EG2 + ["--meshes", BOX, "--mesh-seed", "-1"], "negative mesh seed")
    add("wrong-value", EG2 + ["--meshes", BOX, "--material", "Plastic"], "material capitalised")
    add("empty", EG2 + ["--meshes", ""], "empty --meshes")
    add("bad-mesh", EG2 + ["--meshes", BAD2[:-1]], "a folder of other bad meshes")
    add("out-of-range", EG2 + ["--meshes", BOX, "--size", "0:0"], "size range 0:0")
    add("wrong-value", EP2 + ["--source", "Ground_truth"], "source capitalised")
    EO = ["evaluate", "--task", "grasp", "--selector", SG, "--limit", "1", "--workers", "1", "--videos", "0", "--out"]
    add("out-other", EO + ["eval_badjson"], "--out an evaluation whose mark is cut")
    add("out-other", EO + [SYM_DEMOS], "--out a symlink to demonstrations")
    add("out-other", EO + ["demos_none"], "--out demonstrations without a demo")
    add("out-other", EO + ["labels_noobs"], "--out a damaged label dataset")
    add("out-inside", EO + [f"{EVD}/report.md"], "--out an evaluation's report")
    add("out-bad", EO + [DANGLING], "--out a dangling symlink")
    add("file-for-dir", EO + [BOX], "--out a mesh file")
    add("out-bad", EO + [LOOP], "--out a symlink to itself")
    EV_OLD = ["evaluate", "--task", "push", "--out", EVD, "--selector", SP, "--limit", "1", "--workers", "1", "--videos", "0"]
    add("out-other", EV_OLD + ["--tries", "0"], "existing evaluation, zero tries")
    add("out-other", EV_OLD + ["--abstain-below", "2"], "existing evaluation, threshold 2")
    add("out-other", EV_OLD + ["--policy", "bc=bc_trunc.pt"], "existing evaluation, a truncated policy")
    add("out-other", EV_OLD + ["--labels", L], "existing evaluation, grasp labels for push")
    add("out-other", EV_OLD + ["--protocols", "random,random"], "existing evaluation, a protocol twice")
    add("out-bad", ["evaluate", "--task", "grasp", "--selector", SG, "--out", "new_e/sub", "--limit", "1", "--workers", "1",
                    "--labels", "labels_badobs"], "damaged labels, new nested --out")
    add("out-bad", ["evaluate", "--task", "grasp", "--selector", SG, "--out", "new_e3", "--limit", "1", "--workers", "1",
                    "--meshes", BOX, "--mass", "-1"], "negative mesh mass, new --out")
    crafted(E2 + ["--selector", K2 + "evil_sum.pt"], "evaluate --selector: a checksum key beside a pickled callable")
    crafted(EG2 + ["--selector-2d", K2 + "open_p2.pt"], "evaluate --selector-2d: protocol-2 pickle calling open")
    crafted(EG2 + ["--selector-top", K2 + "system_legacy.pt"], "evaluate --selector-top: legacy torch, os.system")
    crafted(EG2 + ["--extra", f"x={K2}evil.pth"], "evaluate --extra: a torch file named .pth")
    crafted(EG2 + ["--extra", f"x={K2}evil.ckpt"], "evaluate --extra: a torch file named .ckpt")
    crafted(EG2 + ["--policy", f"dexnet={K2}evil_planner.pt"], "evaluate grasp --policy: a planner-looking crafted file")
    crafted(EG2 + ["--policy", f"graspnet_6dof={K2}evil_data_as.pt"], "evaluate --policy graspnet: SB3 zip, live data")
    crafted(EP2 + ["--policy", f"bc={K2}evil_policy.pt"], "evaluate push --policy: a policy-looking crafted file")
    crafted(EP2 + ["--policy", f"rl={K2}evil_data.zip"], "evaluate push --policy: SB3 zip whose data JSON pickles")
    crafted(EP2 + ["--policy", f"rl={K2}evil_rl.pt"], "evaluate push --policy: an RL-looking crafted file")
    crafted(EP2 + ["--policy", f"x={K2}open_p2.pkl"], "evaluate push --policy: protocol-2 .pkl calling open")
    crafted(EG2 + ["--meshes", K2 + "evil.stl"], "evaluate --meshes: a pickle named .stl")
    crafted(EG2 + ["--labels", K2 + "pd_raw"], "evaluate --labels: crafted planner data")
    add("abbreviation", EG2 + ["--abstain", "0.5"], "--abstain for --abstain-below")
    add("abbreviation", EG2 + ["--proto", "front"], "--proto for --protocols")
    add("abbreviation", EG2 + ["--policies"], "--policies for --policies-only")
    add("abbreviation", EG2 + ["--train", L], "--train for --train-labels")
    add("abbreviation", EG2[:-6] + ["--video", "0", "--selector", SG], "--video for --videos")
    add("unknown-flag", EG2 + ["--selector_2d", SG], "underscore for dash in a flag")
    add("unknown-flag", EG2 + ["--epochs", "3"], "train's --epochs")

    # -- dataset --------------------------------------------------------------------------------
    for d, cat, why in (("labels_noobs", "corrupt-file", "no observations.h5"),
                        ("labels_emptyman", "corrupt-file", "an empty manifest"),
                        ("labels_badconfigs", "corrupt-file", "a cut configs.jsonl"),
                        ("labels_nojournal", "corrupt-file", "no journal and no labels"),
                        (LOOP, "missing-file", "a symlink to itself"), (DANGLING, "missing-file", "a dangling symlink"),
                        (SYM_EVAL, "wrong-kind", "a symlink to an evaluation"), ("meshes", "wrong-kind", "a mesh folder"),
                        (f"{L}/observations.h5", "file-for-dir", "a dataset's observations.h5"),
                        ("labels ", "missing-file", "a trailing space")):
        add(cat, ["dataset", "info", d], why)
    crafted(["dataset", "info", K2 + "demos_raw"], "dataset info: crafted demonstrations")
    crafted(["dataset", "info", K2 + "pd_obj"], "dataset info: crafted planner data")
    add("unknown-flag", ["dataset", "info", L, "labels_noobs"], "two directories")
    add("abbreviation", ["dataset", "inf", L], "inf for info")
    add("unknown-flag", ["dataset", "--json", "info", L], "--json before the action")
    add("missing-arg", ["dataset", "info", "--json"], "--json and no directory")

    # -- physics-facts --------------------------------------------------------------------------
    add("unknown-flag", ["physics-facts", "--out", "facts.json"], "an --out it does not have")
    add("abbreviation", ["physics-facts", "--j"], "--j for --json")
    add("unknown-flag", ["physics-facts", "--JSON"], "--JSON in capitals")
    add("unknown-flag", ["physics-facts", "json"], "json without dashes")
    add("unknown-flag", ["physics-facts", "--task", "grasp"], "a --task it does not have")

    # -- bench ----------------------------------------------------------------------------------
    add("out-of-range", ["bench", "sim", "--steps", "10000001"], "steps one past the cap")
    add("wrong-type", ["bench", "sim", "--steps", "150.0"], "steps in float notation")
    add("empty", ["bench", "sim", "--steps", ""], "empty steps")
    add("no-effect", ["bench", "transport", "--steps", "300"], "--steps for transport")
    add("no-effect", ["bench", "selector", "--steps", "3000"], "--steps (its default) for selector")
    add("unknown-flag", ["bench", "sim", "collect"], "two benchmarks")
    add("wrong-value", ["bench", "simulation"], "simulation for sim")
    add("missing-arg", ["bench", "--steps", "500"], "--steps and no benchmark")
    add("abbreviation", ["bench", "sim", "--step", "200"], "--step for --steps")

    # -- '.' and '..' as paths, from inside other directories (cwd) -------------------------------
    add("out-other", ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "."],
        "--out . in a foreign unicode dir", cwd=SPACE)
    add("out-other", ["demos", "--task", "push", "--limit", "1", "--out", "."], "--out . in an evaluation", cwd=EVD)
    add("out-other", ["train-planner", "--kind", "dexnet", "--out", "../p.pt", "--data", "."],
        "--data . in a foreign dir", cwd="foreign")
    add("out-other", ["evaluate", "--task", "grasp", "--selector", f"../{SG}", "--limit", "1", "--out", "."],
        "--out . in a label dataset", cwd=L)
    add("out-other", ["demo", "--task", "grasp", "--out", "..", "--objects", "1"], "--out .. (the sandbox)", cwd="empty ü dir")
    add("out-inside", ["render", "--out", "./x.png"], "--out ./x.png in demonstrations", cwd=DEMOS)
    add("out-inside", ["train", "--task", "grasp", "--data", ".", "--out", "./x.pt"], "--out in its own --data", cwd=L)
    add("wrong-kind", ["evaluate", "--task", "grasp", "--selector", "box copy ü.stl", "--limit", "1", "--out", "../e2"],
        "a unicode mesh as --selector", cwd=SPACE)
    add("out-bad", ["render", "--out", "a file.txt"], "--out an existing foreign .txt", cwd=SPACE)
    return out


LONG = "l" * 300  # a 300-byte path component (the file system's limit is 255)


def cases_holdout() -> list[dict]:
    """The holdout set: new bad inputs no code was mended against (differing from every default and
    fresh case and from tests/test_cli_errors.py, test_cli_flags.py and test_untrusted_files.py);
    its sandbox adds build_fresh_inputs and build_holdout_inputs."""
    out, add = _case_list()
    ALL = MARKERS + FRESH_MARKERS + HOLDOUT_MARKERS

    def crafted(args, why):
        add("crafted", args, why, ALL)

    # -- global ---------------------------------------------------------------------------------
    add("usage", ["physics_facts"], "underscore for dash in physics-facts")
    add("usage", ["train-planer", "--kind", "dexnet", "--out", "h_pl.pt", "--data", "h_pd"], "misspelt train-planner")
    add("usage", ["bench sim"], "command and argument in one word")
    add("unknown-flag", ["--task", "grasp", "objects", "--split", "test"], "a command's --task before the command")

    # -- objects --------------------------------------------------------------------------------
    add("wrong-value", ["objects", "--task", "grasp ", "--split", "test"], "task with a trailing space")
    add("wrong-value", ["objects", "--task", "push", "--split", "train-xl "], "split with a trailing space")
    add("empty", ["objects", "--task", "push", "--split", "train-everyday", "--category", ""], "empty category")
    add("empty", ["objects", "--task", "transport", "--split", "test", "--category", "   "], "spaces as category")
    add("wrong-value", ["objects", "--task", "grasp", "--split", "train", "--category", "../can"], "a path as category")
    add("repeated", ["objects", "--task", "grasp", "--split", "test", "--split", "train"], "--split given twice, differing")
    add("abbreviation", ["objects", "--task", "grasp", "--split", "test", "--categ", "can"], "--categ for --category")

    # -- render ---------------------------------------------------------------------------------
    R3 = ["render", "--out", "h.png"]
    R3M = R3 + ["--mesh", BOX]
    add("out-of-range", R3 + ["--pixels", "-0"], "pixels -0 (zero)")
    add("wrong-type", R3 + ["--pixels", "16.0"], "pixels in float notation")
    add("wrong-type", R3 + ["--index", "nan"], "NaN index")
    add("empty", R3 + ["--index", "   "], "spaces as index")
    add("wrong-type", R3 + ["--views", "random", "--seed", "nan"], "NaN seed")
    add("empty", R3 + ["--views", "random", "--seed", ""], "empty seed")
    add("out-of-range", R3M + ["--scale", "nan"], "NaN scale")
    add("out-of-range", R3M + ["--scale", "0"], "zero scale")
    add("out-of-range", R3M + ["--mass", "1e999"], "mass that overflows to inf")
    add("empty", R3M + ["--mass", ""], "empty mass")
    add("no-effect", R3 + ["--views", "paper", "--seed", "3"], "--seed with --views paper given")
    add("no-effect", R3 + ["--category", "cup", "--mass", "0.2"], "--mass with --category, no --mesh")
    add("empty", R3 + ["--split", ""], "empty split")
    add("empty", R3 + ["--task", ""], "empty task")
    add("wrong-value", R3 + ["--views", "RANDOM"], "views in capitals")
    for f, why in (("nul.stl", "a one-byte STL"), ("nan.stl", "an ASCII STL with a NaN vertex"),
                   ("zeroidx.obj", "OBJ faces with index 0"), ("claim.off", "OFF claiming 10^9 vertices"),
                   ("bin.ply", "binary PLY cut after its header"), ("line.obj", "OBJ whose one face is a line")):
        add("bad-mesh", R3 + ["--mesh", HOLD + "meshes/" + f], why)
    add("symlink", R3 + ["--mesh", HOLD + "sym_note.pt"], "a symlink to a text file as --mesh")
    add("through-file", R3 + ["--mesh", f"{NOTE}/box.stl"], "--mesh through a file")
    add("long-path", R3 + ["--mesh", LONG + ".stl"], "a 300-byte --mesh name")
    crafted(R3 + ["--mesh", K3 + "mesh.ply"], "render --mesh: a pickle calling subprocess named .ply")
    crafted(R3 + ["--mesh", K3 + "mesh.obj"], "render --mesh: a protocol-0 pickle calling Path.touch named .obj")
    add("long-path", ["render", "--out", LONG + ".png"], "a 300-byte --out name")
    add("through-file", ["render", "--out", HOLD + "lib_cut.json/h.png"], "--out through a JSON file")
    add("symlink", ["render", "--out", HOLD + "sym_chain/h.png"], "--out through a symlink to a dangling symlink")
    add("out-inside", ["render", "--out", f"{L}/sub/h.png"], "--out inside a label dataset")
    add("ordering", ["render", "--out", HOLD + "old.png", "--pixels", "2000"], "bad size, --out an existing file")
    add("ordering", ["render", "--out", "new_h_r/deep.png", "--views", "Random"], "bad views, new nested --out")
    add("repeated", ["render", "--out", "h.png", "--out", "h2.png"], "--out given twice")
    add("out-inside", ["render", "--out", f"../{EVD}/h.png"], "--out inside an evaluation, via ..", cwd="meshes")

    # -- demo -----------------------------------------------------------------------------------
    DM3 = ["demo", "--task", "grasp", "--out", "h_dm"]
    add("out-of-range", ["demo", "--task", "push", "--out", "h_dm", "--objects", "0"], "zero objects, new --out")
    add("out-of-range", DM3 + ["--objects", "-0"], "objects -0")
    add("empty", DM3 + ["--objects", ""], "empty objects")
    add("out-of-range", ["demo", "--task", "transport", "--out", "h_dm", "--seed", "-100"], "negative seed, new --out")
    add("wrong-type", DM3 + ["--seed", "nan"], "NaN seed")
    add("wrong-kind", DM3 + ["--selector", HOLD + "sel_v99.pt"], "a selector of a future version")
    add("corrupt-file", DM3 + ["--selector", HOLD + "policy_as_sel.pt"], "a push policy relabelled a selector")
    add("symlink", DM3 + ["--selector", HOLD + "sym_labels.pt"], "a symlink named .pt to a directory as selector")
    add("corrupt-file", DM3 + ["--selector", HOLD + "nul.pt"], "a one-NUL-byte selector")
    add("long-path", DM3 + ["--selector", LONG + ".pt"], "a 300-byte selector name")
    add("through-file", DM3 + ["--selector", f"{NOTE}/x.pt"], "a selector through a file")
    crafted(DM3 + ["--selector", K3 + "p0.pt"], "demo --selector: a protocol-0 pickle calling exec")
    crafted(["demo", "--task", "push", "--out", "h_dm", "--selector", K3 + "top.pt"],
            "demo push --selector: a torch file that is one pickled call")
    add("long-path", ["demo", "--task", "grasp", "--out", LONG, "--objects", "1"], "a 300-byte --out name")
    add("through-file", ["demo", "--task", "grasp", "--out", f"{NOTE}/sub", "--objects", "1"], "--out through a file")
    add("symlink", ["demo", "--task", "grasp", "--out", HOLD + "sym_pd", "--objects", "1"], "--out a symlink to planner data")
    add("out-other", ["demo", "--task", "push", "--out", L, "--objects", "2"], "--out a label dataset")
    add("ordering", ["demo", "--task", "grasp", "--out", DEMO, "--selector", HOLD + "sel_v99.pt"],
        "existing demo, a future-version selector")
    add("ordering", ["demo", "--task", "Push", "--out", "new_h_dm/sub"], "task capitalised, new nested --out")
    add("repeated", ["demo", "--task", "grasp", "--task", "push", "--out", "h_dm", "--objects", "1"], "--task given twice")
    add("abbreviation", DM3 + ["--see", "1"], "--see for --seed")

    # -- behaviors ------------------------------------------------------------------------------
    add("wrong-value", ["behaviors", "--task", " grasp"], "task with a leading space")
    add("repeated", ["behaviors", "--task", "grasp", "--task", "push"], "--task given twice")
    add("unknown-flag", ["behaviors", "--task", "transport", "--category", "can"], "objects' --category")
    add("missing-arg", ["behaviors", "--json"], "--json and no --task")
    add("abbreviation", ["behaviors", "--ta", "push"], "--ta for --task")

    # -- train-behavior -------------------------------------------------------------------------
    TB3 = ["train-behavior", "--task", "push", "--subset", "earphone", "--out", "h_lib.json", "--workers", "1"]
    RL3 = ["train-behavior", "--task", "push", "--subset", "camera", "--learner", "rl", "--out", "h_rl"]
    TBO3 = ["train-behavior", "--task", "push", "--subset", "earphone", "--workers", "1", "--out"]
    add("out-of-range", RL3 + ["--minutes", "nan"], "NaN minutes")
    add("out-of-range", RL3 + ["--minutes", "1e-400"], "minutes that underflow to 0")
    add("empty", RL3 + ["--minutes", " "], "a space as minutes")
    add("wrong-type", RL3 + ["--envs", "256.5"], "fractional envs")
    add("out-of-range", RL3 + ["--envs", "1000000"], "a million envs")
    add("out-of-range", RL3 + ["--grad-ratio", "inf"], "infinite grad ratio")
    add("out-of-range", RL3 + ["--near-start", "nan"], "NaN near-start")
    add("out-of-range", RL3 + ["--near-start", "1.0000001"], "near-start just over 1")
    add("out-of-range", RL3 + ["--expert-episodes", "-0.5"], "negative expert fraction")
    add("out-of-range", RL3 + ["--expert-episodes", "inf"], "infinite expert fraction")
    add("out-of-range", RL3 + ["--expert-episodes", "0.5", "--demo-weight", "nan"], "NaN demo weight")
    add("out-of-range", RL3 + ["--expert-episodes", "0.5", "--demo-weight", "-1e-9"], "a tiny negative demo weight")
    add("wrong-type", RL3 + ["--patience", "1.5"], "fractional patience")
    add("out-of-range", RL3 + ["--seed", "4294967296"], "rl: seed 2**32")
    add("wrong-value", RL3 + ["--algo", "TD3"], "algo in capitals")
    add("out-of-range", TB3 + ["--iterations", "0"], "zero iterations")
    add("wrong-type", TB3 + ["--population", "2.5"], "fractional population")
    add("wrong-type", TB3 + ["--configs", "nan"], "NaN configs")
    add("wrong-type", TB3 + ["--configs", "1e9"], "configs in float notation")
    add("out-of-range", TB3 + ["--seed", "-2"], "cem: negative seed")
    add("out-of-range", TB3[:-2] + ["--workers", "0"], "zero workers")
    add("wrong-value", TB3 + ["--backend", "Ray"], "backend capitalised")
    add("empty", TB3[:-2] + ["--backend", "ray", "--address", ""], "empty --address with --backend ray")
    add("no-effect", RL3 + ["--population", "12"], "CEM's --population (its default) with --learner rl")
    add("no-effect", TB3 + ["--algo", "sac"], "RL's --algo sac with cem")
    add("conflict", RL3 + ["--expert-episodes", "0", "--demo-weight", "2"], "--demo-weight with --expert-episodes 0 given")
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "general ", "--out", "h_lib.json"],
        "subset with a trailing space")
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "car_360", "--out", "h_lib.json"], "car_360")
    add("corrupt-file", TBO3 + [HOLD + "lib_cut.json"], "--out an existing library cut in half")
    add("wrong-kind", TBO3 + [HOLD + "lib_list.json"], "--out an existing JSON list")
    add("corrupt-file", TBO3 + [HOLD + "lib_zero.json"], "--out an existing zero-byte JSON")
    add("through-file", TBO3 + [f"{NOTE}/lib.json"], "--out through a file")
    add("long-path", TBO3 + [LONG + ".json"], "a 300-byte --out name")
    add("out-inside", TBO3 + [f"{L}/h_lib.json"], "--out inside a label dataset")
    add("symlink", TBO3 + [HOLD + "sym_pd/lib.json"], "--out inside planner data, through a symlink")
    # (not "rl --out hold/sym_chain": its PATH.pt, hold/sym_chain.pt, is a new file, so that is a valid --out)
    add("symlink", RL3[:-2] + ["--out", HOLD + "sym_pd/rl"], "rl --out PATH inside planner data, through a symlink")
    add("through-file", RL3[:-2] + ["--out", f"{NOTE}/rl"], "rl --out through a file")
    crafted(RL3[:-2] + ["--out", K3 + "rl_h"], "train-behavior rl --out PATH: PATH.pt an RL-looking Path.touch pickle")
    add("ordering", TBO3 + [LIB, "--configs", "0"], "existing library, zero configs")
    add("ordering", ["train-behavior", "--task", "push", "--subset", "Can", "--out", "new_h_tb/lib.json"],
        "subset capitalised, new nested --out")
    add("repeated", ["train-behavior", "--task", "push", "--subset", "can", "--subset", "cup", "--out", "h_lib.json"],
        "--subset given twice")
    add("abbreviation", RL3 + ["--near", "0.2"], "--near for --near-start")
    add("abbreviation", RL3 + ["--expert", "0.5"], "--expert for --expert-episodes")
    add("unknown-flag", RL3 + ["--lr", "0.001"], "train's --lr")

    # -- demos ----------------------------------------------------------------------------------
    DS3 = ["demos", "--task", "push", "--out", "h_d", "--limit", "1", "--workers", "1"]
    DSO3 = ["demos", "--task", "push", "--limit", "1", "--workers", "1", "--out"]
    add("out-of-range", DS3 + ["--tries", "0"], "zero tries, new --out")
    add("wrong-type", DS3 + ["--tries", "nan"], "NaN tries")
    add("out-of-range", DS3 + ["--repeats", "0"], "zero repeats")
    add("wrong-type", DS3 + ["--repeats", "1e2"], "repeats in float notation")
    add("out-of-range", DS3 + ["--noise", "1e309"], "noise that overflows to inf")
    add("out-of-range", DS3 + ["--noise", "-1e-300"], "a tiny negative noise")
    add("empty", DS3 + ["--noise", " "], "a space as noise")
    add("out-of-range", ["demos", "--task", "push", "--out", "h_d", "--workers", "1", "--limit", "0"], "zero limit")
    add("wrong-type", ["demos", "--task", "push", "--out", "h_d", "--workers", "1", "--limit", "inf"], "infinite limit")
    add("empty", DS3 + ["--split", ""], "empty split")
    add("out-of-range", DS3[:-2] + ["--workers", "0"], "zero workers")
    add("long-path", DSO3 + [LONG], "a 300-byte --out name")
    add("through-file", DSO3 + [f"{NOTE}/d"], "--out through a file")
    add("symlink", DSO3 + [HOLD + "sym_labels.pt"], "--out a symlink to a label dataset")
    add("out-other", DSO3 + [L], "--out a label dataset")
    add("out-other", DSO3 + [HOLD + "eval_h_junkmark"], "--out an evaluation with a damaged mark")
    add("out-other", DSO3 + [HOLD + "pd_h_file"], "--out planner data")
    add("out-other", DSO3 + [HOLD + "demos_h_format"], "--out demonstrations of another format")
    add("file-for-dir", DSO3 + [f"{SPACE}/a file.txt"], "--out a foreign file")
    crafted(DSO3 + [K3 + "demos_rgb", "--tries", "0"], "demos --out crafted demonstrations (object rgb), zero tries")
    add("ordering", DSO3 + [DEMOS, "--limit", "0"], "existing demonstrations, zero limit")
    add("ordering", ["demos", "--task", "push", "--out", "new_h_d/sub", "--limit", "1", "--tries", "0"],
        "zero tries, new nested --out")
    add("repeated", DS3 + ["--out", "h_d2"], "--out given twice")
    add("abbreviation", DS3 + ["--tri", "2"], "--tri for --tries")
    add("unknown-flag", DS3 + ["--seeds", "1"], "--seeds does not exist")

    # -- train-policy ---------------------------------------------------------------------------
    BC3 = ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS, "--out", "h_p.pt"]
    DG3 = ["train-policy", "--task", "push", "--kind", "dagger", "--selector", SP, "--out", "h_p.pt"]
    BCK3 = ["train-policy", "--task", "push", "--kind", "bc", "--out", "h_p.pt", "--demos"]
    DGK3 = ["train-policy", "--task", "push", "--kind", "dagger", "--out", "h_p.pt", "--selector"]
    BCO3 = ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS, "--out"]
    add("wrong-type", BC3 + ["--epochs", "nan"], "NaN epochs")
    add("wrong-type", BC3 + ["--shift", "32.0"], "shift in float notation")
    add("out-of-range", BC3 + ["--shift", "1000"], "shift far past the cap")
    add("out-of-range", DG3 + ["--mix", "inf"], "infinite mix")
    add("empty", DG3 + ["--mix", ""], "empty mix")
    add("wrong-type", DG3 + ["--mix", "0x1"], "hex mix")
    add("out-of-range", DG3 + ["--hidden", "64,0"], "a zero width")
    add("out-of-range", DG3 + ["--hidden", "-64,32"], "a negative first width")
    add("wrong-value", DG3 + ["--hidden", "64,,32"], "an empty width between commas")
    add("wrong-type", DG3 + ["--hidden", "1e2,32"], "a width in float notation")
    add("out-of-range", DG3 + ["--hidden", "99999999999,32"], "a width of 10^11")
    add("wrong-type", DG3 + ["--episodes", "nan"], "NaN episodes")
    add("wrong-type", DG3 + ["--iterations", "1e1"], "iterations in float notation")
    add("out-of-range", BC3 + ["--limit", "0"], "zero limit")
    add("wrong-type", BC3 + ["--seed", "nan"], "NaN seed")
    add("out-of-range", DG3 + ["--seed", "4294967296"], "dagger: seed 2**32")
    add("empty", BC3 + ["--device", ""], "empty device")
    add("wrong-value", BC3 + ["--device", "mps"], "a device it does not have")
    add("empty", BC3 + ["--view", ""], "empty view")
    add("empty", BC3 + ["--head", ""], "empty head")
    add("wrong-value", BC3 + ["--state", "NO_EXTENT"], "state in capitals")
    add("no-effect", DG3 + ["--shift", "0"], "bc's --shift (its default) with dagger")
    add("no-effect", BC3 + ["--selector", SG], "dagger's --selector (a grasp one) with bc")
    add("symlink", BCK3 + [HOLD + "sym_demo"], "a symlink to a demo as demonstrations")
    add("wrong-kind", BCK3 + [HOLD + "demos_h_format"], "demonstrations of another format")
    add("wrong-kind", BCK3 + [HOLD + "demos_h_owner_eval"], "demonstrations marked as an evaluation")
    add("corrupt-file", BCK3 + [HOLD + "demos_h_noman"], "demonstrations without their manifest")
    add("corrupt-file", BCK3 + [HOLD + "demos_h_shape"], "a demo whose labels have the wrong width")
    add("symlink", BCK3 + [HOLD + "sym_chain"], "a symlink to a dangling symlink as demonstrations")
    add("through-file", BCK3 + [f"{NOTE}/demos"], "demonstrations through a file")
    add("long-path", BCK3 + [LONG], "a 300-byte demonstrations name")
    crafted(BCK3 + [K3 + "demos_labels"], "train-policy --demos: labels an object array calling subprocess")
    crafted(BCK3 + [K3 + "demos_rgb"], "train-policy --demos: rgb an object array calling copyfile")
    add("wrong-kind", DGK3 + [HOLD + "sel_v99.pt"], "a selector of a future version")
    add("corrupt-file", DGK3 + [HOLD + "policy_as_sel.pt"], "a push policy relabelled a selector")
    add("wrong-kind", DGK3 + [HOLD + "blank.pt"], "whitespace named .pt as selector")
    add("corrupt-file", DGK3 + [HOLD + "emptyzip.pt"], "an empty zip as selector")
    add("symlink", DGK3 + [HOLD + "sym_note.pt"], "a symlink named .pt to a text file as selector")
    crafted(DGK3 + [K3 + "dagger.pt"], "train-policy --selector: a DAgger-looking file whose selector calls subprocess")
    crafted(DGK3 + [K3 + "sel_nested.pt"], "train-policy --selector: a selector-looking file, a call nested in its weights")
    add("out-bad", BCO3 + [HOLD + "nul.pt"], "--out an existing one-NUL-byte file")
    add("out-bad", BCO3 + [HOLD + "npz.pt"], "--out an existing npz named .pt")
    add("through-file", BCO3 + [f"{NOTE}/p.pt"], "--out through a file")
    add("long-path", BCO3 + [LONG + ".pt"], "a 300-byte --out name")
    add("symlink", BCO3 + [HOLD + "sym_pd/p.pt"], "--out inside planner data, through a symlink")
    add("out-inside", BCO3 + [f"{L}/h.pt"], "--out inside a label dataset")
    crafted(BCO3 + [K3 + "legacy_policy.pt"], "train-policy --out: a legacy torch push-policy calling Path.touch")
    add("ordering", BCO3 + [BC, "--shift", "99"], "existing push policy, shift past the cap")
    add("ordering", ["train-policy", "--task", "push", "--kind", "bc", "--out", "new_h_tp/sub/p.pt", "--demos",
                     HOLD + "demos_h_format"],
        "demonstrations of another format, new nested --out")
    add("repeated", ["train-policy", "--task", "push", "--kind", "bc", "--kind", "dagger", "--selector", SP, "--out", "h_p.pt"],
        "--kind given twice")
    add("abbreviation", DG3 + ["--hid", "64,32"], "--hid for --hidden")
    add("abbreviation", BC3 + ["--sta", "full"], "--sta for --state")

    # -- collect --------------------------------------------------------------------------------
    C3 = ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--limit", "1", "--workers", "1", "--repeats", "1"]
    CM3 = ["collect", "--task", "push", "--out", "h_c", "--workers", "1", "--repeats", "1", "--meshes", BOX]
    CR3 = ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--limit", "1", "--repeats", "1",
           "--workers", "1", "--reuse"]
    CO3 = ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--repeats", "1", "--workers", "1", "--out"]
    add("out-of-range", C3[:-2] + ["--repeats", "0"], "zero repeats")
    add("wrong-type", C3[:-2] + ["--repeats", "nan"], "NaN repeats")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--workers", "1", "--limit", "0"],
        "zero limit")
    add("wrong-type", ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--workers", "1", "--limit", "inf"],
        "infinite limit")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--workers", "1", "--spread", "0"],
        "zero spread")
    add("wrong-type", ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--workers", "1", "--spread", "nan"],
        "NaN spread")
    add("out-of-range", C3 + ["--extra-views", "-1"], "negative extra views")
    add("wrong-type", C3 + ["--extra-views", "3.0"], "extra views in float notation")
    add("out-of-range", C3[:-4] + ["--workers", "0", "--repeats", "1"], "zero workers")
    add("empty", C3 + ["--source", ""], "empty source")
    add("wrong-value", C3 + ["--behaviors", "first:0x3"], "first:N in hex")
    add("wrong-value", C3 + ["--behaviors", "table2 "], "table2 with a trailing space")
    add("wrong-value", C3 + ["--behaviors", "first:1,first:2"], "two first:N")
    add("no-effect", C3 + ["--size", "0.02:0.04"], "--size range without --meshes")
    add("conflict", ["collect", "--task", "grasp", "--split", "test", "--out", "h_c", "--workers", "1", "--spread", "2",
                     "--limit", "1"], "--spread with --limit")
    for value, cat, why in (("0", "out-of-range", "zero size"), ("nan", "out-of-range", "NaN size"),
                            ("0.05:1e309", "out-of-range", "range to a number that overflows"),
                            (":0.1", "wrong-type", "range without LO"), ("0.05-0.1", "wrong-type", "range with a dash")):
        add(cat, CM3 + ["--size", value], why)
    add("out-of-range", CM3 + ["--scale", "inf"], "infinite scale")
    add("out-of-range", CM3 + ["--scale", "1e-400"], "scale that underflows to 0")
    add("out-of-range", CM3 + ["--mass", "0"], "zero mass")
    add("out-of-range", CM3 + ["--mass", "nan"], "NaN mass")
    add("out-of-range", CM3 + ["--density", "-1"], "negative density")
    add("wrong-value", CM3 + ["--material", "rubber "], "material with a trailing space")
    add("wrong-type", CM3 + ["--poses", "1.5"], "fractional poses")
    add("wrong-type", CM3 + ["--mesh-seed", "4294967296.0"], "mesh seed in float notation")
    add("bad-mesh", CM3[:-1] + [HOLD + "meshes"], "a folder of other bad meshes")
    add("missing-file", CM3[:-1] + [HOLD + "empty_meshes"], "an empty mesh folder")
    add("bad-mesh", CM3[:-1] + [HOLD + "meshes/*.off"], "a glob of one bad OFF")
    add("through-file", CM3[:-1] + [f"{NOTE}/x.stl"], "--meshes through a file")
    add("symlink", CM3[:-1] + [HOLD + "sym_note.pt"], "a symlink to a text file as --meshes")
    crafted(CM3[:-1] + [K3 + "meshdir"], "collect --meshes: a folder holding a pickle named .off")
    crafted(CM3[:-1] + [K3 + "mesh.glb"], "collect --meshes: a torch zip named .glb")
    add("symlink", CR3 + [HOLD + "sym_chain"], "--reuse a symlink to a dangling symlink")
    add("wrong-kind", CR3 + [HOLD + "labels_h_world9"], "--reuse labels of another world")
    add("wrong-kind", CR3 + [HOLD + "labels_h_schema99"], "--reuse labels of a future schema")
    add("corrupt-file", CR3 + [HOLD + "labels_h_nocfg"], "--reuse labels without configs.jsonl")
    add("symlink", CR3 + [HOLD + "sym_labels.pt"], "--reuse grasp/train labels for grasp/test, through a symlink")
    crafted(CR3 + [K3 + "demos_labels"], "collect --reuse: crafted demonstrations")
    add("long-path", CO3 + [LONG], "a 300-byte --out name")
    add("through-file", CO3 + [f"{NOTE}/c"], "--out through a file")
    add("out-other", CO3 + [HOLD + "pd_h_file"], "--out planner data")
    add("out-other", CO3 + [HOLD + "eval_h_junkmark"], "--out an evaluation with a damaged mark")
    add("out-other", CO3 + [HOLD + "demos_h_format"], "--out demonstrations of another format")
    add("symlink", CO3 + [HOLD + "sym_pd"], "--out a symlink to planner data")
    add("ordering", ["collect", "--task", "grasp", "--split", "train", "--limit", "1", "--workers", "1", "--out", L,
                     "--repeats", "0"], "existing labels, zero repeats")
    add("ordering", ["collect", "--task", "push", "--out", "new_h_c/sub", "--workers", "1", "--meshes", BOX, "--size", "nan"],
        "NaN size, new nested --out")
    add("repeated", ["collect", "--task", "grasp", "--split", "test", "--split", "train", "--out", "h_c", "--limit", "1",
                     "--workers", "1", "--repeats", "1"], "--split given twice")
    add("abbreviation", CM3[:-2] + ["--mesh", BOX], "--mesh (two flags start so) for --meshes")
    add("abbreviation", CM3 + ["--dens", "500"], "--dens for --density")
    add("unknown-flag", C3 + ["--index", "0"], "render's --index")

    # -- train ----------------------------------------------------------------------------------
    T3 = ["train", "--task", "grasp", "--data", L, "--out", "h_t.pt"]
    TD3 = ["train", "--task", "grasp", "--out", "h_t.pt", "--data"]
    TO3 = ["train", "--task", "grasp", "--data", L, "--out"]
    add("out-of-range", T3 + ["--epochs", "+0"], "epochs +0")
    add("wrong-type", T3 + ["--epochs", "nan"], "NaN epochs")
    add("out-of-range", T3 + ["--batch", "99999"], "batch far past the cap")
    add("wrong-type", T3 + ["--batch", "1e2"], "batch in float notation")
    add("out-of-range", T3 + ["--lr", "-inf"], "lr -inf")
    add("out-of-range", T3 + ["--lr", "-1e-9"], "a tiny negative lr")
    add("out-of-range", T3 + ["--lr", "10.000001"], "lr just past the cap")
    add("wrong-type", T3 + ["--seed", "nan"], "NaN seed")
    add("conflict", T3 + ["--min-views", "4", "--max-views", "2"], "min views > max views, new --out")
    add("out-of-range", T3 + ["--max-views", "31"], "max views past the cap")
    add("out-of-range", T3 + ["--max-views", "-1"], "negative max views")
    add("out-of-range", T3 + ["--aux-occupancy", "-0.001"], "negative aux weight")
    add("out-of-range", T3 + ["--aux-occupancy", "1e309"], "aux weight that overflows to inf")
    add("out-of-range", T3 + ["--turn-augment", "inf"], "infinite turn fraction")
    add("wrong-type", T3 + ["--limit", "0x2"], "hex limit")
    add("wrong-type", T3 + ["--limit", "nan"], "NaN limit")
    add("empty", T3 + ["--config", ""], "empty config")
    add("empty", T3 + ["--encoder", ""], "empty encoder")
    add("wrong-value", T3 + ["--device", "Cpu"], "device capitalised")
    add("no-effect", T3 + ["--calibrate", SG, "--goal-frame"], "--goal-frame with --calibrate")
    add("no-effect", T3 + ["--add-to", SG, "--aux-occupancy", "0.1"], "--aux-occupancy with --add-to")
    add("no-effect", T3 + ["--train-views", "front", "--max-views", "5"], "--max-views (its default) with --train-views front")
    add("symlink", TD3 + [HOLD + "sym_chain"], "--data a symlink to a dangling symlink")
    add("wrong-kind", TD3 + [HOLD + "labels_h_world9"], "--data labels of another world")
    add("wrong-kind", TD3 + [HOLD + "labels_h_schema99"], "--data labels of a future schema")
    add("corrupt-file", TD3 + [HOLD + "labels_h_nocfg"], "--data labels without configs.jsonl")
    add("through-file", TD3 + [f"{NOTE}/x"], "--data through a file")
    add("long-path", TD3 + [LONG], "a 300-byte --data name")
    add("symlink", TD3 + [L, HOLD + "sym_labels.pt"], "one dataset twice, once through a symlink")
    add("wrong-kind", T3 + ["--test-data", HOLD + "labels_h_world9"], "--test-data of another world")
    add("symlink", T3 + ["--test-data", HOLD + "sym_chain"], "--test-data a symlink to a dangling symlink")
    add("through-file", T3 + ["--test-data", f"{NOTE}/x"], "--test-data through a file")
    crafted(T3 + ["--test-data", K3 + "pd_crops"], "train --test-data: crafted planner data")
    crafted(TD3 + [K3 + "demos_rgb"], "train --data: crafted demonstrations")
    add("wrong-kind", T3 + ["--add-to", HOLD + "sel_v99.pt"], "a selector of a future version to grow")
    add("corrupt-file", T3 + ["--add-to", HOLD + "policy_as_sel.pt"], "a push policy relabelled a selector to grow")
    add("corrupt-file", T3 + ["--add-to", HOLD + "emptyzip.pt"], "an empty zip to grow")
    crafted(T3 + ["--add-to", K3 + "sel_nested.pt"], "train --add-to: a call nested in a selector's weights")
    crafted(T3 + ["--add-to", K3 + "top.pt"], "train --add-to: a torch file that is one pickled call")
    add("wrong-kind", T3 + ["--calibrate", HOLD + "npz.pt"], "an npz named .pt to calibrate")
    add("corrupt-file", T3 + ["--calibrate", HOLD + "nul.pt"], "a one-NUL-byte file to calibrate")
    add("symlink", T3 + ["--calibrate", HOLD + "sym_labels.pt"], "a symlink named .pt to a directory to calibrate")
    crafted(T3 + ["--calibrate", K3 + "p0.pt"], "train --calibrate: a protocol-0 pickle calling exec")
    crafted(T3 + ["--calibrate", K3 + "npy.pt"], "train --calibrate: an object .npy named .pt")
    add("out-bad", TO3 + [HOLD + "nul.pt"], "--out an existing one-NUL-byte file")
    add("through-file", TO3 + [f"{NOTE}/x.pt"], "--out through a file")
    add("long-path", TO3 + [LONG + ".pt"], "a 300-byte --out name")
    add("out-inside", TO3 + [HOLD + "labels_h_world9/h.pt"], "--out inside another label dataset")
    add("symlink", TO3 + [HOLD + "sym_pd/x.pt"], "--out inside planner data, through a symlink")
    crafted(TO3 + [K3 + "top.pt"], "train --out: an existing torch file that is one pickled call (it is read)")
    add("ordering", TO3 + [SG, "--lr", "nan"], "existing selector, NaN lr")
    add("ordering", TO3 + ["new_h_t/sub/x.pt", "--batch", "0"], "zero batch, new nested --out")
    add("repeated", T3 + ["--out", "h_t2.pt"], "--out given twice")
    add("abbreviation", T3 + ["--aux", "0.1"], "--aux for --aux-occupancy")
    add("abbreviation", T3 + ["--max", "3"], "--max for --max-views")
    add("unknown-flag", T3 + ["--validation", "0.2"], "--validation does not exist")
    add("wrong-kind", ["train", "--task", "grasp", "--data", ".", "--out", "../h_t.pt"], "--data . in an empty dir",
        cwd="empty ü dir")

    # -- train-planner --------------------------------------------------------------------------
    P4 = ["train-planner", "--kind", "dexnet", "--out", "h_pl.pt", "--data", "h_pd", "--workers", "1",
          "--splits", "train-xl:1"]
    PG4 = ["train-planner", "--kind", "graspnet_6dof", "--out", "h_pl.pt", "--data", "h_pd", "--workers", "1",
           "--splits", "train-xl:1"]
    PO4 = ["train-planner", "--kind", "dexnet", "--data", "h_pd", "--workers", "1", "--splits", "train-xl:1", "--out"]
    PD4 = ["train-planner", "--kind", "dexnet", "--out", "h_pl.pt", "--workers", "1", "--splits", "train-xl:1", "--data"]
    add("wrong-type", P4[:-2] + ["--splits", "train-xl:nan"], "NaN count")
    add("wrong-type", P4[:-2] + ["--splits", "train:1e309"], "count in float notation, overflowing")
    add("out-of-range", P4[:-2] + ["--splits", "train-xl:99999999999999999999"], "a 20-digit count")
    add("out-of-range", P4 + ["--epochs", "-5"], "negative epochs")
    add("wrong-type", P4 + ["--finetune-epochs", "nan"], "NaN finetune epochs")
    add("wrong-type", P4 + ["--finetune-configs", "1.5"], "fractional finetune configs")
    add("wrong-type", P4 + ["--max-examples", "nan"], "NaN examples")
    add("out-of-range", P4 + ["--seed", "4294967297"], "seed 2**32 + 1")
    add("wrong-type", PG4 + ["--steps", "1e309"], "steps in float notation, overflowing")
    add("out-of-range", P4[:-4] + ["--workers", "0", "--splits", "train-xl:1"], "zero workers")
    add("empty", P4 + ["--backend", ""], "empty backend")
    add("no-effect", P4 + ["--finetune-epochs", "0", "--finetune-configs", "200"],
        "--finetune-configs (its default) with --finetune-epochs 0")
    add("out-bad", PO4 + [HOLD + "nul.pt"], "--out an existing one-NUL-byte file")
    add("through-file", PO4 + [f"{NOTE}/p.pt"], "--out through a file")
    add("long-path", PO4 + [LONG + ".pt"], "a 300-byte --out name")
    add("symlink", PO4 + [HOLD + "sym_pd/p.pt"], "--out inside planner data, through a symlink")
    add("out-inside", PO4 + [f"{L}/h.pt"], "--out inside a label dataset")
    crafted(PO4 + [K3 + "planner_legacy.pt"], "train-planner --out: a legacy torch planner calling exec (it is read)")
    add("corrupt-file", PD4 + [HOLD + "pd_h_file"], "--data planner data whose analytic/ is a file")
    add("symlink", PD4 + [HOLD + "sym_chain"], "--data a symlink to a dangling symlink")
    add("out-other", PD4 + [L], "--data a label dataset")
    add("through-file", PD4 + [f"{NOTE}/pd"], "--data through a file")
    add("long-path", PD4 + [LONG], "a 300-byte --data name")
    add("out-other", PD4 + [HOLD + "demos_h_format"], "--data demonstrations of another format")
    crafted(PD4 + [K3 + "pd_crops"], "train-planner --data: an analytic .npz whose crops are an object array")
    add("ordering", ["train-planner", "--kind", "dexnet", "--out", "h_pl.pt", "--data", PD, "--workers", "1",
                     "--max-examples", "-3"], "existing planner data, negative examples")
    add("ordering", ["train-planner", "--kind", "dexnet", "--out", "new_h_p/sub/p.pt", "--data", "new_h_pd/sub",
                     "--seed", "-7"], "negative seed, new nested --out and --data")
    add("repeated", ["train-planner", "--kind", "dexnet", "--kind", "graspnet_6dof", "--out", "h_pl.pt", "--data", "h_pd"],
        "--kind given twice")
    add("abbreviation", PG4 + ["--ste", "5"], "--ste for --steps")
    add("unknown-flag", P4 + ["--lr", "0.01"], "train's --lr")

    # -- evaluate -------------------------------------------------------------------------------
    E3 = ["evaluate", "--task", "grasp", "--out", "h_e", "--limit", "1", "--workers", "1", "--videos", "0"]
    EG3 = E3 + ["--selector", SG]
    EP3 = ["evaluate", "--task", "push", "--out", "h_e", "--limit", "1", "--workers", "1", "--videos", "0", "--selector", SP]
    EPO3 = ["evaluate", "--task", "push", "--out", "h_e", "--limit", "1", "--workers", "1", "--videos", "0",
            "--policies-only", "--policy", f"bc={BC}"]
    EN3 = ["evaluate", "--task", "grasp", "--out", "h_e", "--workers", "1", "--videos", "0", "--selector", SG]
    EM3 = EG3 + ["--meshes", BOX]
    EO3 = ["evaluate", "--task", "grasp", "--selector", SG, "--limit", "1", "--workers", "1", "--videos", "0", "--out"]
    add("out-of-range", EG3 + ["--views", "0"], "zero views")
    add("wrong-type", EG3 + ["--views", "nan"], "NaN views")
    add("out-of-range", EN3 + ["--limit", "0"], "zero limit")
    add("wrong-type", EN3 + ["--spread", "1e1"], "spread in float notation")
    add("wrong-type", EG3 + ["--tries", "nan"], "NaN tries")
    add("out-of-range", EG3 + ["--abstain-below", "inf"], "infinite threshold")
    add("out-of-range", EG3 + ["--abstain-below", "-0.0000001"], "a tiny negative threshold")
    add("empty", EG3 + ["--abstain-below", ""], "empty threshold")
    add("out-of-range", EG3[:-4] + ["--videos", "-1", "--selector", SG], "negative videos")
    add("wrong-type", EG3[:-4] + ["--videos", "1.5", "--selector", SG], "fractional videos")
    add("out-of-range", EG3[:-6] + ["--workers", "0", "--videos", "0", "--selector", SG], "zero workers")
    add("empty", EG3 + ["--source", ""], "empty source")
    add("conflict", EG3 + ["--protocols", "unseen,unseen"], "unseen twice")
    add("wrong-value", EG3 + ["--protocols", "frontal"], "protocol frontal")
    add("empty", EG3 + ["--split", ""], "empty split")
    add("out-of-range", EM3 + ["--size", "0"], "zero mesh size")
    add("out-of-range", EM3 + ["--scale", "0"], "zero mesh scale")
    add("out-of-range", EM3 + ["--mass", "nan"], "NaN mesh mass")
    add("out-of-range", EM3 + ["--density", "0"], "zero density")
    add("out-of-range", EM3 + ["--poses", "101"], "poses one past the cap")
    add("out-of-range", EM3 + ["--mesh-seed", "4294967296"], "mesh seed 2**32")
    add("empty", EM3 + ["--material", ""], "empty material")
    add("empty", EM3 + ["--objects", ""], "empty --objects name")
    add("no-effect", EG3 + ["--density", "500"], "--density (its default) without --meshes")
    add("bad-mesh", EG3 + ["--meshes", HOLD + "meshes"], "a folder of other bad meshes")
    add("missing-file", EG3 + ["--meshes", HOLD + "empty_meshes"], "an empty mesh folder")
    crafted(EG3 + ["--meshes", K3 + "mesh.*"], "evaluate --meshes: a glob of crafted pickles named .ply/.obj/.glb")
    add("wrong-kind", E3 + ["--selector", HOLD + "sel_v99.pt"], "a selector of a future version")
    add("corrupt-file", E3 + ["--selector", HOLD + "policy_as_sel.pt"], "a push policy relabelled a selector")
    add("symlink", E3 + ["--selector", HOLD + "sym_note.pt"], "a symlink named .pt to a text file as selector")
    add("wrong-kind", E3 + ["--selector", HOLD + "blank.pt"], "whitespace named .pt as selector")
    add("wrong-kind", E3 + ["--selector", HOLD + "ü ñ 名.pt"], "a text file with a unicode name as selector")
    add("long-path", E3 + ["--selector", LONG + ".pt"], "a 300-byte selector name")
    add("through-file", E3 + ["--selector", f"{NOTE}/sel.pt"], "a selector through a file")
    crafted(E3 + ["--selector", K3 + "call.pkl"], "evaluate --selector: a protocol-5 pickle calling subprocess")
    crafted(E3 + ["--selector", K3 + "sel_nested.pt"], "evaluate --selector: a call nested in a selector's weights")
    crafted(E3 + ["--selector", K3 + "npy.pt"], "evaluate --selector: an object .npy named .pt")
    add("corrupt-file", EG3 + ["--selector-2d", HOLD + "emptyzip.pt"], "an empty zip as the 2d selector")
    crafted(EG3 + ["--selector-2d", K3 + "top.pt"], "evaluate --selector-2d: a torch file that is one pickled call")
    add("corrupt-file", EG3 + ["--selector-top", HOLD + "nul.pt"], "a one-NUL-byte top selector")
    crafted(EG3 + ["--selector-top", K3 + "legacy_policy.pt"], "evaluate --selector-top: a legacy torch Path.touch")
    add("symlink", EG3 + ["--extra", f"x={HOLD}sym_chain"], "an --extra through a dangling symlink chain")
    add("wrong-value", EG3 + ["--extra", f"x = {SG}"], "--extra with spaces around =")
    add("wrong-kind", EG3 + ["--extra", f"X={HOLD}sel_v99.pt"], "a future-version --extra")
    crafted(EG3 + ["--extra", f"x={K3}p0.pt"], "evaluate --extra: a protocol-0 pickle calling exec")
    add("wrong-kind", EG3 + ["--policy", f"dexnet={HOLD}sel_as_policy.pt"], "a push-policy-format file as grasp planner")
    add("wrong-kind", EG3 + ["--policy", f"graspnet_6dof={HOLD}npz.pt"], "an npz named .pt as graspnet")
    crafted(EG3 + ["--policy", f"dexnet={K3}planner_legacy.pt"], "evaluate grasp --policy: a legacy torch planner (exec)")
    crafted(EG3 + ["--policy", f"graspnet_6dof={K3}sb3_legacy_as.pt"],
            "evaluate grasp --policy: an SB3 zip named .pt whose policy.pth is a legacy pickle")
    add("corrupt-file", EP3 + ["--policy", f"bc={HOLD}sel_as_policy.pt"], "a selector relabelled a push policy")
    crafted(EP3 + ["--policy", f"rl={K3}sb3_legacy.zip"], "evaluate push --policy: an SB3 zip, legacy pickle policy.pth")
    crafted(EP3 + ["--policy", f"rl={K3}rl_h.pt"], "evaluate push --policy: an RL-looking Path.touch pickle")
    crafted(EP3 + ["--policy", f"bc={K3}dagger.pt"], "evaluate push --policy: a DAgger-looking subprocess pickle")
    add("wrong-kind", EG3 + ["--labels", HOLD + "labels_h_world9"], "labels of another world")
    add("symlink", EG3 + ["--labels", HOLD + "sym_chain"], "--labels a symlink to a dangling symlink")
    crafted(EG3 + ["--labels", K3 + "pd_crops"], "evaluate --labels: crafted planner data")
    add("wrong-kind", EG3 + ["--train-labels", HOLD + "labels_h_schema99"], "train labels of a future schema")
    crafted(EG3 + ["--train-labels", K3 + "demos_labels"], "evaluate --train-labels: crafted demonstrations")
    # (not --selector-2d or --train-labels with --policies-only: tests/test_cli_flags.py has those)
    add("no-effect", EPO3[:-5] + ["--policies-only", "--policy", f"bc={BC}", "--videos", "2"],
        "--videos (its default) with --policies-only")
    add("no-effect", EPO3 + ["--tries", "3"], "--tries 3 with --policies-only")
    add("long-path", EO3 + [LONG], "a 300-byte --out name")
    add("through-file", EO3 + [f"{NOTE}/e"], "--out through a file")
    add("out-other", EO3 + [HOLD + "pd_h_file"], "--out planner data")
    add("out-other", EO3 + [HOLD + "demos_h_format"], "--out demonstrations of another format")
    add("symlink", EO3 + [HOLD + "sym_pd"], "--out a symlink to planner data")
    add("ordering", ["evaluate", "--task", "push", "--out", EVD, "--selector", SP, "--limit", "1", "--workers", "1",
                     "--videos", "0", "--views", "0"], "existing evaluation, zero views")
    add("ordering", ["evaluate", "--task", "grasp", "--out", "new_h_e/sub", "--limit", "1", "--workers", "1",
                     "--selector", HOLD + "sel_v99.pt"], "a future-version selector, new nested --out")
    add("repeated", EG3 + ["--out", "h_e2"], "--out given twice")
    add("repeated", ["evaluate", "--task", "grasp", "--task", "push", "--selector", SP, "--out", "h_e", "--limit", "1",
                     "--workers", "1", "--videos", "0"], "--task given twice")
    add("abbreviation", EG3 + ["--selector-2", SG], "--selector-2 for --selector-2d")
    add("abbreviation", EM3 + ["--mesh-s", "1"], "--mesh-s for --mesh-seed")
    add("abbreviation", EN3 + ["--spr", "2"], "--spr for --spread")
    add("unknown-flag", E3 + ["--selector3d", SG], "--selector3d does not exist")

    # -- dataset --------------------------------------------------------------------------------
    # withdrawn after the one run (it was #405 there, results_holdout.json keeps its record): "dataset info
    # hold/labels_h_world9" only inspects a dataset and this vglb can read it; showing another world's
    # dataset is a fair request, not a mistake (using it is one: train --data/--test-data stay in).
    for d, cat, why in ((HOLD + "labels_h_schema99", "wrong-kind", "labels of a future schema"),
                        (HOLD + "labels_h_nocfg", "corrupt-file", "labels without configs.jsonl"),
                        (HOLD + "sym_chain", "symlink", "a symlink to a dangling symlink"),
                        (LONG, "long-path", "a 300-byte name"), (f"{NOTE}/x", "through-file", "through a file"),
                        (" ", "empty", "a space")):
        add(cat, ["dataset", "info", d], why)
    crafted(["dataset", "info", K3 + "pd_crops"], "dataset info: crafted planner data")
    crafted(["dataset", "info", K3 + "demos_labels"], "dataset info: crafted demonstrations")
    add("unknown-flag", ["dataset", "--dir", L], "a --dir it does not have")

    # -- physics-facts --------------------------------------------------------------------------
    add("unknown-flag", ["physics-facts", ""], "an empty argument")
    add("abbreviation", ["physics-facts", "--jso"], "--jso for --json")
    add("wrong-type", ["physics-facts", "--json="], "--json= with nothing")
    add("unknown-flag", ["physics-facts", "-j"], "-j does not exist")

    # -- bench ----------------------------------------------------------------------------------
    add("wrong-type", ["bench", "sim", "--steps", "nan"], "NaN steps")
    add("wrong-type", ["bench", "sim", "--steps", "0x96"], "hex steps")
    add("wrong-type", ["bench", "sim", "--steps", "150.5"], "fractional steps")
    add("no-effect", ["bench", "collect", "--steps", "3000"], "--steps (its default) for collect")
    add("repeated", ["bench", "sim", "--steps", "200", "--steps", "300"], "--steps given twice")
    add("wrong-value", ["bench", "sim "], "benchmark with a trailing space")
    add("empty", ["bench", ""], "empty benchmark")
    return out


def cases_final() -> list[dict]:
    """The final set: new bad inputs, measured once on the final code (differing from every default, fresh
    and holdout case and from tests/test_cli_errors.py, test_cli_flags.py and test_untrusted_files.py);
    its sandbox adds build_fresh_inputs, build_holdout_inputs and build_final_inputs."""
    out, add = _case_list()
    ALL = MARKERS + FRESH_MARKERS + HOLDOUT_MARKERS + FINAL_MARKERS
    LONG_U = "ü" * 130  # 260 bytes in UTF-8: past the file system's 255

    def crafted(args, why):
        add("crafted", args, why, ALL)

    # -- global ---------------------------------------------------------------------------------
    add("usage", ["OBJECTS", "--task", "push", "--split", "train"], "command in capitals")
    add("usage", ["dataset", "--json"], "dataset --json without its subcommand")
    add("usage", ["dataset", "Info", L], "dataset Info capitalised")
    add("usage", ["--", "objects"], "a -- before the command")
    add("unknown-flag", ["--json", "behaviors", "--task", "grasp"], "a command's --json before the command")
    add("usage", ["train_planner", "--kind", "dexnet", "--out", "f_pl.pt", "--data", "f_pd"], "underscore train_planner")

    # -- objects / behaviors / physics-facts / dataset info -------------------------------------
    add("wrong-value", ["objects", "--task", "grab", "--split", "test"], "task grab")
    add("wrong-value", ["objects", "--task", "push", "--split", "validation"], "split validation")
    add("missing-arg", ["objects", "--split", "train-xl", "--category", "can"], "objects without --task")
    add("wrong-value", ["objects", "--task", "transport", "--split", "train", "--category", "cup,can"], "two categories in one")
    add("wrong-value", ["objects", "--task", "push", "--split", "test", "--category", "ĉan"], "a unicode look-alike category")
    add("wrong-type", ["objects", "--task", "grasp", "--split", "test", "--json=no"], "a value given to --json")
    add("repeated", ["objects", "--task", "grasp", "--task", "push", "--split", "test"], "objects --task given twice")
    add("wrong-value", ["behaviors", "--task", "pushing"], "behaviors task pushing")
    add("empty", ["behaviors", "--task", "\t"], "a tab as behaviors task")
    add("unknown-flag", ["behaviors", "--task", "grasp", "--split", "test"], "behaviors has no --split")
    add("repeated", ["behaviors", "--task", "grasp", "--task", "transport"], "behaviors --task given twice")
    add("abbreviation", ["behaviors", "--ta", "grasp"], "--ta for --task")
    add("unknown-flag", ["physics-facts", "--split", "test"], "physics-facts has no --split")
    add("unknown-flag", ["physics-facts", "facts"], "physics-facts with a positional")
    add("wrong-type", ["physics-facts", "--json=true"], "physics-facts --json=true")
    add("missing-arg", ["dataset", "info", "--json", "--json"], "dataset info --json twice, no directory")
    add("wrong-kind", ["dataset", "info", FIN + "labels_mandir"], "labels whose manifest.json is a directory")
    add("corrupt-file", ["dataset", "info", FIN + "labels_obsdir"], "labels whose observations.h5 is a directory")
    add("file-for-dir", ["dataset", "info", FIN + "lib_obj.json"], "a JSON file as dataset")
    add("out-other", ["dataset", "info", FIN + "eval_jsondir"], "an evaluation as dataset")
    add("symlink", ["dataset", "info", FIN + "sym_self.pt"], "a self-loop symlink as dataset")
    add("long-path", ["dataset", "info", LONG_U], "a 260-byte unicode dataset name")
    add("unknown-flag", ["dataset", "info", L, L], "two datasets")
    crafted(["dataset", "info", K4 + "demos_objects"], "dataset info: demonstrations whose objects call os.mkdir")
    crafted(["dataset", "info", K4 + "pd_tips"], "dataset info: planner data whose tips call os.mkdir")

    # -- render ---------------------------------------------------------------------------------
    R = ["render", "--out", "f.png"]
    RM = R + ["--mesh", BOX]
    for flag, val, cat, why in (("--pixels", "-7", "out-of-range", "pixels -7"), ("--pixels", "3", "out-of-range", "pixels 3"),
                                ("--pixels", "100000", "out-of-range", "pixels 100000"), ("--pixels", "Infinity", "wrong-type", "pixels Infinity"),
                                ("--pixels", "0b1000000", "wrong-type", "binary pixels"), ("--index", "-2", "out-of-range", "index -2"),
                                ("--index", "987654", "out-of-range", "index past the split"), ("--index", "1.0", "wrong-type", "index in float notation"),
                                ("--seed", "-3", "out-of-range", "negative seed with random views"),
                                ("--seed", "2.5", "wrong-type", "fractional seed")):
        extra = ["--views", "random"] if flag == "--seed" else []
        add(cat, R + extra + [flag, val], why)
    for flag, val, cat, why in (("--scale", "-0.5", "out-of-range", "negative scale"), ("--scale", "Infinity", "out-of-range", "scale Infinity"),
                                ("--scale", "1e-320", "out-of-range", "a denormal scale"), ("--scale", "two", "wrong-type", "a word as scale"),
                                ("--mass", "-2", "out-of-range", "negative mass"), ("--mass", "0.0", "out-of-range", "mass 0.0"),
                                ("--mass", "NaN", "out-of-range", "mass NaN (capitals)"), ("--mass", "1kg", "wrong-type", "mass with a unit")):
        add(cat, RM + [flag, val], why)
    add("wrong-value", R + ["--task", "Transport"], "render task capitalised")
    add("wrong-value", R + ["--split", "train-XL"], "render split part capitals")
    add("wrong-value", R + ["--category", "no-such-category"], "a category that does not exist")
    add("conflict", R + ["--category", "can", "--mesh", BOX], "--category and --mesh together")
    add("no-effect", R + ["--scale", "2"], "--scale without --mesh")
    add("missing-file", R + ["--mesh", "meshes/none.stl"], "--mesh that does not exist")
    add("dir-for-file", R + ["--mesh", "meshes"], "a directory as --mesh")
    add("bad-mesh", R + ["--mesh", FIN + "meshes/neg.obj"], "an OBJ 10^30 across")
    add("bad-mesh", R + ["--mesh", FIN + "meshes/words.stl"], "an ASCII STL with no facets")
    add("bad-mesh", R + ["--mesh", FIN + "meshes/nofaces.off"], "an OFF without faces")
    add("bad-mesh", R + ["--mesh", FIN + "meshes/neg.ply"], "a PLY claiming -3 vertices")
    add("wrong-kind", R + ["--mesh", LIB], "a JSON file as --mesh")
    add("symlink", R + ["--mesh", FIN + "sym_self.pt"], "a self-loop symlink as --mesh")
    crafted(R + ["--mesh", K4 + "evil_f.stl"], "render --mesh: a protocol-1 pickle calling os.mkdir named .stl")
    crafted(R + ["--mesh", K4 + "evil_f.off"], "render --mesh: a pickle calling Path.write_bytes named .off")
    add("out-bad", ["render", "--out", "f.jpg2"], "--out with an unknown picture suffix")
    add("dir-for-file", ["render", "--out", "meshes"], "--out an existing directory")
    add("out-bad", ["render", "--out", NOTE], "--out an existing text file")
    add("out-inside", ["render", "--out", DEMOS + "/f.png"], "--out inside demonstrations")
    add("out-inside", ["render", "--out", PD + "/analytic/f.png"], "--out inside planner data")
    add("symlink", ["render", "--out", FIN + "sym_eval.json/f.png"], "--out inside an evaluation through a symlink")
    add("long-path", ["render", "--out", LONG_U + ".png"], "a 260-byte unicode --out name")
    add("empty", ["render", "--out", "", "--pixels", "64"], "empty --out with a size")
    add("ordering", ["render", "--out", EVD, "--pixels", "0"], "zero pixels, --out an evaluation")
    add("repeated", R + ["--mesh", BOX, "--mesh", SPACE + "/box copy ü.stl"], "--mesh given twice")
    add("abbreviation", R + ["--pix", "64"], "--pix for --pixels")

    # -- demo -----------------------------------------------------------------------------------
    D = ["demo", "--task", "push", "--out", "f_dm"]
    add("out-of-range", D + ["--objects", "-3"], "objects -3")
    add("out-of-range", D + ["--objects", "100000"], "objects 100000")
    add("wrong-type", D + ["--objects", "two"], "a word as objects")
    add("wrong-type", D + ["--objects", "1.5"], "fractional objects")
    add("wrong-type", D + ["--seed", "1e3"], "seed in float notation")
    add("out-of-range", D + ["--seed", "99999999999999999999"], "a 20-digit seed")
    add("wrong-value", ["demo", "--task", "every", "--out", "f_dm"], "task every")
    add("missing-file", D + ["--selector", "gone.pt"], "a selector that does not exist")
    add("wrong-kind", ["demo", "--task", "grasp", "--out", "f_dm", "--selector", SP], "a push selector for grasp")
    add("wrong-kind", D + ["--selector", FIN + "gztext.pt"], "gzip'd text as selector")
    add("corrupt-file", D + ["--selector", FIN + "dironly.pt"], "a zip holding one directory as selector")
    add("corrupt-file", D + ["--selector", FIN + "sel_numsum.pt"], "a selector whose digest is a number")
    add("dir-for-file", D + ["--selector", "meshes"], "a directory as selector")
    add("no-effect", ["demo", "--task", "all", "--out", "f_dm", "--selector", SG], "one selector for all tasks")
    crafted(D + ["--selector", K4 + "p3.pt"], "demo --selector: a protocol-3 pickle calling os.mkdir")
    crafted(D + ["--selector", FIN + "sym_crafted.pt"], "demo --selector: a symlink to a crafted pickle")
    add("out-other", ["demo", "--task", "push", "--out", DEMOS], "--out demonstrations")
    add("out-other", ["demo", "--task", "push", "--out", "foreign"], "--out a foreign directory")
    add("file-for-dir", ["demo", "--task", "push", "--out", LIB], "--out a library file")
    add("out-inside", ["demo", "--task", "push", "--out", EVD + "/f_dm"], "--out inside an evaluation")
    add("symlink", ["demo", "--task", "push", "--out", FIN + "sym_eval.json"], "--out a symlink to an evaluation")
    add("empty", ["demo", "--task", "push", "--out", " "], "a space as --out")
    add("ordering", ["demo", "--task", "push", "--out", "foreign", "--objects", "0"], "zero objects, foreign --out")
    add("repeated", D + ["--objects", "1", "--objects", "2"], "--objects given twice")
    add("abbreviation", D + ["--obj", "1"], "--obj for --objects")
    add("unknown-flag", D + ["--split", "test"], "demo has no --split")

    # -- behaviors training ---------------------------------------------------------------------
    TR = ["train-behavior", "--task", "push", "--subset", "bowl", "--learner", "rl", "--out", "f_rl"]
    TC = ["train-behavior", "--task", "push", "--subset", "bottle", "--out", "f_lib.json", "--workers", "1"]
    for flag, val, cat, why in (("--minutes", "-1", "out-of-range", "negative minutes"), ("--minutes", "Infinity", "out-of-range", "minutes Infinity"),
                                ("--minutes", "8m", "wrong-type", "minutes with a unit"), ("--envs", "0", "out-of-range", "zero envs"),
                                ("--envs", "-4", "out-of-range", "negative envs"), ("--grad-ratio", "-0.25", "out-of-range", "negative grad ratio"),
                                ("--grad-ratio", "NaN", "out-of-range", "grad ratio NaN (capitals)"), ("--near-start", "-0.1", "out-of-range", "negative near-start"),
                                ("--near-start", "2", "out-of-range", "near-start 2"), ("--expert-episodes", "1.5", "out-of-range", "expert fraction 1.5"),
                                ("--patience", "0", "out-of-range", "zero patience"), ("--patience", "-15", "out-of-range", "negative patience"),
                                ("--seed", "-9", "out-of-range", "rl: seed -9"), ("--algo", "ppo", "wrong-value", "algo ppo")):
        add(cat, TR + [flag, val], why)
    add("out-of-range", TR + ["--expert-episodes", "0.25", "--demo-weight", "-inf"], "demo weight -inf")
    for flag, val, cat, why in (("--iterations", "-8", "out-of-range", "negative iterations"), ("--iterations", "8.0", "wrong-type", "iterations in float notation"),
                                ("--population", "0", "out-of-range", "zero population"), ("--population", "1", "out-of-range", "a population of one"),
                                ("--configs", "-1", "out-of-range", "negative configs"), ("--seed", "1.0", "wrong-type", "cem: seed in float notation"),
                                ("--workers", "-2", "out-of-range", "negative workers")):
        add(cat, TC + [flag, val], why)
    add("wrong-value", ["train-behavior", "--task", "grasp", "--subset", "bowl", "--out", "f_lib.json"], "train-behavior task grasp")
    add("missing-arg", ["train-behavior", "--task", "push", "--out", "f_lib.json"], "no --subset")
    # withdrawn after the run (#125), valid input: with cem, --out defaults to the shipped library (help text)
    add("missing-arg", ["train-behavior", "--task", "push", "--subset", "bowl"], "no --out")
    add("wrong-value", TC[:4] + ["bus_30", "--out", "f_lib.json"], "subset bus_30")
    add("wrong-value", ["train-behavior", "--task", "push", "--subset", "bowl", "--learner", "CEM", "--out", "f_lib.json"], "learner capitalised")
    add("no-effect", TR + ["--iterations", "4"], "CEM's --iterations with --learner rl")
    add("no-effect", TC + ["--envs", "4"], "RL's --envs with cem")
    add("no-effect", TC + ["--address", "127.0.0.1:6379"], "--address with --backend local")
    add("corrupt-file", TC[:-4] + ["--workers", "1", "--out", FIN + "lib_obj.json"], "--out a JSON object of the wrong shape")
    add("corrupt-file", TC[:-4] + ["--workers", "1", "--out", FIN + "lib_nul.json"], "--out a file of NUL bytes")
    add("dir-for-file", TC[:-4] + ["--workers", "1", "--out", "meshes"], "--out a directory")
    add("out-inside", TC[:-4] + ["--workers", "1", "--out", DEMOS + "/f_lib.json"], "--out inside demonstrations")
    add("out-other", ["train-behavior", "--task", "push", "--subset", "bowl", "--learner", "rl", "--out", L], "rl --out a label dataset")
    add("long-path", TC[:-4] + ["--workers", "1", "--out", LONG_U + ".json"], "a 260-byte unicode --out name")
    crafted(TC[:-4] + ["--workers", "1", "--out", K4 + "lib.json"], "train-behavior --out: a pickle named .json (it is read)")
    crafted(["train-behavior", "--task", "push", "--subset", "bowl", "--learner", "rl", "--out", K4 + "rl_f"],
            "train-behavior rl --out PATH: PATH.pt a legacy RL-looking mkdir pickle")
    add("ordering", TC[:-4] + ["--workers", "1", "--out", LIB, "--population", "-1"], "existing library, negative population")
    add("repeated", TR + ["--learner", "cem"], "--learner given twice")
    add("abbreviation", TR + ["--grad", "0.5"], "--grad for --grad-ratio")
    add("unknown-flag", TR + ["--epochs", "3"], "train-behavior has no --epochs")

    # -- demos ----------------------------------------------------------------------------------
    DS = ["demos", "--task", "push", "--out", "f_d", "--limit", "1", "--workers", "1"]
    for flag, val, cat, why in (("--tries", "-3", "out-of-range", "negative tries"), ("--tries", "3.0", "wrong-type", "tries in float notation"),
                                ("--repeats", "-1", "out-of-range", "negative repeats"), ("--repeats", "many", "wrong-type", "a word as repeats"),
                                ("--noise", "-0.5", "out-of-range", "negative noise"), ("--noise", "NaN", "out-of-range", "noise NaN (capitals)"),
                                ("--noise", "Infinity", "out-of-range", "noise Infinity"), ("--workers", "-1", "out-of-range", "negative workers"),
                                ("--split", "TEST", "wrong-value", "split in capitals"), ("--backend", "dask", "wrong-value", "backend dask")):
        add(cat, DS + [flag, val], why)
    add("out-of-range", ["demos", "--task", "push", "--out", "f_d", "--workers", "1", "--limit", "-5"], "negative limit")
    add("wrong-value", ["demos", "--task", "grasp", "--out", "f_d", "--limit", "1"], "demos task grasp")
    add("missing-arg", ["demos", "--task", "push", "--limit", "1"], "demos without --out")
    add("no-effect", DS + ["--address", "10.0.0.1:6379"], "--address with --backend local")
    add("repeated", DS + ["--noise", "0.1", "--noise", "0.2"], "--noise given twice")
    DO = ["demos", "--task", "push", "--limit", "1", "--workers", "1", "--out"]
    add("out-other", DO + [DEMO], "--out a demo's folder")
    add("out-other", DO + [PD], "--out planner data")
    add("wrong-kind", DO + [FIN + "demos_v0"], "--out demonstrations of version 0")
    # withdrawn after the run (#161), valid input: demos resumes into an existing demonstrations folder and
    # never reads the other config's entry (here a directory), so nothing bad is used
    add("corrupt-file", DO + [FIN + "demos_npzdir"], "--out demonstrations whose demo is a directory")
    add("file-for-dir", DO + [BC], "--out a policy file")
    add("out-inside", DO + [L + "/f_d"], "--out inside a label dataset")
    add("symlink", DO + [FIN + "sym_self.pt"], "--out a self-loop symlink")
    add("long-path", DO + [LONG_U], "a 260-byte unicode --out name")
    # withdrawn after the run (#166), valid input: resuming writes its own config's demo, never loads the crafted one
    crafted(DO + [K4 + "demos_phases"], "demos --out: crafted demonstrations (object phases)")
    add("ordering", DO + ["foreign", "--noise", "-1"], "foreign --out, negative noise")
    add("repeated", DS + ["--split", "test", "--split", "train"], "demos --split given twice")
    add("abbreviation", DS + ["--mem"], "--mem for --memoryless")
    add("unknown-flag", DS + ["--selector", SP], "demos has no --selector")

    # -- train-policy ---------------------------------------------------------------------------
    TB = ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS, "--out", "f_p.pt"]
    TD = ["train-policy", "--task", "push", "--kind", "dagger", "--selector", SP, "--out", "f_p.pt"]
    for flag, val, cat, why in (("--epochs", "0", "out-of-range", "zero epochs"), ("--epochs", "-8", "out-of-range", "negative epochs"),
                                ("--epochs", "8.5", "wrong-type", "fractional epochs"), ("--shift", "-4", "out-of-range", "negative shift"),
                                ("--limit", "-1", "out-of-range", "negative limit"), ("--seed", "-1", "out-of-range", "bc: negative seed"),
                                ("--view", "side", "wrong-value", "view side"), ("--head", "Paper", "wrong-value", "head capitalised"),
                                ("--device", "gpu", "wrong-value", "device gpu")):
        add(cat, TB + [flag, val], why)
    for flag, val, cat, why in (("--iterations", "0", "out-of-range", "zero iterations"), ("--iterations", "-20", "out-of-range", "negative iterations"),
                                ("--episodes", "0", "out-of-range", "zero episodes"), ("--episodes", "1.5", "wrong-type", "fractional episodes"),
                                ("--mix", "-0.5", "out-of-range", "negative mix"), ("--mix", "1.5", "out-of-range", "mix past 1"),
                                ("--mix", "NaN", "out-of-range", "mix NaN (capitals)"), ("--hidden", "64;32", "wrong-value", "widths split by ;"),
                                ("--hidden", "", "empty", "empty hidden"), ("--hidden", "a,b", "wrong-type", "words as widths"),
                                ("--hidden", "64,32,", "wrong-value", "a trailing comma in widths")):
        add(cat, TD + [flag, val], why)
    add("wrong-value", ["train-policy", "--task", "push", "--kind", "gail", "--demos", DEMOS, "--out", "f_p.pt"], "kind gail")
    add("missing-arg", ["train-policy", "--task", "push", "--kind", "bc", "--out", "f_p.pt"], "bc without --demos")
    add("missing-arg", ["train-policy", "--task", "push", "--kind", "dagger", "--out", "f_p.pt"], "dagger without --selector")
    add("missing-arg", ["train-policy", "--task", "push", "--kind", "bc", "--demos", DEMOS], "no --out")
    add("no-effect", TB + ["--mix", "0.3"], "dagger's --mix with bc")
    add("no-effect", TD + ["--demos", DEMOS], "bc's --demos with dagger")
    PB = ["train-policy", "--task", "push", "--kind", "bc", "--out", "f_p.pt", "--demos"]
    add("wrong-kind", PB + [FIN + "demos_v0"], "demonstrations of version 0")
    add("corrupt-file", PB + [FIN + "demos_npzdir"], "demonstrations whose demo is a directory")
    add("corrupt-file", PB + [FIN + "demos_task"], "demonstrations of a split that does not exist")
    add("out-other", PB + [L], "a label dataset as demonstrations")
    add("file-for-dir", PB + [BC], "a policy file as demonstrations")
    add("missing-file", PB + ["no_demos_here"], "demonstrations that do not exist")
    add("missing-file", PB + ["empty ü dir"], "an empty directory as demonstrations")
    add("symlink", PB + [FIN + "sym_eval.json"], "a symlink to an evaluation as demonstrations")
    crafted(PB + [K4 + "demos_objects"], "train-policy --demos: objects an object array calling os.mkdir")
    crafted(PB + [K4 + "demos_phases"], "train-policy --demos: phases an object array calling Path.write_bytes")
    PD_ = ["train-policy", "--task", "push", "--kind", "dagger", "--out", "f_p.pt", "--selector"]
    add("wrong-kind", PD_ + [SG], "a grasp selector for push DAgger")
    add("wrong-kind", PD_ + [DG], "a DAgger policy as selector")
    add("wrong-kind", PD_ + [FIN + "number.pt"], "a JSON number named .pt as selector")
    add("corrupt-file", PD_ + [FIN + "ff.pt"], "a file of 0xFF bytes as selector")
    add("corrupt-file", PD_ + [FIN + "sel_numsum.pt"], "a selector whose digest is a number")
    add("symlink", PD_ + [FIN + "sym_self.pt"], "a self-loop symlink as selector")
    crafted(PD_ + [K4 + "list.pt"], "train-policy --selector: a torch list holding an os.mkdir call")
    crafted(PD_ + [K4 + "npz.pt"], "train-policy --selector: an object npz named .pt")
    PO = TB[:-2] + ["--out"]
    add("out-bad", PO + [FIN + "ff.pt"], "--out an existing 0xFF file")
    add("dir-for-file", PO + [FIN + "labels_mandir"], "--out a label dataset")
    add("out-inside", PO + [EVD + "/f_p.pt"], "--out inside an evaluation")
    add("out-inside", PO + [DEMOS + "/f_p.pt"], "--out inside its own demonstrations")
    add("long-path", PO + [LONG_U + ".pt"], "a 260-byte unicode --out name")
    crafted(PO + [K4 + "policy_v3.pt"], "train-policy --out: a protocol-2 push-policy calling Path.write_bytes (it is read)")
    add("ordering", PO + [DG, "--epochs", "-1"], "existing DAgger policy, negative epochs")
    add("repeated", TB + ["--demos", "demos_v3"], "--demos given twice")
    add("abbreviation", TB + ["--ep", "2"], "--ep for --epochs (two flags start so)")
    add("unknown-flag", TB + ["--lr", "0.01"], "train-policy has no --lr")

    # -- collect --------------------------------------------------------------------------------
    CG = ["collect", "--task", "grasp", "--split", "test", "--out", "f_c", "--limit", "1", "--workers", "1", "--repeats", "1"]
    CM = ["collect", "--task", "push", "--out", "f_c", "--workers", "1", "--repeats", "1", "--meshes", BOX]
    for flag, val, cat, why in (("--repeats", "-5", "out-of-range", "negative repeats"), ("--repeats", "5.0", "wrong-type", "repeats in float notation"),
                                ("--workers", "-3", "out-of-range", "negative workers"), ("--extra-views", "1000", "out-of-range", "1000 extra views"),
                                ("--extra-views", "NaN", "wrong-type", "extra views NaN"), ("--source", "lidar", "wrong-value", "source lidar"),
                                ("--behaviors", "", "empty", "empty behaviors"), ("--behaviors", "first:-1", "out-of-range", "first:-1"),
                                ("--behaviors", "no_such_behavior", "wrong-value", "a behavior that does not exist"),
                                ("--backend", "Local", "wrong-value", "backend capitalised")):
        add(cat, CG + [flag, val], why)
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "f_c", "--workers", "1", "--limit", "-2"], "negative limit")
    add("out-of-range", ["collect", "--task", "grasp", "--split", "test", "--out", "f_c", "--workers", "1", "--spread", "-1"], "negative spread")
    for flag, val, cat, why in (("--size", "-0.05", "out-of-range", "negative size"), ("--size", "0.1:0.05", "out-of-range", "size range reversed"),
                                ("--size", "0.05:0.1:0.2", "wrong-type", "a three-part size range"), ("--size", "5cm", "wrong-type", "size with a unit"),
                                ("--scale", "-1", "out-of-range", "negative scale"), ("--mass", "-0.1", "out-of-range", "negative mass"),
                                ("--mass", "Infinity", "out-of-range", "mass Infinity"), ("--density", "0", "out-of-range", "zero density"),
                                ("--density", "NaN", "out-of-range", "density NaN (capitals)"), ("--material", "unobtainium", "wrong-value", "material unobtainium"),
                                ("--poses", "0", "out-of-range", "zero poses"), ("--poses", "-1", "out-of-range", "negative poses"),
                                ("--mesh-seed", "-1", "out-of-range", "negative mesh seed")):
        add(cat, CM + [flag, val], why)
    add("conflict", CM + ["--mass", "0.2", "--density", "400"], "--mass and --density together")
    add("conflict", CM + ["--size", "0.05", "--scale", "2"], "--size and --scale together")
    add("no-effect", CG + ["--mass", "0.3"], "--mass without --meshes")
    add("no-effect", CG + ["--poses", "3"], "--poses without --meshes")
    add("no-effect", CG + ["--address", "1.2.3.4:10001"], "--address with --backend local")
    add("conflict", CG[:4] + ["test", "--out", "f_c", "--workers", "1", "--spread", "1", "--limit", "2"], "--spread with --limit 2")
    CMO = ["collect", "--task", "push", "--out", "f_c", "--workers", "1", "--repeats", "1", "--meshes"]
    add("missing-file", CMO + ["meshes/*.obj"], "a glob that matches nothing")
    add("bad-mesh", CMO + [FIN + "meshes"], "a folder of final bad meshes")
    add("bad-mesh", CMO + [FIN + "meshes/nofaces.off"], "an OFF without faces")
    add("wrong-kind", CMO + [NOTE], "a text file as --meshes")
    add("symlink", CMO + [FIN + "sym_self.pt"], "a self-loop symlink as --meshes")
    crafted(CMO + [K4 + "evil_f.stl"], "collect --meshes: a protocol-1 pickle named .stl")
    crafted(CMO + [K4 + "evil_f.off"], "collect --meshes: a pickle named .off")
    CR = CG + ["--reuse"]
    add("missing-file", CR + ["no_labels_here"], "--reuse that does not exist")
    add("wrong-kind", CR + [FIN + "labels_mandir"], "--reuse labels whose manifest.json is a directory")
    add("corrupt-file", CR + [FIN + "labels_obsdir"], "--reuse labels whose observations.h5 is a directory")
    add("out-other", CR + [EVD], "--reuse an evaluation")
    add("file-for-dir", CR + [SG], "--reuse a selector file")
    crafted(CR + [K4 + "pd_quality"], "collect --reuse: crafted planner data")
    CO = ["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--repeats", "1", "--workers", "1", "--out"]
    add("out-other", CO + [DEMO], "--out a demo's folder")
    add("out-other", CO + [FIN + "eval_jsondir"], "--out an evaluation whose evaluation.json is a directory")
    add("out-other", CO + [SPACE], "--out a directory holding a foreign file")
    add("file-for-dir", CO + [LIB], "--out a library file")
    add("out-inside", CO + [DEMO + "/grasp/f_c"], "--out inside a demo")
    add("out-inside", CO + [L + "/f_c"], "--out inside a label dataset")
    add("long-path", CO + [LONG_U], "a 260-byte unicode --out name")
    add("empty", CO + ["  "], "spaces as --out")
    crafted(CO + [K4 + "demos_objects"], "collect --out: crafted demonstrations")
    add("ordering", CO + [EVD, "--repeats", "-1"], "evaluation --out, negative repeats")
    add("repeated", CG + ["--repeats", "2"], "--repeats given twice")
    add("abbreviation", CG + ["--extra", "1"], "--extra for --extra-views")
    add("unknown-flag", CG + ["--seed", "1"], "collect has no --seed")

    # -- train ----------------------------------------------------------------------------------
    T = ["train", "--task", "grasp", "--data", L, "--out", "f_t.pt"]
    for flag, val, cat, why in (("--epochs", "-30", "out-of-range", "negative epochs"), ("--epochs", "30.0", "wrong-type", "epochs in float notation"),
                                ("--batch", "0", "out-of-range", "zero batch"), ("--batch", "-8", "out-of-range", "negative batch"),
                                ("--lr", "0", "out-of-range", "zero lr"), ("--lr", "NaN", "out-of-range", "lr NaN (capitals)"),
                                ("--lr", "Infinity", "out-of-range", "lr Infinity"), ("--seed", "-5", "out-of-range", "negative seed"),
                                ("--min-views", "0", "out-of-range", "zero min views"), ("--min-views", "-2", "out-of-range", "negative min views"),
                                ("--max-views", "0", "out-of-range", "zero max views"), ("--aux-occupancy", "NaN", "out-of-range", "aux weight NaN"),
                                ("--turn-augment", "-0.5", "out-of-range", "negative turn fraction"), ("--turn-augment", "1.5", "out-of-range", "turn fraction 1.5"),
                                ("--limit", "-3", "out-of-range", "negative limit"), ("--config", "paper", "wrong-value", "config paper"),
                                ("--encoder", "3D", "wrong-value", "encoder capitalised"), ("--behaviors", "some", "wrong-value", "behaviors some"),
                                ("--train-views", "back", "wrong-value", "train views back"), ("--device", "tpu", "wrong-value", "device tpu")):
        add(cat, T + [flag, val], why)
    add("wrong-kind", ["train", "--task", "push", "--data", L, "--out", "f_t.pt"], "push training on grasp labels")
    add("missing-arg", ["train", "--task", "grasp", "--out", "f_t.pt"], "no --data")
    add("missing-arg", ["train", "--task", "grasp", "--data", "--out", "f_t.pt"], "--data with no value before --out")
    add("conflict", T + ["--add-to", SG, "--calibrate", SG], "--add-to and --calibrate together")
    add("no-effect", T + ["--calibrate", SG, "--epochs", "5"], "--epochs with --calibrate")
    add("no-effect", T + ["--calibrate", SG, "--soft-labels"], "--soft-labels with --calibrate")
    TDa = ["train", "--task", "grasp", "--out", "f_t.pt", "--data"]
    add("wrong-kind", TDa + [FIN + "labels_mandir"], "--data labels whose manifest.json is a directory")
    add("corrupt-file", TDa + [FIN + "labels_obsdir"], "--data labels whose observations.h5 is a directory")
    add("out-other", TDa + [DEMOS], "--data demonstrations")
    add("out-other", TDa + [PD], "--data planner data")
    add("file-for-dir", TDa + [SG], "--data a selector file")
    add("missing-file", TDa + [L, "no_labels_2"], "a second --data that does not exist")
    add("symlink", TDa + [FIN + "sym_self.pt"], "--data a self-loop symlink")
    add("long-path", TDa + [LONG_U], "a 260-byte unicode --data name")
    crafted(TDa + [K4 + "pd_tips"], "train --data: crafted planner data (object tips)")
    add("out-other", T + ["--test-data", DEMO], "--test-data a demo's folder")
    add("corrupt-file", T + ["--test-data", FIN + "labels_obsdir"], "--test-data labels whose observations.h5 is a directory")
    crafted(T + ["--test-data", K4 + "demos_phases"], "train --test-data: crafted demonstrations")
    add("wrong-kind", T + ["--add-to", SP], "a push selector to grow for grasp")
    add("wrong-kind", T + ["--add-to", FIN + "gztext.pt"], "gzip'd text to grow")
    add("corrupt-file", T + ["--add-to", FIN + "sel_numsum.pt"], "a selector whose digest is a number to grow")
    add("missing-file", T + ["--add-to", "gone.pt"], "a missing selector to grow")
    crafted(T + ["--add-to", K4 + "p3.pt"], "train --add-to: a protocol-3 pickle calling os.mkdir")
    crafted(T + ["--add-to", K4 + "list.pt"], "train --add-to: a torch list holding an os.mkdir call")
    add("wrong-kind", T + ["--calibrate", BC], "a push policy to calibrate")
    add("corrupt-file", T + ["--calibrate", FIN + "dironly.pt"], "a zip holding one directory to calibrate")
    add("dir-for-file", T + ["--calibrate", L], "a directory to calibrate")
    crafted(T + ["--calibrate", K4 + "npz.pt"], "train --calibrate: an object npz named .pt")
    crafted(T + ["--calibrate", FIN + "sym_crafted.pt"], "train --calibrate: a symlink to a crafted pickle")
    TO = ["train", "--task", "grasp", "--data", L, "--out"]
    add("dir-for-file", TO + ["meshes"], "--out a directory")
    add("out-bad", TO + [FIN + "gztext.pt"], "--out an existing gzip file")
    add("out-inside", TO + [DEMOS + "/f_t.pt"], "--out inside demonstrations")
    add("out-inside", TO + [EVD + "/f_t.pt"], "--out inside an evaluation")
    add("out-inside", TO + [L + "/f_t.pt"], "--out inside its own --data")
    add("long-path", TO + [LONG_U + ".pt"], "a 260-byte unicode --out name")
    crafted(TO + [K4 + "list.pt"], "train --out: an existing torch list holding an os.mkdir call (it is read)")
    add("ordering", TO + [SG, "--batch", "-1"], "existing selector, negative batch")
    add("repeated", T + ["--epochs", "1", "--epochs", "2"], "--epochs given twice")
    add("abbreviation", T + ["--turn", "0.5"], "--turn for --turn-augment")
    add("unknown-flag", T + ["--workers", "2"], "train has no --workers")

    # -- train-planner --------------------------------------------------------------------------
    P = ["train-planner", "--kind", "dexnet", "--out", "f_pl.pt", "--data", "f_pd", "--workers", "1", "--splits", "train-xl:1"]
    for flag, val, cat, why in (("--epochs", "0.5", "wrong-type", "fractional epochs"), ("--epochs", "0", "out-of-range", "zero epochs"),
                                ("--finetune-epochs", "-2", "out-of-range", "negative finetune epochs"),
                                ("--finetune-configs", "-200", "out-of-range", "negative finetune configs"),
                                ("--max-examples", "0", "out-of-range", "zero examples"), ("--max-examples", "1e4", "wrong-type", "examples in float notation"),
                                ("--seed", "-1", "out-of-range", "negative seed"), ("--workers", "-1", "out-of-range", "negative workers"),
                                ("--backend", "threads", "wrong-value", "backend threads")):
        add(cat, P + [flag, val], why)
    P6 = ["train-planner", "--kind", "graspnet_6dof", "--out", "f_pl.pt", "--data", "f_pd", "--workers", "1", "--splits", "train-xl:1"]
    add("out-of-range", P6 + ["--steps", "0"], "zero steps")
    add("out-of-range", P6 + ["--steps", "-3000"], "negative steps")
    PS = ["train-planner", "--kind", "dexnet", "--out", "f_pl.pt", "--data", "f_pd", "--workers", "1", "--splits"]
    add("wrong-value", PS + ["test:5"], "splits naming the test split")
    add("wrong-value", PS + ["nowhere:5"], "splits naming a split that does not exist")
    add("out-of-range", PS + ["train-xl:0"], "a zero count")
    add("out-of-range", PS + ["train-xl:-4"], "a negative count")
    add("wrong-type", PS + ["train-xl"], "a split without its count")
    add("wrong-type", PS + ["train-xl:1;train-everyday:1"], "splits joined by ;")
    add("empty", PS + [""], "empty splits")
    add("conflict", PS + ["train-xl:1,train-xl:2"], "train-xl given twice")
    add("wrong-value", ["train-planner", "--kind", "gqcnn", "--out", "f_pl.pt", "--data", "f_pd"], "kind gqcnn")
    add("missing-arg", ["train-planner", "--kind", "dexnet", "--data", "f_pd"], "no --out")
    add("missing-arg", ["train-planner", "--out", "f_pl.pt", "--data", "f_pd"], "no --kind")
    add("no-effect", P + ["--steps", "100"], "graspnet's --steps with dexnet")
    add("no-effect", P + ["--address", "10.1.1.1:6379"], "--address with --backend local")
    PDD = ["train-planner", "--kind", "dexnet", "--out", "f_pl.pt", "--workers", "1", "--splits", "train-xl:1", "--data"]
    add("corrupt-file", PDD + [FIN + "pd_zero"], "planner data with a zero-byte analytic .npz")
    add("out-other", PDD + [EVD], "--data an evaluation")
    add("out-other", PDD + [DEMO], "--data a demo's folder")
    add("out-other", PDD + ["foreign"], "--data a foreign directory")
    add("file-for-dir", PDD + [NOTE], "--data a text file")
    add("symlink", PDD + [FIN + "sym_self.pt"], "--data a self-loop symlink")
    crafted(PDD + [K4 + "pd_tips"], "train-planner --data: an analytic .npz whose tips are an object array")
    crafted(PDD + [K4 + "pd_quality"], "train-planner --data: an analytic .npz whose quality is an object array")
    PO2 = ["train-planner", "--kind", "dexnet", "--data", "f_pd", "--workers", "1", "--splits", "train-xl:1", "--out"]
    add("dir-for-file", PO2 + ["meshes"], "--out a directory")
    add("out-bad", PO2 + [SG], "--out an existing selector")
    add("out-inside", PO2 + [DEMOS + "/f_pl.pt"], "--out inside demonstrations")
    add("out-inside", PO2 + [EVD + "/f_pl.pt"], "--out inside an evaluation")
    add("long-path", PO2 + [LONG_U + ".pt"], "a 260-byte unicode --out name")
    crafted(PO2 + [K4 + "planner6.pt"], "train-planner --out: a protocol-2 graspnet planner calling os.mkdir (it is read)")
    add("ordering", ["train-planner", "--kind", "dexnet", "--out", SG, "--data", PD, "--epochs", "-2"], "existing selector --out, negative epochs")
    add("repeated", P + ["--data", "f_pd2"], "--data given twice")
    add("abbreviation", P + ["--finetune", "1"], "--finetune (two flags start so)")
    add("unknown-flag", P + ["--batch", "8"], "train-planner has no --batch")

    # -- evaluate -------------------------------------------------------------------------------
    E = ["evaluate", "--task", "grasp", "--out", "f_e", "--limit", "1", "--workers", "1", "--videos", "0", "--selector", SG]
    EP = ["evaluate", "--task", "push", "--out", "f_e", "--limit", "1", "--workers", "1", "--videos", "0", "--selector", SP]
    for flag, val, cat, why in (("--views", "-3", "out-of-range", "negative views"), ("--views", "3.0", "wrong-type", "views in float notation"),
                                ("--views", "1000", "out-of-range", "1000 views"), ("--tries", "0", "out-of-range", "zero tries"),
                                ("--tries", "-1", "out-of-range", "negative tries"), ("--abstain-below", "NaN", "out-of-range", "threshold NaN (capitals)"),
                                ("--abstain-below", "1.5", "out-of-range", "threshold past 1"), ("--abstain-below", "half", "wrong-type", "a word as threshold"),
                                ("--workers", "-1", "out-of-range", "negative workers"), ("--source", "stereo", "wrong-value", "source stereo"),
                                ("--split", "Test", "wrong-value", "split capitalised"), ("--protocols", "", "empty", "empty protocols"),
                                ("--protocols", "random;front", "wrong-value", "protocols split by ;"), ("--protocols", "random,", "wrong-value", "a trailing comma in protocols"),
                                ("--backend", "mpi", "wrong-value", "backend mpi")):
        add(cat, E + [flag, val], why)
    add("out-of-range", ["evaluate", "--task", "grasp", "--out", "f_e", "--workers", "1", "--videos", "0", "--selector", SG, "--limit", "-1"], "negative limit")
    add("out-of-range", ["evaluate", "--task", "grasp", "--out", "f_e", "--workers", "1", "--videos", "0", "--selector", SG, "--spread", "-2"], "negative spread")
    add("out-of-range", E[:10] + ["100000", "--selector", SG], "100000 videos")
    EM = E + ["--meshes", BOX]
    for flag, val, cat, why in (("--size", "-1", "out-of-range", "negative mesh size"), ("--size", "0.2:0.1", "out-of-range", "mesh size range reversed"),
                                ("--scale", "Infinity", "out-of-range", "mesh scale Infinity"), ("--mass", "-1", "out-of-range", "negative mesh mass"),
                                ("--density", "-500", "out-of-range", "negative density"), ("--poses", "0", "out-of-range", "zero poses"),
                                ("--mesh-seed", "1.5", "wrong-type", "fractional mesh seed"), ("--material", "Plastic", "wrong-value", "material capitalised")):
        add(cat, EM + [flag, val], why)
    add("no-effect", E + ["--objects", "box"], "--objects without --meshes")
    add("no-effect", E + ["--poses", "2"], "--poses without --meshes")
    add("no-effect", E + ["--address", "10.2.2.2:6379"], "--address with --backend local")
    add("conflict", E + ["--policies-only"], "--policies-only with no --policy")
    add("conflict", EM + ["--mass", "0.1", "--density", "300"], "mesh --mass and --density together")
    add("conflict", ["evaluate", "--task", "grasp", "--out", "f_e", "--workers", "1", "--videos", "0", "--selector", SG, "--spread", "1", "--limit", "3"], "--spread with --limit 3")
    add("missing-arg", ["evaluate", "--task", "grasp", "--selector", SG], "no --out")
    add("missing-arg", ["evaluate", "--out", "f_e", "--selector", SG], "no --task")
    add("bad-mesh", E + ["--meshes", FIN + "meshes"], "a folder of final bad meshes")
    add("bad-mesh", E + ["--meshes", FIN + "meshes/neg.obj"], "an OBJ 10^30 across")
    crafted(E + ["--meshes", K4 + "evil_f.off"], "evaluate --meshes: a pickle named .off")
    ES = ["evaluate", "--task", "grasp", "--out", "f_e", "--limit", "1", "--workers", "1", "--videos", "0", "--selector"]
    add("wrong-kind", ES + [ST], "a transport selector for grasp")
    add("wrong-kind", ES + [DG], "a DAgger policy as selector")
    add("wrong-kind", ES + [FIN + "number.pt"], "a JSON number named .pt as selector")
    add("corrupt-file", ES + [FIN + "ff.pt"], "a file of 0xFF as selector")
    add("corrupt-file", ES + [FIN + "sel_numsum.pt"], "a selector whose digest is a number")
    add("dir-for-file", ES + [EVD], "a directory as selector")
    add("symlink", ES + [FIN + "sym_self.pt"], "a self-loop symlink as selector")
    add("empty", ES + [""], "empty selector")
    crafted(ES + [K4 + "p3.pt"], "evaluate --selector: a protocol-3 pickle calling os.mkdir")
    crafted(ES + [K4 + "p1.pkl"], "evaluate --selector: a protocol-1 pickle calling Path.write_bytes")
    crafted(ES + [K4 + "list.pt"], "evaluate --selector: a torch list holding an os.mkdir call")
    add("wrong-kind", E + ["--selector-2d", SP], "a push selector as the 2d selector")
    crafted(E + ["--selector-2d", K4 + "npz.pt"], "evaluate --selector-2d: an object npz named .pt")
    add("corrupt-file", E + ["--selector-top", FIN + "dironly.pt"], "a zip holding one directory as top selector")
    crafted(E + ["--selector-top", FIN + "sym_crafted.pt"], "evaluate --selector-top: a symlink to a crafted pickle")
    add("wrong-value", E + ["--extra", SG], "--extra without NAME=")
    add("wrong-value", E + ["--extra", "=" + SG], "--extra with an empty name")
    add("missing-file", E + ["--extra", "x=gone.pt"], "an --extra that does not exist")
    add("corrupt-file", E + ["--extra", "x=" + FIN + "ff.pt"], "an --extra of 0xFF bytes")
    add("conflict", E + ["--extra", "a=" + SG, "--extra", "a=" + SG], "two --extra of one name")
    crafted(E + ["--extra", "x=" + K4 + "p1.pkl"], "evaluate --extra: a protocol-1 pickle")
    add("wrong-value", E + ["--policy", "nosuch=" + BC], "a policy kind that does not exist")
    add("wrong-value", E + ["--policy", "dexnet"], "a grasp --policy without =FILE")
    add("wrong-kind", EP + ["--policy", "bc=" + SP], "a selector as push bc policy")
    add("wrong-kind", EP + ["--policy", "dagger=" + LIB], "a library JSON as dagger policy")
    add("wrong-kind", E + ["--policy", "bc=" + BC], "a push policy for grasp")
    add("corrupt-file", EP + ["--policy", "bc=" + FIN + "gztext.pt"], "gzip'd text as push policy")
    add("corrupt-file", E + ["--policy", "dexnet=" + FIN + "sel_numsum.pt"], "a selector with a numeric digest as planner")
    crafted(EP + ["--policy", "bc=" + K4 + "policy_v3.pt"], "evaluate push --policy: a protocol-2 bc policy calling Path.write_bytes")
    crafted(EP + ["--policy", "rl=" + K4 + "rl_f.pt"], "evaluate push --policy: a legacy RL-looking mkdir pickle")
    crafted(EP + ["--policy", "rl=" + K4 + "sb3_f.zip"], "evaluate push --policy: an SB3 zip whose policy.pth calls os.mkdir")
    crafted(E + ["--policy", "graspnet_6dof=" + K4 + "planner6.pt"], "evaluate grasp --policy: a protocol-2 graspnet planner calling os.mkdir")
    add("wrong-kind", E + ["--labels", FIN + "labels_mandir"], "labels whose manifest.json is a directory")
    add("out-other", E + ["--labels", DEMOS], "demonstrations as --labels")
    add("file-for-dir", E + ["--labels", SG], "a selector file as --labels")
    crafted(E + ["--labels", K4 + "pd_quality"], "evaluate --labels: crafted planner data")
    add("corrupt-file", E + ["--train-labels", FIN + "labels_obsdir"], "train labels whose observations.h5 is a directory")
    crafted(E + ["--train-labels", K4 + "demos_objects"], "evaluate --train-labels: crafted demonstrations")
    EO = ["evaluate", "--task", "grasp", "--selector", SG, "--limit", "1", "--workers", "1", "--videos", "0", "--out"]
    add("out-other", EO + [L], "--out a label dataset")
    add("out-other", EO + [DEMOS], "--out demonstrations")
    add("out-other", EO + [FIN + "eval_jsondir"], "--out an evaluation whose evaluation.json is a directory")
    add("out-other", EO + ["foreign"], "--out a foreign directory")
    add("file-for-dir", EO + [SG], "--out a selector file")
    add("out-inside", EO + [L + "/f_e"], "--out inside a label dataset")
    add("out-inside", EO + [PD + "/f_e"], "--out inside planner data")
    add("symlink", EO + [FIN + "sym_eval.json"], "--out a symlink to an evaluation named .json")
    add("long-path", EO + [LONG_U], "a 260-byte unicode --out name")
    crafted(EO + [K4 + "demos_phases"], "evaluate --out: crafted demonstrations")
    add("ordering", EO + ["foreign", "--views", "-1"], "foreign --out, negative views")
    add("ordering", ["evaluate", "--task", "grasp", "--out", "new_f_e/sub", "--selector", FIN + "ff.pt"], "a 0xFF selector, new nested --out")
    add("repeated", E + ["--labels", L, "--labels", L], "--labels given twice")
    add("abbreviation", E + ["--abstain", "0.5"], "--abstain for --abstain-below")
    add("abbreviation", E + ["--polic", "bc=" + BC], "--polic (two flags start so)")
    add("unknown-flag", E + ["--epochs", "1"], "evaluate has no --epochs")

    # -- bench ----------------------------------------------------------------------------------
    add("out-of-range", ["bench", "sim", "--steps", "-150"], "steps -150")
    add("out-of-range", ["bench", "timestep", "--steps", "-300"], "timestep: negative steps")
    add("wrong-type", ["bench", "sim", "--steps", "3k"], "steps with a k")
    add("wrong-value", ["bench", "Sim"], "benchmark capitalised")
    add("wrong-value", ["bench", "physics"], "benchmark physics")
    add("missing-arg", ["bench", "--json"], "no benchmark, --json")
    add("no-effect", ["bench", "selector", "--steps", "100"], "--steps for selector")
    add("no-effect", ["bench", "transport", "--steps", "100"], "--steps for transport")
    add("unknown-flag", ["bench", "sim", "timestep"], "two benchmarks")
    add("abbreviation", ["bench", "sim", "--st", "100"], "--st for --steps")
    return out


CASE_SETS = {"default": cases, "fresh": cases_fresh, "holdout": cases_holdout, "final": cases_final}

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
    ap.add_argument("--set", choices=tuple(CASE_SETS), default="default",
                    help="which cases: default (the set issue 44's findings were mended by), fresh (new bad inputs "
                         "written afterwards; its sandbox adds build_fresh_inputs), holdout (a third set; its sandbox "
                         "adds build_holdout_inputs too) or final (a fourth, measured once on the final code; its "
                         "sandbox adds build_final_inputs too)")
    opts = ap.parse_args()
    fresh = opts.set != "default"
    holdout = opts.set in ("holdout", "final")
    final = opts.set == "final"
    if opts.list:
        for i, c in enumerate(CASE_SETS[opts.set]()):
            print(f"{i:3d} {c['category']:13s} {' '.join(c['args'])}  # {c['why']}" + (f" (cwd {c['cwd']})" if c["cwd"] else ""))
        return 0

    base = Path(opts.keep).resolve() if opts.keep else Path(tempfile.mkdtemp(prefix="vglb-battery-"))
    base.mkdir(parents=True, exist_ok=True)
    pristine, box, markers, scratch, cache = (base / n for n in (f"pristine_{opts.set}" if holdout else
                                                                 "pristine_fresh" if fresh else "pristine", "box",
                                                                 "markers", "scratch", "cache"))
    notes_file = base / ("build_notes_final.json" if final else "build_notes_holdout.json" if holdout else "build_notes_fresh.json" if fresh
                         else "build_notes.json")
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
                notes_child = build_sandbox(pristine, markers, fresh=fresh, holdout=holdout, final=final)
                notes_file.write_text(json.dumps(notes_child))
            except BaseException:
                traceback.print_exc()
                code = 1
            os._exit(code)
        _, status = os.waitpid(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            print("battery: building the sandbox failed", file=sys.stderr)
            return 1
    if notes_file.exists():
        notes = json.loads(notes_file.read_text())
    print(f"sandbox {base} ready in {time.time() - t_start:.0f} s; crafted files live: {notes.get('crafted_files_live')}"
          + (f"; fresh crafted files live: {notes.get('fresh_crafted_files_live')}" if fresh else "")
          + (f"; holdout crafted files live: {notes.get('holdout_crafted_files_live')}" if holdout else "")
          + (f"; final crafted files live: {notes.get('final_crafted_files_live')}" if final else ""), flush=True)

    # import vglb once, and warm what most cases read, before forking the cases
    import importlib

    import vglb.cli  # noqa: F401
    from vglb.objects.catalogue import catalogue

    # the modules the commands import lazily (torch and the rest: seconds a case otherwise)
    for name in ("torch", "trimesh", "vglb.evaluation.evaluate", "vglb.evaluation.demo", "vglb.selector.train",
                 "vglb.selector.checkpoint", "vglb.baselines.bc", "vglb.baselines.imitation", "vglb.baselines.rl",
                 "vglb.baselines.planner_train", "vglb.baselines.planners", "vglb.baselines.policies",
                 "vglb.labels.dataset", "vglb.labels.collect", "vglb.objects.user_meshes", "vglb.objects.mesh_import",
                 "vglb.evaluation.bench", "vglb.sim.physics", "vglb.behaviors.push_train", "vglb.baselines.gqcnn"):
        try:
            importlib.import_module(name)
        except Exception as err:  # a module being edited right now: the cases will show it
            print(f"battery: could not pre-import {name}: {type(err).__name__}: {err}", flush=True)

    for task, split in (("grasp", "test"), ("grasp", "train"), ("push", "test"), ("push", "train"),
                        ("transport", "test"), ("transport", "train")):
        catalogue(task, split)
    all_cases = CASE_SETS[opts.set]()  # after the import: a few flag names are looked up in the parser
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
        found = [m for m in MARKERS + FRESH_MARKERS + HOLDOUT_MARKERS + FINAL_MARKERS if (markers / m).exists()]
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
        for m in found:  # a marker may be a directory (os.mkdir payloads of the final set)
            (markers / m).rmdir() if (markers / m).is_dir() else (markers / m).unlink()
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
        summary = {"passed": passed, "failed": failed, "cases": len(records),
                   "pass_rate": round(passed / max(len(records), 1), 4), "per_command": by_cmd, "per_category": by_cat,
                   "sandbox_notes": notes, "timeout_s": opts.timeout, "python": sys.version.split()[0]}
        if fresh:
            summary = {"set": opts.set, **summary}
        text = json.dumps({**summary, "records": records}, indent=1, ensure_ascii=False)
        if holdout or (fresh and len(text) > 300_000):  # compact past ~300 KB (holdout: always)
            text = json.dumps({**summary, "records": records}, ensure_ascii=False)
        Path(opts.json).write_text(text)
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
