"""`vglb bench ...`: timings, compared as ratios within one run (never asserted in tests)."""
from __future__ import annotations

import platform
import time

import mujoco
import numpy as np

from vglb.behaviors.base import behavior_names, make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.labels.collect import label_config
from vglb.objects.catalogue import catalogue, get_config
from vglb.perception.views import paper_views
from vglb.selector.model import PRESETS, build_selector, preset, views_sample
from vglb.sim import scene
from vglb.tasks import cached_env, make_env
from vglb.tasks.tabletop import GraspEnv
from vglb.world import WORLD_VERSION


def bench_sim(control_steps: int = 2000, render_repeats: int = 30, seed: int = 0) -> dict:
    """Bare physics vs env control steps on the same grasp scene, and 5-view render time."""
    cfg = get_config("grasp", "train", 0)
    env = make_env("grasp", split="train", render_views=False)
    rng = np.random.default_rng(seed)
    episode = 150
    env_s = bare_s = 0.0
    ratios = []  # per episode: robust to the load changes of a shared machine
    n_episodes = max(1, control_steps // episode)
    for _ in range(n_episodes):
        env.reset(options={"config": cfg})
        bare = mujoco.MjData(env.model)
        mujoco.mj_copyData(bare, env.model, env.data)
        # Smooth random actions that sweep the arm through the workspace.
        actions = np.clip(np.cumsum(rng.normal(0, 0.3, (episode, 4)), 0) * 0.1, -1, 1)
        ctrls, episode_env_s = [], 0.0
        for a in actions:
            t0 = time.perf_counter()
            env.step(a)
            episode_env_s += time.perf_counter() - t0
            ctrls.append(env.data.ctrl.copy())
        # Bare bound, right after each episode (so both see the same machine load): the same
        # physics, from the same start state with the same servo commands, stepped by
        # mj_step in a tight loop. The difference is exactly the env's own work.
        t0 = time.perf_counter()
        for c in ctrls:
            bare.ctrl[:] = c
            mujoco.mj_step(env.model, bare, scene.SUBSTEPS)
        episode_bare_s = time.perf_counter() - t0
        env_s, bare_s = env_s + episode_env_s, bare_s + episode_bare_s
        ratios.append(episode_env_s / episode_bare_s)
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
        "overhead": float(np.median(ratios)),  # median over episodes of env time / bare time
        "overhead_total": env_s / bare_s,
        "render_5views_ms": render_ms,
        "image_size": 128,
        "control_steps": n_control,
        "substeps": scene.SUBSTEPS,
        "machine": _machine(),
        "mujoco": mujoco.__version__,
        "world": WORLD_VERSION,
    }


def _machine() -> str:
    import os

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{platform.machine()}, {cores} cores"


def bench_collect(n_configs: int = 12, n_behaviors: int = 10, seed: int = 0) -> dict:
    """Label-collection throughput: grasp rollouts per second per worker against the bare
    physics bound for the same physics steps, and the speed-up from 1 to 2 workers.

    Early end: the same rollouts run to the end of their budget and ended early once they can
    no longer succeed (what `vglb collect` does), side by side, with their labels compared.

    Per worker: n_configs train configs x n_behaviors behaviors, one rollout each, in this
    process, every servo command recorded; the bound replays those commands from the same
    start states with mj_step in a tight loop (the same physics, nothing else), and charges
    the settling steps at the same rate. Speed-up: the same rollouts through a pool of 1 and
    of 2 spawned workers, each warmed up (env built) before the clock starts."""
    import multiprocessing as mp

    rng = np.random.default_rng(seed)
    configs = catalogue("grasp", "train")
    picks = [configs[int(i)] for i in rng.choice(len(configs), n_configs, replace=False)]
    names = behavior_names("grasp")
    names = [names[int(i)] for i in np.linspace(0, len(names) - 1, n_behaviors).astype(int)]

    class Recording(GraspEnv):
        def reset(self, **kw):
            out = super().reset(**kw)
            start = mujoco.MjData(self.model)
            mujoco.mj_copyData(start, self.model, self.data)
            self.episodes.append((self.model, start, []))
            return out

        def step(self, action):
            out = super().step(action)
            self.episodes[-1][2].append(self.data.ctrl.copy())
            return out

    env = Recording(split="train", control="pose", render_views=False)
    env.episodes = []
    run_rollout(env, make_behavior("grasp", names[0]), picks[0], 0)  # warm-up
    env.episodes = []
    t0 = time.perf_counter()
    phys = 0
    for c in picks:
        for n in names:
            phys += run_rollout(env, make_behavior("grasp", n), c, rollout_seed(c.id, n, 0)).physics_steps
    wall = time.perf_counter() - t0
    rollouts = len(picks) * len(names)
    bare_s, bare_steps = 0.0, 0
    for model, data, ctrls in env.episodes:
        t0 = time.perf_counter()
        for c in ctrls:
            data.ctrl[:] = c
            mujoco.mj_step(model, data, scene.SUBSTEPS)
        bare_s += time.perf_counter() - t0
        bare_steps += len(ctrls) * scene.SUBSTEPS
    env.close()
    bound = (bare_steps / bare_s) / (phys / rollouts)
    achieved = rollouts / wall

    # Early end against full length: the same rollouts in this process, labels compared.
    cached_env("grasp", "train", 128)  # built before either clock starts
    modes = {}
    for early in (False, True):
        t0 = time.perf_counter()
        out = [label_config({"config": c.to_dict(), "behaviors": names, "repeats": 1, "source": "ground_truth",
                             "observe": False, "extra_views": 0, "image_size": 128, "early_end": early})
               for c in picks]
        modes[early] = (time.perf_counter() - t0, [(p["successes"], p["reasons"]) for r in out for p in r["pairs"]])
    # One job per (config, behavior): small jobs keep two workers evenly loaded to the end.
    jobs = [{"config": c.to_dict(), "behaviors": [n], "repeats": 1, "source": "ground_truth", "observe": False,
             "extra_views": 0, "image_size": 128} for c in picks for n in names]
    walls = {}
    for workers in (1, 2):
        with mp.get_context("spawn").Pool(workers, initializer=_warm_worker) as pool:
            pool.map(_noop, range(workers))  # wait until every worker is up and warm
            t0 = time.perf_counter()
            pool.map(label_config, jobs, chunksize=1)
            walls[workers] = time.perf_counter() - t0
    return {
        "rollouts_per_s_per_worker": achieved,
        "bare_bound_rollouts_per_s": bound,
        "bare_bound_ratio": achieved / bound,
        "speedup_2_workers": walls[1] / walls[2],
        "speedup_vs_full_length": modes[False][0] / modes[True][0],
        "early_end_labels_equal": modes[False][1] == modes[True][1],
        "rollouts": rollouts,
        "physics_steps_per_rollout": phys / rollouts,
        "wall_pool_1_worker_s": walls[1],
        "wall_pool_2_workers_s": walls[2],
        "machine": _machine(),
        "world": WORLD_VERSION,
    }


def _warm_worker() -> None:
    cached_env("grasp", "train", 128)


def _noop(_) -> None:
    time.sleep(0.2)


def bench_selector(n_objects: int = 8, batch: int = 8, steps: int = 5, decisions: int = 10, seed: int = 0) -> dict:
    """Selector speed on this CPU, for our default configuration, the original's sizes and the
    2D baseline:
    training steps per second (batch of `batch` objects, 5 views each, random labels: the
    cost does not depend on them) and milliseconds per decision (5 views in, behavior out,
    the object box estimated from the views included)."""
    import torch
    import torch.nn.functional as F

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    configs = catalogue("grasp", "test")
    env = make_env("grasp", split="test", render_views=False)
    samples = []
    for i in rng.choice(len(configs), n_objects, replace=False):
        env.reset(options={"config": configs[int(i)]})
        obs = env.observe_views(paper_views())
        samples.append(views_sample(obs))
    env.close()
    n_behaviors = len(behavior_names("grasp"))
    out = {"batch": batch, "views": 5, "threads": torch.get_num_threads(), "machine": _machine()}
    variants = {name: preset(name, n_behaviors) for name in PRESETS}
    variants["2d_baseline"] = preset("default", n_behaviors, encoder="2d")
    for name, cfg in variants.items():
        model = build_selector(cfg)
        opt = torch.optim.Adam(model.parameters(), lr=1e-3)
        target = torch.randint(0, 2, (batch, n_behaviors)).float()

        def train_step():
            loss = F.binary_cross_entropy_with_logits(model([samples[j % len(samples)] for j in range(batch)]), target)
            opt.zero_grad()
            loss.backward()
            opt.step()

        model.train()
        train_step()  # warm-up
        t0 = time.perf_counter()
        for _ in range(steps):
            train_step()
        train_s = (time.perf_counter() - t0) / steps
        model.eval()
        with torch.no_grad():
            model([samples[0]])
            t0 = time.perf_counter()
            for k in range(decisions):
                int(model([samples[k % len(samples)]]).argmax())
            decide_s = (time.perf_counter() - t0) / decisions
        out[name] = {"train_steps_per_s": 1.0 / train_s, "decision_ms": decide_s * 1e3,
                     "parameters": int(sum(p.numel() for p in model.parameters())),
                     "config": {k: v for k, v in model.cfg.to_dict().items() if k != "n_behaviors"}}
    return out


def bench_timestep(n_configs: int = 12, n_behaviors: int = 10, seed: int = 0) -> dict:
    """Whether the physics step is fine enough (not a timing): the same seeded rollouts, one per
    (config, behavior), at scene.TIMESTEP and at half of it (twice the substeps, the same 25 Hz
    control), and the fraction of outcomes that change; grasp and push, train configs."""
    out = {"timestep_s": scene.TIMESTEP, "substeps": scene.SUBSTEPS, "half_timestep_s": scene.TIMESTEP / 2,
           "target_changed_at_most": 0.05}
    rng = np.random.default_rng(seed)
    for task in ("grasp", "push"):
        configs = catalogue(task, "train")
        picks = [configs[int(i)] for i in rng.choice(len(configs), n_configs, replace=False)]
        names = behavior_names(task)
        names = [names[int(i)] for i in np.linspace(0, len(names) - 1, n_behaviors).astype(int)]
        runs = {}
        for ts in (scene.TIMESTEP, scene.TIMESTEP / 2):
            env = make_env(task, split="train", control="pose", render_views=False, timestep=ts)
            runs[ts] = [run_rollout(env, make_behavior(task, n), c, rollout_seed(c.id, n, 0)).success
                        for c in picks for n in names]
            env.close()
        full, half = np.array(runs[scene.TIMESTEP]), np.array(runs[scene.TIMESTEP / 2])
        out[task] = {"rollouts": int(len(full)), "changed_fraction": float(np.mean(full != half)),
                     "success_rate": float(full.mean()), "success_rate_half_timestep": float(half.mean())}
    return out


# (train config index, pour behavior) pairs of `vglb bench transport`: a granular and a
# free-flowing portion, each poured by a behavior that transfers it (tests/test_transport.py).
TRANSPORT_BENCH = ((57, "t18_pour_rim_left"), (100, "t19_pour_rim_front-left"))


def bench_transport(repeats: int = 2) -> dict:
    """Physics cost of the particles: the same pour rollout (config, behavior, seed) with its
    portion and with the container empty, wall time and physics steps per second, and the
    reset's settling alone; the ratio is what the particles cost."""
    from vglb.tasks.transport import TransportEnv

    configs = catalogue("transport", "train")
    out = {"machine": _machine()}
    envs = {True: TransportEnv(split="train", control="pose", render_views=False),
            False: TransportEnv(split="train", control="pose", render_views=False, particles=False)}
    for index, name in TRANSPORT_BENCH:
        cfg = configs[index]
        times, rates = {}, {}
        for with_particles, env in envs.items():
            best = None
            for _ in range(repeats):
                t0 = time.perf_counter()
                r = run_rollout(env, make_behavior("transport", name), cfg, seed=0)
                dt = time.perf_counter() - t0
                best = dt if best is None or dt < best else best
            times[with_particles], rates[with_particles] = best, r.physics_steps / best
            if with_particles:
                out[f"{cfg.ingredient}_particles"] = cfg.portion().count
                out[f"{cfg.ingredient}_transferred"] = r.transferred
        out[f"{cfg.ingredient}_rollout_s"] = times[True]
        out[f"{cfg.ingredient}_empty_rollout_s"] = times[False]
        out[f"{cfg.ingredient}_cost_ratio"] = times[True] / times[False]
        out[f"{cfg.ingredient}_steps_per_s"] = rates[True]
        out[f"{cfg.ingredient}_empty_steps_per_s"] = rates[False]
    return out
