"""Objects as sets of convex pieces.

Every object, procedural or imported, is a list of convex vertex clouds in the object's
frame (origin at the centre of its bounding box, metres). Keeping vertices rather than
primitives makes any per-axis scale exact, and MuJoCo takes each cloud as a convex mesh
for both collision and rendering.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from vglb.errors import VglbError

WALL_VERTICAL, WALL_RAYS, WALL_ACROSS = 0, 1, 2  # how a scaled wall piece gets its thickness back (Part.wall)


@dataclass
class Part:
    vertices: np.ndarray  # (N, 3) convex cloud, object frame
    density: float        # kg/m^3
    rgba: tuple | None = None  # None: the object's colour
    # What the piece is made of: its friction against the fingertips and the table top comes
    # from vglb.objects.materials (one of its MATERIALS).
    material: str = "plastic"
    # A wall piece (a bowl's wall, a plate's lip): (thickness, nx, ny, nz, way, ax, ay), its real
    # thickness, the unit normal it is measured along (out of the face that stays put when it is
    # scaled), and how its other faces move back to that thickness: WALL_VERTICAL, WALL_RAYS
    # (along rays from the vertical axis through (ax, ay): a ring's pieces, so neighbours stay
    # joined) or WALL_ACROSS (horizontally along the normal). ObjectShape.scaled keeps the
    # thickness; None: a solid piece.
    wall: tuple | None = None


@dataclass
class ObjectShape:
    category: str
    parts: list[Part]
    rgba: tuple = (0.6, 0.6, 0.6, 1.0)
    params: dict = field(default_factory=dict)  # the drawn shape parameters

    @property
    def vertices(self) -> np.ndarray:
        return np.concatenate([p.vertices for p in self.parts])

    @property
    def extents(self) -> np.ndarray:
        v = self.vertices
        return v.max(0) - v.min(0)

    def centred(self) -> "ObjectShape":
        """The same shape with its bounding-box centre at the origin."""
        v = self.vertices
        c = (v.max(0) + v.min(0)) / 2
        parts = [replace(p, vertices=p.vertices - c, wall=_moved_wall(p.wall, -c)) for p in self.parts]
        return ObjectShape(self.category, parts, self.rgba, dict(self.params))

    def scaled(self, scale) -> "ObjectShape":
        s = np.broadcast_to(np.asarray(scale, float), (3,))
        if np.any(s <= 0) or not np.all(np.isfinite(s)):
            raise VglbError(f"scale must be positive and finite, got {list(s)}")
        parts = [replace(p, vertices=p.vertices * s) for p in self.parts]
        if np.any(s != 1.0):  # (the normal too, so that a scaled shape scales again as it should)
            walls = [_scaled_wall(p.wall, s) if p.wall else None for p in parts]
            parts = [replace(p, vertices=_keep_wall(p.vertices, w), wall=w) if w else p for p, w in zip(parts, walls)]
        return ObjectShape(self.category, parts, self.rgba, dict(self.params))

    def recoloured(self, rgba) -> "ObjectShape":
        return ObjectShape(self.category, list(self.parts), tuple(rgba), dict(self.params))


def _moved_wall(wall: tuple | None, shift: np.ndarray) -> tuple | None:
    return None if wall is None else (*wall[:5], float(wall[5] + shift[0]), float(wall[6] + shift[1]))


def _scaled_wall(wall: tuple, s: np.ndarray) -> tuple:
    n = np.asarray(wall[1:4], float) / s  # a plane's normal maps by the inverse scale
    return (wall[0], *(float(x) for x in n / np.linalg.norm(n)), wall[4], float(wall[5] * s[0]),
            float(wall[6] * s[1]))


def _keep_wall(v: np.ndarray, wall: tuple) -> np.ndarray:
    """A wall piece scaled (vertices `v`; `wall` already maps its normal), brought back to its
    thickness: a scale would thicken a bowl's wall with its size, a real bowl's wall is as thick
    at any size. The face the normal points out of (a wall's outside, a base's underside, a
    rim's top) stays where the scale put it; the others move towards it, each in proportion to
    its depth, along the vertical where the wall is flat (a base, a lip) and horizontally where
    it is steep (a bowl's wall: along the ring's rays, where the piece has an axis, so that a
    corner its neighbour shares moves with it), so the piece's height, or its footprint, stays
    as scaled; its thickness along the normal is then exactly t."""
    t, n, way = wall[0], np.asarray(wall[1:4], float), wall[4]
    d = v @ n
    depth = d.max() - d
    if way == WALL_VERTICAL:
        e = np.broadcast_to([0.0, 0.0, 1.0], v.shape)
    elif way == WALL_RAYS:
        e = np.c_[v[:, :2] - np.asarray(wall[5:7]), np.zeros(len(v))]
    else:
        e = np.broadcast_to([n[0], n[1], 0.0], v.shape)
    e = e / np.linalg.norm(e, axis=1, keepdims=True)
    en = e @ n
    return v + e * (depth * (1.0 - t / np.ptp(d)) / en)[:, None]  # each moves depth * (1 - t/w) along n


# --- convex primitives as vertex clouds ------------------------------------------------------

def rot(rx: float = 0.0, ry: float = 0.0, rz: float = 0.0) -> np.ndarray:
    """Rotation matrix from x-y-z Euler angles in radians (applied x first)."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    mx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    my = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    mz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return mz @ my @ mx


def _place(v: np.ndarray, pos, r) -> np.ndarray:
    return v @ (np.eye(3) if r is None else np.asarray(r)).T + np.asarray(pos, float)


def box(half, pos=(0, 0, 0), r=None) -> np.ndarray:
    h = np.asarray(half, float)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    return _place(corners * h, pos, r)


def cylinder(radius, half_height, pos=(0, 0, 0), r=None, segments: int = 16) -> np.ndarray:
    """Cylinder along local z (a prism of `segments` sides); radius may be (rx, ry)."""
    rx, ry = np.broadcast_to(np.asarray(radius, float), (2,))
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([rx * np.cos(a), ry * np.sin(a)], 1)
    v = np.concatenate([np.c_[ring, np.full(segments, -half_height)],
                        np.c_[ring, np.full(segments, half_height)]])
    return _place(v, pos, r)


def frustum(r_bottom, r_top, half_height, pos=(0, 0, 0), r=None, segments: int = 16) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    c, s = np.cos(a), np.sin(a)
    v = np.concatenate([np.c_[r_bottom * c, r_bottom * s, np.full(segments, -half_height)],
                        np.c_[r_top * c, r_top * s, np.full(segments, half_height)]])
    return _place(v, pos, r)


def ellipsoid(radii, pos=(0, 0, 0), r=None, rings: int = 6, segments: int = 12,
              z_min: float = -1.0) -> np.ndarray:
    """Ellipsoid; z_min in [-1, 1] cuts it flat below that fraction of the z radius (a dome)."""
    rad = np.asarray(radii, float)
    pts = []
    for t in np.linspace(np.arcsin(np.clip(z_min, -1, 1)), np.pi / 2, rings + 1):
        for a in np.linspace(0, 2 * np.pi, segments, endpoint=False):
            pts.append([np.cos(t) * np.cos(a), np.cos(t) * np.sin(a), np.sin(t)])
    v = np.unique(np.round(np.array(pts) * rad, 9), axis=0)
    return _place(v, pos, r)


def capsule(radius, half_length, pos=(0, 0, 0), r=None) -> np.ndarray:
    """Capsule along local z."""
    top = ellipsoid([radius] * 3, (0, 0, half_length), rings=3, segments=10, z_min=0.0)
    bot = top * np.array([1, 1, -1])
    return _place(np.concatenate([top, bot]), pos, r)


def ring_of_boxes(n: int, radius, half_thick, half_height, z, tilt: float = 0.0) -> list[np.ndarray]:
    """n wall segments on a circle of `radius`, tilted outward by `tilt` rad: a closed wall."""
    walls = []
    for k in range(n):
        a = 2 * np.pi * k / n
        # Segment length: the chord, with a little overlap to stay closed.
        half_len = radius * np.sin(np.pi / n) * 1.15
        centre = (radius * np.cos(a), radius * np.sin(a), z)
        walls.append(box((half_thick, half_len, half_height), centre, rot(rz=a) @ rot(ry=tilt)))
    return walls
