"""Files given on the command line are data, never code: a file crafted to run code when
unpickled (here: to create a marker file) is refused with one clear line (exit 2) by every
option that takes one, before any rollout, and the marker never appears. RL push policies are
weights-only files acted by a plain torch MLP (vglb.baselines.rl.RLActor) with the SB3
model's exact actions; SB3's zips are refused and converted without unpickling."""
import base64
import io
import json
import pickle
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from vglb.baselines import rl
from vglb.cli import main
from vglb.errors import VglbError
from vglb.paths import CHECKSUM, write_checkpoint
from vglb.selector.checkpoint import pretrained_selector
from vglb.tasks.tabletop import STATE_DIM

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.filterwarnings("ignore:Detected pickle protocol")  # torch refusing the planted pickles


class _Plant:
    """Unpickled, it creates `marker` (what an attacker's file would do, harmlessly)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


def _torch_bytes(obj) -> bytes:
    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def _summary(algo="td3", subset="can") -> dict:
    return {"subset": subset, "algo": algo, "learner": "rl", "success": 0.5, "measured_on": 2, "history": []}


def _sb3_zip(path: Path, marker: Path, policy_pth: bytes | None = None) -> Path:
    """A zip laid out as SB3 saves a model, every pickled part of it planted; with `policy_pth`
    (a real state dict's bytes) the weights are genuine. Its summary PATH.json beside it."""
    planted = base64.b64encode(pickle.dumps(_Plant(marker))).decode()
    data = {"policy_class": {":type:": "<class 'abc.ABCMeta'>", ":serialized:": planted,
                             "__module__": "stable_baselines3.td3.policies"},
            "policy_kwargs": {":type:": "<class 'dict'>", ":serialized:": planted, "net_arch": [16, 16]},
            "observation_space": {":type:": "<class 'gymnasium.spaces.dict.Dict'>", ":serialized:": planted},
            "action_space": {":type:": "<class 'gymnasium.spaces.box.Box'>", ":serialized:": planted},
            "lr_schedule": {":type:": "<class 'function'>", ":serialized:": planted}}
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("data", json.dumps(data))
        z.writestr("pytorch_variables.pth", _torch_bytes(_Plant(marker)))
        z.writestr("policy.pth", policy_pth if policy_pth is not None else _torch_bytes({"w": _Plant(marker)}))
        z.writestr("_stable_baselines3_version", "2.9.2")
    path.with_suffix(".json").write_text(json.dumps(_summary()))
    return path


@pytest.fixture
def crafted(tmp_path, monkeypatch):
    """(marker, {name: file}) in tmp_path (the working directory): files that create `marker`
    when unpickled: a torch checkpoint, a bare pickle, an SB3 zip, the same zip named .pt."""
    marker = tmp_path / "PWNED"
    files = {"pt": tmp_path / "evil.pt", "pkl": tmp_path / "evil.pkl", "zip": _sb3_zip(tmp_path / "evil.zip", marker)}
    torch.save({"state_dict": _Plant(marker), CHECKSUM: "0" * 64}, files["pt"])
    files["pkl"].write_bytes(pickle.dumps(_Plant(marker)))
    files["zip_as_pt"] = tmp_path / "zipped.pt"
    files["zip_as_pt"].write_bytes(files["zip"].read_bytes())
    monkeypatch.chdir(tmp_path)
    return marker, files


def test_the_crafted_files_do_run_code_when_unpickled(crafted):
    """The files the refusals below are tested with are live: loaded unsafely, each plants the marker."""
    from stable_baselines3.common.save_util import load_from_zip_file

    marker, files = crafted
    for load in (lambda: torch.load(files["pt"], weights_only=False), lambda: pickle.loads(files["pkl"].read_bytes()),
                 lambda: load_from_zip_file(files["zip"], device="cpu")):
        assert not marker.exists()
        try:
            load()
        except Exception:  # after the code ran, the rest of the file may not make sense
            pass
        assert marker.exists()
        marker.unlink()


def _refused(args, capsys, marker, match: str) -> str:
    code = main([str(a) for a in args])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("vglb: error:"), lines
    assert match in lines[0], lines[0]
    assert not marker.exists()
    return lines[0]


EV_PUSH = ["evaluate", "--task", "push", "--policies-only", "--limit", "1", "--out", "ev"]
EV_GRASP = ["evaluate", "--task", "grasp", "--limit", "1", "--out", "ev"]
UNREADABLE = "is not a readable checkpoint"


@pytest.mark.parametrize("kind, match", [("zip", "convert_sb3"), ("zip_as_pt", "convert_sb3"), ("pt", UNREADABLE),
                                         ("pkl", UNREADABLE)])
def test_evaluate_push_policy_refuses_crafted_files(crafted, capsys, kind, match):
    marker, files = crafted
    line = _refused(EV_PUSH + ["--policy", f"abstract_3d_rl={files[kind]}"], capsys, marker, match)
    if kind.startswith("zip"):  # says how to convert it, and that the conversion is safe
        assert f"python -m vglb.baselines.convert_sb3 {files[kind]}" in line and "never its pickles" in line
    assert not Path("ev/records.jsonl").exists()  # refused before any rollout


@pytest.mark.parametrize("kind, match", [("zip", "convert_sb3"), ("zip_as_pt", "convert_sb3"), ("pt", UNREADABLE),
                                         ("pkl", UNREADABLE)])
def test_the_rl_loader_itself_refuses_crafted_files(crafted, kind, match):
    marker, files = crafted
    with pytest.raises(VglbError, match=match):
        rl.load_policy(files[kind])
    assert not marker.exists()


@pytest.mark.parametrize("kind", ["pt", "pkl", "zip"])
def test_evaluate_grasp_policy_refuses_crafted_files(crafted, capsys, kind):
    marker, files = crafted
    _refused(EV_GRASP[:3] + ["--policies-only"] + EV_GRASP[3:] + ["--policy", f"dexnet={files[kind]}"], capsys, marker,
             UNREADABLE)
    assert not Path("ev/records.jsonl").exists()


@pytest.mark.parametrize("option", ["--selector", "--selector-2d", "--selector-top", "--extra"])
@pytest.mark.parametrize("kind", ["pt", "pkl"])
def test_evaluate_selector_options_refuse_crafted_files(crafted, capsys, option, kind):
    marker, files = crafted
    value = f"mine={files[kind]}" if option == "--extra" else files[kind]
    base = [] if option == "--selector" else ["--selector", pretrained_selector("grasp")]
    _refused(EV_GRASP + base + [option, value], capsys, marker, UNREADABLE)
    assert not Path("ev/records.jsonl").exists()


@pytest.mark.parametrize("args", [
    ["train", "--task", "grasp", "--data", "no_labels", "--out", "new.pt", "--add-to", "{f}"],
    ["train", "--task", "grasp", "--data", "no_labels", "--out", "new.pt", "--calibrate", "{f}"],
    ["train-policy", "--task", "push", "--kind", "dagger", "--selector", "{f}", "--out", "new.pt", "--limit", "1",
     "--iterations", "1", "--episodes", "1"],
    ["demo", "--task", "push", "--selector", "{f}", "--out", "demo_out"],
], ids=["train-add-to", "train-calibrate", "train-policy-selector", "demo-selector"])
@pytest.mark.parametrize("kind", ["pt", "pkl"])
def test_training_and_demo_options_refuse_crafted_files(crafted, capsys, args, kind):
    marker, files = crafted
    _refused([str(files[kind]) if a == "{f}" else a for a in args], capsys, marker, UNREADABLE)
    assert not Path("new.pt").exists() and not list(Path("demo_out").rglob("*.md"))


def test_an_imitation_loader_gets_no_rl_file_and_the_rl_loader_no_other_kind(tmp_path, capsys, monkeypatch):
    """A checkpoint of the wrong kind given as --policy: one line, no traceback."""
    monkeypatch.chdir(tmp_path)
    marker = tmp_path / "PWNED"
    _refused(EV_PUSH + ["--policy", f"x={pretrained_selector('push')}"], capsys, marker, "not a vglb push policy")
    with pytest.raises(VglbError, match="not a valid vglb RL push policy: not of format"):
        rl.load_policy(pretrained_selector("push"))
    with pytest.raises(VglbError, match="not a valid vglb RL push policy: not of format"):
        rl.load_policy(REPO / "vglb/models/bc_push.pt")


# -- the RL policy file: the SB3 model's actions, exactly ------------------------------------------

class _PushLikeEnv(gym.Env):
    """The push env's observation and action spaces, without the simulator (bounds as given)."""

    def __init__(self, low=-1.0, high=1.0):
        box = lambda n: gym.spaces.Box(-np.inf, np.inf, (n,), np.float64)  # noqa: E731
        self.observation_space = gym.spaces.Dict({"state": box(STATE_DIM), "achieved_goal": box(3),
                                                  "desired_goal": box(3)})
        self.action_space = gym.spaces.Box(np.asarray(low, np.float32) * np.ones(4, np.float32),
                                           np.asarray(high, np.float32) * np.ones(4, np.float32), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


def _tiny_model(algo: str, bounds=((-1, -2, 0, -1), (1, 2, 0.5, 3))):
    from stable_baselines3 import SAC, TD3

    torch.manual_seed(0)
    env = _PushLikeEnv(*bounds)
    return {"td3": TD3, "sac": SAC}[algo]("MultiInputPolicy", env, policy_kwargs={"net_arch": [16, 16]},
                                          buffer_size=10, learning_starts=0, seed=0, device="cpu")


def _observations(n=40, seed=0) -> list:
    rng = np.random.default_rng(seed)
    scale = [0.05, 0.3, 3.0]  # some deep in tanh's saturation
    return [{"state": rng.normal(0.3, scale[i % 3], STATE_DIM), "achieved_goal": rng.normal(0.4, 0.1, 3),
             "desired_goal": rng.normal(0.4, scale[i % 3], 3)} for i in range(n)]


def _assert_same_actions(model, actor) -> None:
    for obs in _observations():
        want, _ = model.predict(obs, deterministic=True)
        got, state = actor.predict(obs, deterministic=True)
        assert state is None and got.dtype == want.dtype and got.shape == want.shape == (4,)
        np.testing.assert_array_equal(got, want)
    batch = {k: np.stack([o[k] for o in _observations(8, 1)]) for k in rl.OBS_KEYS}
    np.testing.assert_array_equal(actor.predict(batch)[0], model.predict(batch, deterministic=True)[0])


@pytest.mark.parametrize("algo", rl.ALGOS)
def test_the_policy_file_acts_exactly_as_the_sb3_model(tmp_path, algo):
    """train_rl's way (the live model) and the converter's (its SB3 zip) give the same actor."""
    model = _tiny_model(algo)
    actor, summary = rl.load_policy(rl.save_rl_policy(model, tmp_path / "live.pt", _summary(algo)))
    assert isinstance(actor, rl.RLActor) and actor.algo == algo and summary == _summary(algo)
    _assert_same_actions(model, actor)
    model.save(tmp_path / "m.zip")
    (tmp_path / "m.json").write_text(json.dumps(_summary(algo)))
    out = rl.convert_sb3_zip(tmp_path / "m.zip")
    assert out == tmp_path / "m.pt"
    converted, _ = rl.load_policy(out)
    _assert_same_actions(model, converted)
    payload = torch.load(out, weights_only=True)
    assert payload["net_arch"] == [16, 16] and payload["action_low"] == [-1.0, -2.0, 0.0, -1.0]
    assert payload["source"]["converted_from"] == "m.zip"


def test_the_rl_behavior_acts_the_same_on_the_file_and_the_model(tmp_path):
    """RLPushBehavior (what evaluate runs) gives the same pose targets from either."""
    from vglb.behaviors.base import AbstractState

    model = _tiny_model("td3", (-1, 1))
    actor, _ = rl.load_policy(rl.save_rl_policy(model, tmp_path / "p.pt", _summary()))
    rng = np.random.default_rng(3)
    for _ in range(10):
        lo = rng.uniform(0.3, 0.5, 3)
        state = AbstractState(object_pos=lo + 0.02, object_quat=rng.normal(size=4), box_lo=lo, box_hi=lo + 0.04,
                              gripper_pos=rng.uniform(0.3, 0.6, 3), gripper_rot=np.eye(3),
                              finger_widths=rng.uniform(0, 0.04, 2), goal=rng.uniform(0.3, 0.6, 3))
        np.testing.assert_array_equal(rl.RLPushBehavior(actor).act(state), rl.RLPushBehavior(model).act(state))


def test_converting_reads_no_pickle(tmp_path):
    """A genuine SB3 zip whose every pickle is planted converts (the pickles are never decoded),
    and a planted policy.pth is refused: both without the marker appearing."""
    marker = tmp_path / "PWNED"
    model = _tiny_model("td3")
    model.save(tmp_path / "real.zip")
    with zipfile.ZipFile(tmp_path / "real.zip") as z:
        data = json.loads(z.read("data"))
        policy_pth = z.read("policy.pth")
    planted = base64.b64encode(pickle.dumps(_Plant(marker))).decode()
    for entry in data.values():
        if isinstance(entry, dict) and ":serialized:" in entry:
            entry[":serialized:"] = planted
    with zipfile.ZipFile(tmp_path / "planted.zip", "w") as z:  # the real model's data, its pickles planted
        z.writestr("data", json.dumps(data))
        z.writestr("policy.pth", policy_pth)
        z.writestr("pytorch_variables.pth", _torch_bytes(_Plant(marker)))
    (tmp_path / "planted.json").write_text(json.dumps(_summary()))
    actor, _ = rl.load_policy(rl.convert_sb3_zip(tmp_path / "planted.zip"))
    _assert_same_actions(model, actor)
    assert not marker.exists()
    with pytest.raises(VglbError, match="policy.pth is not a weights-only state dict"):
        rl.convert_sb3_zip(_sb3_zip(tmp_path / "bad.zip", marker))
    assert not marker.exists() and not (tmp_path / "bad.pt").exists()


def test_the_shipped_rl_policy_acts_as_its_sb3_zip_did():
    """results/push_rl_demos/general_td3_rerun.pt, converted from the zip it replaces: its actions
    on a test config's first observation and on a made-up one, as the SB3 model gave them."""
    actor, summary = rl.load_policy(REPO / "results/push_rl_demos/general_td3_rerun.pt")
    assert (summary["algo"], summary["subset"], summary["env_steps"]) == ("td3", "general", 202000)
    first = {"state": [0.4596567617541256, 0.1478801071366873, 0.4619553231678515, 0.15263719170304552,
                       0.1478801074135828, -0.4249142351136692, 0.026098140019157973, -0.026067852888632226,
                       0.7066423640753549, -0.7066087484791781, 0.3070195700510801, -2.7689548700069585e-10,
                       0.8868695582815207, -2.83139130049557e-08, -6.08660973049485e-09, 0.17955782224314087,
                       0.10302279125718818, 0.12413441022508462],
             "achieved_goal": [0.4596567617541256, 0.1478801071366873, 0.4619553231678515],
             "desired_goal": [0.5653295275828115, 0.24211528302922347, 0.4]}
    made_up = {"state": np.linspace(0.1, 0.6, 18), "achieved_goal": [0.5, 0.0, 0.42], "desired_goal": [0.6, 0.1, 0.4]}
    for obs, want in ((first, [-0.16441035270690918, 0.34978461265563965, 0.6496467590332031, -0.6997548937797546]),
                      (made_up, [-0.9828964471817017, 0.5287206172943115, -0.5825012922286987, -0.7041102647781372])):
        np.testing.assert_allclose(actor.predict(obs)[0], want, rtol=0, atol=1e-6)


# -- settings and sidecar validation ----------------------------------------------------------------

@pytest.fixture(scope="module")
def payload(tmp_path_factory):
    """A valid RL policy file's content (the tiny TD3's)."""
    path = rl.save_rl_policy(_tiny_model("td3", (-1, 1)), tmp_path_factory.mktemp("p") / "ok.pt", _summary())
    return torch.load(path, weights_only=True)


def _without(d: dict, key: str) -> dict:
    return {k: v for k, v in d.items() if k != key}


MUTATIONS = {
    "no format": (lambda p: _without(p, "format"), "not of format"),
    "imitation format": (lambda p: {**p, "format": "vglb-push-policy"}, "not of format"),
    "another version": (lambda p: {**p, "version": 2}, "version 2"),
    "unknown algo": (lambda p: {**p, "algo": "ppo"}, "algo 'ppo'"),
    "no net_arch": (lambda p: _without(p, "net_arch"), "net_arch None"),
    "net_arch not widths": (lambda p: {**p, "net_arch": ["16", 16]}, "net_arch"),
    "other observations": (lambda p: {**p, "obs_keys": ["state", "achieved_goal", "desired_goal"]}, "observations"),
    "other activation": (lambda p: {**p, "activation": "tanh"}, "activation 'tanh'"),
    "bounds not numbers": (lambda p: {**p, "action_low": ["-1"] * 4}, "action bounds"),
    "bounds inverted": (lambda p: {**p, "action_low": p["action_high"], "action_high": p["action_low"]},
                        "action bounds"),
    "no summary": (lambda p: _without(p, "summary"), "training summary: it is not a JSON object"),
    "summary of no rl": (lambda p: {**p, "summary": {**p["summary"], "learner": "cem"}}, "learner is not 'rl'"),
    "summary of another algo": (lambda p: {**p, "summary": {**p["summary"], "algo": "sac"}}, "differs"),
    "summary with a tensor": (lambda p: {**p, "summary": {**p["summary"], "x": torch.zeros(1)}}, "not plain JSON"),
    "a weight missing": (lambda p: {**p, "actor": _without(p["actor"], "0.bias")}, "actor's weights"),
    "a weight misshapen": (lambda p: {**p, "actor": {**p["actor"], "0.weight": torch.zeros(16, 5)}}, "shape"),
    "a weight not float32": (lambda p: {**p, "actor": {**p["actor"], "0.bias": p["actor"]["0.bias"].double()}},
                             "float32"),
    "weights not a dict": (lambda p: {**p, "actor": [1, 2]}, "actor's weights"),
}


@pytest.mark.parametrize("case", list(MUTATIONS))
def test_rl_policy_settings_are_validated(payload, tmp_path, case):
    mutate, match = MUTATIONS[case]
    clean = _without(payload, CHECKSUM)
    write_checkpoint(tmp_path / "ok.pt", clean)
    assert rl.load_policy(tmp_path / "ok.pt")[1] == _summary()  # unchanged, it loads
    write_checkpoint(tmp_path / "bad.pt", mutate(clean))
    with pytest.raises(VglbError, match="is not a valid vglb RL push policy") as err:
        rl.load_policy(tmp_path / "bad.pt")
    assert match in str(err.value)


def test_an_rl_file_without_its_checksum_or_altered_is_refused(payload, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    torch.save(_without(payload, CHECKSUM), tmp_path / "nosum.pt")
    with pytest.raises(VglbError, match="no checksum"):
        rl.load_policy(tmp_path / "nosum.pt")
    torch.save({**payload, "net_arch": [16, 17]}, tmp_path / "altered.pt")
    with pytest.raises(VglbError, match="does not match its checksum"):
        rl.load_policy(tmp_path / "altered.pt")
    write_checkpoint(tmp_path / "v2.pt", {**_without(payload, CHECKSUM), "version": 2})
    _refused(EV_PUSH + ["--policy", "abstract_3d_rl=v2.pt"], capsys, tmp_path / "PWNED", "version 2")
    _refused(EV_PUSH + ["--policy", "abstract_3d_rl=nosum.pt"], capsys, tmp_path / "PWNED", "no checksum")


@pytest.mark.parametrize("sidecar, match", [
    (None, "is missing: the training summary"),
    ("{}", "not an RL training summary: its learner is not 'rl'"),
    ("{not json", "is not a readable JSON training summary"),
    ("[1, 2]", "it is not a JSON object"),
    (json.dumps({**_summary(), "algo": "ppo"}), "its algo 'ppo'"),
    (json.dumps({**_summary(), "subset": "nowhere"}), "its subset 'nowhere'"),
    (json.dumps(_summary(algo="sac")), "holds a td3 policy but its summary says sac"),
])
def test_the_converter_validates_the_zips_summary(tmp_path, sidecar, match):
    model = _tiny_model("td3", (-1, 1))
    model.save(tmp_path / "m.zip")
    if sidecar is not None:
        (tmp_path / "m.json").write_text(sidecar)
    with pytest.raises(VglbError, match=match):
        rl.convert_sb3_zip(tmp_path / "m.zip")
    assert not (tmp_path / "m.pt").exists()


def test_the_converter_refuses_what_is_not_an_sb3_zip(tmp_path, capsys):
    from vglb.baselines.convert_sb3 import main as convert

    (tmp_path / "x.zip").write_bytes(b"not a zip")
    assert convert([str(tmp_path / "x.zip")]) == 2
    assert "not a stable-baselines3 model zip" in capsys.readouterr().err
    assert convert([str(tmp_path / "missing.zip")]) == 2
    assert "not found" in capsys.readouterr().err


def test_planted_planner_data_is_refused_and_runs_nothing(crafted, capsys):
    """train-planner --data: a stage file that is a pickle (named as the config's .npz) is
    refused with one line naming it, nothing run, and the folder left as it was."""
    from vglb.objects.catalogue import catalogue

    marker, files = crafted
    data = Path("pdata")
    (data / "analytic").mkdir(parents=True)
    planted = data / "analytic" / f"{catalogue('grasp', 'train-xl')[0].id}.npz"
    planted.write_bytes(files["pkl"].read_bytes())
    before = sorted(p.name for p in data.rglob("*"))
    code = main(["train-planner", "--kind", "dexnet", "--out", "planner.pt", "--data", str(data), "--workers", "1",
                 "--splits", "train-xl:1", "--epochs", "1", "--finetune-epochs", "0"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and str(planted) in err, err
    assert not marker.exists() and not Path("planner.pt").exists()
    assert sorted(p.name for p in data.rglob("*")) == before
