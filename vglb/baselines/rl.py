"""Push behaviors learned by goal-conditioned RL (supplement E.3): TD3 or SAC with hindsight
relabelling (stable-baselines3), on the E.3 state vector, gripper closed.

Actor and critic are 3 x 256 ReLU layers, the actor's output tanh-squashed ([-1, 1]: the
env's delta action, 5 cm of TCP motion per unit, hand pointing down). Training runs one env
whose episodes draw configs from the behavior's subset (E.3 runs 60 envs in parallel; this
CPU runs one). E.3's stopping rule, scaled to our budget: an *epoch* is `epoch_steps` env
steps followed by a deterministic test on `epoch_tests` configs of the subset; training stops
when that test reaches 95 % for `patience` consecutive epochs, when it has not improved for
`patience` epochs after epoch `min_epochs`, or when the CPU budget (`minutes`) is spent.
E.3 uses patience 15 and min_epochs 100 with 60 envs; our defaults are 5 and 10.

The trained policy is measured exactly as a CEM behavior is (vglb.behaviors.push_train):
the same configs and rollout seeds, through `run_rollout` in a pose-controlled env, so the
two learners' successes per CPU-minute compare directly.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

from vglb.behaviors.base import AbstractState, Behavior
from vglb.behaviors.push_train import measured_configs, score, subset_configs
from vglb.errors import VglbError, check_float, check_int
from vglb.tasks import make_env, task_spec
from vglb.tasks.tabletop import DELTA_SCALE, TOP_DOWN

ALGOS = ("td3", "sac")


def state_vector(state: AbstractState) -> np.ndarray:
    """The E.3 vector (vglb.tasks.tabletop.STATE_LAYOUT) from an abstract state."""
    q = state.object_quat if state.object_quat[0] >= 0 else -state.object_quat
    return np.concatenate([state.object_pos, state.object_pos - state.gripper_pos, q, state.gripper_pos,
                           state.finger_widths, state.box_hi - state.box_lo])


class SubsetPushEnv(gym.Env):
    """The push env (delta control, no cameras) drawing each episode's config from `configs`,
    truncated after the task's episode length; `compute_reward` is the env's, for HER."""

    def __init__(self, configs: list, seed: int = 0):
        if not configs:
            raise VglbError("an RL push env needs at least one config")
        self.env = make_env("push", split=configs[0].split, control="delta", render_views=False)
        self.configs, self.rng = configs, np.random.default_rng(seed)
        self.max_steps = task_spec("push").max_episode_steps
        self.observation_space, self.action_space = self.env.observation_space, self.env.action_space

    def reset(self, *, seed=None, options=None):
        cfg = self.configs[int(self.rng.integers(len(self.configs)))]
        self.t = 0
        return self.env.reset(seed=int(self.rng.integers(2**31)), options={"config": cfg})

    def step(self, action):
        obs, reward, terminated, _, info = self.env.step(action)
        self.t += 1
        return obs, reward, terminated, self.t >= self.max_steps, info

    def compute_reward(self, achieved_goal, desired_goal, info):
        return self.env.compute_reward(achieved_goal, desired_goal, info)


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


def load_policy(path):
    """(SB3 model, its training summary) from train_rl's PATH.zip (PATH.json beside it)."""
    from stable_baselines3 import SAC, TD3

    path = Path(path)
    if not path.is_file() or not path.with_suffix(".json").is_file():
        raise VglbError(f"no RL push policy at {path} (train_rl writes PATH.zip and PATH.json)")
    meta = json.loads(path.with_suffix(".json").read_text())
    env = SubsetPushEnv(subset_configs(meta["subset"]))  # HER's replay buffer wants its env back
    return {"td3": TD3, "sac": SAC}[meta["algo"]].load(path, env=env, device="cpu"), meta


def _success(model, configs: list, seed: int) -> float:
    return score(lambda: RLPushBehavior(model), configs, seed)[0]


def train_rl(subset: str, out, algo: str = "td3", minutes: float = 8.0, seed: int = 0, epoch_steps: int = 2000,
             epoch_tests: int = 10, patience: int = 5, min_epochs: int = 10, measure: int = 40, log=print) -> dict:
    """Train one push behavior by RL on its subset; saves OUT.zip and OUT.json, returns the summary."""
    import torch
    from stable_baselines3 import SAC, TD3, HerReplayBuffer
    from stable_baselines3.common.callbacks import BaseCallback

    if algo not in ALGOS:
        raise VglbError(f"unknown RL algorithm {algo!r}; choose one of: {', '.join(ALGOS)}")
    check_float("--minutes", minutes, 0.0, 7 * 24 * 60, lo_open=True)
    check_int("epoch steps", epoch_steps, 100)
    check_int("--seed", seed, 0, 2**32 - 1)
    torch.set_num_threads(1)  # CPU time is the budget: one core, measured with process_time
    pool = subset_configs(subset)
    out = Path(out).with_suffix("")
    out.parent.mkdir(parents=True, exist_ok=True)
    env = SubsetPushEnv(pool, seed)
    kwargs = dict(replay_buffer_class=HerReplayBuffer,
                  replay_buffer_kwargs={"n_sampled_goal": 4, "goal_selection_strategy": "future"},
                  policy_kwargs={"net_arch": [256, 256, 256], "activation_fn": torch.nn.ReLU},
                  learning_starts=1000, batch_size=256, gamma=0.95, seed=seed, device="cpu", verbose=0)
    model = (TD3 if algo == "td3" else SAC)("MultiInputPolicy", env, **kwargs)
    tests = [pool[int(i)] for i in np.random.default_rng([seed, 5]).choice(len(pool), min(epoch_tests, len(pool)),
                                                                           replace=False)]
    history, t0 = [], time.process_time()
    state = {"best": -1.0, "since_best": 0, "streak": 0, "stop": None}

    class Epochs(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % epoch_steps:
                return True
            rate = _success(self.model, tests, seed + 2)
            cpu = time.process_time() - t0
            history.append({"epoch": len(history) + 1, "steps": self.num_timesteps, "test_success": rate,
                            "cpu_seconds": round(cpu, 1)})
            log(json.dumps({"subset": subset, "algo": algo, **history[-1]}))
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
    summary = {"subset": subset, "algo": algo, "learner": "rl", "success": round(_success(model, measured, seed + 1), 4),
               "measured_on": len(measured), "subset_configs": len(pool), "cpu_seconds": round(cpu, 1),
               "env_steps": int(model.num_timesteps), "stopped": state["stop"], "seed": seed,
               "settings": {"minutes": minutes, "epoch_steps": epoch_steps, "epoch_tests": epoch_tests,
                            "patience": patience, "min_epochs": min_epochs, **{k: v for k, v in kwargs.items()
                                                                               if k in ("learning_starts", "batch_size", "gamma")}},
               "history": history}
    out.with_suffix(".json").write_text(json.dumps(summary, indent=1))
    return summary
