"""The task registry: one TaskSpec per task, registered by name (and with gymnasium).

A TaskSpec says everything the rest of vglb needs to know about a task: its env, its step
budget, which module holds its behavior library, where its behaviors get the object state
from when evaluated, and how a failed episode is named. Adding a task is one more
`register_task` call; nothing else branches on task names.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

import gymnasium as gym

from vglb.errors import VglbError
from vglb.tasks.outcomes import (GRASP_REASONS, PUSH_REASONS, TRANSPORT_REASONS, EpisodeEnd, grasp_decided, grasp_reason,
                                 push_reason, transport_reason)


@dataclass(frozen=True)
class TaskSpec:
    name: str
    env_id: str                   # gymnasium id
    entry_point: str              # "module:EnvClass"
    max_episode_steps: int        # control steps at 25 Hz
    library: str                  # module whose import registers the task's behaviors
    eval_source: str              # where behaviors get the object state in `vglb evaluate` by default
    closed_loop: bool             # behaviors re-read the object every step (the multiview source observes once)
    failure_reasons: tuple        # every reason judge can return
    judge: Callable[[EpisodeEnd], str]
    # (fingers_empty, touching, lift) -> whether the episode can no longer succeed (None: never
    # known before the end): label collection ends such episodes early, with the same labels
    decided: Callable[[bool, bool, float], bool] | None = None

    def env_class(self):
        module, _, cls = self.entry_point.partition(":")
        return getattr(importlib.import_module(module), cls)


_TASKS: dict[str, TaskSpec] = {}


def register_task(spec: TaskSpec) -> None:
    if spec.name in _TASKS:
        raise ValueError(f"task {spec.name!r} is already registered")
    _TASKS[spec.name] = spec
    if spec.env_id not in gym.registry:
        gym.register(id=spec.env_id, entry_point=spec.entry_point, max_episode_steps=spec.max_episode_steps)


def task_names() -> list[str]:
    return list(_TASKS)


def task_spec(name: str) -> TaskSpec:
    if name not in _TASKS:
        raise VglbError(f"unknown task {name!r}; choose one of: {', '.join(_TASKS)}")
    return _TASKS[name]


def make_env(task: str, **kwargs):
    """A new env of `task` (the env class itself, no gymnasium wrappers)."""
    return task_spec(task).env_class()(**kwargs)


_ENV_CACHE: dict = {}


def cached_env(task: str, split: str, image_size: int = 128):
    """One pose-controlled env per (task, split, image size) and process: job workers reuse it."""
    key = (task, split, image_size)
    if key not in _ENV_CACHE:
        _ENV_CACHE[key] = make_env(task, split=split, control="pose", render_views=False, image_size=image_size)
    return _ENV_CACHE[key]


register_task(TaskSpec("grasp", "vglb/Grasp-v0", "vglb.tasks.tabletop:GraspEnv", 150, "vglb.behaviors.grasp",
                       eval_source="multiview", closed_loop=False, failure_reasons=GRASP_REASONS, judge=grasp_reason,
                       decided=grasp_decided))
register_task(TaskSpec("push", "vglb/Push-v0", "vglb.tasks.tabletop:PushEnv", 100, "vglb.behaviors.push",
                       eval_source="ground_truth", closed_loop=True, failure_reasons=PUSH_REASONS, judge=push_reason))
register_task(TaskSpec("transport", "vglb/Transport-v0", "vglb.tasks.transport:TransportEnv", 250,
                       "vglb.behaviors.transport", eval_source="multiview", closed_loop=False,
                       failure_reasons=TRANSPORT_REASONS, judge=transport_reason, decided=grasp_decided))
