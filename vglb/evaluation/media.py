"""Pictures and videos a person looks at: multi-view sheets and rollout videos."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vglb.paths import atomic_path

# Instance colours for masks: background, object, robot, table.
MASK_COLOURS = np.array([[20, 20, 20], [230, 80, 40], [90, 140, 230], [180, 160, 120]], np.uint8)


def depth_image(depth: np.ndarray) -> np.ndarray:
    """Depth as grey levels, near bright, far dark; pixels without depth black."""
    valid = depth > 0
    out = np.zeros(depth.shape + (3,), np.uint8)
    if valid.any():
        lo, hi = np.percentile(depth[valid], [1, 99])
        g = 1.0 - np.clip((depth - lo) / max(hi - lo, 1e-6), 0, 1)
        out[valid] = (40 + 215 * g[valid, None]).astype(np.uint8)
    return out


def mask_image(mask: np.ndarray) -> np.ndarray:
    return MASK_COLOURS[np.clip(mask, 0, len(MASK_COLOURS) - 1)]


def views_sheet(views: list[dict]) -> np.ndarray:
    """One column per view; rows: rgb, depth, instance mask. 2 px gaps."""
    cols = []
    for v in views:
        col = [v["rgb"], depth_image(v["depth"]), mask_image(v["mask"])]
        cols.append(np.concatenate([_pad(c, bottom=2) for c in col], 0))
    return np.concatenate([_pad(c, right=2) for c in cols], 1)


def _pad(img: np.ndarray, bottom: int = 0, right: int = 0) -> np.ndarray:
    return np.pad(img, ((0, bottom), (0, right), (0, 0)), constant_values=255)


def write_image(path, img: np.ndarray) -> Path:
    import imageio.v3 as iio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, img, extension=path.suffix)
    return path


def write_video(path, frames: list[np.ndarray], fps: int = 25) -> Path:
    """MP4 (H.264 through the ffmpeg that imageio-ffmpeg ships) or GIF, by suffix."""
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".gif":
            imageio.mimsave(tmp, frames, format="GIF", duration=1000 / fps, loop=0)
        else:
            with imageio.get_writer(tmp, format="FFMPEG", fps=fps, codec="libx264", quality=7,
                                    macro_block_size=8, ffmpeg_log_level="error") as w:
                for f in frames:
                    w.append_data(f)
    return path
