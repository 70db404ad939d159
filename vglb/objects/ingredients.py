"""The transport task's ingredients (supplement F.1): 20 rigid foods, 20 granular foods in open
containers, and 12 "sauces" stood in for by free-flowing beads in wide containers.

Sim-free: shapes as convex pieces (vglb.objects.shapes) and particles as plain numbers; the
scene (vglb.sim.scene.build_transport_model) turns them into bodies.

Rigid foods are procedural shapes of their real size and density (each row of RIGID names its
source, or says "not cited"). A granular food is a portion of grains, each a sphere of the
grain's geometric mean diameter (a bean of 17.6 x 9.8 x 5.8 mm is a 10.1 mm sphere) and true
density, in a cup, bowl or jar of its real wall thickness. MuJoCo has no liquid: a sauce is a
portion of 5-7 mm beads with low friction (0.05-0.1, our choice, not a measured sauce property)
that roll and flow out of a tilted container. They model a free-flowing pour only: no viscosity,
no surface tension, no splashing, no wetting, nothing sticks to the container.

A portion is PARTICLES_MIN-PARTICLES_MAX particles, not a full container: physics time grows
faster than linearly with the particles in contact (measured in README, `vglb bench transport`),
and these counts keep a pour rollout within the budget the README states.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vglb.errors import VglbError
from vglb.objects.generators import _cone_wall, _disc, _prism_along, _u, banana_clouds, generate
from vglb.objects.shapes import ObjectShape, Part, box, capsule, ellipsoid, ring_of_boxes

TYPES = ("rigid", "granular", "free_flowing")
PARTICLES_MIN, PARTICLES_MAX = 20, 30
PORTION_FLOOR = 9  # fewest particles a container holds (large grains in a small wide bowl)

_BEAN = ("organic bean grains 17.55 x 9.75 x 5.83 mm, true density 1110-1285 kg/m^3, static friction on "
         "stainless steel 0.30-0.34, glass 0.29-0.32 (J. Food Agric. Environ. 11(1) 2013), "
         "https://avesis.uludag.edu.tr/yayin/b008d960-6edc-45d2-9d02-2849e3c2a739/moisture-dependent-physical-"
         "and-mechanical-properties-of-organic-beans-phaseolus-vulgaris-l")
_CORN = "corn kernels 7-10 x 6-8 mm, 720 kg/m^3: https://hakilotrading.com/corn.php"
_APPLE = "whole apples 0.70-0.85 g/cm^3 (vglb.objects.generators SOURCES, fruit)"


@dataclass(frozen=True)
class Grain:
    """One granular food or sauce: its particles' diameter range (m), density (kg/m^3), sliding
    friction (against the container, plate, table and each other), colour and source."""

    name: str
    diameter: tuple
    density: float
    friction: float
    rgba: tuple
    source: str = "not cited"


def _gmd(*dims_mm) -> float:
    """Geometric mean diameter (m) of a grain's three axes in mm."""
    return float(np.prod(dims_mm) ** (1 / 3) / 1000)


_BEAN_D = _gmd(17.55, 9.75, 5.83)
GRANULAR = [
    Grain("kidney_beans", (_BEAN_D * 0.95, _BEAN_D * 1.05), 1200.0, 0.32, (0.55, 0.12, 0.12, 1), _BEAN),
    Grain("black_beans", (0.0075, 0.0085), 1200.0, 0.32, (0.1, 0.1, 0.12, 1), "bean density and friction: " + _BEAN),
    Grain("navy_beans", (0.0075, 0.0085), 1200.0, 0.32, (0.9, 0.88, 0.8, 1), "bean density and friction: " + _BEAN),
    Grain("pinto_beans", (0.0095, 0.0105), 1200.0, 0.32, (0.75, 0.6, 0.45, 1), "bean density and friction: " + _BEAN),
    Grain("chickpeas", (0.0085, 0.0095), 1200.0, 0.32, (0.85, 0.72, 0.45, 1), "bean density and friction: " + _BEAN),
    Grain("dried_peas", (0.007, 0.008), 1200.0, 0.32, (0.5, 0.65, 0.3, 1), "bean density and friction: " + _BEAN),
    Grain("corn_kernels", (_gmd(7, 6, 4), _gmd(10, 8, 4)), 720.0, 0.32, (0.95, 0.8, 0.2, 1),
          _CORN + "; thickness 4 mm and friction (a bean's) not cited"),
    Grain("coffee_beans", (0.0075, 0.0085), 700.0, 0.32, (0.35, 0.2, 0.1, 1)),
    Grain("peanuts", (0.0095, 0.011), 1000.0, 0.32, (0.8, 0.65, 0.45, 1)),
    Grain("almonds", (0.012, 0.014), 1000.0, 0.32, (0.65, 0.45, 0.3, 1)),
    Grain("hazelnuts", (0.014, 0.016), 1000.0, 0.32, (0.6, 0.4, 0.25, 1)),
    Grain("cashews", (0.011, 0.013), 1000.0, 0.32, (0.9, 0.82, 0.65, 1)),
    Grain("walnut_halves", (0.017, 0.02), 600.0, 0.32, (0.6, 0.42, 0.25, 1)),
    Grain("macaroni", (0.011, 0.013), 500.0, 0.32, (0.95, 0.85, 0.55, 1)),
    Grain("penne", (0.012, 0.014), 500.0, 0.32, (0.95, 0.8, 0.5, 1)),
    Grain("cereal_rings", (0.010, 0.012), 300.0, 0.32, (0.85, 0.6, 0.3, 1)),
    Grain("granola_clusters", (0.013, 0.016), 450.0, 0.32, (0.7, 0.5, 0.3, 1)),
    Grain("grapes", (0.018, 0.021), 1050.0, 0.32, (0.45, 0.6, 0.2, 1)),
    Grain("blueberries", (0.011, 0.013), 1050.0, 0.32, (0.2, 0.2, 0.5, 1)),
    Grain("cherry_tomatoes", (0.02, 0.024), 1000.0, 0.32, (0.85, 0.15, 0.1, 1)),
]
_BEAD = "bead size, friction and density: a modelling choice (no sauce property is modelled)"
FREE_FLOWING = [
    Grain(name, (0.005, 0.007), 1100.0, mu, rgba, _BEAD) for name, mu, rgba in [
        ("ketchup", 0.1, (0.75, 0.1, 0.05, 1)), ("mustard", 0.1, (0.9, 0.75, 0.1, 1)),
        ("mayonnaise", 0.1, (0.95, 0.93, 0.8, 1)), ("soy_sauce", 0.05, (0.2, 0.1, 0.05, 1)),
        ("olive_oil", 0.05, (0.6, 0.6, 0.15, 1)), ("honey", 0.1, (0.85, 0.6, 0.1, 1)),
        ("bbq_sauce", 0.1, (0.35, 0.12, 0.05, 1)), ("hot_sauce", 0.05, (0.85, 0.25, 0.05, 1)),
        ("vinegar", 0.05, (0.75, 0.6, 0.5, 1)), ("sriracha", 0.1, (0.8, 0.15, 0.05, 1)),
        ("ranch", 0.1, (0.92, 0.92, 0.88, 1)), ("teriyaki", 0.05, (0.3, 0.15, 0.05, 1)),
    ]
]


# --- rigid foods -----------------------------------------------------------------------------
# Each: (name, builder(rng) -> list of (cloud, density), material, rgba, source). Sizes in m.

def _round(d_range, squash_range, density):
    def build(rng):
        d, sq = _u(rng, *d_range), _u(rng, *squash_range)
        return [(ellipsoid((d / 2, d / 2, d / 2 * sq), rings=6, segments=14, z_min=-0.85), density)]
    return build


def _long(length, diameter, density, taper=1.0):
    def build(rng):
        ln, d = _u(rng, *length), _u(rng, *diameter)
        if taper < 1.0:
            a0 = d / 2 * np.cos(np.pi / 8)
            return [(_prism_along((-ln / 2, 0, 0), (ln / 2, 0, 0), a0, a0 * taper), density)]
        return [(capsule(d / 2, ln / 2 - d / 2, r=_ALONG_X), density)]
    return build


def _ovoid(lx, ly, lz, density):
    def build(rng):
        a, b, c = _u(rng, *lx), _u(rng, *ly), _u(rng, *lz)
        return [(ellipsoid((a / 2, b / 2, c / 2), rings=6, segments=14, z_min=-0.8), density)]
    return build


def _block(lx, ly, lz, density):
    def build(rng):
        a, b, c = _u(rng, *lx), _u(rng, *ly), _u(rng, *lz)
        return [(box((a / 2, b / 2, c / 2)), density)]
    return build


def _banana(rng):
    clouds, rho, _ = banana_clouds(rng)
    return [(v, rho) for v in clouds]


def _bagel(rng):
    d, h = _u(rng, 0.095, 0.11), _u(rng, 0.025, 0.035)
    ring = d / 2 * 0.68
    return [(v, 300.0) for v in ring_of_boxes(10, ring, d / 2 * 0.3, h / 2, 0.0)]


def _can(rng):
    shape = generate("can", int(rng.integers(1 << 30)))
    return [(p.vertices, p.density) for p in shape.parts]


_ALONG_X = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # local z onto x
RIGID = [
    ("apple", _round((0.070, 0.083), (0.85, 0.95), 775.0), "fruit", (0.75, 0.1, 0.1, 1), _APPLE),
    ("orange", _round((0.060, 0.078), (0.9, 1.0), 775.0), "fruit", (0.95, 0.55, 0.1, 1),
     "orange sizes: vglb.objects.generators SOURCES (fruit); an apple's density"),
    ("lemon", _ovoid((0.07, 0.085), (0.05, 0.06), (0.05, 0.06), 900.0), "fruit", (0.95, 0.9, 0.2, 1)),
    ("banana", _banana, "fruit", (0.95, 0.85, 0.25, 1), "banana sizes and density: vglb.objects.generators SOURCES"),
    ("potato", _ovoid((0.08, 0.11), (0.055, 0.07), (0.045, 0.055), 1080.0), "fruit", (0.7, 0.55, 0.35, 1)),
    ("onion", _round((0.06, 0.08), (0.85, 0.95), 950.0), "fruit", (0.8, 0.6, 0.35, 1)),
    ("tomato", _round((0.06, 0.075), (0.75, 0.85), 950.0), "fruit", (0.85, 0.15, 0.1, 1)),
    ("carrot", _long((0.15, 0.2), (0.025, 0.035), 1030.0, taper=0.35), "fruit", (0.95, 0.5, 0.1, 1)),
    ("cucumber", _long((0.18, 0.22), (0.04, 0.05), 960.0), "fruit", (0.2, 0.45, 0.15, 1)),
    ("zucchini", _long((0.16, 0.22), (0.04, 0.055), 960.0), "fruit", (0.3, 0.5, 0.2, 1)),
    ("eggplant", _ovoid((0.16, 0.21), (0.065, 0.085), (0.065, 0.085), 500.0), "fruit", (0.3, 0.1, 0.3, 1)),
    ("bell_pepper", _round((0.07, 0.09), (0.9, 1.05), 450.0), "fruit", (0.2, 0.6, 0.15, 1)),
    ("bread_roll", _ovoid((0.09, 0.12), (0.065, 0.08), (0.045, 0.06), 250.0), "cardboard", (0.8, 0.6, 0.35, 1)),
    ("half_baguette", _long((0.22, 0.28), (0.05, 0.065), 250.0), "cardboard", (0.85, 0.65, 0.35, 1)),
    ("bagel", _bagel, "cardboard", (0.8, 0.6, 0.3, 1)),
    ("cheese_block", _block((0.09, 0.12), (0.055, 0.07), (0.025, 0.035), 1100.0), "plastic", (0.95, 0.8, 0.3, 1)),
    ("butter_pack", _block((0.11, 0.13), (0.06, 0.07), (0.03, 0.035), 910.0), "cardboard", (0.95, 0.95, 0.7, 1)),
    ("juice_box", _block((0.055, 0.065), (0.035, 0.045), (0.095, 0.11), 1000.0), "cardboard", (0.3, 0.6, 0.9, 1)),
    ("cracker_box", _block((0.18, 0.22), (0.12, 0.15), (0.045, 0.06), 200.0), "cardboard", (0.9, 0.3, 0.2, 1)),
    ("canned_food", _can, "aluminium", (0.7, 0.7, 0.72, 1), "vglb.objects.generators can (full can)"),
]
RIGID_NAMES = [r[0] for r in RIGID]


# --- containers ------------------------------------------------------------------------------
CERAMIC, GLASS, PLASTIC = 2400.0, 2500.0, 1040.0
CONTAINER_SEGMENTS = 12


def container(rng, wide: bool) -> ObjectShape:
    """An open container: a cup or jar (narrow: 6.4-7.8 cm across, 7-11 cm tall, so a side grasp
    spans it) or, `wide`, a bowl (10-15 cm across, 4.5-7 cm tall). Walls of their material's real
    thickness: ceramic 3-6 mm (vglb.objects.generators bowl and cup), glass 3-5 mm, plastic 2-3 mm
    (glass and plastic not cited). Vertical or flaring walls on a flat base."""
    kind = ("ceramic", "glass", "plastic")[int(rng.integers(3))]
    density, t = {"ceramic": (CERAMIC, _u(rng, 0.003, 0.006)), "glass": (GLASS, _u(rng, 0.003, 0.005)),
                  "plastic": (PLASTIC, _u(rng, 0.002, 0.003))}[kind]
    material = {"ceramic": "ceramic", "glass": "glass", "plastic": "plastic"}[kind]
    if wide:
        r_top, h = _u(rng, 0.05, 0.075), _u(rng, 0.045, 0.07)
        r_base = r_top * _u(rng, 0.6, 0.8)
    else:
        r_top, h = _u(rng, 0.032, 0.039), _u(rng, 0.07, 0.11)
        r_base = r_top * _u(rng, 0.85, 1.0)
    n = CONTAINER_SEGMENTS
    clouds = [_disc(n, r_base, 0.0, t)] + _cone_wall(n, r_base, r_top, 0.0, h, t)
    rgba = {"ceramic": (0.92, 0.92, 0.9, 1), "glass": (0.75, 0.85, 0.85, 1), "plastic": (0.3, 0.5, 0.8, 1)}[kind]
    parts = [Part(v, density, material=material) for v in clouds]
    return ObjectShape("container", parts, rgba, params=dict(kind=kind, r_top=r_top, r_base=r_base, h=h, t=t,
                                                              wide=wide))


# --- the plate the ingredients go to ----------------------------------------------------------
PLATE_RADIUS, PLATE_RIM, PLATE_T = 0.13, 0.025, 0.005  # a 26 cm dinner plate (generators.plate's range)


def plate_shape() -> ObjectShape:
    """The one rimmed plate every config delivers to: 26 cm across, a 2.5 cm sloping rim 5 mm
    thick, a flat well 0.65 of its radius (within vglb.objects.generators.plate's ranges)."""
    n = 16
    r_base = PLATE_RADIUS * 0.65
    clouds = [_disc(n, r_base, 0.0, PLATE_T)] + _cone_wall(n, r_base, PLATE_RADIUS, 0.0, PLATE_RIM, PLATE_T)
    return ObjectShape("plate", [Part(v, CERAMIC, material="ceramic") for v in clouds], (0.97, 0.97, 0.95, 1))


# --- an ingredient ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Particles:
    """A portion: `count` spheres of `radius` (m), `density`, sliding `friction`."""

    count: int
    radius: float
    density: float
    friction: float
    rgba: tuple

    @property
    def mass(self) -> float:
        return self.count * self.density * 4 / 3 * np.pi * self.radius**3


def kinds(kind_type: str) -> list[str]:
    if kind_type == "rigid":
        return list(RIGID_NAMES)
    if kind_type == "granular":
        return [g.name for g in GRANULAR]
    if kind_type == "free_flowing":
        return [g.name for g in FREE_FLOWING]
    raise VglbError(f"unknown ingredient type {kind_type!r}; choose one of: {', '.join(TYPES)}")


def kind_type(name: str) -> str:
    for t in TYPES:
        if name in kinds(t):
            return t
    raise VglbError(f"unknown ingredient {name!r}")


def _grain(name: str) -> Grain:
    return next(g for g in GRANULAR + FREE_FLOWING if g.name == name)


def _rng(name: str, seed: int) -> np.random.Generator:
    return np.random.default_rng([int.from_bytes(name.encode()[:8], "little"), int(seed)])


def carrier(name: str, seed: int) -> ObjectShape:
    """What the hand takes: the rigid food itself, or the container of the grains or beads.
    Canonical pose (z up, resting on its base), bounding box centred at the origin."""
    rng = _rng(name, seed)
    t = kind_type(name)
    if t == "rigid":
        build, material, rgba = RIGID[RIGID_NAMES.index(name)][1:4]
        parts = [Part(v, rho, material=material) for v, rho in build(rng)]
        return ObjectShape("rigid", parts, rgba, params=dict(kind=name, seed=int(seed))).centred()
    shape = container(rng, wide=(t == "free_flowing" or rng.random() < 0.4))
    largest = _grain(name).diameter[1] / 2
    if len(portion_lattice(shape.params, largest)) < PARTICLES_MIN:
        shape = container(rng, wide=True)  # a jar too narrow for a portion of these grains
    radius = _portion_draws(name, seed)[0] / 2
    while len(portion_lattice(shape.params, radius)) < PORTION_FLOOR:
        shape = container(rng, wide=True)  # rare: a small bowl and large grains
    shape.params.update(kind=name, seed=int(seed))
    return shape.centred()


def _portion_draws(name: str, seed: int) -> tuple[float, int]:
    """A portion's grain diameter and the count it asks for (before the container's room)."""
    rng = _rng(name + "/portion", seed)
    d = _u(rng, *_grain(name).diameter)
    return d, int(rng.integers(PARTICLES_MIN, PARTICLES_MAX + 1))


def particles(name: str, seed: int) -> Particles | None:
    """The portion in the container (None for a rigid food): a diameter in the grain's range and
    PARTICLES_MIN-PARTICLES_MAX of them, fewer where the container's lattice holds fewer (large
    grains in a narrow jar)."""
    if kind_type(name) == "rigid":
        return None
    g = _grain(name)
    d, count = _portion_draws(name, seed)
    room = len(portion_lattice(carrier(name, seed).params, d / 2))
    return Particles(min(count, room), d / 2, g.density, g.friction, g.rgba)


LATTICE_GAP = 1.05  # lattice spacing over a particle's diameter


def portion_lattice(params: dict, radius: float) -> np.ndarray:
    """Where a portion's particles start, in the container's frame (bounding box centred): a
    square lattice inside its base's inner radius, layer on layer (each offset by half a spacing)
    up to the rim, lowest first."""
    spacing = 2 * radius * LATTICE_GAP
    inner = params["r_base"] - params["t"] / np.cos(np.pi / CONTAINER_SEGMENTS) - radius - 0.001
    z, top, layer, out = -params["h"] / 2 + params["t"] + radius + 0.001, params["h"] / 2 - radius, 0, []
    k = int(np.ceil(inner / spacing)) + 1
    while z <= top:
        shift = 0.5 * spacing * (layer % 2)
        out += [(x * spacing + shift, y * spacing + shift, z) for x in range(-k, k + 1) for y in range(-k, k + 1)
                if (x * spacing + shift) ** 2 + (y * spacing + shift) ** 2 <= inner**2]
        z, layer = z + spacing, layer + 1
    return np.array(out).reshape(-1, 3)


def sources() -> dict:
    out = {g.name: g.source for g in GRANULAR + FREE_FLOWING}
    out.update({r[0]: (r[4] if len(r) > 4 else "not cited") for r in RIGID})
    return out
