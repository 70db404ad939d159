"""The imitation learners' networks, their checkpoints, and a trained one run as a VisualPolicy.

Abstract 3D + Image (E.4, "image" kind): a 128 x 128 RGB-D camera frame every IMAGE_EVERY
control steps (the policy holds the last frame in between); 4 conv layers, a spatial softmax
(keypoints), an auxiliary head predicting the object position from the keypoints, keypoints +
state through 3 fully connected layers. Contextual 3D (E.5, "context" kind): multi-view RGB-D
observed once at the start, encoded by a push selector's frozen 3D encoder (its code is the
context), code + state through an MLP (E.5's 64/32 unless told). Either has the paper's head
(`head="paper"`: one action) or a phased one (`"phased"`: the logits of the expert's phase,
vglb.baselines.experts.PHASES, and an action for each; it acts with the likeliest phase's),
which does not average the actions of phases that meet at the same state (the experts are
phase machines whose action jumps there).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from vglb.baselines.experts import (ACTION_DIM, ACTION_SCALE, IMAGE_EVERY, PHASES, STATE_IN, policy_input, to_pose,
                                    visible_input)
from vglb.behaviors.base import VisualPolicy
from vglb.errors import VglbError
from vglb.paths import read_checkpoint, write_checkpoint
from vglb.selector.model import views_sample
from vglb.selector.checkpoint import selector_from_payload
from vglb.settings import HEADS

IMAGE_SIZE = 128      # E.4
POLICY_FORMAT, POLICY_VERSION = "vglb-push-policy", 3  # 2: whole wrist yaw, 0.25 m steps; 3: push-frame inputs and actions


def image_tensor(rgb, depth) -> torch.Tensor:
    """[..., H, W, 3] uint8 and [..., H, W] depth (m) -> [..., 4, H, W] float."""
    rgb = torch.as_tensor(np.asarray(rgb)).float() / 255.0
    d = torch.as_tensor(np.asarray(depth, np.float32)).clamp(0, 2.0).unsqueeze(-1) - 1.0
    return torch.cat([rgb, d], -1).movedim(-1, -3)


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


class _Head(nn.Module):
    """What both policies share: [feature, normalised state] through `mlp`, read by the
    paper's head (one tanh action) or the phased one."""

    def _head(self, head: str, layers: list, width: int) -> None:
        """Set `head`, the state normaliser and `mlp`: `layers` then the head's output layer."""
        if head not in HEADS:
            raise VglbError(f"unknown policy head {head!r}; choose one of: {', '.join(HEADS)}")
        self.head = head
        self.norm = Normaliser(STATE_IN)
        out = ACTION_DIM if head == "paper" else len(PHASES) * (1 + ACTION_DIM)
        self.mlp = nn.Sequential(*layers, nn.Linear(width, out), *([nn.Tanh()] if head == "paper" else []))

    def outputs(self, inputs: torch.Tensor, feature: torch.Tensor):
        """Phased head: (phase logits [B, P], each phase's action [B, P, ACTION_DIM])."""
        h = self.mlp(torch.cat([feature, self.norm(inputs)], 1))
        P = len(PHASES)
        return h[:, :P], torch.tanh(h[:, P:]).view(-1, P, ACTION_DIM)

    def forward(self, inputs: torch.Tensor, feature: torch.Tensor) -> torch.Tensor:
        if self.head == "paper":
            return self.mlp(torch.cat([feature, self.norm(inputs)], 1))
        return _acted(*self.outputs(inputs, feature))


class ImagePolicy(_Head):
    """Abstract 3D + Image: conv x 4 -> spatial softmax -> (object-position head) + state -> FC x 3."""

    def __init__(self, channels: int = 32, hidden: int = 256, head: str = "paper"):
        super().__init__()
        c = channels
        self.conv = nn.Sequential(nn.Conv2d(4, c, 5, 2, 2), nn.ReLU(), nn.Conv2d(c, c, 3, 2, 1), nn.ReLU(),
                                  nn.Conv2d(c, c, 3, 2, 1), nn.ReLU(), nn.Conv2d(c, c, 3, 1, 1))
        self.aux = nn.Linear(2 * c, 3)
        self._head(head, [nn.Linear(2 * c + STATE_IN, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU()], hidden)

    def keypoints(self, images: torch.Tensor) -> torch.Tensor:
        """[B, 4, H, W] -> [B, 2C]: each channel's expected image position under its softmax."""
        h = self.conv(images)
        B, C, H, W = h.shape
        p = F.softmax(h.flatten(2), -1).view(B, C, H, W)
        ys, xs = torch.linspace(-1, 1, H, device=h.device), torch.linspace(-1, 1, W, device=h.device)
        return torch.cat([(p.sum(2) * xs).sum(-1), (p.sum(3) * ys).sum(-1)], 1)


MAX_WIDTH = 4096  # a hidden layer's width (E.5's are 64 and 32)


class ContextPolicy(_Head):
    """Contextual 3D: [object code, state] -> MLP (E.5's 64/32) -> the paper's or the phased head."""

    def __init__(self, code: int, hidden=(64, 32), head: str = "paper"):
        super().__init__()
        self._head(head, [nn.Linear(code + STATE_IN, hidden[0]), nn.ReLU(), nn.Linear(hidden[0], hidden[1]), nn.ReLU()],
                   hidden[1])


def _acted(logits: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """The action of the likeliest phase."""
    return actions[torch.arange(len(actions)), logits.argmax(1)]


def action_loss(pred, target):
    return F.mse_loss(pred, target) + 0.1 * F.l1_loss(pred, target)


def fit_loss(model, inputs, feature, labels, phases=None):
    """(the loss to train on, the loss of the action the policy takes). Paper head: the action
    loss. Phased: the phase's cross-entropy plus the action loss of the labelled phase's action."""
    if model.head == "paper":
        acted = model(inputs, feature)
        fit = action_loss(acted, labels)
    else:
        logits, actions = model.outputs(inputs, feature)
        fit = action_loss(actions[torch.arange(len(phases)), phases], labels) + F.cross_entropy(logits, phases)
        acted = _acted(logits, actions)
    return fit, action_loss(acted.detach(), labels)


def context_code(selector, views: list[dict], goal) -> torch.Tensor:
    """The frozen selector's object code of one observation (the Contextual 3D policy's context)."""
    with torch.no_grad():
        return selector.codes([views_sample(views, goal=goal)])[0]


def save_policy(out, kind: str, model: nn.Module, args: dict, history: list, selector: dict | None = None) -> Path:
    out = Path(out)
    write_checkpoint(out, {"format": POLICY_FORMAT, "version": POLICY_VERSION, "kind": kind,
                           "state_dict": model.state_dict(), "train_args": args, "history": history,
                           "selector": selector})
    return out


def load_policy(path, payload: dict | None = None) -> tuple:
    """(policy, its selector or None, payload) from a checkpoint of train_bc / train_dagger
    (`payload`: its content, if already read with read_checkpoint)."""
    path = Path(path)
    payload = read_checkpoint(path, "vglb push policy") if payload is None else payload
    if not isinstance(payload, dict) or payload.get("format") != POLICY_FORMAT:
        raise VglbError(f"{path} is not a vglb push policy checkpoint")
    if payload.get("version") != POLICY_VERSION:
        raise VglbError(f"{path} is a version {payload.get('version')} push policy; this vglb reads version "
                        f"{POLICY_VERSION} (its inputs or action space changed): train it again with 'vglb train-policy'")
    try:  # a file that says it is a push policy but is not one: one line, never a traceback
        selector = None
        if payload["kind"] == "context":
            selector = selector_from_payload(payload["selector"], path, task="push")[0]
            args = payload["train_args"]
            hidden = tuple(int(w) for w in args.get("hidden", (64, 32)))
            if len(hidden) != 2 or not all(1 <= w <= MAX_WIDTH for w in hidden):
                raise ValueError(f"layer widths {hidden}")
            model = ContextPolicy(selector.cfg.code, hidden=hidden, head=args.get("head", "paper"))
        else:
            model = ImagePolicy(head=payload["train_args"].get("head", "paper"))
        model.load_state_dict(payload["state_dict"])
    except (KeyError, TypeError, ValueError, AttributeError, RuntimeError) as err:
        why = (str(err).strip().splitlines() or [type(err).__name__])[0][:160]
        raise VglbError(f"{path} is not a valid vglb push policy ({type(err).__name__}: {why})") from err
    model.eval()
    return model, selector, payload


class ImitationPolicy(VisualPolicy):
    """A learned push policy, seeing what its kind sees: image policies a frame of the first
    camera every IMAGE_EVERY steps, context policies all cameras once, at the start."""

    task = "push"

    def __init__(self, loaded: tuple, name: str = "policy"):
        self.model, self.selector, payload = loaded
        self.kind, self.name = payload["kind"], name
        self.scale = payload["train_args"].get("action_scale", ACTION_SCALE)  # m per unit of its step
        self.state_kind = payload["train_args"].get("state", "full")  # what of the state it was trained to read

    def params(self) -> dict:
        return {"kind": self.kind}

    def reset(self, state, cameras) -> None:
        self.t, self.feature = 0, None
        if self.kind == "context":
            self.feature = context_code(self.selector, cameras(), state.goal)[None]

    def act(self, state, cameras) -> np.ndarray:
        with torch.no_grad():
            if self.kind == "image" and self.t % IMAGE_EVERY == 0:
                o = cameras(IMAGE_SIZE, 1)[0]
                self.feature = self.model.keypoints(image_tensor(o["rgb"], o["depth"])[None])
            x = visible_input(policy_input(state), self.state_kind)
            a = self.model(torch.as_tensor(x)[None], self.feature)[0].numpy()
        self.t += 1
        return to_pose(a, state, self.scale)
