"""`vglb bench ...`: timings, compared as ratios within one run (never asserted in tests)."""
from __future__ import annotations

import platform
import time

import mujoco
import numpy as np

from vglb.objects.catalogue import get_config
from vglb.sim import scene
from vglb.sim.camera import paper_views


def bench_sim(control_steps: int = 2000, render_repeats: int = 30, seed: int = 0) -> dict:
    """Bare physics vs env control steps on the same grasp scene, and 5-view render time."""
    from vglb.tasks.tabletop import GraspEnv

    cfg = get_config("grasp", "train", 0)
    env = GraspEnv(split="train", render_views=False)
    rng = np.random.default_rng(seed)
    episode = 150
    env_s = bare_s = 0.0
    n_episodes = max(1, control_steps // episode)
    for _ in range(n_episodes):
        env.reset(options={"config": cfg})
        bare = mujoco.MjData(env.model)
        mujoco.mj_copyData(bare, env.model, env.data)
        # Smooth random actions that sweep the arm through the workspace.
        actions = np.clip(np.cumsum(rng.normal(0, 0.3, (episode, 4)), 0) * 0.1, -1, 1)
        ctrls = []
        for a in actions:
            t0 = time.perf_counter()
            env.step(a)
            env_s += time.perf_counter() - t0
            ctrls.append(env.data.ctrl.copy())
        # Bare bound, right after each episode (so both see the same machine load): the same
        # physics, from the same start state with the same servo commands, stepped by
        # mj_step in a tight loop. The difference is exactly the env's own work.
        t0 = time.perf_counter()
        for c in ctrls:
            bare.ctrl[:] = c
            mujoco.mj_step(env.model, bare, scene.SUBSTEPS)
        bare_s += time.perf_counter() - t0
    n_control = episode * n_episodes
    n_phys = n_control * scene.SUBSTEPS

    renderer_env = GraspEnv(split="train", render_views=True)
    renderer_env.reset(seed=seed, options={"config": cfg})
    views = paper_views()
    renderer_env.observe_views(views)  # warm-up: GL context and mesh upload
    t0 = time.perf_counter()
    for _ in range(render_repeats):
        renderer_env.observe_views(views)
    render_ms = (time.perf_counter() - t0) / render_repeats * 1e3
    renderer_env.close()
    env.close()
    return {
        "bare_steps_per_s": n_phys / bare_s,
        "env_steps_per_s": control_steps / env_s,
        "env_physics_steps_per_s": n_phys / env_s,
        "overhead": env_s / bare_s,
        "render_5views_ms": render_ms,
        "image_size": 128,
        "control_steps": n_control,
        "substeps": scene.SUBSTEPS,
        "machine": f"{platform.machine()} {platform.processor() or ''} {_cpu_count()} cores".strip(),
        "mujoco": mujoco.__version__,
    }


def _cpu_count() -> int:
    import os

    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
