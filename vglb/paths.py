"""Where vglb keeps generated files (never committed)."""
from __future__ import annotations

import hashlib
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from vglb.errors import VglbError


def cache_dir(*parts: str) -> Path:
    """The cache root ($VGLB_CACHE, else ~/.cache/vglb), joined with parts and created."""
    root = Path(os.environ.get("VGLB_CACHE", Path.home() / ".cache" / "vglb"))
    path = root.joinpath(*parts)
    path.mkdir(parents=True, exist_ok=True)
    return path


def refuse_foreign_dir(out: Path, marker: str, what: str) -> None:
    """Refuse to write `what` into `out` unless it is new, empty, or already holds one (it has
    `marker`, which the job writes before anything else): a typo in --out must not scatter files
    into, or replace files of, anything else."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise VglbError(f"--out {out} exists and is not a directory")
    if not out.is_dir() or (out / marker).is_file():
        return
    foreign = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    if foreign:
        raise VglbError(f"--out {out} holds files that are not {what}'s (e.g. {foreign[0]}); "
                        "use a new or empty directory")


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
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o644)  # mkstemp makes files private; results are for sharing
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
