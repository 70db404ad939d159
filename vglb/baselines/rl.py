"""Push behaviors learned by goal-conditioned RL (supplement E.3): TD3 or SAC with hindsight
relabelling (stable-baselines3), on the E.3 state vector, gripper closed.

Actor and critic are 3 x 256 ReLU layers, the actor's output tanh-squashed ([-1, 1]: the
env's delta action, 5 cm of TCP motion per unit, hand pointing down). Training steps `n_envs`
envs side by side in this process (E.3 runs 60 in parallel; SB3's DummyVecEnv keeps all CPU
time in the one process the budget measures), each drawing its episodes' configs from the
behavior's subset, and takes `grad_ratio` gradient steps per env step collected (HER's own
implementation: 40 updates per 100 transitions, 0.4). TD3 explores with Gaussian action noise
of 0.2 (HER's noise_eps), SAC by its entropy term. E.3's stopping rule, scaled to our budget:
an *epoch* is `epoch_steps` env steps followed by a deterministic test on `epoch_tests` configs
of the subset; training stops when that test reaches 95 % for `patience` consecutive epochs,
when it has not improved for `patience` epochs after epoch `min_epochs`, or when the CPU
budget (`minutes`) is spent: E.3's patience 15 and min_epochs 100 are the defaults. Each
epoch also records the training episodes' success (the last 100 ended, near starts
included) and the test's mean final distance, which move before the test's success does.
The summary (the learning curve so far, OUT.json) and the policy (OUT.pt: the deterministic
actor alone, weights only, with the summary; see "the policy file" below) are written
after every epoch, so an interrupted run keeps its curve and its latest policy.

`expert_episodes` of the training episodes are acted by the library's expert for the config
instead (demonstrations in the replay buffer), and `demo_weight` weighs a behavior-cloning
loss of the actor on those steps (SubsetPushEnv, _with_experts): without them no run learned.

The trained policy is measured exactly as a CEM behavior is (vglb.behaviors.push_train):
the same configs and rollout seeds, through `run_rollout` in a pose-controlled env, so the
two learners' successes per CPU-minute compare directly.
"""
from __future__ import annotations

import collections
import json
import re
import time
import zipfile
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from vglb.baselines.experts import expert_name
from vglb.behaviors.base import AbstractState, Behavior, StateSource, make_behavior
from vglb.behaviors.push_train import SUBSETS, measured_configs, score, subset_configs
from vglb.errors import VglbError, check_float, check_int
from vglb.paths import read_checkpoint, write_checkpoint
from vglb.settings import ALGOS
from vglb.tasks import make_env, task_spec
from vglb.tasks.tabletop import DELTA_SCALE, STATE_DIM, STATE_SLICES, TOP_DOWN


def state_vector(state: AbstractState) -> np.ndarray:
    """The E.3 vector (vglb.tasks.tabletop.STATE_LAYOUT) from an abstract state."""
    q = state.object_quat if state.object_quat[0] >= 0 else -state.object_quat
    return np.concatenate([state.object_pos, state.object_pos - state.gripper_pos, q, state.gripper_pos,
                           state.finger_widths, state.box_hi - state.box_lo])


class SubsetPushEnv(gym.Env):
    """The push env (delta control, no cameras) drawing each episode's config from `configs`,
    truncated after the task's episode length; `compute_reward` is the env's, for HER.

    `near_start`: the probability that an episode starts with the hand beside the object
    rather than at home. From home the hand needs some 30 steps of one steady action to reach
    the object (the arm moves about 1.4 cm a step at full action), which undirected exploration
    never does: 30 episodes of uniform random actions never brought the hand down to the
    object's height. So the hand is first driven (simulated, as any motion) towards a point 5
    cm above one 3-10 cm outside the object's box at a random bearing, then down to between the
    object's centre and its top, for a random 0-79 steps (half the starts end within 15 cm of
    the object's centre, the rest on the way there), as the Fetch tasks start the gripper near
    the object; the policy is still measured from home.

    `expert_episodes`: the probability that an episode (from home) is acted by the config's
    library expert instead of the learner (`expert_action`, which the algorithm asks for):
    demonstrations in the replay buffer, as DDPGfD (Vecerik et al. 2017) and Nair et al. (2018)
    put them, relabelled by HER as any episode. The expert's pose targets become this env's
    delta actions, clipped to one step (5 cm), its wrist yaw left as the env holds it (down,
    fixed): so acted, the experts succeeded on 12 of 20 training episodes (general subset).
    """

    APPROACH_STEPS = 40

    def __init__(self, configs: list, seed: int = 0, near_start: float = 0.0, failure_reward: float = -1.0,
                 expert_episodes: float = 0.0):
        if not configs:
            raise VglbError("an RL push env needs at least one config")
        check_float("near start", near_start, 0.0, 1.0)
        check_float("expert episodes", expert_episodes, 0.0, 1.0)
        self.failure_reward, self.expert_episodes, self.expert = failure_reward, expert_episodes, None
        self.learner_success = collections.deque(maxlen=100)  # the learner's own episodes, ended
        self.env = make_env("push", split=configs[0].split, control="delta", render_views=False)
        self.configs, self.rng, self.near_start = configs, np.random.default_rng(seed), near_start
        self.max_steps = task_spec("push").max_episode_steps
        self.observation_space, self.action_space = self.env.observation_space, self.env.action_space

    def reset(self, *, seed=None, options=None):
        cfg = self.configs[int(self.rng.integers(len(self.configs)))]
        self.t = 0
        obs, info = self.env.reset(seed=int(self.rng.integers(2**31)), options={"config": cfg})
        self.expert = None
        if self.expert_episodes and self.rng.random() < self.expert_episodes:
            self.expert, self.source = make_behavior("push", expert_name(cfg)), StateSource("ground_truth")
            self.expert.reset(self.source.reset(self.env))
            return obs, info
        if self.rng.random() >= self.near_start:
            return obs, info
        hand, s = STATE_SLICES["gripper_pos"], obs["state"]
        centre, size = s[STATE_SLICES["object_pos"]], s[STATE_SLICES["object_size"]]
        bearing = self.rng.uniform(0, 2 * np.pi)
        beside = centre[:2] + (size[:2].max() / 2 + self.rng.uniform(0.03, 0.10)) * np.array([np.cos(bearing), np.sin(bearing)])
        low = centre[2] + self.rng.uniform(0, size[2] / 2)
        # cut short after a random number of steps: starts all along the way from home, so
        # that what is learned beside the object carries back to where the test starts
        steps = int(self.rng.integers(0, 2 * self.APPROACH_STEPS))
        for target in (np.append(beside, centre[2] + size[2] / 2 + 0.05), np.append(beside, low)):
            while steps > 0:
                step = target - obs["state"][hand]
                if np.linalg.norm(step) < 0.01:
                    break
                obs, _, terminated, _, info = self.env.step(np.append(np.clip(step / DELTA_SCALE, -1, 1), -1.0))
                steps -= 1
                if terminated:  # the approach failed (a collision): start from home instead
                    return self.env.reset(seed=int(self.rng.integers(2**31)), options={"config": cfg})
        return obs, info

    def expert_action(self):
        """The expert's action at this step of an expert episode (None in the learner's): its
        TCP target as a delta action, clipped to one step."""
        if self.expert is None:
            return None
        state = self.source.state(self.env)
        step = (self.expert.act(state)[:3] - state.gripper_pos) / DELTA_SCALE
        return np.append(np.clip(step, -1, 1), -1.0).astype(np.float32)

    def step(self, action):
        obs, reward, terminated, _, info = self.env.step(action)
        self.t += 1
        if info["failure"] is not None:
            reward = self.failure_reward
        truncated = self.t >= self.max_steps
        if (terminated or truncated) and self.expert is None:
            self.learner_success.append(bool(info["is_success"]))
        return obs, reward, terminated, truncated, info

    def compute_reward(self, achieved_goal, desired_goal, info):
        """The env's sparse reward; a failure's step (a collision, the object off the table:
        the episode ends there) gets `failure_reward` whatever the goal, for no goal is reached
        after it (HER passes the stored infos: copy_info_dict)."""
        reward = self.env.compute_reward(achieved_goal, desired_goal, info)
        if info is not None:
            failed = np.array([bool(i) and i.get("failure") is not None for i in np.atleast_1d(info)])
            reward = np.where(failed.reshape(np.shape(reward)), self.failure_reward, reward)
        return reward


class RLPushBehavior(Behavior):
    """A trained SB3 policy as a library behavior (pose actions for `run_rollout`)."""

    task = "push"

    def __init__(self, model, name: str = "push_rl"):
        self.model, self.name, self.scale = model, name, DELTA_SCALE
        self.quat = np.zeros(4)
        mujoco.mju_mat2Quat(self.quat, TOP_DOWN.reshape(9))

    def params(self) -> dict:
        return {"policy": type(self.model).__name__}

    def act(self, state: AbstractState) -> np.ndarray:
        obs = {"state": state_vector(state), "achieved_goal": state.object_pos.copy(), "desired_goal": state.goal.copy()}
        a, _ = self.model.predict(obs, deterministic=True)
        target = state.gripper_pos + self.scale * np.clip(a[:3], -1, 1)
        return np.concatenate([target, self.quat, [-1.0]])


def _with_experts(algorithm):
    """`algorithm` (an SB3 off-policy class) acting, in each env's expert episodes, with the
    env's expert instead of itself (SubsetPushEnv.expert_action): what it stores is what was
    done. With `demo_weight` > 0 the actor also learns to do what the experts did (Nair et al.
    2018's behavior-cloning loss, weighted), on a batch of the expert steps after each training
    call; not with their Q-filter, which imitates only where the critic rates the expert's
    action above the actor's own: early on (300 steps, can) it rated every expert step lower
    and the filter passed none. Defined on first use: SB3 is imported only where RL runs."""
    import torch

    class WithExperts(algorithm):
        demo_weight = 0.0

        def _setup_model(self) -> None:
            super()._setup_model()
            self.demos, self.n_demos = None, 0  # the expert steps taken: observations and actions
            self.experts = None  # whether any env has expert episodes: asked once, not every step

        def _excluded_save_params(self) -> list:
            return super()._excluded_save_params() + ["demos", "n_demos", "experts"]  # training data, as the replay buffer

        def _keep_demo(self, obs: dict, action: np.ndarray) -> None:
            if self.demos is None or self.n_demos == len(self.demos[1]):  # grow by doubling
                size = 1024 if self.demos is None else 2 * len(self.demos[1])
                grown = ({k: np.zeros((size,) + v.shape, np.float32) for k, v in obs.items()},
                         np.zeros((size,) + action.shape, np.float32))
                if self.demos is not None:
                    for k in obs:
                        grown[0][k][:self.n_demos] = self.demos[0][k][:self.n_demos]
                    grown[1][:self.n_demos] = self.demos[1][:self.n_demos]
                self.demos = grown
            for k, v in obs.items():
                self.demos[0][k][self.n_demos] = v
            self.demos[1][self.n_demos] = action
            self.n_demos += 1

        def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
            action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
            if self.experts is None:
                self.experts = any(self.env.get_attr("expert_episodes"))
            expert = self.env.env_method("expert_action") if self.experts else ()
            if any(a is not None for a in expert):
                for i, a in enumerate(expert):
                    if a is not None:
                        buffer_action[i] = a  # the action space is [-1, 1]: scaled as the policy's
                        if self.demo_weight:
                            self._keep_demo({k: v[i] for k, v in self._last_obs.items()}, a)
                action = self.policy.unscale_action(buffer_action)
            return action, buffer_action

        def train(self, gradient_steps: int, batch_size: int = 100) -> None:
            super().train(gradient_steps, batch_size)
            if not self.demo_weight or self.n_demos < batch_size:
                return
            for _ in range(max(1, gradient_steps // getattr(self, "policy_delay", 1))):
                pick = np.random.randint(self.n_demos, size=batch_size)
                obs = {k: torch.as_tensor(v[pick]) for k, v in self.demos[0].items()}
                done = torch.as_tensor(self.demos[1][pick])
                own = self.policy._predict(obs, deterministic=True)
                loss = self.demo_weight * torch.square(own - done).sum(-1).mean()
                self.actor.optimizer.zero_grad()
                loss.backward()
                self.actor.optimizer.step()

    WithExperts.__name__ = WithExperts.__qualname__ = f"{algorithm.__name__}WithExperts"
    return WithExperts


def _her_td3():
    """TD3 with the two exploration aids of HER's own DDPG (Andrychowicz et al. 2017, its
    baselines code): `random_eps` of the actions taken in training uniformly random instead of
    the policy's (plus noise), and the actor penalised by `action_l2` times its mean squared
    action, which keeps it from saturating at the bounds; acting with the env's experts in
    their episodes (_with_experts)."""
    import torch
    from stable_baselines3 import TD3

    class HerTD3(TD3):
        random_eps, action_l2 = 0.3, 1.0

        def _setup_model(self) -> None:
            super()._setup_model()
            q1 = self.critic.q1_forward  # TD3's actor loss is -q1_forward(obs, actor(obs)).mean()

            def penalised(obs, actions):
                return q1(obs, actions) - self.action_l2 * torch.square(actions).mean(-1, keepdim=True)

            self.critic.q1_forward = penalised

        def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
            action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
            if self.num_timesteps >= learning_starts:
                pick = np.random.random(n_envs) < self.random_eps  # SB3 seeds numpy's global generator
                buffer_action[pick] = np.random.uniform(-1, 1, (int(pick.sum()),) + buffer_action.shape[1:])
                action = self.policy.unscale_action(buffer_action)
            return action, buffer_action

    return _with_experts(HerTD3)


def _her_sac():
    from stable_baselines3 import SAC

    return _with_experts(SAC)


# -- the policy file ------------------------------------------------------------------------------
# An RL push policy is kept as its deterministic actor only, in a weights-only checkpoint
# (vglb.paths.write_checkpoint: tensors and plain JSON-safe values, checksummed), and acted by
# a plain torch MLP rebuilt from its settings: never by stable-baselines3's `load`, which
# unpickles parts of its zip (a crafted zip runs any code it likes). train_rl writes it;
# convert_sb3_zip makes one from an older SB3 zip without unpickling anything.

RL_FORMAT, RL_VERSION = "vglb-rl-push-policy", 1
RL_WHAT = "vglb RL push policy"
OBS_KEYS = ("achieved_goal", "desired_goal", "state")  # the Dict space's (sorted) order: the actor's input order
OBS_DIMS = (3, 3, STATE_DIM)
CONVERT = "python -m vglb.baselines.convert_sb3"
_MAX_LAYERS, _MAX_WIDTH = 16, 8192
_SB3_ALGO_MODULES = {"stable_baselines3.td3.policies": "td3", "stable_baselines3.sac.policies": "sac"}
_MAX_ZIP_MEMBER = 512 * 2**20  # bytes read from one member of an SB3 zip


def actor_from_sb3(state_dict: dict, where: str = "the policy") -> tuple:
    """(algo, weights, hidden widths) of the deterministic actor in an SB3 TD3 or SAC policy's
    state dict (a live model's policy.state_dict(), or its zip's policy.pth): TD3's actor.mu is
    Linear, ReLU, ..., Linear, Tanh; SAC's actor.latent_pi holds the hidden layers and actor.mu
    the output, which a deterministic action takes the tanh of (its log-std head is not needed).
    `weights` are those of RLActor's nn.Sequential (Linear layers at 0, 2, 4, ...)."""
    import torch

    actor = {k[len("actor."):]: v for k, v in state_dict.items() if isinstance(k, str) and k.startswith("actor.")}
    if "mu.weight" in actor:  # SAC
        algo, prefix = "sac", "latent_pi."
        allowed = {"mu.weight", "mu.bias", "log_std.weight", "log_std.bias"}
    elif any(k.startswith("mu.") for k in actor):
        algo, prefix, allowed = "td3", "mu.", set()
    else:
        raise VglbError(f"{where} holds no TD3 or SAC actor (no actor.mu weights)")
    hidden = {k for k in actor if k.startswith(prefix)}
    extra = sorted(set(actor) - hidden - allowed)
    if extra:
        raise VglbError(f"{where} has an actor unlike train_rl's MLP (e.g. actor.{extra[0]}); it cannot be converted")
    idx = sorted({int(k[len(prefix):].split(".")[0]) for k in hidden if k[len(prefix):].split(".")[0].isdigit()})
    linears = [(actor.get(f"{prefix}{i}.weight"), actor.get(f"{prefix}{i}.bias")) for i in idx]
    if idx != list(range(0, 2 * len(idx), 2)) or len(hidden) != 2 * len(idx):
        raise VglbError(f"{where}'s actor layers are not Linear/activation pairs as train_rl's MLP")
    if algo == "sac":
        linears.append((actor["mu.weight"], actor.get("mu.bias")))
    if not 2 <= len(linears) <= _MAX_LAYERS + 1:
        raise VglbError(f"{where}'s actor has {len(linears)} layers; an RL push actor has 2..{_MAX_LAYERS + 1}")
    weights, width, widths = {}, None, []
    for n, (w, b) in enumerate(linears):
        if not (isinstance(w, torch.Tensor) and isinstance(b, torch.Tensor) and w.dtype == b.dtype == torch.float32
                and w.ndim == 2 and b.shape == (w.shape[0],) and (width is None or w.shape[1] == width)
                and 0 < w.shape[0] <= _MAX_WIDTH and 0 < w.shape[1] <= _MAX_WIDTH):
            raise VglbError(f"{where}'s actor layer {n} is not a float32 Linear layer fitting the one before")
        weights[f"{2 * n}.weight"], weights[f"{2 * n}.bias"] = w.detach().clone(), b.detach().clone()
        widths.append(int(w.shape[0]))
        width = w.shape[0]
    return algo, weights, widths[:-1]


def _summary_problem(summary) -> str | None:
    """What is wrong with an RL training summary (train_rl's), or None."""
    if not isinstance(summary, dict):
        return "it is not a JSON object"
    if summary.get("learner") != "rl":
        return "its learner is not 'rl'"
    if summary.get("algo") not in ALGOS:
        return f"its algo {summary.get('algo')!r} is not one of {', '.join(ALGOS)}"
    if summary.get("subset") not in SUBSETS:
        return f"its subset {summary.get('subset')!r} is not a push subset"
    try:
        json.dumps(summary)
    except (TypeError, ValueError) as err:
        return f"it is not plain JSON ({err})"
    return None


def read_summary(path) -> dict:
    """The training summary train_rl wrote beside its policy (PATH.json), validated."""
    path = Path(path)
    if not path.is_file():
        raise VglbError(f"{path} is missing: the training summary that train_rl wrote beside the policy")
    try:
        summary = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise VglbError(f"{path} is not a readable JSON training summary ({err})") from None
    problem = _summary_problem(summary)
    if problem:
        raise VglbError(f"{path} is not an RL training summary: {problem}")
    return summary


def write_rl_policy(out, algo: str, weights: dict, hidden: list, action_low, action_high, summary: dict,
                    source: dict | None = None) -> Path:
    """Write an RL policy file: the actor's weights and its settings (plain JSON-safe values)."""
    out = Path(out)
    payload = {"format": RL_FORMAT, "version": RL_VERSION, "algo": algo, "subset": summary.get("subset"),
               "obs_keys": list(OBS_KEYS), "obs_dims": list(OBS_DIMS), "net_arch": [int(w) for w in hidden],
               "activation": "relu", "action_low": [float(x) for x in action_low],
               "action_high": [float(x) for x in action_high], "actor": weights,
               "summary": json.loads(json.dumps(summary)), "source": source}
    _check_rl_payload(payload, out)  # never write what load_policy would refuse
    write_checkpoint(out, payload)
    return out


def save_rl_policy(model, out, summary: dict) -> Path:
    """Write an SB3 TD3/SAC model's (trained on SubsetPushEnv) deterministic actor as an RL policy file."""
    spaces = model.observation_space.spaces
    layout = [(k, int(np.prod(s.shape))) for k, s in spaces.items()]
    if layout != list(zip(OBS_KEYS, OBS_DIMS)):
        raise VglbError(f"the model's observations {layout} are not the push env's {list(zip(OBS_KEYS, OBS_DIMS))}")
    algo, weights, hidden = actor_from_sb3(model.policy.state_dict(), "the model")
    return write_rl_policy(out, algo, weights, hidden, model.action_space.low, model.action_space.high, summary)


def _check_rl_payload(payload, path) -> None:
    """One clear VglbError if `payload` is not a valid RL policy file's content."""
    import torch

    def bad(why: str):
        raise VglbError(f"{path} is not a valid {RL_WHAT}: {why}")

    if not isinstance(payload, dict) or payload.get("format") != RL_FORMAT:
        bad("not of format " + repr(RL_FORMAT))
    if payload.get("version") != RL_VERSION:
        bad(f"it is of version {payload.get('version')!r}; this vglb reads version {RL_VERSION}")
    if payload.get("algo") not in ALGOS:
        bad(f"its algo {payload.get('algo')!r} is not one of {', '.join(ALGOS)}")
    if payload.get("obs_keys") != list(OBS_KEYS) or payload.get("obs_dims") != list(OBS_DIMS):
        bad(f"its observations {payload.get('obs_keys')!r} {payload.get('obs_dims')!r} are not the push env's")
    arch = payload.get("net_arch")
    if (not isinstance(arch, list) or not 1 <= len(arch) <= _MAX_LAYERS
            or not all(isinstance(w, int) and not isinstance(w, bool) and 0 < w <= _MAX_WIDTH for w in arch)):
        bad(f"its net_arch {arch!r} is not a list of 1..{_MAX_LAYERS} layer widths")
    if payload.get("activation") != "relu":
        bad(f"its activation {payload.get('activation')!r} is not 'relu'")
    low, high = payload.get("action_low"), payload.get("action_high")
    ok = (isinstance(low, list) and isinstance(high, list) and len(low) == len(high) > 0
          and all(isinstance(x, float) and np.isfinite(x) for x in low + high)
          and all(a < b for a, b in zip(low, high)))
    if not ok:
        bad("its action bounds are not two equal-length lists of finite numbers, low < high")
    problem = _summary_problem(payload.get("summary"))
    if problem:
        bad(f"its training summary: {problem}")
    if (payload["summary"]["algo"], payload["summary"]["subset"]) != (payload["algo"], payload.get("subset")):
        bad("its algo or subset differs from its training summary's")
    if payload.get("source") is not None and not isinstance(payload.get("source"), dict):
        bad("its source is not a JSON object")
    weights = payload.get("actor")
    dims = [sum(OBS_DIMS), *arch, len(low)]
    want = {f"{2 * n}.{p}": (dims[n + 1], dims[n]) if p == "weight" else (dims[n + 1],)
            for n in range(len(dims) - 1) for p in ("weight", "bias")}
    if not isinstance(weights, dict) or set(weights) != set(want):
        bad("its actor's weights are not those of its net_arch")
    for k, shape in want.items():
        t = weights[k]
        if not isinstance(t, torch.Tensor) or t.dtype != torch.float32 or tuple(t.shape) != shape:
            bad(f"its actor weight {k} is not a float32 tensor of shape {shape}")


class RLActor:
    """An RL push policy's deterministic actor as a plain torch MLP (Linear and ReLU layers, a
    tanh output), acting exactly as the SB3 model's `predict(obs, deterministic=True)` did: the
    observation's keys flattened and concatenated in the Dict space's order as float32, the
    tanh output mapped from [-1, 1] onto the action bounds as SB3's unscale_action does."""

    def __init__(self, payload: dict):
        import torch

        layers, width = [], sum(payload["obs_dims"])
        for w in payload["net_arch"]:
            layers += [torch.nn.Linear(width, w), torch.nn.ReLU()]
            width = w
        layers += [torch.nn.Linear(width, len(payload["action_low"])), torch.nn.Tanh()]
        self.net = torch.nn.Sequential(*layers)
        self.net.load_state_dict(payload["actor"])
        self.net.eval()
        self.algo, self.keys, self.dims = payload["algo"], payload["obs_keys"], payload["obs_dims"]
        self.low = np.asarray(payload["action_low"], np.float32)
        self.high = np.asarray(payload["action_high"], np.float32)

    def predict(self, observation: dict, deterministic: bool = True) -> tuple:
        """(action, None) as SB3's predict: one observation (an action) or a batch of them (a batch)."""
        import torch

        if not deterministic:
            raise ValueError("an RL push policy file holds the deterministic actor only")
        x = [np.array(observation[k]) for k in self.keys]
        batched = x[0].ndim == 2
        x = torch.cat([torch.as_tensor(a.reshape(-1, d)).float() for a, d in zip(x, self.dims)], dim=1)
        with torch.no_grad():
            a = self.net(x).cpu().numpy().reshape(-1, len(self.low))
        a = self.low + (0.5 * (a + 1.0) * (self.high - self.low))
        return (a if batched else a.squeeze(axis=0)), None


def is_rl_policy(payload) -> bool:
    """Whether a checkpoint's payload is meant as an RL policy file (then load_policy checks it)."""
    return isinstance(payload, dict) and payload.get("format") == RL_FORMAT


def is_sb3_zip(path) -> bool:
    """Whether `path` is a stable-baselines3 model zip (its `data` and `policy.pth`); opens it only as a zip."""
    try:
        with zipfile.ZipFile(path) as z:
            return {"data", "policy.pth"} <= set(z.namelist())
    except (OSError, zipfile.BadZipFile, ValueError):
        return False


def refuse_sb3_zip(path) -> None:
    """A VglbError saying how to convert it safely, if `path` is an SB3 zip (or named .zip)."""
    path = Path(path)
    if path.is_file() and (path.suffix.lower() == ".zip" or is_sb3_zip(path)):
        raise VglbError(f"{path} is a stable-baselines3 zip: loading one unpickles parts of it, which can run any "
                        f"code, so vglb does not load them; convert it once with '{CONVERT} {path}' (it reads only "
                        "its weights and plain JSON settings, never its pickles) and give the .pt file it writes")


def load_policy(path, payload: dict | None = None) -> tuple:
    """(RLActor, its training summary) from an RL policy file (train_rl's PATH.pt, or convert_sb3's),
    read weights-only with its checksum verified; SB3 zips and anything else are refused."""
    path = Path(path)
    refuse_sb3_zip(path)
    if payload is None:
        payload = read_checkpoint(path, RL_WHAT)
    _check_rl_payload(payload, path)
    return RLActor(payload), payload["summary"]


def _parse_floats(text, n: int, what: str) -> list:
    """The n numbers of a numpy array's str (e.g. '[-1. -1. -1. -1.]'), as SB3's data JSON keeps them."""
    try:
        values = [float(x) for x in str(text).strip().removeprefix("[").removesuffix("]").split()]
    except ValueError:
        values = []
    if len(values) != n:
        raise VglbError(f"{what}: cannot read {n} numbers from {str(text)[:80]!r}")
    return values


def convert_sb3_zip(src, out=None) -> Path:
    """Write the RL policy file (OUT, default SRC with .pt) of an SB3 TD3/SAC zip that train_rl
    wrote (SRC, with its training summary SRC.json beside it), without unpickling anything: the
    actor's weights come from the zip's policy.pth, read with torch.load(weights_only=True);
    the observation and action spaces, the algorithm and the activation from plain JSON fields of
    its `data` (never from the base64 pickles beside them); the net architecture from the
    weights' shapes. The result acts exactly as the SB3 model did."""
    import hashlib
    import io

    import torch

    src = Path(src)
    out = src.with_suffix(".pt") if out is None else Path(out)
    if not src.is_file():
        raise VglbError(f"{src} not found")
    if not is_sb3_zip(src):
        raise VglbError(f"{src} is not a stable-baselines3 model zip (no data and policy.pth in it)")
    if out.suffix != ".pt" or out.resolve() == src.resolve():
        raise VglbError(f"the converted policy must be a new .pt file, got {out}")
    summary = read_summary(src.with_suffix(".json"))
    with zipfile.ZipFile(src) as z:
        sizes = {i.filename: i.file_size for i in z.infolist()}
        if max(sizes["data"], sizes["policy.pth"]) > _MAX_ZIP_MEMBER:
            raise VglbError(f"{src}: its data or policy.pth is implausibly large")
        try:
            data = json.loads(z.read("data"))
        except (UnicodeDecodeError, ValueError) as err:
            raise VglbError(f"{src}: its data is not JSON ({err})") from None
        try:
            state_dict = torch.load(io.BytesIO(z.read("policy.pth")), map_location="cpu", weights_only=True)
        except Exception as err:
            first = str(err).strip().splitlines()[0][:200] if str(err).strip() else type(err).__name__
            raise VglbError(f"{src}: its policy.pth is not a weights-only state dict ({first})") from None
        version = z.read("_stable_baselines3_version").decode(errors="replace")[:40] \
            if "_stable_baselines3_version" in sizes else None
    if not isinstance(data, dict) or not isinstance(state_dict, dict):
        raise VglbError(f"{src}: its data or policy.pth is not a mapping")

    def field(entry, key):  # a plain JSON field of one of data's entries (pickled objects keep some beside)
        value = data.get(entry)
        return value.get(key) if isinstance(value, dict) else None

    algo = _SB3_ALGO_MODULES.get(field("policy_class", "__module__"))
    if algo is None:
        raise VglbError(f"{src}: its policy class ({field('policy_class', '__module__')!r}) is not SB3's TD3 or SAC "
                        "policy")
    if algo != summary["algo"]:
        raise VglbError(f"{src} holds a {algo} policy but its summary says {summary['algo']}")
    if data.get("use_sde"):
        raise VglbError(f"{src} uses gSDE, which train_rl's policies do not: it cannot be converted")
    kwargs = data.get("policy_kwargs")
    kwargs = kwargs if isinstance(kwargs, dict) else {}
    activation = kwargs.get("activation_fn", "<class 'torch.nn.modules.activation.ReLU'>")  # SB3's default
    if activation != "<class 'torch.nn.modules.activation.ReLU'>":
        raise VglbError(f"{src}: its actor's activation {activation!r} is not ReLU")
    unsupported = sorted(k for k in set(kwargs) - {":type:", ":serialized:", "net_arch", "activation_fn"}
                         if not (k == "use_sde" and kwargs[k] is False))  # SAC records use_sde there
    if unsupported:
        raise VglbError(f"{src}: its policy_kwargs set {unsupported[0]}, which train_rl's policies do not")
    spaces = str(field("observation_space", "spaces"))
    layout = [(k, int(n)) for k, n in re.findall(r"'(\w+)': Box\([^()]*\((\d+),\)", spaces)]
    if layout != list(zip(OBS_KEYS, OBS_DIMS)) or spaces.count("Box(") != len(layout):
        raise VglbError(f"{src}: its observation space {spaces[:160]!r} is not the push env's")
    shape = field("action_space", "_shape")
    if not (isinstance(shape, list) and len(shape) == 1 and isinstance(shape[0], int)) \
            or field("action_space", "dtype") != "float32":
        raise VglbError(f"{src}: its action space is not a float32 vector Box")
    low = _parse_floats(field("action_space", "low"), shape[0], f"{src}: its action space's low")
    high = _parse_floats(field("action_space", "high"), shape[0], f"{src}: its action space's high")
    got, weights, hidden = actor_from_sb3(state_dict, f"{src}'s policy.pth")
    if got != algo:
        raise VglbError(f"{src}: its policy.pth holds a {got} actor, its data a {algo} policy")
    arch = kwargs.get("net_arch")
    arch = arch.get("pi") if isinstance(arch, dict) else arch
    if isinstance(arch, list) and arch != hidden:
        raise VglbError(f"{src}: its actor's layers {hidden} differ from its net_arch {arch}")
    source = {"converted_from": src.name, "sha256": hashlib.sha256(src.read_bytes()).hexdigest(),
              "stable_baselines3": version}
    return write_rl_policy(out, algo, weights, hidden, low, high, summary, source)


def _measure(model, configs: list, seed: int) -> tuple:
    """(success rate, mean final distance to the goal) of the deterministic policy."""
    return score(lambda: RLPushBehavior(model), configs, seed)


def train_rl(subset: str, out, algo: str = "td3", minutes: float = 8.0, seed: int = 0, epoch_steps: int = 2000,
             epoch_tests: int = 10, patience: int = 15, min_epochs: int = 100, measure: int = 40, n_envs: int = 8,
             grad_ratio: float = 0.25, near_start: float = 0.5, expert_episodes: float = 0.0, demo_weight: float = 4.0,
             log=print) -> dict:
    """Train one push behavior by RL on its subset; saves OUT.pt (the policy file: its actor, weights
    only, with the summary) and OUT.json (the summary), returns the summary."""
    import torch
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import NormalActionNoise, VectorizedActionNoise
    from stable_baselines3.common.vec_env import DummyVecEnv

    if algo not in ALGOS:
        raise VglbError(f"unknown RL algorithm {algo!r}; choose one of: {', '.join(ALGOS)}")
    check_float("--minutes", minutes, 0.0, 7 * 24 * 60, lo_open=True)
    check_int("epoch steps", epoch_steps, 100)
    check_int("--seed", seed, 0, 2**32 - 1)
    check_int("--envs", n_envs, 1, 256)
    check_float("--grad-ratio", grad_ratio, 0.0, 4.0, lo_open=True)
    check_int("--patience", patience, 1)
    check_float("--expert-episodes", expert_episodes, 0.0, 1.0)
    check_float("--demo-weight", demo_weight, 0.0, 1000.0)
    torch.set_num_threads(1)  # CPU time is the budget: one core, measured with process_time
    pool = subset_configs(subset)
    out = Path(out).with_suffix("")
    out.parent.mkdir(parents=True, exist_ok=True)
    gamma = 0.95
    # A failure ends the episode where -1 a step would go on: as an absorbing state of -1 forever,
    # -1 / (1 - gamma), or ending it by a collision would be worth more than pushing on.
    env = DummyVecEnv([lambda i=i: SubsetPushEnv(pool, seed + 1000 * i, near_start, -1 / (1 - gamma), expert_episodes)
                       for i in range(n_envs)])
    gradient_steps = max(1, int(round(grad_ratio * n_envs)))
    kwargs = dict(replay_buffer_class=HerReplayBuffer,
                  replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future",
                                        "copy_info_dict": True},
                  policy_kwargs={"net_arch": [256, 256, 256], "activation_fn": torch.nn.ReLU},
                  learning_starts=1000, batch_size=256, gamma=gamma, train_freq=1, gradient_steps=gradient_steps,
                  seed=seed, device="cpu", verbose=0)
    if algo == "td3":
        kwargs["action_noise"] = VectorizedActionNoise(NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)), n_envs)
    model = (_her_td3() if algo == "td3" else _her_sac())("MultiInputPolicy", env, **kwargs)
    model.demo_weight = demo_weight if expert_episodes else 0.0
    settings = {"minutes": minutes, "epoch_steps": epoch_steps, "epoch_tests": epoch_tests, "patience": patience,
                "min_epochs": min_epochs, "n_envs": n_envs, "grad_ratio": grad_ratio, "gradient_steps": gradient_steps,
                "near_start": near_start, "expert_episodes": expert_episodes,
                "demo_weight": model.demo_weight, "failure_reward": round(-1 / (1 - gamma), 3),
                "action_noise": 0.2 if algo == "td3" else None,
                **({"random_eps": model.random_eps, "action_l2": model.action_l2} if algo == "td3" else {}),
                **{k: v for k, v in kwargs.items() if k in ("learning_starts", "batch_size", "gamma")}}
    tests = [pool[int(i)] for i in np.random.default_rng([seed, 5]).choice(len(pool), min(epoch_tests, len(pool)),
                                                                           replace=False)]
    # the untrained policy on the epoch tests: where the curve starts
    start = dict(zip(("test_success", "test_distance"), _measure(model, tests, seed + 2)))
    start["test_distance"] = round(start["test_distance"], 4)
    history, t0 = [], time.process_time()
    state = {"best": -1.0, "since_best": 0, "streak": 0, "stop": None}

    def summary(stopped, cpu, success=None, measured_on=None) -> dict:
        return {"subset": subset, "algo": algo, "learner": "rl", "success": success, "measured_on": measured_on,
                "subset_configs": len(pool), "cpu_seconds": round(cpu, 1),
                "env_steps": int(model.num_timesteps), "stopped": stopped, "seed": seed, "settings": settings,
                "start": start, "history": history}

    class Epochs(BaseCallback):
        def _on_step(self) -> bool:
            # n_envs steps a call: an epoch ends on the first call at or past its last step
            if self.num_timesteps < epoch_steps * (len(history) + 1):
                return True
            rate, distance = _measure(self.model, tests, seed + 2)
            cpu = time.process_time() - t0
            ended = [x for e in self.training_env.get_attr("learner_success") for x in e]  # experts' not
            history.append({"epoch": len(history) + 1, "steps": self.num_timesteps, "test_success": rate,
                            "test_distance": round(distance, 4),
                            "train_success": round(float(np.mean(ended)), 3) if ended else None,
                            "cpu_seconds": round(cpu, 1)})
            log(json.dumps({"subset": subset, "algo": algo, **history[-1]}))
            running = summary("running", cpu)
            save_rl_policy(self.model, out.with_suffix(".pt"), running)
            out.with_suffix(".json").write_text(json.dumps(running, indent=1))
            state["streak"] = state["streak"] + 1 if rate >= 0.95 else 0
            if rate > state["best"]:
                state["best"], state["since_best"] = rate, 0
            else:
                state["since_best"] += 1
            if state["streak"] >= patience:
                state["stop"] = "reached_95"
            elif len(history) > min_epochs and state["since_best"] >= patience:
                state["stop"] = "no_improvement"
            elif cpu > minutes * 60:
                state["stop"] = "budget"
            return state["stop"] is None

    model.learn(total_timesteps=10**8, callback=Epochs())
    cpu = time.process_time() - t0
    measured = measured_configs(pool, measure, seed)
    # the training's CPU time: the final measurement is not part of the budget
    result = summary(state["stop"], cpu, round(_measure(model, measured, seed + 1)[0], 4), len(measured))
    save_rl_policy(model, out.with_suffix(".pt"), result)
    out.with_suffix(".json").write_text(json.dumps(result, indent=1))
    return result
