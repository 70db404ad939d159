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
The summary (the learning curve so far) and the policy are written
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
import time
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from vglb.baselines.experts import expert_name
from vglb.behaviors.base import AbstractState, Behavior, StateSource, make_behavior
from vglb.behaviors.push_train import measured_configs, score, subset_configs
from vglb.errors import VglbError, check_float, check_int
from vglb.tasks import make_env, task_spec
from vglb.tasks.tabletop import DELTA_SCALE, STATE_SLICES, TOP_DOWN

ALGOS = ("td3", "sac")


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


def load_policy(path):
    """(SB3 model, its training summary) from train_rl's PATH.zip (PATH.json beside it)."""
    path = Path(path)
    if not path.is_file() or not path.with_suffix(".json").is_file():
        raise VglbError(f"no RL push policy at {path} (train_rl writes PATH.zip and PATH.json)")
    meta = json.loads(path.with_suffix(".json").read_text())
    env = SubsetPushEnv(subset_configs(meta["subset"]))  # HER's replay buffer wants its env back
    return {"td3": _her_td3, "sac": _her_sac}[meta["algo"]]().load(path, env=env, device="cpu"), meta


def _measure(model, configs: list, seed: int) -> tuple:
    """(success rate, mean final distance to the goal) of the deterministic policy."""
    return score(lambda: RLPushBehavior(model), configs, seed)


def train_rl(subset: str, out, algo: str = "td3", minutes: float = 8.0, seed: int = 0, epoch_steps: int = 2000,
             epoch_tests: int = 10, patience: int = 15, min_epochs: int = 100, measure: int = 40, n_envs: int = 8,
             grad_ratio: float = 0.25, near_start: float = 0.5, expert_episodes: float = 0.0, demo_weight: float = 4.0,
             log=print) -> dict:
    """Train one push behavior by RL on its subset; saves OUT.zip and OUT.json, returns the summary."""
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
            self.model.save(out.with_suffix(".zip"))
            out.with_suffix(".json").write_text(json.dumps(summary("running", cpu), indent=1))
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
    model.save(out.with_suffix(".zip"))
    measured = measured_configs(pool, measure, seed)
    # the training's CPU time: the final measurement is not part of the budget
    result = summary(state["stop"], cpu, round(_measure(model, measured, seed + 1)[0], 4), len(measured))
    out.with_suffix(".json").write_text(json.dumps(result, indent=1))
    return result
