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

    env.reset(seed=seed, options={"config": cfg})
    views = paper_views()
    env.observe_views(views)  # warm-up: GL context and mesh upload
    t0 = time.perf_counter()
    for _ in range(render_repeats):
        env.observe_views(views)
    render_ms = (time.perf_counter() - t0) / render_repeats * 1e3
    env.close()
    return {
        "bare_steps_per_s": n_phys / bare_s,
        "env_steps_per_s": n_control / env_s,
        "env_physics_steps_per_s": n_phys / env_s,
        "overhead": env_s / bare_s,
        "render_5views_ms": render_ms,
        "image_size": 128,
        "control_steps": n_control,
        "substeps": scene.SUBSTEPS,
        "machine": _machine(),
        "mujoco": mujoco.__version__,
    }


def _machine() -> str:
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{platform.machine()}, {cores} cores"


def bench_collect(n_configs: int = 4, n_behaviors: int = 6, seed: int = 0) -> dict:
    """Label-collection throughput: grasp rollouts per second per worker against the bare
    physics bound for the same number of physics steps, and the speed-up from 1 to 2 workers.

    The same jobs (n_configs train configs x n_behaviors behaviors x 1 rollout each) run with 1
    and with 2 worker processes; the bound is mj_step in a tight loop on the same scenes for the
    same number of physics steps (settling included)."""
    from vglb.behaviors.base import behavior_names
    from vglb.labels.collect import _run
    from vglb.objects.catalogue import catalogue

    rng = np.random.default_rng(seed)
    configs = catalogue("grasp", "train")
    picks = [configs[int(i)] for i in rng.choice(len(configs), n_configs, replace=False)]
    names = behavior_names("grasp")
    names = [names[int(i)] for i in np.linspace(0, len(names) - 1, n_behaviors).astype(int)]
    jobs = [{"config": c.to_dict(), "behaviors": names, "repeats": 1, "source": "ground_truth", "observe": False,
             "extra_views": 0, "image_size": 128} for c in picks]

    def timed(workers: int):
        t0 = time.perf_counter()
        results = list(_run(jobs, "local", workers, None))
        wall = time.perf_counter() - t0
        pairs = [p for r in results for p in r["pairs"]]
        return wall, sum(p["rollouts"] for p in pairs), sum(p["physics_steps"] for p in pairs)

    timed(1)  # warm-up: asset cache, imports
    wall1, rollouts, phys = timed(1)
    wall2, _, _ = timed(2)
    # Bare bound on the same scenes: physics steps per second of mj_step alone.
    from vglb.tasks.tabletop import GraspEnv

    env = GraspEnv(split="train", render_views=False)
    bare_s, bare_steps = 0.0, 0
    per_config = phys // len(picks)
    for c in picks:
        env.reset(options={"config": c})
        t0 = time.perf_counter()
        mujoco.mj_step(env.model, env.data, per_config)
        bare_s += time.perf_counter() - t0
        bare_steps += per_config
    env.close()
    bare_rate = bare_steps / bare_s
    achieved = rollouts / wall1
    bound = bare_rate / (phys / rollouts)
    return {
        "rollouts_per_s_per_worker": achieved,
        "bare_bound_rollouts_per_s": bound,
        "bare_bound_ratio": achieved / bound,
        "speedup_2_workers": wall1 / wall2,
        "rollouts": rollouts,
        "physics_steps_per_rollout": phys / rollouts,
        "wall_1_worker_s": wall1,
        "wall_2_workers_s": wall2,
        "machine": _machine(),
    }
