"""Every user mistake on the command line: one line on stderr, exit code 2, no file touched.

Run in-process (vglb.cli.main) for speed, in a directory of real inputs whose every file is
checksummed before and after; test_cli.py runs the real entry point."""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vglb.cli import main
from vglb.selector.checkpoint import pretrained_selector

BEHAVIOR = "g09_top_centre_el90_yaw0_d23"


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """Real inputs: a tiny label dataset, the shipped selector, a corrupted copy, a mesh, a file."""
    import trimesh

    from vglb.jobs import Runner
    from vglb.labels.collect import CollectJob, collect

    root = tmp_path_factory.mktemp("inputs")
    collect(CollectJob("grasp", "train", str(root / "labels"), repeats=1, limit=1, behaviors=(BEHAVIOR,),
                       runner=Runner(workers=1)), progress=False)
    shutil.copy(pretrained_selector("grasp"), root / "sel.pt")
    bad = bytearray((root / "sel.pt").read_bytes())
    mid = len(bad) // 2
    bad[mid:mid + 64] = bytes(255 - b for b in bad[mid:mid + 64])  # 64 flipped bytes inside the weights
    (root / "flipped.pt").write_bytes(bytes(bad))
    trimesh.creation.box((0.05, 0.05, 0.05)).export(root / "box.stl")
    (root / "note.txt").write_text("not a directory\n")
    (root / "foreign").mkdir()
    (root / "foreign" / "report.md").write_text("someone else's report\n")
    (root / "garbage_eval").mkdir()
    (root / "garbage_eval" / "evaluation.json").write_text("{not json")
    # Earlier outputs of other commands, each as its command leaves it (what must survive a typo)
    old = root / "old_demo" / "grasp"
    (old / "evaluation_seed0").mkdir(parents=True)
    (old / "evaluation_seed0" / "evaluation.json").write_text(json.dumps({"protocols": ["random"]}))
    (old / "evaluation_seed0" / "report.md").write_text("an earlier demo's report\n")
    (old / "demo.json").write_text(json.dumps({"report": "evaluation_seed0/report.md"}))
    (root / "old_eval").mkdir()
    (root / "old_eval" / "evaluation.json").write_text(json.dumps({"protocols": ["random"]}))
    (root / "old_eval" / "records.jsonl").write_text("")
    clash = root / "demo_clash" / "grasp" / "evaluation_seed0"
    clash.mkdir(parents=True)
    (clash / "notes.txt").write_text("not an evaluation: someone's notes\n")
    (clash.parent / "demo.json").write_text(json.dumps({"report": "evaluation_seed0/report.md"}))
    (root / "junk.pt").write_bytes(b"not a checkpoint")
    shutil.copy(Path(pretrained_selector("grasp")).parent / "bc_push.pt", root / "policy.pt")
    (root / "other.json").write_text(json.dumps({"some": "other json"}))
    from vglb.paths import read_checkpoint, write_checkpoint
    policy = read_checkpoint(root / "policy.pt", "vglb push policy")  # a policy relabelled as a selector, digest valid
    write_checkpoint(root / "forged_sel.pt", {**policy, "format": "vglb-selector", "version": 1})
    shutil.copytree(root / "labels", root / "labels_w9")
    manifest = json.loads((root / "labels_w9" / "manifest.json").read_text())
    (root / "labels_w9" / "manifest.json").write_text(json.dumps({**manifest, "world": 9}))
    os.symlink("loop.pt", root / "loop.pt")  # a symlink to itself
    (root / "old_demos").mkdir()
    (root / "old_demos" / "demos.json").write_text(json.dumps({"format": "vglb-demos", "noise": 0.02}))
    return root


def _tree(root: Path) -> dict:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(root.rglob("*"))}


S, L, F = "sel.pt", "labels", "note.txt"
EV = ["evaluate", "--task", "grasp", "--selector", S, "--labels", "labels_test_missing"]
TR = ["train", "--task", "grasp", "--data", L, "--out", "new.pt"]
PL = ["train-planner", "--kind", "dexnet", "--out", "planner.pt", "--data", "planner_data"]
CASES = [
    # counts that Python would take as a slice, or that mean nothing
    (["demos", "--task", "push", "--limit", "-1", "--out", "d"], "--limit"),
    (["train-policy", "--task", "push", "--kind", "bc", "--demos", "d", "--limit", "0", "--out", "p.pt"], "--limit"),
    (["evaluate", "--task", "grasp", "--selector", S, "--limit", "0", "--out", "e"], "--limit"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "0", "--out", "c"], "--limit"),
    (["collect", "--task", "push", "--split", "train", "--spread", "0", "--out", "c"], "--spread"),
    (["collect", "--task", "push", "--split", "train", "--spread", "5", "--limit", "2", "--out", "c"], "not with"),
    (TR[:-2] + ["--epochs", "0", "--out", "new.pt"], "--epochs"),
    (TR + ["--batch", "0"], "--batch"),
    (TR + ["--lr", "nan"], "--lr"),
    (TR + ["--lr", "-1"], "--lr"),
    (TR + ["--seed", "-1"], "--seed"),
    (TR + ["--min-views", "5", "--max-views", "2"], "--min-views"),
    (TR + ["--turn-augment", "2"], "--turn-augment"),
    (TR + ["--turn-augment", "nan"], "--turn-augment"),
    (TR + ["--aux-occupancy", "-1"], "--aux-occupancy"),
    (TR + ["--test-data", "no_such_dataset"], "no_such_dataset"),
    (["train", "--task", "grasp", "--data", "no_such_dataset", "--out", "new.pt"], "no_such_dataset"),
    (["train", "--task", "push", "--data", L, "--out", "new.pt", "--behaviors", "top"], "has no top grasps"),
    (["train-behavior", "--task", "push", "--subset", "can", "--learner", "rl", "--minutes", "nan", "--out", "rl"],
     "--minutes"),
    (["train-behavior", "--task", "push", "--subset", "can", "--workers", "0", "--out", "lib.json"], "--workers"),
    (["train-behavior", "--task", "push", "--subset", "can", "--seed", "-1", "--out", "lib.json"], "--seed"),
    (["train-behavior", "--task", "push", "--subset", "can", "--iterations", "0", "--out", "lib.json"], "--iterations"),
    (["demos", "--task", "push", "--workers", "0", "--out", "d"], "--workers"),
    (["demos", "--task", "push", "--tries", "0", "--out", "d"], "--tries"),
    (["demos", "--task", "push", "--repeats", "0", "--out", "d"], "--repeats"),
    (["train-policy", "--task", "push", "--kind", "dagger", "--selector", "s.pt", "--mix", "2", "--out", "p.pt"], "--mix"),
    (["train-policy", "--task", "push", "--kind", "dagger", "--selector", "s.pt", "--hidden", "64,x", "--out", "p.pt"],
     "--hidden"),
    (["train-policy", "--task", "push", "--kind", "dagger", "--selector", "s.pt", "--hidden", "64,0", "--out", "p.pt"],
     "--hidden"),
    (["train-policy", "--task", "push", "--kind", "dagger", "--selector", "s.pt", "--hidden", "64,32,16", "--out", "p.pt"],
     "--hidden"),
    (["demos", "--task", "push", "--noise", "0.5", "--out", "d"], "--noise"),
    (["evaluate", "--task", "grasp", "--selector", S, "--workers", "-2", "--out", "e"], "--workers"),
    (["evaluate", "--task", "grasp", "--selector", S, "--videos", "-1", "--out", "e"], "--videos"),
    (["evaluate", "--task", "grasp", "--selector", S, "--spread", "5", "--limit", "3", "--out", "e"], "--spread"),
    (["evaluate", "--task", "grasp", "--selector", S, "--views", "0", "--out", "e"], "--views"),
    (["evaluate", "--task", "grasp", "--selector", S, "--protocols", "random,behind", "--out", "e"], "protocol"),
    (["evaluate", "--task", "grasp", "--selector", S, "--address", "127.0.0.1:6379", "--out", "e"], "--backend ray"),
    (["evaluate", "--task", "grasp", "--selector", "flipped.pt", "--out", "e"], "corrupted"),
    (["evaluate", "--task", "grasp", "--selector", F, "--out", "e"], "checkpoint"),
    (["evaluate", "--task", "push", "--selector", S, "--out", "e"], "grasp selector"),
    (["evaluate", "--task", "grasp", "--selector", S, "--extra", "nameonly", "--out", "e"], "NAME=CHECKPOINT"),
    # --out that is not this command's to write
    (["evaluate", "--task", "grasp", "--selector", S, "--out", "foreign"], "not an evaluation"),
    (["evaluate", "--task", "grasp", "--selector", S, "--out", L], "not an evaluation"),
    (["evaluate", "--task", "grasp", "--selector", S, "--out", F], "not a directory"),
    (["evaluate", "--task", "grasp", "--selector", S, "--out", "garbage_eval"], "corrupted"),
    (["collect", "--task", "grasp", "--split", "test", "--out", F], "not a directory"),
    (["collect", "--task", "grasp", "--split", "test", "--out", "foreign"], "not a vglb label dataset"),
    (["collect", "--task", "grasp", "--split", "test", "--out", "note.txt/sub"], "not a writable directory"),
    (["collect", "--task", "grasp", "--split", "test", "--extra-views", "-1", "--out", "c"], "--extra-views"),
    (["collect", "--task", "grasp", "--split", "test", "--repeats", "0", "--out", "c"], "--repeats"),
    (["collect", "--task", "grasp", "--split", "test", "--workers", "0", "--out", "c"], "--workers"),
    (["collect", "--task", "grasp", "--split", "train", "--limit", "1", "--repeats", "2", "--out", L], "different"),
    (TR[:-1] + [L], "directory"),
    (TR[:-1] + ["note.txt/x.pt"], "not a writable directory"),
    (["demos", "--task", "push", "--out", "foreign"], "not a demonstrations directory"),
    (["render", "--out", L], "--out"),
    (["render", "--out", "note.txt/x.png"], "not a writable directory"),
    (["render", "--seed", "-1", "--views", "random", "--out", "x.png"], "--seed"),
    (["render", "--pixels", "0", "--out", "x.png"], "--pixels"),
    (["render", "--category", "", "--out", "x.png"], "--category must not be empty"),
    (["render", "--mesh", "box.stl", "--scale", "1e6", "--out", "x.png"], "m"),
    (["render", "--mesh", "box.stl", "--scale", "1e-5", "--out", "x.png"], "m"),
    (["render", "--mesh", "box.stl", "--mass", "inf", "--out", "x.png"], "--mass"),
    (["render", "--mesh", "box.stl", "--scale", "nan", "--out", "x.png"], "--scale"),
    (["objects", "--task", "grasp", "--split", "test", "--category", ""], "--category must not be empty"),
    (["bench", "sim", "--steps", "0"], "--steps"),
    (["dataset", "info", "no_such_dataset"], "no_such_dataset"),
    (["dataset", "info", F], "note.txt"),
    (["demo", "--objects", "0", "--out", "dm"], "--objects"),
    (["demo", "--seed", "-1", "--out", "dm"], "--seed"),
    (["objects", "--task", "pour", "--split", "train"], "invalid choice"),
    (PL + ["--splits", "test:5"], "training splits"),
    (PL + ["--splits", "train-xl:many"], "SPLIT:N"),
    (PL + ["--splits", "train-xl:0"], "--splits"),
    (PL + ["--epochs", "0"], "--epochs"),
    (PL + ["--max-examples", "1"], "--max-examples"),
    (PL + ["--seed", "-1"], "--seed"),
    (PL[:-2] + ["--data", F], "not a directory"),
    (PL[:4] + ["note.txt/x.pt"] + PL[5:], "not a writable directory"),
    (["evaluate", "--task", "grasp", "--selector", S, "--policy", f"dexnet={S}", "--out", "e"], "not a vglb grasp planner"),
    (["train", "--task", "grasp", "--data", L, "--out", "new.pt", "--epochs", "x"], "invalid int"),
    # no mistake deletes or overwrites: --out at another command's folder, a file in it, or a foreign file
    (["demo", "--task", "grasp", "--out", "old_demo", "--selector", "missing.pt"], "not found"),
    (["demo", "--task", "grasp", "--out", "old_demo", "--selector", "junk.pt"], "junk.pt"),
    (["demo", "--task", "grasp", "--out", "demo_clash", "--objects", "1"], "not an evaluation"),
    (["demo", "--task", "grasp", "--out", "/", "--objects", "1"], "--out /"),
    (["demo", "--task", "grasp", "--out", "labels", "--objects", "1"], "label dataset"),
    (["demo", "--task", "grasp", "--out", "old_eval", "--objects", "1"], "holds an evaluation"),
    (TR[:-2] + ["--out", "labels/manifest.json"], "inside"),
    (TR[:-2] + ["--out", "labels/new.pt"], "inside"),
    (TR[:-2] + ["--out", "old_demo/grasp/evaluation_seed0/sel.pt"], "inside"),
    (TR[:-2] + ["--out", F], "must end in .pt"),
    (TR[:-2] + ["--out", "junk.pt"], "not a vglb selector checkpoint"),
    (TR[:-2] + ["--out", "policy.pt"], "not a vglb selector checkpoint"),
    (TR[:-2] + ["--out", "policy.pt", "--add-to", S], "not a vglb selector checkpoint"),
    (["train-policy", "--task", "push", "--kind", "bc", "--demos", "d", "--out", S], "not a push policy checkpoint"),
    (["train-policy", "--task", "push", "--kind", "bc", "--demos", "d", "--out", "old_eval/p.pt"], "inside"),
    (PL[:4] + [S] + PL[5:], "not a grasp planner checkpoint"),
    (PL[:4] + ["labels/p.pt"] + PL[5:], "inside"),
    (PL[:-2] + ["--data", L], "holds a vglb label dataset"),
    (PL[:-2] + ["--data", "foreign"], "not a grasp planner's data"),
    (PL[:-2] + ["--data", "old_eval/stage"], "inside"),
    (EV[:-2] + ["--out", L], "holds a vglb label dataset"),
    (EV[:-2] + ["--out", "labels/eval"], "inside"),
    (EV[:-2] + ["--out", "foreign"], "not an evaluation"),
    (EV[:-2] + ["--out", "old_demo"], "not an evaluation"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "old_eval"], "holds an evaluation"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "old_eval/labels"], "inside"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "foreign"], "not a vglb label dataset"),
    (["demos", "--task", "push", "--limit", "1", "--out", L], "holds a vglb label dataset"),
    (["demos", "--task", "push", "--limit", "1", "--out", "old_demo/grasp"], "holds a demo"),
    (["train-behavior", "--task", "push", "--subset", "can", "--out", "other.json"], "not a push library file"),
    (["train-behavior", "--task", "push", "--subset", "can", "--out", "labels/lib.json"], "inside"),
    (["render", "--out", "labels/x.png"], "inside"),
    # found by results/bad_input_battery: each refused before anything is made
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "c_new", "--reuse", F], "note.txt"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", ""], "--out must not be empty"),
    (["collect", "--task", "grasp", "--meshes", "box.stl", "--scale", "0", "--out", "cm"], "--scale"),
    (["demos", "--task", "push", "--limit", "1", "--out", ""], "--out must not be empty"),
    (["demos", "--task", "push", "--limit", "1", "--out", "old_demos"], "other settings"),
    (["demo", "--task", "grasp", "--out", "dm", "--selector", ""], "--selector must not be empty"),
    (EV[:-2] + ["--selector-2d", S, "--out", "e2"], "--encoder 2d"),
    (PL + ["--splits", "train-xl:5,train-xl:5"], "twice"),
    (PL + ["--splits", "train-xl:100000000"], "--splits train-xl"),
    (PL[:-2] + ["--data", ""], "--data must not be empty"),
    (["demo", "--task", "grasp", "--out", "", "--objects", "1"], "--out must not be empty"),
    (TR + ["--add-to", " "], "--add-to must not be empty"),
    (EV[:-2] + ["--out", "e2", "--extra", ""], "--extra must not be empty"),
    (["collect", "--task", "grasp", "--split", "test", "--limit", "1", "--out", "c2", "--behaviors",
      f"{BEHAVIOR},{BEHAVIOR}"], "twice"),
    (["train-behavior", "--task", "push", "--subset", "can", "--learner", "rl", "--out", "foreign"], "not a directory"),
    # found by the battery's holdout set
    (["objects", "--task", "grasp", "--split", "test", "--split", "train"], "--split is given 2 times"),
    (TR[:-2] + ["--out", "a.pt", "--out", "b.pt"], "--out is given 2 times"),
    (TR + ["--add-to", "forged_sel.pt"], "no selector config"),
    (["train-policy", "--task", "push", "--kind", "dagger", "--selector", S, "--out", "p.pt", "--hidden", "99999,32"],
     "--hidden"),
    (["train", "--task", "grasp", "--data", "labels_w9", "--out", "new.pt"], "labels of world 9"),
    (TR + ["--test-data", "labels_w9"], "labels of world 9"),
    # found by the battery's final set
    (EV[:-2] + ["--out", "e2", "--protocols", "random,"], "view protocols"),
    (["evaluate", "--task", "grasp", "--selector", "loop.pt", "--out", "e2"], "cannot be resolved"),
]


@pytest.mark.parametrize("args,message", CASES, ids=[" ".join(a)[:90] for a, _ in CASES])
def test_bad_input_gets_one_line_exit_2_and_touches_nothing(world, args, message, monkeypatch, capsys):
    monkeypatch.chdir(world)
    before = _tree(world)
    try:
        code = main(args)
    except SystemExit as e:  # argparse's own refusals
        code = e.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("vglb: error: ") and message in err, err
    assert _tree(world) == before


def test_a_library_warning_is_not_printed_before_the_error(tmp_path):
    """A mesh 1e30 across makes trimesh warn (a cast of inf); the user still sees one line."""
    (tmp_path / "huge.obj").write_text("v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\n"
                                       "f 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n")
    done = subprocess.run([sys.executable, "-m", "vglb.cli", "render", "--mesh", "huge.obj", "--out", "x.png"],
                          cwd=tmp_path, capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": ""})
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and done.stderr.startswith("vglb: error: "), done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["huge.obj"]


def test_a_second_evaluate_on_one_out_is_refused(world, tmp_path, capsys):
    """Two evaluations on one --out: while the first holds the directory the second is refused
    at once and writes nothing."""
    from vglb.paths import claim_output_dir, output_lock

    out = tmp_path / "ev"
    claim_output_dir(out, "evaluation")
    with output_lock(out, "evaluation"):  # the first run, holding its --out
        before = _tree(out)
        code = main(["evaluate", "--task", "grasp", "--selector", str(world / S), "--limit", "1",
                     "--protocols", "front", "--workers", "1", "--videos", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "in use by another vglb evaluation" in err, err
    assert _tree(out) == before


def test_demo_replaces_only_its_own_earlier_evaluation(world, tmp_path, monkeypatch):
    """The demo removes its earlier evaluation_seed<k> (it made it) and nothing else; whatever
    else sits in its folder stays."""
    import vglb.evaluation.demo as demo

    out = tmp_path / "dm"
    shutil.copytree(world / "old_demo", out)
    (out / "grasp" / "mine.txt").write_text("kept\n")
    seen = {}

    def fake_evaluate(job, progress=True):  # stands in for the rollouts: what the demo asked for is checked
        seen["existed"] = Path(job.out).exists()
        raise KeyboardInterrupt

    monkeypatch.setattr(demo, "evaluate", fake_evaluate)
    assert main(["demo", "--task", "grasp", "--out", str(out), "--objects", "1"]) == 130
    assert seen == {"existed": False}  # the old run was removed before the new one
    assert (out / "grasp" / "mine.txt").read_text() == "kept\n" and (out / "grasp" / "demo.json").is_file()


def test_interrupted_collection_says_how_to_resume_and_resumes(tmp_path):
    """Ctrl-C: no traceback, one line with how to resume, exit 130; the same command finishes."""
    # Full-length rollouts: with early ends and the collision reflex the 90 rollouts can finish
    # within the second the test waits before its Ctrl-C.
    cmd = [sys.executable, "-m", "vglb.cli", "collect", "--task", "grasp", "--split", "test", "--limit", "3",
           "--repeats", "1", "--workers", "2", "--full-length", "--out", str(tmp_path / "c")]
    # A shell's background job inherits SIGINT ignored, and Python then never raises
    # KeyboardInterrupt: give the child the default disposition, as a terminal would.
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while not (tmp_path / "c" / "journal.sqlite").exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    lines = [x for x in err.splitlines() if x.strip() and "%|" not in x]  # tqdm's bar is not a message
    assert p.returncode == 130 and "Traceback" not in err, err
    assert len(lines) == 1 and "run the same command again to resume" in lines[0], err
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0 and "3/3 configs" in done.stdout, done.stderr


def _job(x):
    if x == "die":
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.05)
    return x


def test_a_worker_killed_mid_job_ends_the_run_with_a_clear_error():
    from vglb.errors import VglbError
    from vglb.jobs import Runner

    got = []
    with pytest.raises(VglbError, match="worker process died .*run the same command again"):
        for r in Runner(workers=2).map(_job, [1, 2, "die", 3, 4, 5, 6, 7, 8]):
            got.append(r)
    assert "die" not in got


WORKERS_SCRIPT = """
import os, sys, time
from vglb.jobs import Runner

def job(x):
    open(os.path.join(sys.argv[1], str(os.getpid())), "w").close()
    time.sleep(60)
    return x

if __name__ == "__main__":
    for _ in Runner(workers=2).map(job, [1, 2, 3, 4]):
        pass
"""


def test_the_pool_workers_die_with_a_killed_main_process(tmp_path):
    """kill -9 of the main process (no finally runs there) does not leave its workers running
    their jobs, orphaned."""
    script, pids = tmp_path / "run.py", tmp_path / "pids"
    script.write_text(WORKERS_SCRIPT)
    pids.mkdir()
    p = subprocess.Popen([sys.executable, str(script), str(pids)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while len(list(pids.iterdir())) < 2 and time.time() < deadline:
        time.sleep(0.2)
    workers = [int(f.name) for f in pids.iterdir()]
    assert len(workers) == 2
    p.kill()
    p.wait()

    def alive(pid):  # running: not gone and not a zombie waiting for its new parent to reap it
        try:
            return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
        except (FileNotFoundError, ProcessLookupError):
            return False

    deadline = time.time() + 20
    while any(alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.2)
    left = [w for w in workers if alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left


def test_an_unreachable_ray_cluster_is_a_clear_error_not_a_hang():
    from vglb.errors import VglbError
    from vglb.jobs import Runner

    t0 = time.perf_counter()
    with pytest.raises(VglbError, match="no Ray cluster answers at 127.0.0.1:1"):
        list(Runner(backend="ray", address="127.0.0.1:1").map(_job, [1]))
    assert time.perf_counter() - t0 < 60


def test_a_corrupted_checkpoint_is_refused(world):
    from vglb.errors import VglbError
    from vglb.selector.checkpoint import load_checkpoint

    load_checkpoint(world / "sel.pt", task="grasp")  # the intact copy loads
    with pytest.raises(VglbError, match="corrupted"):
        load_checkpoint(world / "flipped.pt", task="grasp")
