"""Contextual 3D by DAgger (supplement E.5).

Each iteration rolls the current policy out on `episodes` training configs (the expert's
action executed with probability beta = 0.5^iteration), the expert labels every visited
state, and the policy is refit on all labels so far. The labeller is the expert with its
phase read off the state (PushController.memoryless_act): the remembered phase of the running
controller falls out of step with the learner's states, and labels that are not a function
of the state cannot be imitated exactly (measured, neither labeller gave DAgger a policy that
pushes: docs/push.md).
"""
from __future__ import annotations

import json
import time

import numpy as np
import torch

from vglb.baselines.experts import MEMORYLESS_SCALE, expert_name, policy_input, run_episode, to_pose
from vglb.baselines.policies import IMAGE_SIZE, ContextPolicy, context_code, fit_loss, save_policy
from vglb.behaviors.base import make_behavior
from vglb.behaviors.rollout import rollout_seed
from vglb.errors import VglbError
from vglb.perception.views import TRAINING_RANGES, sample_views
from vglb.selector.checkpoint import load_checkpoint
from vglb.tasks import cached_env


def train_dagger(selector_path, out, configs: list, iterations: int = 20, episodes: int = 15, steps_per_iter: int = 300,
                 batch: int = 256, lr: float = 1e-3, n_views: int = 3, seed: int = 0, head: str = "paper",
                 mix: float = 0.5, hidden=(64, 32), log=print) -> dict:
    """Contextual 3D by DAgger on `configs` (training configs), the push selector's encoder
    frozen, with the paper's or the phased head (the phases memoryless_act reads off the state),
    an MLP of `hidden` widths (E.5's 64/32), the expert acting with probability mix^iteration."""
    if iterations < 1 or episodes < 1:
        raise VglbError("--iterations and --episodes must be >= 1")
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    selector, payload = load_checkpoint(selector_path, task="push")
    model = ContextPolicy(selector.cfg.code, hidden=tuple(hidden), head=head)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    env = cached_env("push", configs[0].split, IMAGE_SIZE)
    X, C, Y, PH, history, t0 = [], [], [], [], [], time.process_time()
    for it in range(iterations):
        beta = mix ** it
        model.eval()
        hits = []
        for e in range(episodes):
            cfg = configs[int(rng.integers(len(configs)))]
            views = sample_views(rng, n_views, **TRAINING_RANGES)
            env.reset(seed=0, options={"config": cfg})
            code = context_code(selector, env.observe_views(views), env.goal)

            def act(state, t, code=code):
                with torch.no_grad():
                    a = model(torch.as_tensor(policy_input(state))[None], code[None])[0].numpy()
                return to_pose(a, state, MEMORYLESS_SCALE)

            ep = run_episode(env, cfg, rollout_seed(cfg.id, "dagger", it * 1000 + e), make_behavior("push", expert_name(cfg)),
                             act=act, beta=beta, memoryless=True)
            X.append(ep["inputs"])
            Y.append(ep["labels"])
            PH.append(ep["phases"])
            C.append(np.repeat(code.numpy()[None], len(ep["inputs"]), 0))
            hits.append(ep["success"])
        x, c, y = (torch.as_tensor(np.concatenate(a)) for a in (X, C, Y))
        ph = torch.as_tensor(np.concatenate(PH), dtype=torch.long)
        if it == 0:
            model.norm.fit(x.numpy())
        model.train()
        losses = []
        for _ in range(steps_per_iter):
            j = torch.as_tensor(rng.integers(len(x), size=min(batch, len(x))))
            loss = fit_loss(model, x[j], c[j], y[j], ph[j])[0]
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        history.append({"iteration": it, "beta": beta, "rollout_success": round(float(np.mean(hits)), 4),
                        "labels": len(x), "loss_first": round(losses[0], 5), "loss_last": round(float(np.mean(losses[-20:])), 5),
                        "cpu_seconds": round(time.process_time() - t0, 1)})
        log(json.dumps(history[-1]))
    args = {"selector": str(selector_path), "head": head, "mix": mix, "hidden": list(hidden), "iterations": iterations,
            "episodes": episodes, "steps_per_iter": steps_per_iter, "batch": batch, "lr": lr, "n_views": n_views, "seed": seed,
            "configs": len(configs), "action_scale": MEMORYLESS_SCALE, "cpu_seconds": round(time.process_time() - t0, 1)}
    save_policy(out, "context", model, args, history, selector=payload)
    return {"model": model, "history": history, **args}
