"""The push library as the imitation learners' expert (supplement E.4, E.5), and the action space
they share.

Both policies read the experts' inputs in the push's frame (policy_input) and output a TCP step
and a wrist yaw in that frame (ACTION_DIM: [along, across, dz] / ACTION_SCALE, then cos y, sin y
of the yaw from the push direction), tanh-squashed. The yaw is
whole, not modulo the parallel gripper's 180 deg: a wrist turned 180 deg is another arm
configuration (joint 7 stops at +-166 deg), and with the yaw halved the decoded labels no
longer replayed the world-2 library, whose wrist yaws span -250..110 deg. The *expert* of
a config is the library behavior trained on the config's E.2 subset
(vglb.behaviors.push_train); it labels every state with the step and yaw it commands there.
"""
from __future__ import annotations

import numpy as np

from vglb.behaviors.base import StateSource
from vglb.behaviors.push import MEMORYLESS_LEAD, push_direction, wrist_quat
from vglb.behaviors.push_train import SUBSETS, behavior_name
from vglb.behaviors.rollout import PERCEPTION_NOISE
from vglb.errors import VglbError
from vglb.settings import STATE_KINDS
from vglb.tasks import task_spec

ACTION_SCALE = 0.25   # m: the largest TCP target offset per axis a learned policy commands (the world-2 library's lead reaches 21 cm)
# m: the same for the memoryless expert, whose targets lead the hand by at most MEMORYLESS_LEAD
# (pushing: LEAD): 4x finer steps for the same error in the policy's output (at 0.25 m, a
# policy that fit its demos to 1 cm pressed a bowl's rim from above and tripped the reflex)
MEMORYLESS_SCALE = MEMORYLESS_LEAD
ACTION_DIM = 5
IMAGE_EVERY = 4       # control steps per camera frame
PHASES = ("above", "down", "push", "hold")  # vglb.behaviors.push.PushController's phases, as demos record them


def push_frame(state) -> np.ndarray:
    """[2, 2] rows u (box centre to goal, horizontal) and v (u turned 90 deg left): the frame
    the imitation policies see and act in."""
    u = push_direction(state)
    return np.array([u, [-u[1], u[0]]])


def policy_input(state) -> np.ndarray:
    """What the imitation policies read of the abstract state: what the push experts read
    (vglb.behaviors.push), in the frame of the push (push_frame: along and across the line
    from the object to the goal), so that a push learnt in one place and direction is the same
    input in another: the hand from the box centre (u, v, z), the goal's distance from the box
    centre and from the object (u, v), the hand's height, the box's size, its half-widths
    along u and v, and the hand's height over the box's bottom as a fraction of the box's
    height (the experts push at a fraction of it). Not the E.3 vector
    (vglb.baselines.rl.state_vector, the RL baseline's): its object orientation is the
    identity on every training config (canonical poses, yaws of 0-135 deg) but flips and
    random yaws on the test split, so a normalised orientation is far outside anything trained
    on (measured: DAgger's test rollouts stopped in the air, docs/push.md); E.5's Contextual 3D
    reads a 10-vector of states too, not E.3."""
    R = push_frame(state)
    c, g, size = state.box_centre, state.gripper_pos, state.box_hi - state.box_lo
    rel, half = g - c, np.abs(R) @ (size[:2] / 2)
    return np.concatenate([R @ rel[:2], [rel[2]], [np.linalg.norm(state.goal[:2] - c[:2])],
                           R @ (state.goal[:2] - state.object_pos[:2]), [g[2]], size, half,
                           [(g[2] - state.box_lo[2]) / max(size[2], 1e-3)]]).astype(np.float32)


STATE_IN = 13  # len(policy_input)

# What of policy_input a BC policy may read (train_bc's `state`): all of it (the paper's
# Abstract 3D state has the object's size), or not the object's extent: the hand's height from
# the box centre, the box's size and half-widths and the hand's height as a fraction of it are
# zeroed, so the policy has to see from its image how tall and wide the object is (a
# diagnostic: whether a policy that needs its image loses on cameras it was not trained on).
# STATE_KINDS (vglb.settings) names the two.
EXTENT_COLUMNS = (2, 7, 8, 9, 10, 11, 12)


def check_state_kind(kind: str) -> None:
    if kind not in STATE_KINDS:
        raise VglbError(f"unknown policy state {kind!r}; choose one of: {', '.join(STATE_KINDS)}")


def visible_input(x: np.ndarray, kind: str = "full") -> np.ndarray:
    """policy_input's rows `x` (..., STATE_IN) as a policy of state `kind` reads them."""
    check_state_kind(kind)
    if kind == "full":
        return x
    x = np.array(x, copy=True)
    x[..., list(EXTENT_COLUMNS)] = 0.0
    return x


def expert_name(cfg) -> str:
    """The library behavior trained on the config's subset (the general one if none fits)."""
    for subset in (cfg.category, f"{cfg.category}_{int(round(cfg.yaw)) % 180}"):
        if subset in SUBSETS:
            return behavior_name(subset)
    return behavior_name("general")


def label_scale(memoryless: bool) -> float:
    """The m per unit of a label's (and its policy's) step: its expert's largest lead."""
    return MEMORYLESS_SCALE if memoryless else ACTION_SCALE


def expert_label(expert, state, memoryless: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(the expert's pose action, its label in the policies' action space) at `state`;
    `memoryless`: the expert's phase read off the state (PushController.memoryless_act)."""
    pose = expert.memoryless_act(state) if memoryless else expert.act(state)
    step = (pose[:3] - state.gripper_pos) / label_scale(memoryless)
    R = push_frame(state)
    step = np.clip(np.concatenate([R @ step[:2], step[2:]]), -1, 1)
    y = np.deg2rad(expert.wrist_yaw) - np.arctan2(R[0, 1], R[0, 0])  # the wrist's yaw from the push direction
    return pose, np.concatenate([step, [np.cos(y), np.sin(y)]]).astype(np.float32)


def to_pose(action: np.ndarray, state, scale: float = ACTION_SCALE) -> np.ndarray:
    """A policy output as the env's pose action (`scale`: label_scale of its labels)."""
    a = np.clip(np.asarray(action, float), -1, 1)
    R = push_frame(state)
    target = state.gripper_pos + scale * np.concatenate([R.T @ a[:2], a[2:3]])
    yaw = np.arctan2(a[4], a[3]) + np.arctan2(R[0, 1], R[0, 0])
    return np.concatenate([target, wrist_quat(np.degrees(yaw)), [-1.0]])


def run_episode(env, cfg, seed: int, expert, act=None, beta: float = 1.0, frame=None, memoryless: bool = False,
                noise: float = 0.0) -> dict:
    """One push episode. The expert labels every state; `act(state, t)` (a pose action) is
    executed instead of the expert's with probability 1 - beta; `noise` (m): the executed TCP
    target is offset by a normal draw of that deviation per axis (the labels stay the
    expert's: the demos then show how to come back to its path, as DART's); `frame(t)` is
    called at the camera steps. Returns inputs, labels, frames, success and the expert's phase
    at each step (the index in PHASES of the phase whose rule made the label: the remembered
    one before the step, or the one memoryless_act read off the state)."""
    rng = np.random.default_rng(seed)
    env.reset(seed=seed, options={"config": cfg})
    src = StateSource("ground_truth", noise=PERCEPTION_NOISE, noise_rng=np.random.default_rng(seed))
    state = src.reset(env)
    expert.reset(state)
    inputs, labels, frames, objects, phases, info = [], [], [], [], [], {}
    for t in range(task_spec("push").max_episode_steps):
        if frame is not None and t % IMAGE_EVERY == 0:
            frames.append(frame(t))
            objects.append(state.object_pos.astype(np.float32))
        before = expert.phase
        pose, label = expert_label(expert, state, memoryless)
        phases.append(PHASES.index(expert.phase if memoryless else before))
        inputs.append(policy_input(state))
        labels.append(label)
        if act is not None and rng.random() >= beta:
            pose = act(state, t)
        if noise:
            pose = pose.copy()
            pose[:3] += rng.normal(0.0, noise, 3)
        _, _, terminated, _, info = env.step(pose)
        if terminated:
            break
        state = src.state(env)
    return {"inputs": np.stack(inputs), "labels": np.stack(labels), "frames": frames,
            "objects": np.stack(objects) if objects else None, "success": bool(info.get("is_success")),
            "phases": np.array(phases, np.int8)}
