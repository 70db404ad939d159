"""Running one behavior (or visual policy) for one episode, and naming why it failed."""
from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass

import numpy as np

from vglb.behaviors.base import Behavior, StateSource, VisualPolicy
from vglb.errors import VglbError
from vglb.objects.catalogue import Config
from vglb.sim.physics import EpisodeMonitor
from vglb.tasks import task_spec
from vglb.tasks.outcomes import DECIDED_STEPS, FINGERS_EMPTY, LIFTED, EpisodeEnd

PERCEPTION_NOISE = 0.003  # m: per-rollout offset of the perceived object (see StateSource)


@dataclass
class Rollout:
    success: bool
    reason: str          # "success" or why not (the task's failure_reasons)
    steps: int
    final_distance: float  # object to goal, m
    max_lift: float        # highest the object got above its start, m
    seed: int
    physics_steps: int     # mj_step calls since reset, settling included (for benchmarks)
    physics: dict          # the hand's extremes (vglb.sim.physics.PhysicsRecord.to_dict)
    artefact: bool         # a success a real Franka Hand could not have had (PhysicsRecord.artefact)
    transferred: float | None = None  # transport: fraction of the portion on the plate (the soft label)

    def to_dict(self) -> dict:
        return asdict(self)


def rollout_seed(config_id: str, behavior: str, repeat: int) -> int:
    """A seed per (config, behavior, repeat), the same on every machine and backend."""
    return int.from_bytes(hashlib.sha1(f"{config_id}/{behavior}/{repeat}".encode()).digest()[:4], "little")


def run_rollout(env, behavior: Behavior | VisualPolicy, cfg: Config, seed: int, source: str = "ground_truth",
                noise: float = PERCEPTION_NOISE, max_steps: int | None = None, frames: list | None = None,
                views=None, early_end: bool = False, reset: bool = True) -> Rollout:
    """One episode of `behavior` on `cfg` in `env` (made with control="pose"). `views`: the
    cameras the multiview state source observes and a visual policy sees (default: the config's).
    `early_end`: stop once the task says the episode can no longer succeed (TaskSpec.decided,
    for DECIDED_STEPS steps in a row: the hand closed on nothing, the object down); the outcome,
    reason and soft label are those of the full episode
    (tests/test_physics.py checks it on a sample), `steps` says how many were run. `reset`
    False: go on from the scene as it is (a retry, after env.recover())."""
    if reset:
        env.reset(seed=seed, options={"config": cfg})
    elif env.config is None or env.config.id != cfg.id:
        raise VglbError(f"a rollout that goes on from the scene needs config {cfg.id} in the env")
    src = StateSource(source, noise=noise, noise_rng=np.random.default_rng(seed), views=views)
    state = src.reset(env)
    visual = isinstance(behavior, VisualPolicy)
    cameras = None
    if visual:
        cams = list(views) if views is not None else cfg.camera_views()
        cameras = lambda size=None, count=None: env.observe_views(cams[:count], size=size)  # noqa: E731
    behavior.reset(state, cameras) if visual else behavior.reset(state)
    start = env.object_pos().copy()
    start_z = start[2]
    max_lift, info, decided_for, closed_empty = 0.0, {}, 0, False
    monitor = EpisodeMonitor()
    spec = task_spec(cfg.task)
    steps = max_steps or spec.max_episode_steps
    decided = spec.decided
    for t in range(steps):
        action = behavior.act(state, cameras) if visual else behavior.act(state)
        # The motion reaction the behavior wants on this action (a grasp's guarded descent),
        # armed on the env as a real program arms it on the robot; a stop is told back to it.
        guard = getattr(behavior, "guard", None)
        env.set_guard(*guard) if guard is not None else env.set_guard(None)
        _, _, terminated, _, info = env.step(action)
        if info.get("guard_stop") is not None:
            behavior.guard_stopped(info["guard_stop"])
        lift = float(env.object_pos()[2] - start_z)
        max_lift = max(max_lift, lift)
        monitor.update(env.hand, lifted=lift > LIFTED)
        if frames is not None:
            frames.append(env.render())
        if terminated:
            break
        if decided is not None:
            # Watched in both modes: a hand that closed on nothing is an empty grasp even where the
            # behavior opens it again later (transport's place), so both end with the same reason.
            empty = bool(np.all(env.controller.finger_widths() < FINGERS_EMPTY))
            decided_for = decided_for + 1 if decided(empty, max(env.hand["finger_forces"]) > 0, lift) else 0
            if decided_for >= DECIDED_STEPS:
                closed_empty = True
                if early_end:
                    break
        state = src.state(env)
    notes = getattr(behavior, "notes", {})
    end = EpisodeEnd(success=bool(info["is_success"]), failure=info["failure"], max_lift=max_lift,
                     final_lift=float(env.object_pos()[2] - start_z),
                     fingers_empty=closed_empty or bool(np.all(env.controller.finger_widths() < FINGERS_EMPTY)),
                     moved=float(np.linalg.norm(env.object_pos()[:2] - start[:2])),
                     unreached=bool(notes.get("unreached")), blocked=bool(notes.get("blocked")),
                     **env.end_facts())
    rec = monitor.record
    return Rollout(end.success, spec.judge(end), t + 1, float(info["distance"]), max_lift, int(seed),
                   int(round(env.data.time / env.model.opt.timestep)), rec.to_dict(), end.success and rec.artefact(),
                   end.transferred)
