"""Where vglb keeps generated files (never committed)."""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


def cache_dir(*parts: str) -> Path:
    """The cache root ($VGLB_CACHE, else ~/.cache/vglb), joined with parts and created."""
    root = Path(os.environ.get("VGLB_CACHE", Path.home() / ".cache" / "vglb"))
    path = root.joinpath(*parts)
    path.mkdir(parents=True, exist_ok=True)
    return path


def read_checkpoint(path, what: str):
    """A torch checkpoint's payload, or one clear error naming `what` it should have been."""
    import torch

    from vglb.errors import VglbError

    path = Path(path)
    if not path.is_file():
        raise VglbError(f"{what} checkpoint not found: {path}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:
        raise VglbError(f"{path} is not a readable checkpoint (corrupted or not a {what}): {err}") from err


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
