"""Running one behavior for one episode, and naming why it failed."""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from vglb.behaviors.base import Behavior, StateSource
from vglb.objects.catalogue import Config
from vglb.tasks import MAX_EPISODE_STEPS

PERCEPTION_NOISE = 0.003  # m: per-rollout offset of the perceived object (see StateSource)
LIFTED = 0.03  # m above its start: the object left the table


@dataclass
class Rollout:
    success: bool
    reason: str          # "success" or why not
    steps: int
    final_distance: float  # object to goal, m
    max_lift: float        # highest the object got above its start, m
    seed: int

    def to_dict(self) -> dict:
        return asdict(self)


def rollout_seed(config_id: str, behavior: str, repeat: int) -> int:
    """A seed per (config, behavior, repeat), the same on every machine and backend."""
    import hashlib

    return int.from_bytes(hashlib.sha1(f"{config_id}/{behavior}/{repeat}".encode()).digest()[:4], "little")


def run_rollout(env, behavior: Behavior, cfg: Config, seed: int, source: str = "ground_truth",
                noise: float = PERCEPTION_NOISE, max_steps: int | None = None, frames: list | None = None) -> Rollout:
    """One episode of `behavior` on `cfg` in `env` (made with control="pose")."""
    env.reset(seed=seed, options={"config": cfg})
    src = StateSource(source, noise=noise, noise_rng=np.random.default_rng(seed))
    state = src.reset(env)
    behavior.reset(state)
    start_z = env.object_pos()[2]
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
    return Rollout(bool(info["is_success"]), _reason(info, behavior, max_lift), t + 1,
                   float(info["distance"]), max_lift, int(seed))


def _reason(info: dict, behavior: Behavior, max_lift: float) -> str:
    if info["is_success"]:
        return "success"
    if info["failure"]:
        return info["failure"]
    notes = getattr(behavior, "notes", {})
    if notes.get("unreached"):
        return "unreachable"  # the arm could not get the hand to the pre-grasp or grasp point
    if notes.get("empty_grasp"):
        return "empty_grasp"  # the fingers closed on nothing
    if max_lift < LIFTED:
        return "not_lifted"
    if info["distance"] > 0.05 and max_lift >= LIFTED:
        return "dropped_or_off_goal"
    return "off_goal"
