"""Single-policy push baselines learned by imitating the push library (supplement E.4, E.5).

Both policies read the E.3 state vector and the goal and output a TCP step and a wrist yaw
(ACTION_DIM: [dx, dy, dz] / ACTION_SCALE, then cos 2y, sin 2y: a parallel gripper repeats
every 180 deg), tanh-squashed. The *expert* of a config is the library behavior trained on
the config's E.2 subset (vglb.behaviors.push_train); it labels every state with the step
and yaw it commands there.

Abstract 3D + Image (behavior cloning, E.4): successful expert demonstrations with a
128 x 128 RGB-D camera frame every IMAGE_EVERY control steps (the policy holds the last
frame in between); 4 conv layers, a spatial softmax (keypoints), an auxiliary head predicting
the object position from the keypoints, keypoints + state through 3 fully connected layers.
Loss 1.0 L2 + 0.1 L1 on the action + 0.1 L2 on the object position. Each demonstration
stores the frames of two cameras: the paper's front (0 deg) view and one random view inside
the training ranges, so single-view and multi-view training (Table 3) use the same demos.

Contextual 3D (DAgger, E.5): multi-view RGB-D observed once at the start, lifted to the 3D
grid and encoded by the push selector's 3D encoder (frozen: its code is the context), the
code concatenated with the state through an MLP 64/32. Each iteration rolls the current
policy out on `episodes` training configs (the expert's action executed with probability
beta = 0.5^iteration), the expert labels every visited state, and the policy is refit on all
labels so far. The labeller is the expert with its phase read off the state
(PushController.memoryless_act): the remembered phase of the running controller falls out of
step with the learner's states, and labels that are not a function of the state cannot be
imitated exactly (measured, neither labeller gave DAgger a policy that pushes: README).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from vglb.errors import VglbError
from vglb.paths import atomic_path, read_checkpoint

ACTION_SCALE = 0.2    # m: the largest TCP target offset per axis a learned policy commands (the expert's own lead reaches 17 cm in transit)
ACTION_DIM = 5
IMAGE_EVERY = 4       # control steps per camera frame
IMAGE_SIZE = 128      # E.4
DEMO_REPEAT = 2000    # rollout seeds of demonstrations: repeat indices no labels or evaluation use
POLICY_FORMAT, POLICY_VERSION = "vglb-push-policy", 1
VIEW_KINDS = ("front", "random")


# -- state, actions, experts --------------------------------------------------------------------

def policy_input(state) -> np.ndarray:
    from vglb.baselines.rl import state_vector

    return np.concatenate([state_vector(state), state.goal]).astype(np.float32)


STATE_IN = 21  # len(policy_input)


def expert_name(cfg) -> str:
    """The library behavior trained on the config's subset (the general one if none fits)."""
    from vglb.behaviors.push_train import SUBSETS, behavior_name

    for subset in (cfg.category, f"{cfg.category}_{int(round(cfg.yaw)) % 180}"):
        if subset in SUBSETS:
            return behavior_name(subset)
    return behavior_name("general")


def expert_label(expert, state, memoryless: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(the expert's pose action, its label in the policies' action space) at `state`;
    `memoryless`: the expert's phase read off the state (PushController.memoryless_act)."""
    pose = expert.memoryless_act(state) if memoryless else expert.act(state)
    step = np.clip((pose[:3] - state.gripper_pos) / ACTION_SCALE, -1, 1)
    y = np.deg2rad(2 * expert.wrist_yaw)
    return pose, np.concatenate([step, [np.cos(y), np.sin(y)]]).astype(np.float32)


def to_pose(action: np.ndarray, state) -> np.ndarray:
    """A policy output as the env's pose action."""
    from vglb.behaviors.push import wrist_quat

    a = np.asarray(action, float)
    target = state.gripper_pos + ACTION_SCALE * np.clip(a[:3], -1, 1)
    return np.concatenate([target, wrist_quat(np.degrees(np.arctan2(a[4], a[3])) / 2), [-1.0]])


def image_tensor(rgb, depth) -> torch.Tensor:
    """[..., H, W, 3] uint8 and [..., H, W] depth (m) -> [..., 4, H, W] float."""
    rgb = torch.as_tensor(np.asarray(rgb)).float() / 255.0
    d = torch.as_tensor(np.asarray(depth, np.float32)).clamp(0, 2.0).unsqueeze(-1) - 1.0
    return torch.cat([rgb, d], -1).movedim(-1, -3)


def run_episode(env, cfg, seed: int, expert, act=None, beta: float = 1.0, frame=None, memoryless: bool = False) -> dict:
    """One push episode. The expert labels every state; `act(state, t)` (a pose action) is
    executed instead of the expert's with probability 1 - beta; `frame(t)` is called at the
    camera steps. Returns inputs, labels, frames and success."""
    from vglb.behaviors.base import StateSource
    from vglb.behaviors.rollout import PERCEPTION_NOISE
    from vglb.tasks import MAX_EPISODE_STEPS

    rng = np.random.default_rng(seed)
    env.reset(seed=seed, options={"config": cfg})
    src = StateSource("ground_truth", noise=PERCEPTION_NOISE, noise_rng=np.random.default_rng(seed))
    state = src.reset(env)
    expert.reset(state)
    inputs, labels, frames, objects, info = [], [], [], [], {}
    for t in range(MAX_EPISODE_STEPS["push"]):
        if frame is not None and t % IMAGE_EVERY == 0:
            frames.append(frame(t))
            objects.append(state.object_pos.astype(np.float32))
        pose, label = expert_label(expert, state, memoryless)
        inputs.append(policy_input(state))
        labels.append(label)
        if act is not None and rng.random() >= beta:
            pose = act(state, t)
        _, _, terminated, _, info = env.step(pose)
        if terminated:
            break
        state = src.state(env)
    return {"inputs": np.stack(inputs), "labels": np.stack(labels), "frames": frames,
            "objects": np.stack(objects) if objects else None, "success": bool(info.get("is_success"))}


# -- networks ------------------------------------------------------------------------------------

class Normaliser(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))

    def fit(self, x: np.ndarray) -> "Normaliser":
        self.mean.copy_(torch.as_tensor(x.mean(0)))
        self.std.copy_(torch.as_tensor(x.std(0)).clamp_min(1e-3))
        return self

    def forward(self, x):
        return (x - self.mean) / self.std


class ImagePolicy(nn.Module):
    """Abstract 3D + Image: conv x 4 -> spatial softmax -> (object-position head) + state -> FC x 3."""

    def __init__(self, channels: int = 32, hidden: int = 256):
        super().__init__()
        c = channels
        self.conv = nn.Sequential(nn.Conv2d(4, c, 5, 2, 2), nn.ReLU(), nn.Conv2d(c, c, 3, 2, 1), nn.ReLU(),
                                  nn.Conv2d(c, c, 3, 2, 1), nn.ReLU(), nn.Conv2d(c, c, 3, 1, 1))
        self.aux = nn.Linear(2 * c, 3)
        self.norm = Normaliser(STATE_IN)
        self.mlp = nn.Sequential(nn.Linear(2 * c + STATE_IN, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, ACTION_DIM), nn.Tanh())

    def keypoints(self, images: torch.Tensor) -> torch.Tensor:
        """[B, 4, H, W] -> [B, 2C]: each channel's expected image position under its softmax."""
        h = self.conv(images)
        B, C, H, W = h.shape
        p = F.softmax(h.flatten(2), -1).view(B, C, H, W)
        ys, xs = torch.linspace(-1, 1, H), torch.linspace(-1, 1, W)
        return torch.cat([(p.sum(2) * xs).sum(-1), (p.sum(3) * ys).sum(-1)], 1)

    def forward(self, inputs: torch.Tensor, keypoints: torch.Tensor) -> torch.Tensor:
        return self.mlp(torch.cat([keypoints, self.norm(inputs)], 1))


class ContextPolicy(nn.Module):
    """Contextual 3D: [object code, state] -> MLP 64/32 -> action."""

    def __init__(self, code: int, hidden=(64, 32)):
        super().__init__()
        self.norm = Normaliser(STATE_IN)
        self.mlp = nn.Sequential(nn.Linear(code + STATE_IN, hidden[0]), nn.ReLU(), nn.Linear(hidden[0], hidden[1]),
                                 nn.ReLU(), nn.Linear(hidden[1], ACTION_DIM), nn.Tanh())

    def forward(self, inputs: torch.Tensor, code: torch.Tensor) -> torch.Tensor:
        return self.mlp(torch.cat([code, self.norm(inputs)], 1))


def action_loss(pred, target):
    return F.mse_loss(pred, target) + 0.1 * F.l1_loss(pred, target)


# -- behavior cloning from demonstrations -------------------------------------------------------------

def _demo_job(job: dict) -> dict:
    from vglb.behaviors.base import make_behavior
    from vglb.behaviors.rollout import rollout_seed
    from vglb.evaluation.evaluate import TRAINING_RANGES
    from vglb.labels.collect import cached_env
    from vglb.objects.catalogue import Config
    from vglb.sim.camera import paper_views, sample_views

    cfg = Config.from_dict(job["config"])
    env = cached_env("push", cfg.split, IMAGE_SIZE)
    views = [paper_views()[2], sample_views(np.random.default_rng([int(cfg.id, 16) % 2**32, 11]), 1,
                                            **TRAINING_RANGES)[0]]

    def frame(t):
        obs = env.observe_views(views, size=IMAGE_SIZE)
        return (np.stack([o["rgb"] for o in obs]),
                np.stack([np.round(o["depth"] * 1000).clip(0, 65535).astype(np.uint16) for o in obs]))

    tried = []
    for name in (expert_name(cfg), "p24_general"):
        for k in range(job["tries"]):
            seed = rollout_seed(cfg.id, name, DEMO_REPEAT + k)
            ep = run_episode(env, cfg, seed, make_behavior("push", name), frame=frame)
            tried.append(name)
            if ep["success"] and len(ep["inputs"]) % IMAGE_EVERY == 0:
                return {"config_id": cfg.id, "expert": name, "seed": seed, "tries": len(tried),
                        "inputs": ep["inputs"], "labels": ep["labels"], "objects": ep["objects"],
                        "rgb": np.stack([f[0] for f in ep["frames"]]), "depth_mm": np.stack([f[1] for f in ep["frames"]]),
                        "views": [v.to_dict() for v in views]}
    return {"config_id": cfg.id, "expert": None, "tries": len(tried)}


def collect_demos(out, configs: list, tries: int = 3, workers: int | None = None, progress: bool = True) -> dict:
    """One successful expert demonstration per config (front + one random view per frame),
    each in its own file OUT/<config id>.npz: run again to resume. Returns a summary."""
    from tqdm import tqdm

    from vglb.labels.collect import run_jobs

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    failed_file = out / "no_demo.json"
    failed = set(json.loads(failed_file.read_text())) if failed_file.exists() else set()
    jobs = [{"config": c.to_dict(), "tries": tries} for c in configs
            if not (out / f"{c.id}.npz").exists() and c.id not in failed]
    t0 = time.perf_counter()
    bar = tqdm(total=len(configs), initial=len(configs) - len(jobs), unit="demo", disable=not progress)
    for r in run_jobs(_demo_job, jobs, "local", workers):
        if r["expert"] is None:
            failed.add(r["config_id"])
            with atomic_path(failed_file) as tmp:
                Path(tmp).write_text(json.dumps(sorted(failed)))
        else:
            meta = {k: r[k] for k in ("config_id", "expert", "seed", "tries", "views")}
            with atomic_path(out / f"{r['config_id']}.npz") as tmp:
                with open(tmp, "wb") as f:
                    np.savez_compressed(f, inputs=r["inputs"], labels=r["labels"], objects=r["objects"], rgb=r["rgb"],
                                        depth_mm=r["depth_mm"], meta=json.dumps(meta))
        bar.update(1)
    bar.close()
    return {"demos": len(list(out.glob("*.npz"))), "no_demo": len(failed), "seconds": round(time.perf_counter() - t0, 1)}


def load_demos(directory, view: str):
    """Stacked demonstrations of one camera: inputs [N, T, 21], labels [N, T, 5], objects [N, F, 3]
    (the object's position at each frame), rgb [N, F, H, W, 3] uint8 and depth_mm [N, F, H, W]
    uint16 (kept so until a batch needs them), config_ids."""
    if view not in VIEW_KINDS:
        raise VglbError(f"unknown demo view {view!r}; choose one of: {', '.join(VIEW_KINDS)}")
    files = sorted(Path(directory).glob("*.npz"))
    if not files:
        raise VglbError(f"no demonstrations in {directory}; collect them with 'vglb demos --task push --out {directory}'")
    v = VIEW_KINDS.index(view)
    keys = {"inputs": [], "labels": [], "objects": [], "rgb": [], "depth_mm": [], "config_ids": []}
    for f in files:
        with np.load(f) as z:
            for k in ("inputs", "labels", "objects"):
                keys[k].append(z[k])
            keys["rgb"].append(z["rgb"][:, v])
            keys["depth_mm"].append(z["depth_mm"][:, v])
            keys["config_ids"].append(json.loads(str(z["meta"]))["config_id"])
    lengths = {len(x) for x in keys["inputs"]}
    if len(lengths) != 1:
        raise VglbError(f"{directory}: demonstrations of different lengths {sorted(lengths)}")
    return {k: (np.stack(v_) if k != "config_ids" else v_) for k, v_ in keys.items()}


def train_bc(demos_dir, out, view: str = "front", epochs: int = 8, batch: int = 32, lr: float = 1e-3,
             seed: int = 0, val_fraction: float = 0.1, max_demos: int | None = None, log=print) -> dict:
    """Behavior cloning of Abstract 3D + Image on the demos of one camera kind; best validation epoch kept."""
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    d = load_demos(demos_dir, view)
    n = len(d["inputs"]) if max_demos is None else min(max_demos, len(d["inputs"]))
    order = rng.permutation(len(d["inputs"]))[:n]
    n_val = max(1, int(round(n * val_fraction))) if n >= 4 else 0
    val, train = order[:n_val], order[n_val:]
    model = ImagePolicy()
    model.norm.fit(d["inputs"][train].reshape(-1, STATE_IN))
    obj_norm = Normaliser(3).fit(d["objects"][train].reshape(-1, 3))
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    n_frames = d["rgb"].shape[1]
    frames = [(i, k) for i in train for k in range(n_frames)]

    def batch_loss(items):
        i, k = np.array([x[0] for x in items]), np.array([x[1] for x in items])
        img = image_tensor(d["rgb"][i, k], d["depth_mm"][i, k].astype(np.float32) / 1000)
        kp = model.keypoints(img)
        steps = (k[:, None] * IMAGE_EVERY + np.arange(IMAGE_EVERY)[None]).reshape(-1)
        rows = np.repeat(i, IMAGE_EVERY)
        pred = model(torch.as_tensor(d["inputs"][rows, steps]), kp.repeat_interleave(IMAGE_EVERY, 0))
        a = action_loss(pred, torch.as_tensor(d["labels"][rows, steps]))
        aux = F.mse_loss(model.aux(kp), obj_norm(torch.as_tensor(d["objects"][i, k])))
        return a + 0.1 * aux, a, aux

    history, best, best_state, t0 = [], None, None, time.process_time()
    for epoch in range(epochs):
        model.train()
        perm = rng.permutation(len(frames))
        losses = []
        for b in range(0, len(perm), batch):
            loss, _, _ = batch_loss([frames[j] for j in perm[b:b + batch]])
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        model.eval()
        with torch.no_grad():
            vf = [(i, k) for i in val for k in range(n_frames)]
            vl = [float(batch_loss(vf[b:b + 64])[1]) for b in range(0, len(vf), 64)] if vf else [np.mean(losses)]
        history.append({"epoch": epoch, "train_loss": round(float(np.mean(losses)), 5),
                        "val_action_loss": round(float(np.mean(vl)), 5), "cpu_seconds": round(time.process_time() - t0, 1)})
        log(json.dumps(history[-1]))
        if best is None or history[-1]["val_action_loss"] < best:
            best, best_state = history[-1]["val_action_loss"], {k: v.clone() for k, v in model.state_dict().items()}
    model.load_state_dict(best_state)
    args = {"demos": str(demos_dir), "view": view, "epochs": epochs, "batch": batch, "lr": lr, "seed": seed,
            "train_demos": len(train), "val_demos": len(val), "cpu_seconds": round(time.process_time() - t0, 1)}
    save_policy(out, "image", model, args, history)
    return {"model": model, "history": history, **args}


# -- DAgger ----------------------------------------------------------------------------------------

def _context(env, selector, views) -> torch.Tensor:
    from vglb.selector.model import views_sample

    sample = views_sample(env.observe_views(views), goal=env.goal)
    with torch.no_grad():
        return selector.codes([sample])[0]


def train_dagger(selector_path, out, configs: list, iterations: int = 20, episodes: int = 15, steps_per_iter: int = 300,
                 batch: int = 256, lr: float = 1e-3, n_views: int = 3, seed: int = 0, log=print) -> dict:
    """Contextual 3D by DAgger on `configs` (training configs), the push selector's encoder frozen."""
    from vglb.behaviors.base import make_behavior
    from vglb.behaviors.rollout import rollout_seed
    from vglb.evaluation.evaluate import TRAINING_RANGES
    from vglb.labels.collect import cached_env
    from vglb.selector.train import load_checkpoint
    from vglb.sim.camera import sample_views

    if iterations < 1 or episodes < 1:
        raise VglbError("--iterations and --episodes must be >= 1")
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(seed)
    selector, payload = load_checkpoint(selector_path, task="push")
    model = ContextPolicy(selector.cfg.code)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    env = cached_env("push", configs[0].split, IMAGE_SIZE)
    X, C, Y, history, t0 = [], [], [], [], time.process_time()
    for it in range(iterations):
        beta = 0.5 ** it
        model.eval()
        hits = []
        for e in range(episodes):
            cfg = configs[int(rng.integers(len(configs)))]
            views = sample_views(rng, n_views, **TRAINING_RANGES)
            env.reset(seed=0, options={"config": cfg})
            code = _context(env, selector, views)

            def act(state, t, code=code):
                with torch.no_grad():
                    a = model(torch.as_tensor(policy_input(state))[None], code[None])[0].numpy()
                return to_pose(a, state)

            ep = run_episode(env, cfg, rollout_seed(cfg.id, "dagger", it * 1000 + e), make_behavior("push", expert_name(cfg)),
                             act=act, beta=beta, memoryless=True)
            X.append(ep["inputs"])
            Y.append(ep["labels"])
            C.append(np.repeat(code.numpy()[None], len(ep["inputs"]), 0))
            hits.append(ep["success"])
        x, c, y = (torch.as_tensor(np.concatenate(a)) for a in (X, C, Y))
        if it == 0:
            model.norm.fit(x.numpy())
        model.train()
        losses = []
        for _ in range(steps_per_iter):
            j = torch.as_tensor(rng.integers(len(x), size=min(batch, len(x))))
            loss = action_loss(model(x[j], c[j]), y[j])
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
        history.append({"iteration": it, "beta": beta, "rollout_success": round(float(np.mean(hits)), 4),
                        "labels": len(x), "loss_first": round(losses[0], 5), "loss_last": round(float(np.mean(losses[-20:])), 5),
                        "cpu_seconds": round(time.process_time() - t0, 1)})
        log(json.dumps(history[-1]))
    args = {"selector": str(selector_path), "iterations": iterations, "episodes": episodes,
            "steps_per_iter": steps_per_iter, "batch": batch, "lr": lr, "n_views": n_views, "seed": seed,
            "configs": len(configs), "cpu_seconds": round(time.process_time() - t0, 1)}
    save_policy(out, "context", model, args, history, selector=payload)
    return {"model": model, "history": history, **args}


# -- checkpoints and the policies as behaviors --------------------------------------------------------------

def save_policy(out, kind: str, model: nn.Module, args: dict, history: list, selector: dict | None = None) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    payload = {"format": POLICY_FORMAT, "version": POLICY_VERSION, "kind": kind, "state_dict": model.state_dict(),
               "train_args": args, "history": history, "selector": selector}
    with atomic_path(out) as tmp:
        torch.save(payload, tmp)
    return out


def load_policy(path) -> tuple:
    """(policy, its selector or None, payload) from a checkpoint of train_bc / train_dagger."""
    from vglb.selector.train import selector_from_payload

    path = Path(path)
    payload = read_checkpoint(path, "vglb push policy")
    if not isinstance(payload, dict) or payload.get("format") != POLICY_FORMAT:
        raise VglbError(f"{path} is not a vglb push policy checkpoint")
    selector = None
    if payload["kind"] == "context":
        selector = selector_from_payload(payload["selector"], path, task="push")[0]
        model = ContextPolicy(selector.cfg.code)
    else:
        model = ImagePolicy()
    model.load_state_dict(payload["state_dict"])
    model.eval()
    return model, selector, payload


class PolicyBehavior:
    """A learned push policy run like a library behavior. It sees what its kind sees: image
    policies a frame of `views[0]` every IMAGE_EVERY steps, context policies all `views` once."""

    task = "push"

    def __init__(self, loaded: tuple, env, views, name: str = "policy"):
        self.model, self.selector, payload = loaded
        self.kind, self.env, self.views, self.name = payload["kind"], env, list(views), name

    def params(self) -> dict:
        return {"kind": self.kind}

    def reset(self, state) -> None:
        self.t, self.feature = 0, None
        if self.kind == "context":
            self.feature = _context(self.env, self.selector, self.views)[None]

    def act(self, state) -> np.ndarray:
        with torch.no_grad():
            if self.kind == "image" and self.t % IMAGE_EVERY == 0:
                o = self.env.observe_views(self.views[:1], size=IMAGE_SIZE)[0]
                self.feature = self.model.keypoints(image_tensor(o["rgb"], o["depth"])[None])
            a = self.model(torch.as_tensor(policy_input(state))[None], self.feature)[0].numpy()
        self.t += 1
        return to_pose(a, state)
