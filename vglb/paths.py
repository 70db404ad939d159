"""Where vglb keeps generated files (never committed)."""
from __future__ import annotations

import hashlib
import json
import os
import re
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

from vglb.errors import VglbError


def cache_dir(*parts: str) -> Path:
    """The cache root ($VGLB_CACHE, else ~/.cache/vglb), joined with parts and created."""
    root = Path(os.environ.get("VGLB_CACHE", Path.home() / ".cache" / "vglb"))
    path = root.joinpath(*parts)
    path.mkdir(parents=True, exist_ok=True)
    return path


# -- output directories: one mechanism decides "this directory is ours" for every command --------

OWNER = ".vglb-owner"  # {"kind": KIND}: the first file a command writes into an output directory it makes
# Directories made before OWNER existed are known by the file their command wrote first, and a
# key that file always has (so another program's manifest.json is not taken for ours).
# key None: a folder of that name holding a config's .npz (a 12-hex-digit config id). A mark that
# is not JSON is taken as ours, damaged: the command then says so.
LEGACY_MARKS = {"label dataset": (("manifest.json", "config_ids"),), "evaluation": (("evaluation.json", "protocols"),),
                "demonstrations": (("demos.json", "format"),), "demo": (("demo.json", "report"),),
                "planner data": (("analytic", None), ("analytic6", None))}


_CONFIG_FILE = re.compile(r"[0-9a-f]{12}\.npz")


def dir_owner(path) -> str | None:
    """The kind of vglb output `path` is (OWNER, else a legacy mark), or None."""
    path = Path(path)
    if not path.is_dir():
        return None
    if (path / OWNER).is_file():
        try:
            kind = json.loads((path / OWNER).read_text()).get("kind")
        except (OSError, ValueError, AttributeError):
            kind = None
        return kind if isinstance(kind, str) else "unknown vglb output"
    for kind, marks in LEGACY_MARKS.items():
        for mark, key in marks:
            if key is None and (path / mark).is_dir() and any(_CONFIG_FILE.fullmatch(p.name)
                                                               for p in (path / mark).iterdir()):
                return kind
            if key is not None and (path / mark).is_file():
                try:
                    content = json.loads((path / mark).read_text())
                except (OSError, ValueError):
                    return kind
                if isinstance(content, dict) and key in content:
                    return kind
    return None


# What each kind is called in messages.
KIND_NAMES = {"label dataset": "a vglb label dataset", "evaluation": "an evaluation",
              "demonstrations": "a demonstrations directory", "demo": "a demo", "planner data": "a grasp planner's data"}


def _called(kind: str) -> str:
    return KIND_NAMES.get(kind, kind)


def inside_message(out, inside: tuple) -> str:
    return f"--out {out} is inside {inside[0]}, {_called(inside[1])}; write it elsewhere"


def owned_ancestor(path) -> tuple[Path, str] | None:
    """(directory, kind) of the nearest directory above `path` that is a vglb output, or None."""
    for parent in Path(os.path.abspath(path)).parents:
        kind = dir_owner(parent)
        if kind is not None:
            return parent, kind
    return None


def check_output_dir(out, kind: str, nested_ok: bool = False, flag: str = "--out") -> Path:
    """Refuse `out` as KIND's output directory unless it is new, empty, or already KIND's, and
    (unless `nested_ok`: a command placing its own parts) inside no other output. Only looks:
    nothing is created, so a command calls this (with every other check) before it makes anything."""
    if str(out).strip() == "":  # before Path(): Path("") is the current directory
        raise VglbError(f"{flag} must name a directory")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise VglbError(f"{flag} {out} exists and is not a directory")
    inside = None if nested_ok else owned_ancestor(out)
    if inside is not None:
        raise VglbError(f"{flag} {out} is inside {inside[0]}, {_called(inside[1])}; use a directory outside it")
    owner = dir_owner(out)
    if owner is not None and owner != kind:
        raise VglbError(f"{flag} {out} holds {_called(owner)}, not {_called(kind)}; use a new or empty directory")
    if owner is None and out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
        if foreign:
            raise VglbError(f"{flag} {out} holds files that are not {_called(kind)} (e.g. {foreign[0]}); "
                            "use a new or empty directory")
    check_writable(out, out, flag)
    return out


def claim_output_dir(out, kind: str) -> Path:
    """check_output_dir (the command has checked where --out lies), then make `out` and mark it
    KIND's before anything else is written."""
    out = check_output_dir(out, kind, nested_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    if dir_owner(out) is None:
        with atomic_path(out / OWNER) as tmp:
            Path(tmp).write_text(json.dumps({"kind": kind}) + "\n")
    return out


@contextmanager
def output_lock(out, what: str):
    """Hold `out`'s lock while a command writes in it: a second command on the same directory is
    refused at once. An flock on the directory itself, so no lock file is made (a refused or
    failed run leaves the folder as it was) and the lock goes when the process ends, however it
    ends."""
    import fcntl

    out = Path(out)
    try:
        fd = os.open(out, os.O_RDONLY | os.O_DIRECTORY)
    except OSError as err:
        raise VglbError(f"cannot open {out} ({err.strerror or err}); use another --out") from err
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise VglbError(f"{out} is in use by another vglb {what}; wait for it or use another --out") from None
        except OSError as err:
            raise VglbError(f"cannot lock {out} ({err.strerror or err}); use another --out on a local disk") from err
        yield
    finally:
        os.close(fd)


def check_writable(out: Path, start: Path, flag: str = "--out") -> None:
    """The nearest existing directory at or above `start` must be one this process can write in."""
    start = Path(start)
    while not start.exists():
        start = start.parent
    if not start.is_dir() or not os.access(start, os.W_OK):
        raise VglbError(f"{flag} {out}: {start} is not a writable directory")


def check_output_checkpoint(path, fmt: str, what: str, suffixes: tuple = (".pt",)) -> Path:
    """--out of a training command: a new file with one of `suffixes`, or an existing checkpoint
    of the same format `fmt` (retraining replaces it); never a directory, any other file, or a
    file inside another command's output directory. Only looks."""
    out = Path(path)
    if str(path).strip() == "":
        raise VglbError("--out must name a file")
    if out.is_dir():
        raise VglbError(f"--out {out} is a directory; give a file path")
    inside = owned_ancestor(out)
    if inside is not None:
        raise VglbError(inside_message(out, inside))
    if suffixes and out.suffix.lower() not in suffixes:
        raise VglbError(f"--out must end in {' or '.join(suffixes)}, got {out.name!r}")
    if out.exists():
        try:
            payload = read_checkpoint(out, what)
        except VglbError:
            payload = None
        if not isinstance(payload, dict) or payload.get("format") != fmt:
            raise VglbError(f"--out {out} exists and is not a {what} checkpoint; give a new path "
                            "(only a checkpoint of the same kind is replaced)")
    check_writable(out, out.parent)
    return out


CHECKSUM = "sha256"  # key of a checkpoint's own digest


def _digest(payload) -> str:
    """SHA-256 over a checkpoint's content (tensors by dtype, shape and bytes; the rest by repr)."""
    import torch

    h = hashlib.sha256()

    def walk(x):
        if isinstance(x, torch.Tensor):
            t = x.detach().cpu().contiguous()
            h.update(f"T{t.dtype}{tuple(t.shape)}".encode())
            h.update(t.reshape(-1).view(torch.uint8).numpy().tobytes() if t.numel() else b"")
        elif isinstance(x, dict):
            h.update(b"{")
            for k in sorted(x, key=str):
                h.update(repr(k).encode())
                walk(x[k])
            h.update(b"}")
        elif isinstance(x, (list, tuple)):
            h.update(b"[")
            for v in x:
                walk(v)
            h.update(b"]")
        else:
            h.update(repr(x).encode())

    walk(payload)
    return h.hexdigest()


def write_checkpoint(path, payload: dict) -> None:
    """Save a torch checkpoint atomically, with a digest of its content that read_checkpoint checks."""
    import torch

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        torch.save({**payload, CHECKSUM: _digest(payload)}, tmp)


def read_checkpoint(path, what: str):
    """A checkpoint's payload with its digest verified, or one clear error naming `what` it should have been."""
    import torch

    path = Path(path)
    if not path.is_file():
        raise VglbError(f"{what} checkpoint not found: {path}")
    try:
        with warnings.catch_warnings():  # torch warns about a file's pickle protocol: the error below says it
            warnings.simplefilter("ignore")
            payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:
        first = str(err).strip().splitlines()[0][:200] if str(err).strip() else type(err).__name__
        raise VglbError(f"{path} is not a readable checkpoint (corrupted or not a {what}): {first}") from err
    if not isinstance(payload, dict) or CHECKSUM not in payload:
        raise VglbError(f"{path} is not a {what} checkpoint written by this vglb (no checksum)")
    stored = payload.pop(CHECKSUM)
    if stored != _digest(payload):
        raise VglbError(f"{path} is corrupted: its content does not match its checksum; train or copy it again")
    return payload


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside `path`; on success it is renamed onto `path` (readable by
    all), on error removed. A killed or failed write never leaves a half file looking complete."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
        os.close(fd)
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp makes files private; results are for sharing
        os.replace(tmp, path)
    except OSError as err:  # a full disk names no file by itself: name the one being written
        if err.filename is None or err.filename == tmp:
            err.filename = str(path)
        raise
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.remove(tmp)
