"""The table-top scene: floor, table, lights, the Panda, and one object of convex pieces.

The world's frame and the table's place are vglb.world's.
"""
from __future__ import annotations

import functools

import mujoco

from vglb.objects.shapes import ObjectShape
from vglb.sim.robot import load_panda_spec
from vglb.world import TABLE_CENTRE, TABLE_HALF, TABLE_TOP, WORKSPACE_CENTRE, on_table  # noqa: F401

TIMESTEP = 0.002
SUBSTEPS = 20  # 25 Hz control, as the paper's simulation
CONTROL_DT = TIMESTEP * SUBSTEPS
OBJECT_BODY = "object"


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
    table = world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX,
                           size=[TABLE_HALF[0], TABLE_HALF[1], TABLE_TOP / 2],
                           pos=[TABLE_CENTRE[0], TABLE_CENTRE[1], TABLE_TOP / 2],
                           rgba=[0.72, 0.6, 0.45, 1])
    for g in (floor, table):
        g.contype, g.conaffinity = 1, 3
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
        geom.contype, geom.conaffinity = 1, 3
        if part.friction is not None:
            geom.friction, geom.condim = list(part.friction), 6


def build_model(shape: ObjectShape, pos, quat, timestep: float = TIMESTEP) -> mujoco.MjModel:
    """Compile the scene with `shape` placed at pos / quat (wxyz); `timestep`: the physics step
    (s; CONTROL_DT must be a whole number of them)."""
    spec = _base_spec().copy()
    spec.option.timestep = timestep
    add_object(spec, shape, pos, quat)
    return spec.compile()
