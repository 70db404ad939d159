"""Selector checkpoints: writing, reading with every check, and the shipped ones. No simulator
and no behavior library are imported here: a checkpoint loads on a machine with a camera only."""
from __future__ import annotations

from pathlib import Path

from vglb.errors import VglbError
from vglb.paths import read_checkpoint, write_checkpoint
from vglb.selector.model import SelectorBase, SelectorConfig, build_selector

CHECKPOINT_FORMAT, CHECKPOINT_VERSION = "vglb-selector", 1
PRETRAINED_DIR = Path(__file__).resolve().parent.parent / "models"  # shipped checkpoints (see its README)


def pretrained_selector(task: str = "grasp") -> Path:
    """The shipped selector checkpoint of a task."""
    path = PRETRAINED_DIR / f"selector_{task}.pt"
    if not path.is_file():
        raise VglbError(f"no pretrained {task} selector is shipped ({path} is missing)")
    return path


def save_checkpoint(path, model: SelectorBase, behaviors: list[str], history: list, train_args: dict,
                    state_dict: dict | None = None) -> None:
    """`state_dict` defaults to the model's (training passes its best epoch's)."""
    state = state_dict if state_dict is not None else model.state_dict()
    write_checkpoint(path, {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "config": model.cfg.to_dict(),
                            "behaviors": list(behaviors), "state_dict": state, "history": history,
                            "train_args": train_args})


def load_checkpoint(path, task: str | None = None, behaviors: list[str] | None = None) -> tuple[SelectorBase, dict]:
    """A selector from a checkpoint, checked against the task and behavior library it must serve."""
    path = Path(path)
    return selector_from_payload(read_checkpoint(path, "vglb selector"), path, task, behaviors)


def selector_from_payload(payload, path, task: str | None = None, behaviors: list[str] | None = None) -> tuple:
    """load_checkpoint's checks and model on an already-read checkpoint dict (`path` names it in errors)."""
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise VglbError(f"{path} is not a vglb selector checkpoint")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise VglbError(f"{path} has checkpoint version {payload.get('version')}; this vglb reads {CHECKPOINT_VERSION}")
    try:
        cfg = SelectorConfig(**payload["config"])
    except (KeyError, TypeError) as err:
        raise VglbError(f"{path} has no selector config this vglb knows ({type(err).__name__}: {err})") from err
    if task is not None and cfg.task != task:
        raise VglbError(f"{path} is a {cfg.task} selector, not {task}")
    scored = payload.get("behaviors", [])
    if not isinstance(scored, list) or not all(isinstance(n, str) for n in scored):
        raise VglbError(f"{path} does not name the behaviors it scores")
    if len(scored) != cfg.n_behaviors:
        raise VglbError(f"{path} names {len(scored)} behaviors but its model scores {cfg.n_behaviors}")
    unknown = [n for n in scored if behaviors is not None and n not in behaviors]
    if unknown:
        raise VglbError(f"{path} scores {len(scored)} behaviors, {len(unknown)} of them not in the library of "
                        f"{len(behaviors)} ({', '.join(unknown[:3])}, ...): retrain it on labels of this library")
    try:
        model = build_selector(cfg)
        model.load_state_dict(payload["state_dict"])
    except (KeyError, TypeError, AttributeError, ValueError, RuntimeError, MemoryError) as err:
        raise VglbError(f"{path}: weights do not fit the model its config describes ({err})") from err
    model.eval()
    return model, payload
