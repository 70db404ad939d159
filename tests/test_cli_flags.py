"""The CLI's flags (issue 44): `vglb --help` imports nothing heavy, no flag may be abbreviated,
every flag says what it does and its default, and a flag that would have no effect is refused."""
import argparse
import json
import subprocess
import sys

import pytest

from vglb.cli import build_parser, main

HEAVY = ("torch", "mujoco", "trimesh", "scipy", "ray", "coacd")


def _parsers(parser=None, path=("vglb",)):
    """(path, parser) of the vglb parser and every subparser under it."""
    parser = parser or build_parser()
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, path + (name,))


PARSERS = list(_parsers())


def test_help_imports_no_heavy_package():
    """Building the parser and formatting every command's help (what `vglb CMD --help` does)
    loads none of torch, MuJoCo, trimesh, SciPy or Ray: they load in a command's run()."""
    script = ("import argparse, json, sys\n"
              "from vglb.cli import build_parser\n"
              "todo = [build_parser()]\n"
              "while todo:\n"
              "    p = todo.pop()\n"
              "    p.format_help()\n"
              "    todo += [s for a in p._actions if isinstance(a, argparse._SubParsersAction) for s in a.choices.values()]\n"
              f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == []


def test_vglb_help_runs_without_heavy_imports():
    out = subprocess.run([sys.executable, "-X", "importtime", "-m", "vglb.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "train-planner" in out.stdout
    imported = {line.split("|")[-1].strip().split(".")[0] for line in out.stderr.splitlines() if "|" in line}
    assert "vglb" in imported and not imported & set(HEAVY), sorted(imported & set(HEAVY))


@pytest.mark.parametrize("path, parser", PARSERS, ids=[" ".join(p) for p, _ in PARSERS])
def test_no_parser_takes_abbreviations(path, parser):
    assert parser.allow_abbrev is False


@pytest.mark.parametrize("flag", ["--sel", "--train-lab"])  # ambiguous, and the start of --train-labels only
def test_an_abbreviated_flag_is_refused(flag, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["evaluate", "--task", "grasp", "--selector", "s.pt", flag, "x", "--out", "e"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and err.count("\n") == 1 and f"unrecognized arguments: {flag} x" in err, err


@pytest.mark.parametrize("path, parser", PARSERS, ids=[" ".join(p) for p, _ in PARSERS])
def test_every_flag_has_help_and_shows_its_default(path, parser):
    formatter = parser._get_formatter()
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        if isinstance(action, argparse._SubParsersAction):  # each command it offers says what it is
            assert sorted(c.dest for c in action._choices_actions if c.help) == sorted(action.choices), path
            continue
        name = "/".join(action.option_strings) or action.dest
        assert action.help and action.help.strip(), f"{' '.join(path)} {name} has no help"
        shown = formatter._get_help_string(action)
        if action.option_strings and action.nargs != 0 and action.default not in (None, False, argparse.SUPPRESS):
            assert "default" in shown, f"{' '.join(path)} {name}: its default {action.default!r} is not shown"
    assert "(default: None)" not in parser.format_help() and "(default: False)" not in parser.format_help()


def test_defaults_appear_in_the_help():
    train = dict(PARSERS)[("vglb", "train")].format_help()
    assert "(default: 30)" in train and "(default: 0.001)" in train  # --epochs, --lr: TrainSettings'
    render = dict(PARSERS)[("vglb", "render")].format_help()
    assert "--pixels PIXELS" in render and "(default: 128)" in render and "--size" not in render


def test_given_flags_are_the_options_on_the_command_line():
    args = build_parser().parse_args(["train", "--task", "grasp", "--data", "a", "b", "--out", "x.pt", "--epochs=3",
                                      "--lr", "0.1"])
    assert {"--epochs", "--lr", "--task", "--data", "--out"} <= args.given_flags
    assert "--batch" not in args.given_flags and args.batch == 8


S = "sel.pt"
TRAIN = ["train", "--task", "grasp", "--data", "labels", "--out", "new.pt"]
TB = ["train-behavior", "--task", "push", "--subset", "can"]
TP = ["train-policy", "--task", "push", "--out", "p.pt"]
PL = ["train-planner", "--out", "planner.pt", "--data", "planner_data"]
EV = ["evaluate", "--task", "push", "--out", "ev"]
COLLECT = ["collect", "--task", "grasp", "--split", "test", "--out", "c"]

REFUSED = [
    # mesh flags without --meshes (collect and evaluate)
    (COLLECT + ["--poses", "2"], "--poses is for --meshes"),
    (COLLECT + ["--mesh-seed", "3"], "--mesh-seed is for --meshes"),
    (COLLECT + ["--material", "plastic"], "--material is for --meshes"),  # its default, given: still refused
    (COLLECT + ["--size", "0.1"], "--size is for --meshes"),
    (EV + ["--selector", S, "--density", "300"], "--density is for --meshes"),
    # the runner
    (COLLECT + ["--backend", "ray", "--address", "127.0.0.1:1", "--workers", "2"], "--workers sizes"),
    (COLLECT + ["--address", "127.0.0.1:1"], "--backend ray"),
    # train: --calibrate and --add-to take everything else from their checkpoint
    (TRAIN + ["--calibrate", S, "--epochs", "3"], "--epochs is not used with --calibrate"),
    (TRAIN + ["--calibrate", S, "--add-to", S], "--add-to is not used with --calibrate"),
    (TRAIN + ["--calibrate", S, "--test-data", "t"], "--test-data is not used with --calibrate"),
    (TRAIN + ["--calibrate", S, "--seed", "1"], "--seed is not used with --calibrate"),
    (TRAIN + ["--add-to", S, "--lr", "0.1"], "--lr is not used with --add-to"),
    (TRAIN + ["--add-to", S, "--device", "cpu"], "--device is not used with --add-to"),
    (TRAIN + ["--train-views", "front", "--max-views", "3"], "--max-views is not used with --train-views front"),
    # train-behavior: one learner's flags with the other
    (TB + ["--envs", "4"], "--envs is for --learner rl"),
    (TB + ["--algo", "td3"], "--algo is for --learner rl"),
    (TB + ["--learner", "rl", "--population", "6", "--out", "rl"], "--population is for --learner cem"),
    (TB + ["--learner", "rl", "--backend", "local", "--out", "rl"], "--backend is for --learner cem"),
    (TB + ["--learner", "rl", "--demo-weight", "2", "--out", "rl"], "give --expert-episodes too"),
    # train-policy: bc's flags with dagger and dagger's with bc
    (TP + ["--kind", "bc", "--demos", "d", "--mix", "0.3"], "--mix is not used by --kind bc"),
    (TP + ["--kind", "bc", "--demos", "d", "--selector", S], "--selector is not used by --kind bc"),
    (TP + ["--kind", "dagger", "--selector", S, "--epochs", "2"], "--epochs is not used by --kind dagger"),
    (TP + ["--kind", "dagger", "--selector", S, "--device", "cpu"], "--device is not used by --kind dagger"),
    # train-planner: dexnet's flags with graspnet_6dof and its --steps with dexnet
    (PL + ["--kind", "dexnet", "--steps", "10"], "--steps is not used by --kind dexnet"),
    (PL + ["--kind", "graspnet_6dof", "--max-examples", "10"], "--max-examples is not used by --kind graspnet_6dof"),
    (PL + ["--kind", "graspnet_6dof", "--finetune-epochs", "1"], "--finetune-epochs is not used by --kind graspnet"),
    (PL + ["--kind", "dexnet", "--finetune-epochs", "0", "--finetune-configs", "5"], "--finetune-epochs 0 does none"),
    # evaluate
    (EV + ["--policies-only", "--policy", f"bc={S}", "--selector-2d", S], "--selector-2d is not used with --policies-only"),
    (EV + ["--policies-only", "--policy", f"bc={S}", "--train-labels", "l"], "--train-labels is not used with"),
    (EV + ["--policies-only", "--policy", f"bc={S}", "--videos", "1"], "--videos is not used with --policies-only"),
    (EV + ["--policies-only", "--policy", f"bc={S}", "--tries", "2"], "--tries is not used with --policies-only"),
    (EV + ["--selector", S, "--protocols", "front", "--views", "2"], "--views counts the cameras"),
    # render
    (["render", "--scale", "2", "--out", "x.png"], "--scale is for --mesh"),
    (["render", "--mass", "0.2", "--out", "x.png"], "--mass is for --mesh"),
    (["render", "--mesh", "box.stl", "--index", "1", "--out", "x.png"], "--index picks a catalogue config"),
    (["render", "--seed", "3", "--out", "x.png"], "--seed is for --views random"),
    # bench
    (["bench", "selector", "--steps", "500"], "--steps is for bench sim"),
]


@pytest.mark.parametrize("argv, message", REFUSED, ids=[" ".join(a) for a, _ in REFUSED])
def test_a_flag_with_no_effect_is_refused_before_any_work(argv, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("vglb: error: ") and message in err, err
    assert list(tmp_path.iterdir()) == []  # nothing made


def test_render_size_is_now_pixels(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["render", "--size", "64", "--out", "x.png"])
    assert exit_.value.code == 2 and "--size" in capsys.readouterr().err


def test_the_flags_pass_where_they_act(tmp_path, monkeypatch):
    """The same flags in the combination they are for reach the job (the work itself stubbed)."""
    import vglb.baselines.imitation as imitation
    import vglb.baselines.planner_train as planner_train
    import vglb.evaluation.evaluate as evaluate

    monkeypatch.chdir(tmp_path)
    jobs = []
    monkeypatch.setattr(imitation, "train_policy", lambda job: jobs.append(job) or {"cpu_seconds": 0})
    monkeypatch.setattr(planner_train, "train_planner", lambda job: jobs.append(job) or {"wall_seconds": 0})
    monkeypatch.setattr(evaluate, "evaluate", lambda job: jobs.append(job) or {"protocols": {}})
    monkeypatch.setattr(evaluate, "check_checkpoints", lambda job: None)  # S is no real checkpoint
    assert main(TP + ["--kind", "dagger", "--selector", S, "--mix", "0.3", "--iterations", "2"]) == 0
    assert main(PL + ["--kind", "graspnet_6dof", "--steps", "10"]) == 0
    assert main(PL + ["--kind", "dexnet", "--max-examples", "10", "--finetune-configs", "5"]) == 0
    # what the recorded policies-only runs give (docs/push.md): no videos and one try, accepted
    assert main(EV + ["--policies-only", "--policy", f"bc={S}", "--videos", "0", "--tries", "1"]) == 0
    assert (jobs[0].mix, jobs[0].iterations, jobs[1].steps, jobs[2].max_examples, jobs[2].finetune_configs) == (
        0.3, 2, 10, 10, 5)
    assert jobs[3].policies_only and jobs[3].videos == 0


def test_mesh_flags_pass_with_meshes():
    from vglb.commands.common import check_shared_flags

    args = build_parser().parse_args(COLLECT + ["--meshes", "m", "--poses", "2", "--material", "plastic",
                                                "--mesh-seed", "1"])
    check_shared_flags(args)  # no error


# -- a local Ray -----------------------------------------------------------------------------------

class _Stop(Exception):
    pass


def _ray_init_kwargs(monkeypatch, address=None, workers=None) -> dict:
    """The keyword arguments the runner passes to ray.init (ray.init stubbed)."""
    ray = pytest.importorskip("ray")
    import vglb.jobs as jobs

    seen = {}

    def init(**kwargs):
        seen.update(kwargs)
        raise _Stop

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", init)
    monkeypatch.setattr(jobs, "_check_address", lambda address: None)
    with pytest.raises(_Stop):
        list(jobs.Runner(backend="ray", workers=workers, address=address).map(abs, [1]))
    return seen


def test_a_local_ray_has_no_dashboard(monkeypatch):
    kwargs = _ray_init_kwargs(monkeypatch, workers=3)
    assert kwargs["include_dashboard"] is False and kwargs["num_cpus"] == 3 and "address" not in kwargs


def test_a_ray_cluster_is_joined_at_its_address(monkeypatch):
    kwargs = _ray_init_kwargs(monkeypatch, address="127.0.0.1:6379")
    assert kwargs["address"] == "127.0.0.1:6379" and "num_cpus" not in kwargs
