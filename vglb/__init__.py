"""vglb: a visually-grounded library of behaviors for table-top manipulation."""
import ctypes.util
import os


def _choose_gl_backend() -> None:
    # Headless rendering: EGL (Mesa renders on the CPU), OSMesa where no EGL library exists.
    # MuJoCo reads MUJOCO_GL when it is first imported, so this runs before any import of it.
    if "MUJOCO_GL" in os.environ:
        return
    if ctypes.util.find_library("EGL") is None and ctypes.util.find_library("OSMesa") is not None:
        os.environ["MUJOCO_GL"] = "osmesa"
    else:
        os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])


_choose_gl_backend()
# Mesa's CPU rasteriser (llvmpipe) renders in the calling thread, not in a thread per core:
# at 128 px its threads cost more than they save, and workers already use every core. The
# same pixels (5 views RGB-D + mask: 12-13 ms against 14-25 ms, 2026-12-23, 2-core Xeon).
os.environ.setdefault("LP_NUM_THREADS", "0")

__version__ = "0.1.0"

from vglb import tasks as _tasks  # noqa: E402,F401  (registers vglb/Grasp-v0, vglb/Push-v0)
