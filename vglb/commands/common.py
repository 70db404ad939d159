"""Flags and checks that several commands share."""
from __future__ import annotations

import os
from pathlib import Path

from vglb.errors import VglbError
from vglb.jobs import BACKENDS, DEVICES, Runner
from vglb.objects.catalogue import SPLITS
from vglb.tasks import task_names


def add_task(p, default: str | None = None) -> None:
    """--task, required unless it has a default."""
    p.add_argument("--task", choices=task_names(), default=default, required=default is None)


def add_split(p, default: str | None = None) -> None:
    """--split, required unless it has a default."""
    p.add_argument("--split", choices=SPLITS, default=default, required=default is None)


def add_runner(p, what: str = "processes") -> None:
    """--backend, --workers, --address: where the command's many rollouts run (vglb.jobs.Runner)."""
    p.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local: a process pool on this machine; ray: Ray tasks (a local Ray, or --address)")
    p.add_argument("--workers", type=int, help=f"{what} (local) or CPUs (local Ray); default all cores")
    p.add_argument("--address", help="an existing Ray cluster, HOST:PORT (with --backend ray)")


def runner(args) -> Runner:
    return Runner(backend=args.backend, workers=args.workers, address=args.address)


def add_device(p) -> None:
    p.add_argument("--device", choices=DEVICES, default="auto",
                   help="where the networks train: auto (a CUDA GPU when there is one), cpu or cuda")


def output_file(path, suffixes: tuple = ()) -> Path:
    """--out as a file this command may write: not a directory, in a directory that exists or
    can be made, with one of `suffixes` when given. Checked before any work is done."""
    out = Path(path)
    if str(path).strip() == "":
        raise VglbError("--out must name a file")
    if out.is_dir():
        raise VglbError(f"--out {out} is a directory; give a file path")
    if suffixes and out.suffix.lower() not in suffixes:
        raise VglbError(f"--out must end in {' or '.join(suffixes)}, got {out.name!r}")
    _check_writable(out, out.parent)
    return out


def output_dir(path) -> Path:
    """--out as a directory this command may write into (its own checks of what is inside follow)."""
    out = Path(path)
    if str(path).strip() == "":
        raise VglbError("--out must name a directory")
    if out.exists() and not out.is_dir():
        raise VglbError(f"--out {out} exists and is not a directory")
    _check_writable(out, out)
    return out


def _check_writable(out: Path, start: Path) -> None:
    """The nearest existing directory at or above `start` must be one this process can write in."""
    while not start.exists():
        start = start.parent
    if not start.is_dir() or not os.access(start, os.W_OK):
        raise VglbError(f"--out {out}: {start} is not a writable directory")


def name_value(spec: str, flag: str) -> tuple[str, str]:
    name, sep, value = spec.partition("=")
    if not sep or not name or not value:
        raise VglbError(f"{flag} wants NAME=CHECKPOINT, got {spec!r}")
    return name, value
