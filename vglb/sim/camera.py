"""Cameras: view specifications, view layouts, and multi-view RGB-D + instance-mask rendering.

Array conventions are those of vglb.perception.geometry (K, OpenCV camera-to-world, depth in
metres, mask ids). MuJoCo's cameras look down -z with y up; `_opencv_extrinsics` is the one
place that converts.
"""
from __future__ import annotations

import os
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from vglb.errors import VglbError
from vglb.perception.geometry import MASK_BACKGROUND, MASK_OBJECT, MASK_ROBOT, MASK_TABLE, intrinsics
from vglb.sim.scene import OBJECT_BODY, WORKSPACE_CENTRE
DEFAULT_LOOKAT = tuple(WORKSPACE_CENTRE + np.array([0.0, 0.0, 0.05]))


@dataclass(frozen=True)
class View:
    """A camera on a sphere around `lookat`: azimuth 0 looks from the table front (+x) back
    toward the robot, positive azimuth moves toward +y; elevation is above the table plane."""

    azimuth: float = 0.0     # degrees
    elevation: float = 40.0  # degrees
    distance: float = 0.8    # metres
    lookat: tuple = DEFAULT_LOOKAT
    fovy: float = 45.0       # degrees, vertical

    def __post_init__(self):
        if not (0.0 < self.distance < 10.0):
            raise VglbError(f"camera distance must be in (0, 10) m, got {self.distance}")
        if not (-90.0 <= self.elevation <= 90.0):
            raise VglbError(f"camera elevation must be in [-90, 90] deg, got {self.elevation}")
        if not (1.0 <= self.fovy <= 170.0):
            raise VglbError(f"camera fovy must be in [1, 170] deg, got {self.fovy}")
        object.__setattr__(self, "lookat", tuple(float(x) for x in self.lookat))

    @property
    def position(self) -> np.ndarray:
        az, el = np.deg2rad(self.azimuth), np.deg2rad(self.elevation)
        offset = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        return np.asarray(self.lookat) + self.distance * offset

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "View":
        return cls(**{**d, "lookat": tuple(d.get("lookat", DEFAULT_LOOKAT))})


def paper_views(elevation: float = 40.0, distance: float = 0.65) -> list[View]:
    """The paper's 5 views: azimuth -90, -45, 0, 45, 90 deg relative to the table front."""
    return [View(az, elevation, distance) for az in (-90.0, -45.0, 0.0, 45.0, 90.0)]


def original_views() -> list[View]:
    """The original code's layout: radius 0.5 m, pitch 20/40/60 deg, yaw every 36 deg (30 views)."""
    return [View(yaw, pitch, 0.5) for pitch in (20.0, 40.0, 60.0) for yaw in np.arange(0.0, 360.0, 36.0)]


def sample_views(rng: np.random.Generator, n: int, azimuth=(-90.0, 90.0), elevation=(20.0, 60.0),
                 distance=(0.6, 1.0), lookat_jitter: float = 0.0) -> list[View]:
    """n random views on a hemisphere shell, uniform in azimuth, elevation and distance."""
    for name, (lo, hi) in (("azimuth", azimuth), ("elevation", elevation), ("distance", distance)):
        if lo > hi:
            raise VglbError(f"{name} range must be (low, high), got ({lo}, {hi})")
    views = []
    for _ in range(int(n)):
        look = np.asarray(DEFAULT_LOOKAT) + rng.uniform(-lookat_jitter, lookat_jitter, 3) * [1, 1, 0]
        views.append(View(float(rng.uniform(*azimuth)), float(rng.uniform(*elevation)),
                          float(rng.uniform(*distance)), tuple(look)))
    return views


def _opencv_extrinsics(glcam_left, glcam_right) -> np.ndarray:
    """Camera-to-world (OpenCV axes) from MuJoCo's GL camera pair (averaged: mono render)."""
    pos = (np.asarray(glcam_left.pos) + np.asarray(glcam_right.pos)) / 2
    fwd = (np.asarray(glcam_left.forward) + np.asarray(glcam_right.forward)) / 2
    up = (np.asarray(glcam_left.up) + np.asarray(glcam_right.up)) / 2
    fwd /= np.linalg.norm(fwd)
    up = up - fwd * (up @ fwd)
    up /= np.linalg.norm(up)
    right = np.cross(fwd, up)
    tf = np.eye(4)
    tf[:3, 0], tf[:3, 1], tf[:3, 2], tf[:3, 3] = right, -up, fwd, pos
    return tf


class MultiViewRenderer:
    """Offscreen renderer of rgb (uint8), depth (float32 m), mask (int32 instance ids), K and
    camera-to-world extrinsics for any list of Views. Shadows and reflections are off: on a
    CPU they cost far more than they show."""

    def __init__(self, model: mujoco.MjModel, width: int = 128, height: int = 128):
        if width < 8 or height < 8 or width > 4096 or height > 4096:
            raise VglbError(f"image size must be within 8..4096 px, got {width}x{height}")
        self.model, self.width, self.height = model, int(width), int(height)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        self.gl = _gl_context(self.width, self.height)
        self.gl.make_current()
        self.ctx = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.ctx)
        self.scene = mujoco.MjvScene(model, maxgeom=1000)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = 0
        self.option = mujoco.MjvOption()
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.rect = mujoco.MjrRect(0, 0, self.width, self.height)
        self._rgb = np.zeros((self.height, self.width, 3), np.uint8)
        self._depth = np.zeros((self.height, self.width), np.float32)
        self._seg = np.zeros((self.height, self.width, 3), np.uint8)
        self.geom_instance = _geom_instances(model)

    def close(self) -> None:
        if getattr(self, "ctx", None) is not None:
            self.ctx.free()
            self.ctx = None
        if getattr(self, "gl", None) is not None:
            self.gl.free()
            self.gl = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def render(self, data: mujoco.MjData, views: list[View]) -> list[dict]:
        self.gl.make_current()
        return [self._render_one(data, v) for v in views]

    def _render_one(self, data: mujoco.MjData, view: View) -> dict:
        m, scn = self.model, self.scene
        m.vis.global_.fovy = view.fovy
        self.cam.lookat[:] = view.lookat
        self.cam.distance = view.distance
        self.cam.azimuth = view.azimuth + 180.0  # MuJoCo's azimuth is the viewing direction
        self.cam.elevation = -view.elevation
        mujoco.mjv_updateScene(m, data, self.option, None, self.cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        mujoco.mjr_render(self.rect, scn, self.ctx)
        mujoco.mjr_readPixels(self._rgb, self._depth, self.rect, self.ctx)
        near, far = scn.camera[0].frustum_near, scn.camera[0].frustum_far
        zbuf = np.flipud(self._depth)
        depth = (near / (1.0 - zbuf * (1.0 - near / far))).astype(np.float32)
        depth[zbuf >= 1.0] = 0.0
        rgb = np.flipud(self._rgb).copy()
        # Segmentation pass: each scene geom drawn in a flat colour that encodes its index.
        scn.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 1
        scn.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
        mujoco.mjr_render(self.rect, scn, self.ctx)
        mujoco.mjr_readPixels(self._seg, None, self.rect, self.ctx)
        scn.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 0
        scn.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
        seg = np.flipud(self._seg).astype(np.int64)
        idx = seg[..., 0] + (seg[..., 1] << 8) + (seg[..., 2] << 16) - 1  # scene geom index, -1 none
        lut = np.full(scn.ngeom + 1, MASK_BACKGROUND, np.int32)
        for i in range(scn.ngeom):
            g = scn.geoms[i]
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lut[i] = self.geom_instance[g.objid]
        mask = lut[np.clip(idx, -1, scn.ngeom - 1)]
        mask[idx < 0] = MASK_BACKGROUND
        K = intrinsics(self.width, self.height, view.fovy)
        ext = _opencv_extrinsics(scn.camera[0], scn.camera[1])
        return {"rgb": rgb, "depth": depth, "mask": mask.astype(np.int32), "K": K, "extrinsics": ext}


def _geom_instances(model: mujoco.MjModel) -> np.ndarray:
    inst = np.full(model.ngeom, MASK_BACKGROUND, np.int32)
    obj = model.body(OBJECT_BODY).id
    for g in range(model.ngeom):
        name = model.geom(g).name
        body = model.geom_bodyid[g]
        if body == obj:
            inst[g] = MASK_OBJECT
        elif model.body(body).name.startswith("panda_"):
            inst[g] = MASK_ROBOT
        elif name == "table":
            inst[g] = MASK_TABLE
    return inst


def _gl_context(width: int, height: int):
    """A headless GL context of the backend chosen in vglb/__init__.py (MUJOCO_GL)."""
    backend = os.environ.get("MUJOCO_GL", "egl").lower()
    try:
        # Import the backend explicitly: if mujoco was imported before vglb chose one, its
        # default (glfw) needs a display that a headless machine does not have.
        if backend == "egl":
            from mujoco.egl import GLContext
        elif backend == "osmesa":
            from mujoco.osmesa import GLContext
        else:
            GLContext = mujoco.GLContext
        return GLContext(width, height)
    except Exception as err:  # pragma: no cover - depends on the machine's GL stack
        raise RuntimeError(
            f"no headless OpenGL with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} ({err}); "
            "install Debian's libegl1 (egl) or libosmesa6 and set MUJOCO_GL=osmesa") from err
