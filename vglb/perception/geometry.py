"""Camera geometry on plain arrays: intrinsics, depth unprojection, multi-view object boxes.

Conventions: K is 3x3 for pixel-index coordinates (the centre of pixel (u, v) is
at (u, v)); extrinsics are 4x4 camera-to-world in OpenCV convention (x right, y down, z
forward); depth is metres along the optical axis, 0 where nothing was hit; masks hold
instance ids (MASK_*).
"""
from __future__ import annotations

import numpy as np

from vglb.errors import ObjectNotSeen

MASK_BACKGROUND, MASK_OBJECT, MASK_ROBOT, MASK_TABLE = 0, 1, 2, 3


def intrinsics(width: int, height: int, fovy_deg: float) -> np.ndarray:
    """K of a pinhole camera with square pixels and vertical field of view fovy."""
    f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2)
    return np.array([[f, 0.0, (width - 1) / 2], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])


def unproject(depth: np.ndarray, K: np.ndarray, cam_to_world: np.ndarray, pixels=None) -> np.ndarray:
    """World points (N, 3) of the depth pixels given as a boolean mask (all valid if None)."""
    valid = depth > 0 if pixels is None else (pixels & (depth > 0))
    v, u = np.nonzero(valid)
    z = depth[v, u]
    pts = np.stack([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z], 1)
    return pts @ cam_to_world[:3, :3].T + cam_to_world[:3, 3]


def object_cloud(views: list[dict], trim: float = 0.5) -> tuple:
    """The object's pixels from every camera unprojected to one world point cloud: (the points
    within the bounds, lo, hi), the bounds being the `trim` and 100 - `trim` percentiles per
    axis (stray edge pixels lie outside them)."""
    pts = [unproject(v["depth"], v["K"], v["extrinsics"], v["mask"] == MASK_OBJECT) for v in views]
    pts = np.concatenate(pts) if pts else np.zeros((0, 3))
    if len(pts) < 10:
        raise ObjectNotSeen("the object is not visible in the views: cannot estimate its box")
    lo, hi = np.percentile(pts, trim, axis=0), np.percentile(pts, 100 - trim, axis=0)
    return pts[np.all((pts >= lo) & (pts <= hi), axis=1)], lo, hi


def box_on_table(lo: np.ndarray, hi: np.ndarray, table_z: float | None = None) -> tuple:
    """The seen box with its bottom dropped to the table plane when given (the table hides
    the object's underside from every camera)."""
    lo = lo.copy()
    if table_z is not None:
        lo[2] = min(lo[2], table_z)
    return lo, hi


def estimate_object_box(views: list[dict], table_z: float | None = None, trim: float = 0.5):
    """World-aligned box (lo, hi) of the object from the views' masks and depth: the bounds of
    object_cloud, the bottom on the table plane when given."""
    _, lo, hi = object_cloud(views, trim)
    return box_on_table(lo, hi, table_z)


def oriented_box(points: np.ndarray, table_z: float | None = None) -> tuple:
    """(centre (3,), half extents (3,), yaw rad) of the smallest-area rectangle holding the
    points' projection on the table plane (rotating calipers over their convex hull), with
    the points' vertical range. Half extent 0 lies along yaw, the longer side, yaw in
    [-pi/2, pi/2); the bottom drops to the table plane when given, as estimate_object_box's."""
    from scipy.spatial import ConvexHull, QhullError

    pts = np.asarray(points, float)
    xy = pts[:, :2]
    best = (np.inf, 0.0)
    try:
        hull = xy[ConvexHull(xy).vertices]
        edges = np.roll(hull, -1, axis=0) - hull
        for a in np.arctan2(edges[:, 1], edges[:, 0]):
            c, s = np.cos(a), np.sin(a)
            r = hull @ np.array([[c, -s], [s, c]])  # coordinates along (a, a + 90 deg)
            area = np.ptp(r[:, 0]) * np.ptp(r[:, 1])
            if area < best[0] - 1e-12:
                best = (area, a)
    except QhullError:  # fewer than 3 points off one line: the world axes will do
        pass
    a = best[1]
    c, s = np.cos(a), np.sin(a)
    r = xy @ np.array([[c, -s], [s, c]])
    lo, hi = r.min(0), r.max(0)
    half, mid = (hi - lo) / 2, (hi + lo) / 2
    if half[1] > half[0]:  # the longer side first
        a, half = a + np.pi / 2, half[::-1]
    yaw = (a + np.pi / 2) % np.pi - np.pi / 2
    centre_xy = mid @ np.array([[c, s], [-s, c]])  # back to the world
    z_lo, z_hi = pts[:, 2].min(), pts[:, 2].max()
    if table_z is not None:
        z_lo = min(z_lo, table_z)
    return (np.array([centre_xy[0], centre_xy[1], (z_lo + z_hi) / 2]),
            np.array([half[0], half[1], (z_hi - z_lo) / 2]), float(yaw))
