"""Cameras in the simulator: multi-view RGB-D + instance-mask rendering of vglb.perception.views' Views.

Array conventions are those of vglb.perception.geometry (K, OpenCV camera-to-world, depth in
metres, mask ids). MuJoCo's cameras look down -z with y up; `_opencv_extrinsics` is the one
place that converts.
"""
from __future__ import annotations

import os

import mujoco
import numpy as np

from vglb.errors import VglbError
from vglb.perception.geometry import MASK_BACKGROUND, MASK_OBJECT, MASK_ROBOT, MASK_TABLE, intrinsics
from vglb.perception.views import View
from vglb.sim.scene import OBJECT_BODY, PARTICLE_PREFIX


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
            # MjrContext.free deletes its GL objects by id in whichever context is current: with
            # another renderer's current it deleted that one's framebuffer (same ids), whose every
            # render then read back the last image (tests/test_camera.py)
            if getattr(self, "gl", None) is not None:
                self.gl.make_current()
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
        if body == obj or model.body(body).name.startswith(PARTICLE_PREFIX):  # a container's contents are the object's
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
