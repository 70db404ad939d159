"""How an episode ended, and why it failed: each task's reading of its last state.

Plain numbers in, a reason out (no simulator here): the rollout loop measures the episode
(EpisodeEnd) and the task's judge names the first cause of a failure.
"""
from __future__ import annotations

from dataclasses import dataclass

LIFTED = 0.03  # m above its start: the object left the table
FINGERS_EMPTY = 0.002  # m: both fingers closer than this to the centre hold nothing
NOT_MOVED = 0.02  # m: a pushed object that moved less than this in the table plane was not pushed


@dataclass(frozen=True)
class EpisodeEnd:
    success: bool
    failure: str | None   # the env's own ending: physics divergence, object off the table
    max_lift: float       # highest the object got above its start, m
    final_lift: float     # where it ended above its start, m
    fingers_empty: bool   # both fingers closed past FINGERS_EMPTY on nothing, the object down (then or at the end)
    moved: float          # how far the object's centre moved in the table plane, m
    unreached: bool       # the behavior noted a target the arm could not bring the hand to
    blocked: bool = False  # the behavior's descent to its grasp point stopped short of it
    # transport only (vglb.tasks.transport.TransportEnv.end_facts)
    held: bool = False                # a finger touches the object at the end
    on_plate: bool = False            # a rigid food rests on the plate
    transferred: float | None = None  # fraction of the particles' mass on the plate (None: a rigid food)


DECIDED_STEPS = 5  # control steps (0.2 s) a decided state must last before an episode ends early


def grasp_decided(fingers_empty: bool, touching: bool, lift: float) -> bool:
    """Whether a grasp (or transport) episode can no longer succeed: the fingers are closed on
    nothing and the object is down (never lifted, or dropped). A grasp controller never opens
    again; transport's place opens at the plate, with nothing to put down there."""
    return fingers_empty and not touching and lift < LIFTED


def grasp_reason(end: EpisodeEnd) -> str:
    """Why a grasp (pick, lift, carry) failed, first cause first."""
    if end.success:
        return "success"
    if end.failure:
        return end.failure
    if end.unreached:
        return "unreachable"    # the arm could not bring the hand to the pre-grasp point
    if end.blocked:
        return "blocked"        # the descent stopped short of the grasp point
    if end.max_lift < LIFTED:
        return "empty_grasp" if end.fingers_empty else "not_lifted"  # closed on nothing / held but not raised
    if end.final_lift < LIFTED:
        return "dropped"        # raised, then fell back
    return "off_goal"           # still held, more than 5 cm from the goal


def push_reason(end: EpisodeEnd) -> str:
    """Why a push failed: never pushed, or pushed but not to the goal."""
    if end.success:
        return "success"
    if end.failure:
        return end.failure
    return "not_moved" if end.moved < NOT_MOVED else "off_goal"


def transport_reason(end: EpisodeEnd) -> str:
    """Why a transport failed: the grasp's causes first, then what went wrong at the plate."""
    if end.success:
        return "success"
    if end.failure:
        return end.failure
    if end.unreached:
        return "unreachable"
    if end.blocked:
        return "blocked"
    if end.max_lift < LIFTED:
        return "empty_grasp" if end.fingers_empty else "not_lifted"
    if end.transferred is None:  # a rigid food
        if end.on_plate:
            return "not_released"  # on the plate, still in the hand
        return "off_plate"         # dropped on the way, or put down beside the plate
    if not end.held:
        return "dropped"           # the container left the hand
    return "not_transferred"       # under TRANSFERRED of the portion reached the plate


ENV_FAILURES = ("physics_nan", "physics_unstable", "physics_blowup", "object_left_table", "collision")
GRASP_REASONS = ("success", *ENV_FAILURES, "unreachable", "blocked", "empty_grasp", "not_lifted", "dropped", "off_goal")
PUSH_REASONS = ("success", *ENV_FAILURES, "not_moved", "off_goal")
TRANSPORT_REASONS = ("success", *ENV_FAILURES, "unreachable", "blocked", "empty_grasp", "not_lifted", "not_released",
                     "off_plate", "dropped", "not_transferred")
