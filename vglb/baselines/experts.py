"""The push library as the imitation learners' expert (supplement E.4, E.5), and the action space
they share.

Both policies read the experts' inputs in the hand's frame (policy_input) and output a TCP step and a wrist yaw
(ACTION_DIM: [dx, dy, dz] / ACTION_SCALE, then cos y, sin y), tanh-squashed. The yaw is
whole, not modulo the parallel gripper's 180 deg: a wrist turned 180 deg is another arm
configuration (joint 7 stops at +-166 deg), and with the yaw halved the decoded labels no
longer replayed the world-2 library, whose wrist yaws span -250..110 deg. The *expert* of
a config is the library behavior trained on the config's E.2 subset
(vglb.behaviors.push_train); it labels every state with the step and yaw it commands there.
"""
from __future__ import annotations

import numpy as np

from vglb.behaviors.base import StateSource
from vglb.behaviors.push import MEMORYLESS_LEAD, wrist_quat
from vglb.behaviors.push_train import SUBSETS, behavior_name
from vglb.behaviors.rollout import PERCEPTION_NOISE
from vglb.tasks import task_spec

ACTION_SCALE = 0.25   # m: the largest TCP target offset per axis a learned policy commands (the world-2 library's lead reaches 21 cm)
# m: the same for the memoryless expert, whose targets lead the hand by at most MEMORYLESS_LEAD
# (pushing: LEAD): 4x finer steps for the same error in the policy's output (at 0.25 m, a
# policy that fit its demos to 1 cm pressed a bowl's rim from above and tripped the reflex)
MEMORYLESS_SCALE = MEMORYLESS_LEAD
ACTION_DIM = 5
IMAGE_EVERY = 4       # control steps per camera frame
PHASES = ("above", "down", "push", "hold")  # vglb.behaviors.push.PushController's phases, as demos record them


def policy_input(state) -> np.ndarray:
    """What the imitation policies read of the abstract state: the object's box centre from the
    hand, the goal from the box centre and from the object, the hand's height and the box's
    size. These are all the push experts read (vglb.behaviors.push), expressed in the hand's
    frame so that a push learnt in one place is the same input in another. Not the E.3
    vector (vglb.baselines.rl.state_vector, the RL baseline's): its object orientation is the
    identity on every training config (canonical poses, yaws of 0-135 deg) but flips and
    random yaws on the test split, so a normalised orientation is far outside anything trained
    on (measured: DAgger's test rollouts stopped in the air, docs/push.md); E.5's Contextual 3D
    reads a 10-vector of states too, not E.3."""
    c, g = state.box_centre, state.gripper_pos
    return np.concatenate([c - g, state.goal[:2] - c[:2], state.goal[:2] - state.object_pos[:2], [g[2]],
                           state.box_hi - state.box_lo]).astype(np.float32)


STATE_IN = 11  # len(policy_input)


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
    step = np.clip((pose[:3] - state.gripper_pos) / label_scale(memoryless), -1, 1)
    y = np.deg2rad(expert.wrist_yaw)
    return pose, np.concatenate([step, [np.cos(y), np.sin(y)]]).astype(np.float32)


def to_pose(action: np.ndarray, state, scale: float = ACTION_SCALE) -> np.ndarray:
    """A policy output as the env's pose action (`scale`: label_scale of its labels)."""
    a = np.asarray(action, float)
    target = state.gripper_pos + scale * np.clip(a[:3], -1, 1)
    return np.concatenate([target, wrist_quat(np.degrees(np.arctan2(a[4], a[3]))), [-1.0]])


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
