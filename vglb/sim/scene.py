"""The table-top scene: floor, table, lights, the Panda, and one object of convex pieces.

The world's frame and the table's place are vglb.world's.
"""
from __future__ import annotations

import functools

import mujoco

from vglb.objects.materials import ROLLING, TABLE_MATERIAL, TORSIONAL, friction
from vglb.objects.shapes import ObjectShape
from vglb.sim.robot import (FLOOR_BITS, OBJECT_BITS, PAD_GEOMS, STIFF_SOLIMP, STIFF_SOLREF, TABLE_BITS,
                            load_panda_spec)
from vglb.world import TABLE_CENTRE, TABLE_HALF, TABLE_TOP, WORKSPACE_CENTRE, on_table  # noqa: F401

TIMESTEP = 0.002
SUBSTEPS = 20  # 25 Hz control, as the paper's simulation
CONTROL_DT = TIMESTEP * SUBSTEPS
OBJECT_BODY = "object"
TABLE_GEOM = "table"


@functools.lru_cache(maxsize=1)
def _base_spec() -> mujoco.MjSpec:
    spec = load_panda_spec(base_pos=(0.0, 0.0, TABLE_TOP))
    spec.modelname = "vglb_tabletop"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0  # stiffer friction cone: grasps slip less, as with real pads
    vis = spec.visual
    vis.global_.fovy = 45.0
    vis.global_.ipd = 0.0  # mono cameras: no stereo eye offset in the extrinsics
    vis.global_.offwidth = vis.global_.offheight = 128
    vis.map.znear = 0.01
    vis.map.zfar = 10.0
    vis.headlight.ambient = [0.35, 0.35, 0.35]
    vis.headlight.diffuse = [0.45, 0.45, 0.45]
    vis.headlight.specular = [0.0, 0.0, 0.0]
    vis.quality.shadowsize = 0
    vis.quality.offsamples = 0  # no multisampling: blended edge pixels would corrupt mask ids and depth
    world = spec.worldbody
    floor = world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[8, 8, 0.1],
                           rgba=[0.55, 0.57, 0.6, 1])
    table = world.add_geom(name=TABLE_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX,
                           size=[TABLE_HALF[0], TABLE_HALF[1], TABLE_TOP / 2],
                           pos=[TABLE_CENTRE[0], TABLE_CENTRE[1], TABLE_TOP / 2],
                           rgba=[0.72, 0.6, 0.45, 1])
    floor.contype, floor.conaffinity = FLOOR_BITS
    table.contype, table.conaffinity = TABLE_BITS
    # Dynamic contacts take the larger of the two geoms' friction: the robot's geoms (robot.py)
    # and the floor have none of their own, so the table's pad value rules the pads' and links'
    # contacts with the table top, and an object's table value its contacts with links and the floor.
    table.friction = list(friction("pad", TABLE_MATERIAL))
    floor.friction = [0.0, 0.0, 0.0]
    world.add_light(name="sun", pos=[0.5, 0.3, 2.5], dir=[-0.1, -0.1, -1.0], diffuse=[0.5, 0.5, 0.5],
                    castshadow=False, type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    return spec


def add_object(spec: mujoco.MjSpec, shape: ObjectShape, pos, quat, name: str = OBJECT_BODY) -> None:
    """Add `shape` as a free body of convex mesh pieces; masses come from volume x density."""
    body = spec.worldbody.add_body(name=name, pos=list(pos), quat=list(quat))
    body.add_freejoint(name=f"{name}_joint")
    for i, part in enumerate(shape.parts):
        mesh = spec.add_mesh(name=f"{name}_part{i}", uservert=part.vertices.astype(float).flatten().tolist())
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
        geom = body.add_geom(name=f"{name}_part{i}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name,
                             density=part.density, rgba=list(part.rgba or shape.rgba))
        add_object_geom(spec, geom, part.material)


def add_object_geom(spec: mujoco.MjSpec, geom, material: str) -> None:
    """Give an object's geom (named) its collision bits and its contact pairs with the two
    fingertip pads and the table top, each with that pair's friction (vglb.objects.materials).
    The pads' contacts are as stiff as the hand's stops (1.5 mm at most under 70 N); the table's
    keep MuJoCo's default softness. Condim 4 (torsional friction) on the pads, as a pad's
    finite area resists twisting; 3 on the table."""
    geom.contype, geom.conaffinity = OBJECT_BITS
    geom.friction = list(friction("table", material))
    for other in (*PAD_GEOMS, TABLE_GEOM):
        pad = other != TABLE_GEOM
        mu, torsion, rolling = friction("pad" if pad else "table", material)
        pair = spec.add_pair(name=f"{other}/{geom.name}", geomname1=other, geomname2=geom.name)
        pair.condim = 4 if pad else 3
        pair.friction = [mu, mu, torsion, rolling, rolling]
        if pad:
            pair.solref, pair.solimp = STIFF_SOLREF, STIFF_SOLIMP


def build_model(shape: ObjectShape, pos, quat, timestep: float = TIMESTEP) -> mujoco.MjModel:
    """Compile the scene with `shape` placed at pos / quat (wxyz); `timestep`: the physics step
    (s; CONTROL_DT must be a whole number of them)."""
    spec = _base_spec().copy()
    spec.option.timestep = timestep
    add_object(spec, shape, pos, quat)
    return spec.compile()


# -- transport: a fixed plate and a portion of particles ----------------------------------------
PLATE_BODY = "plate"
PARTICLE_PREFIX = "particle"
# Particles touch each other, the table and floor (bit 1), the arm's links (2), objects: the
# container and the plate (4), and the fingertip pads (16). The plate is struck by objects,
# particles and links, never by the table it is fixed on.
PARTICLE_BITS = (32, 1 | 2 | 4 | 16 | 32)
PLATE_BITS = (1 | 4, 2 | 4)


def add_plate(spec: mujoco.MjSpec, shape: ObjectShape, pos) -> None:
    """The plate, fixed to the table at `pos` (its base on the table top): a static body, as a
    plate that the ingredient never moves (ours: a plate knocked aside would be a failure we
    do not model)."""
    body = spec.worldbody.add_body(name=PLATE_BODY, pos=list(pos))
    for i, part in enumerate(shape.parts):
        mesh = spec.add_mesh(name=f"{PLATE_BODY}_part{i}", uservert=part.vertices.astype(float).flatten().tolist())
        geom = body.add_geom(name=f"{PLATE_BODY}_part{i}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh.name,
                             rgba=list(part.rgba or shape.rgba))
        geom.contype, geom.conaffinity = PLATE_BITS
        geom.friction = list(friction("table", part.material))


def add_particles(spec: mujoco.MjSpec, portion, positions) -> None:
    """One free sphere per position. A particle's geom has priority over what it meets, so its
    own friction (the grain's or bead's) governs its contacts with the container, plate and table."""
    for i, p in enumerate(positions):
        body = spec.worldbody.add_body(name=f"{PARTICLE_PREFIX}{i}", pos=[float(x) for x in p])
        body.add_freejoint(name=f"{PARTICLE_PREFIX}{i}_joint")
        geom = body.add_geom(name=f"{PARTICLE_PREFIX}{i}", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                             size=[portion.radius, 0.0, 0.0], density=portion.density, rgba=list(portion.rgba))
        geom.contype, geom.conaffinity = PARTICLE_BITS
        geom.priority = 1
        geom.condim = 3
        # MuJoCo's default contact softness (solref 0.02 s) lets a grain that falls 16 cm onto the
        # plate sink through its 5 mm base (tests/test_transport.py watches every step): the
        # particles' contacts are as stiff as the hand's stops.
        geom.solref, geom.solimp = STIFF_SOLREF, STIFF_SOLIMP
        geom.friction = [portion.friction, TORSIONAL, ROLLING]


def build_transport_model(shape: ObjectShape, plate: ObjectShape, plate_pos, portion=None,
                          particle_positions=(), timestep: float = TIMESTEP) -> mujoco.MjModel:
    """The table-top scene with `shape` (the food, or the container) as the object, the plate
    fixed at `plate_pos`, and the portion's particles at `particle_positions` (world; the env
    moves them into the container at every reset)."""
    spec = _base_spec().copy()
    spec.option.timestep = timestep
    add_object(spec, shape, (0, 0, 1), (1, 0, 0, 0))
    add_plate(spec, plate, plate_pos)
    if portion is not None:
        add_particles(spec, portion, particle_positions)
    return spec.compile()
