"""One procedural generator per object category of supplement D, plus plates.

A generator draws a distinct shape from a seed: our stand-in for one ShapeNet mesh. Shapes
are in their canonical pose (x the long axis, z up, resting on z = min) and sized against
the Panda's 8 cm gripper opening. SIZE_RANGES states, per category, the bounds of the
canonical bounding box (metres, before augmentation); a test holds every generator to them.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from vglb.errors import VglbError
from vglb.objects.shapes import (ObjectShape, Part, box, capsule, cylinder, ellipsoid, frustum,
                                 ring_of_boxes, rot)

# Plausible bulk densities (kg/m^3) for solid convex pieces of hollow everyday objects.
PLASTIC, CERAMIC, STEEL, WOOD, WICKER, FABRIC = 1000.0, 2300.0, 7800.0, 700.0, 400.0, 80.0
SHELL = 250.0  # a hollow plastic body modelled as a solid block (toy cars and buses)
CAMERA = 650.0  # a camera body: electronics and glass in a shell
CLOTH = (1.0, 0.02, 0.01)  # sliding, torsional, rolling: fabric deforms and damps rocking


def _u(rng, lo, hi):
    return float(rng.uniform(lo, hi))


def camera(rng) -> ObjectShape:
    w, d, h = _u(rng, 0.09, 0.13), _u(rng, 0.04, 0.06), _u(rng, 0.06, 0.085)
    lens_r, lens_l = _u(rng, 0.018, min(0.03, h / 2 - 0.004)), _u(rng, 0.02, 0.045)
    lens_x = _u(rng, -0.15, 0.15) * w
    parts = [Part(box((w / 2, d / 2, h / 2), (0, 0, h / 2)), CAMERA),
             Part(cylinder(lens_r, lens_l / 2, (lens_x, -d / 2 - lens_l / 2, h * 0.45), rot(np.pi / 2)),
                  CAMERA, (0.1, 0.1, 0.1, 1))]
    if rng.random() < 0.7:  # viewfinder hump
        vw = _u(rng, 0.02, 0.04)
        parts.append(Part(box((vw / 2, d * 0.35, 0.008), (lens_x, 0, h + 0.008)), CAMERA))
    return ObjectShape("camera", parts, params=dict(w=w, d=d, h=h, lens_r=lens_r, lens_l=lens_l))


def cap(rng) -> ObjectShape:
    rx, ry, h = _u(rng, 0.075, 0.095), _u(rng, 0.07, 0.09), _u(rng, 0.06, 0.09)
    brim_l, brim_t = _u(rng, 0.05, 0.075), 0.004
    parts = [Part(ellipsoid((rx, ry, h), (0, 0, 0), z_min=0.0, rings=5, segments=14), FABRIC, friction=CLOTH),
             Part(cylinder((brim_l, ry * 0.8), brim_t, (rx * 0.75, 0, brim_t)), FABRIC, friction=CLOTH)]
    return ObjectShape("cap", parts, params=dict(rx=rx, ry=ry, h=h, brim=brim_l))


def basket(rng) -> ObjectShape:
    lx, ly, h = _u(rng, 0.07, 0.12), _u(rng, 0.06, 0.10), _u(rng, 0.06, 0.11)
    t = 0.005
    parts = [Part(box((lx, ly, t), (0, 0, t)), WICKER)]
    for sign in (-1, 1):  # four walls: a hollow box
        parts.append(Part(box((t, ly, h / 2), (sign * (lx - t), 0, h / 2)), WICKER))
        parts.append(Part(box((lx, t, h / 2), (0, sign * (ly - t), h / 2)), WICKER))
    if rng.random() < 0.5:  # carrying handle arching over the long axis
        arc_h = _u(rng, 0.04, 0.08)
        for k in range(5):
            a0, a1 = np.pi * k / 5, np.pi * (k + 1) / 5
            p0 = np.array([-(lx - t) * np.cos(a0), 0, h + arc_h * np.sin(a0)])
            p1 = np.array([-(lx - t) * np.cos(a1), 0, h + arc_h * np.sin(a1)])
            parts.append(Part(np.concatenate([box((0.004, 0.006, 0.004), p0), box((0.004, 0.006, 0.004), p1)]), WICKER))
    return ObjectShape("basket", parts, params=dict(lx=lx, ly=ly, h=h))


def keyboard(rng) -> ObjectShape:
    lx, ly, h = _u(rng, 0.28, 0.40), _u(rng, 0.09, 0.14), _u(rng, 0.015, 0.03)
    tilt_h = _u(rng, 0.0, 0.008)
    parts = [Part(box((lx / 2, ly / 2, h / 2), (0, 0, h / 2)), 600.0)]
    # Key block: a raised slab inset from the frame, and a rear riser for the tilt.
    parts.append(Part(box((lx / 2 - 0.01, ly / 2 - 0.01, 0.003), (0, 0, h + 0.003)), PLASTIC, (0.15, 0.15, 0.15, 1)))
    if tilt_h > 0.001:
        parts.append(Part(box((lx / 2, 0.012, tilt_h / 2), (0, ly / 2 - 0.012, -tilt_h / 2)), 600.0))
    return ObjectShape("keyboard", parts, params=dict(lx=lx, ly=ly, h=h, tilt=tilt_h))


def earphone(rng) -> ObjectShape:
    """Over-ear headphones lying flat: two ear cups joined by an arched headband."""
    span, cup_r, cup_t = _u(rng, 0.12, 0.17), _u(rng, 0.028, 0.042), _u(rng, 0.02, 0.035)
    band_r, band_w = _u(rng, 0.006, 0.01), _u(rng, 0.05, 0.09)
    parts = []
    for sign in (-1, 1):
        parts.append(Part(cylinder(cup_r, cup_t / 2, (sign * span / 2, 0, cup_r), rot(ry=np.pi / 2)), PLASTIC))
    n = 6
    for k in range(n):  # headband: capsules along a half ellipse in the xy plane
        a0, a1 = np.pi * k / n, np.pi * (k + 1) / n
        p0 = np.array([-span / 2 * np.cos(a0), band_w * np.sin(a0), band_r])
        p1 = np.array([-span / 2 * np.cos(a1), band_w * np.sin(a1), band_r])
        mid, vec = (p0 + p1) / 2, p1 - p0
        ang = np.arctan2(vec[1], vec[0])
        parts.append(Part(capsule(band_r, np.linalg.norm(vec) / 2, mid, rot(rz=ang) @ rot(ry=np.pi / 2)), PLASTIC,
                          (0.1, 0.1, 0.1, 1)))
    return ObjectShape("earphone", parts, params=dict(span=span, cup_r=cup_r, cup_t=cup_t, band=band_w))


def bottle(rng) -> ObjectShape:
    r, h = _u(rng, 0.025, 0.04), _u(rng, 0.15, 0.24)
    neck_r, shoulder = _u(rng, 0.011, 0.016), _u(rng, 0.15, 0.3) * h
    body_h = h - shoulder
    neck_h = shoulder * 0.55
    parts = [Part(cylinder(r, body_h / 2, (0, 0, body_h / 2)), 500.0),
             Part(frustum(r, neck_r, (shoulder - neck_h) / 2, (0, 0, body_h + (shoulder - neck_h) / 2)), 500.0),
             Part(cylinder(neck_r, neck_h / 2, (0, 0, h - neck_h / 2)), 500.0, (0.9, 0.9, 0.9, 1))]
    return ObjectShape("bottle", parts, params=dict(r=r, h=h, neck_r=neck_r, shoulder=shoulder))


def bowl(rng) -> ObjectShape:
    r_top, h = _u(rng, 0.06, 0.10), _u(rng, 0.045, 0.085)
    r_base, t = r_top * _u(rng, 0.45, 0.7), 0.003
    n = 12
    tilt = np.arctan2(r_top - r_base, h)
    wall_h = np.hypot(h, r_top - r_base) / 2
    parts = [Part(cylinder(r_base, t, (0, 0, t)), CERAMIC)]
    parts += [Part(w, CERAMIC) for w in ring_of_boxes(n, (r_top + r_base) / 2, t, wall_h, h / 2, tilt)]
    return ObjectShape("bowl", parts, params=dict(r_top=r_top, r_base=r_base, h=h))


def cup(rng) -> ObjectShape:
    r, h, t = _u(rng, 0.03, 0.045), _u(rng, 0.07, 0.11), 0.003
    taper = _u(rng, 0.8, 1.0)
    n = 10
    tilt = np.arctan2(r * (1 - taper), h)
    parts = [Part(cylinder(r * taper, t, (0, 0, t)), CERAMIC)]
    parts += [Part(w, CERAMIC) for w in ring_of_boxes(n, r * (1 + taper) / 2, t, h / 2, h / 2, tilt)]
    # Handle: a C of three boxes on +x.
    hw, hz = _u(rng, 0.02, 0.03), _u(rng, 0.3, 0.4) * h
    hx = r + hw
    parts += [Part(box((hw / 2 + 0.003, 0.005, 0.004), (r + hw / 2, 0, h / 2 + hz)), CERAMIC),
              Part(box((hw / 2 + 0.003, 0.005, 0.004), (r + hw / 2, 0, h / 2 - hz)), CERAMIC),
              Part(box((0.004, 0.005, hz + 0.004), (hx, 0, h / 2)), CERAMIC)]
    return ObjectShape("cup", parts, params=dict(r=r, h=h, taper=taper, handle=hw))


def can(rng) -> ObjectShape:
    r, h = _u(rng, 0.026, 0.036), _u(rng, 0.08, 0.13)
    lip = 0.004
    parts = [Part(cylinder(r, (h - lip) / 2, (0, 0, (h - lip) / 2), segments=18), 900.0),
             Part(cylinder(r * 0.88, lip / 2, (0, 0, h - lip / 2), segments=18), 900.0, (0.8, 0.8, 0.82, 1))]
    return ObjectShape("can", parts, params=dict(r=r, h=h))


def _wheels(lx, ly, wheel_r, wheel_w, inset, colour=(0.05, 0.05, 0.05, 1)) -> list[Part]:
    out = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            out.append(Part(cylinder(wheel_r, wheel_w / 2, (sx * (lx / 2 - inset), sy * (ly / 2 - wheel_w / 2), wheel_r),
                                     rot(np.pi / 2), segments=12), 900.0, colour))
    return out


def bus(rng) -> ObjectShape:
    lx, ly, h = _u(rng, 0.18, 0.28), _u(rng, 0.06, 0.09), _u(rng, 0.07, 0.11)
    wr = _u(rng, 0.012, 0.018)
    parts = [Part(box((lx / 2, ly / 2, (h - wr) / 2), (0, 0, wr + (h - wr) / 2)), SHELL)]
    # Window band: a slightly proud dark strip along both sides.
    parts.append(Part(box((lx / 2 - 0.01, ly / 2 + 0.001, h * 0.12), (0, 0, h * 0.72)), SHELL, (0.15, 0.2, 0.25, 1)))
    parts += _wheels(lx, ly, wr, 0.012, lx * _u(rng, 0.15, 0.22))
    return ObjectShape("bus", parts, params=dict(lx=lx, ly=ly, h=h, wr=wr))


def car(rng) -> ObjectShape:
    lx, ly = _u(rng, 0.12, 0.20), _u(rng, 0.05, 0.08)
    body_h, cabin_h = _u(rng, 0.02, 0.035), _u(rng, 0.015, 0.03)
    wr = _u(rng, 0.01, 0.015)
    cabin_l, cabin_x = lx * _u(rng, 0.4, 0.6), lx * _u(rng, -0.1, 0.1)
    z0 = wr * 0.8
    parts = [Part(box((lx / 2, ly / 2, body_h / 2), (0, 0, z0 + body_h / 2)), SHELL),
             Part(_cabin(cabin_l, ly * 0.85, cabin_h, (cabin_x, 0, z0 + body_h)), SHELL, (0.2, 0.25, 0.3, 1))]
    parts += _wheels(lx, ly, wr, 0.01, lx * _u(rng, 0.15, 0.2))
    return ObjectShape("car", parts, params=dict(lx=lx, ly=ly, body_h=body_h, cabin_h=cabin_h, cabin_l=cabin_l))


def _cabin(length, width, height, base) -> np.ndarray:
    """A trapezoidal cabin: the roof is shorter than the base along x."""
    bx, by, bz = base
    lo = np.array([[sx * length / 2, sy * width / 2, 0] for sx in (-1, 1) for sy in (-1, 1)])
    hi = np.array([[sx * length * 0.32, sy * width * 0.45, height] for sx in (-1, 1) for sy in (-1, 1)])
    return np.concatenate([lo, hi]) + np.array([bx, by, bz])


def knife(rng) -> ObjectShape:
    blade_l, blade_w = _u(rng, 0.11, 0.17), _u(rng, 0.016, 0.03)
    handle_l, handle_w, handle_h = _u(rng, 0.08, 0.11), _u(rng, 0.016, 0.024), _u(rng, 0.014, 0.02)
    blade_t = 0.004
    # The blade tapers to a point; it lies flat, raised to the handle's mid-height.
    tip = np.array([[blade_l, blade_w * 0.1, 0], [blade_l, -blade_w * 0.1, 0]])
    base = np.array([[0, blade_w / 2, 0], [0, -blade_w / 2, 0]])
    blade = np.concatenate([base, tip])
    blade = np.concatenate([blade + [0, 0, handle_h / 2 - blade_t / 2], blade + [0, 0, handle_h / 2 + blade_t / 2]])
    parts = [Part(blade, STEEL, (0.8, 0.8, 0.82, 1)),
             Part(box((handle_l / 2, handle_w / 2, handle_h / 2), (-handle_l / 2, 0, handle_h / 2)), WOOD)]
    return ObjectShape("knife", parts, params=dict(blade_l=blade_l, blade_w=blade_w, handle_l=handle_l))


def plate(rng) -> ObjectShape:
    """Flat and wider than the gripper opening: dinner to deep plates, 5 mm ceramic."""
    r, h, t = _u(rng, 0.08, 0.13), _u(rng, 0.02, 0.035), 0.0025
    r_base = r * _u(rng, 0.55, 0.75)
    tilt = np.arctan2(r - r_base, h)
    parts = [Part(cylinder(r_base, t, (0, 0, t), segments=20), CERAMIC)]
    n = 16
    rim_h = np.hypot(h, r - r_base) / 2
    parts += [Part(w, CERAMIC) for w in ring_of_boxes(n, (r + r_base) / 2, t, rim_h, h / 2, tilt)]
    return ObjectShape("plate", parts, params=dict(r=r, h=h, r_base=r_base))


GENERATORS: dict[str, Callable] = {
    "camera": camera, "cap": cap, "basket": basket, "keyboard": keyboard, "earphone": earphone,
    "bottle": bottle, "bowl": bowl, "cup": cup, "can": can, "bus": bus, "car": car, "knife": knife,
    "plate": plate,
}
CATEGORIES = tuple(GENERATORS)

# (min, max) of the canonical bounding box, full extents in metres.
SIZE_RANGES: dict[str, tuple[tuple, tuple]] = {
    "camera": ((0.09, 0.06, 0.06), (0.13, 0.11, 0.105)),
    "cap": ((0.15, 0.112, 0.06), (0.26, 0.19, 0.09)),
    "basket": ((0.14, 0.12, 0.06), (0.24, 0.20, 0.19)),
    "keyboard": ((0.28, 0.09, 0.018), (0.40, 0.14, 0.045)),
    "earphone": ((0.14, 0.08, 0.056), (0.21, 0.18, 0.084)),
    "bottle": ((0.05, 0.05, 0.15), (0.08, 0.08, 0.24)),
    "bowl": ((0.12, 0.12, 0.045), (0.21, 0.21, 0.09)),
    "cup": ((0.085, 0.06, 0.07), (0.13, 0.105, 0.112)),
    "can": ((0.05, 0.05, 0.08), (0.072, 0.072, 0.13)),
    "bus": ((0.18, 0.06, 0.07), (0.28, 0.095, 0.11)),
    "car": ((0.12, 0.05, 0.04), (0.20, 0.08, 0.085)),
    "knife": ((0.19, 0.016, 0.014), (0.28, 0.03, 0.024)),
    "plate": ((0.16, 0.16, 0.02), (0.27, 0.27, 0.04)),
}


def generate(category: str, seed: int) -> ObjectShape:
    """The shape of `category` drawn from `seed`, bounding box centred at the origin."""
    if category not in GENERATORS:
        raise VglbError(f"unknown category {category!r}; choose one of: {', '.join(CATEGORIES)}")
    rng = np.random.default_rng([_category_salt(category), int(seed)])
    shape = GENERATORS[category](rng)
    shape.params["seed"] = int(seed)
    return shape.centred()


def _category_salt(category: str) -> int:
    # A stable per-category salt (Python's hash() is randomised per process).
    return int.from_bytes(category.encode(), "little") % (2**31)
