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
