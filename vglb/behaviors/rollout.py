"""Running one behavior for one episode, and naming why it failed."""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from vglb.behaviors.base import Behavior, StateSource
from vglb.objects.catalogue import Config
from vglb.tasks import MAX_EPISODE_STEPS

PERCEPTION_NOISE = 0.003  # m: per-rollout offset of the perceived object (see StateSource)
LIFTED = 0.03  # m above its start: the object left the table
FINGERS_EMPTY = 0.002  # m: both fingers closer than this to the centre hold nothing
NOT_MOVED = 0.02  # m: a pushed object that moved less than this in the table plane was not pushed


@dataclass
class Rollout:
    success: bool
    reason: str          # "success" or why not
    steps: int
    final_distance: float  # object to goal, m
    max_lift: float        # highest the object got above its start, m
    seed: int
    physics_steps: int     # mj_step calls since reset, settling included (for benchmarks)

    def to_dict(self) -> dict:
        return asdict(self)


def rollout_seed(config_id: str, behavior: str, repeat: int) -> int:
    """A seed per (config, behavior, repeat), the same on every machine and backend."""
    import hashlib

    return int.from_bytes(hashlib.sha1(f"{config_id}/{behavior}/{repeat}".encode()).digest()[:4], "little")


def run_rollout(env, behavior: Behavior, cfg: Config, seed: int, source: str = "ground_truth",
                noise: float = PERCEPTION_NOISE, max_steps: int | None = None, frames: list | None = None,
                views=None) -> Rollout:
    """One episode of `behavior` on `cfg` in `env` (made with control="pose"). `views`: the
    cameras the multiview state source observes (default: the config's)."""
    env.reset(seed=seed, options={"config": cfg})
    src = StateSource(source, noise=noise, noise_rng=np.random.default_rng(seed), views=views)
    state = src.reset(env)
    behavior.reset(state)
    start = env.object_pos().copy()
    start_z = start[2]
    max_lift, info = 0.0, {}
    steps = max_steps or MAX_EPISODE_STEPS[cfg.task]
    for t in range(steps):
        _, _, terminated, _, info = env.step(behavior.act(state))
        max_lift = max(max_lift, float(env.object_pos()[2] - start_z))
        if frames is not None:
            frames.append(env.render())
        if terminated:
            break
        state = src.state(env)
    final_lift = float(env.object_pos()[2] - start_z)
    empty = bool(np.all(env.controller.finger_widths() < FINGERS_EMPTY))
    moved = float(np.linalg.norm(env.object_pos()[:2] - start[:2]))
    return Rollout(bool(info["is_success"]), _reason(info, behavior, max_lift, final_lift, empty, moved), t + 1,
                   float(info["distance"]), max_lift, int(seed), int(round(env.data.time / env.model.opt.timestep)))


def _reason(info: dict, behavior: Behavior, max_lift: float, final_lift: float, empty: bool, moved: float) -> str:
    """Why an episode failed, first cause first."""
    if info["is_success"]:
        return "success"
    if info["failure"]:
        return info["failure"]  # physics divergence, object off the table
    if behavior.task == "push":
        return "not_moved" if moved < NOT_MOVED else "off_goal"  # never pushed / pushed, not to the goal
    if getattr(behavior, "notes", {}).get("unreached"):
        return "unreachable"    # the arm could not bring the hand to the pre-grasp or grasp point
    if max_lift < LIFTED:
        return "empty_grasp" if empty else "not_lifted"  # closed on nothing / held but not raised
    if final_lift < LIFTED:
        return "dropped"        # raised, then fell back
    return "off_goal"           # still held, more than 5 cm from the goal
