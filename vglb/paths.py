"""Where vglb keeps generated files (never committed)."""
from __future__ import annotations

import os
from pathlib import Path


def cache_dir(*parts: str) -> Path:
    """The cache root ($VGLB_CACHE, else ~/.cache/vglb), joined with parts and created."""
    root = Path(os.environ.get("VGLB_CACHE", Path.home() / ".cache" / "vglb"))
    path = root.joinpath(*parts)
    path.mkdir(parents=True, exist_ok=True)
    return path
