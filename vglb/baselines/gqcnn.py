"""The Dex-Net grasp planner: a GQ-CNN (Dex-Net 2.0's network) ranking antipodal top-down grasps
by the cross-entropy method (Dex-Net 2.1's policy). Written and trained here; no public weights.

Image: a top-down height map of the object fused from the given cameras (depth and object mask,
vglb.perception.geometry.object_cloud), i.e. an orthographic virtual overhead camera over the
table: the table is height 0, each HM_RES cell holds the highest object point in it, and holes
of one cell (sparse pixels) are closed. Any camera placement gives the same kind of image.

Grasp: (x, y) of the centre, the closing axis' angle theta in the table plane (mod pi) and the
fingertips' height above the table; executed as a top-down grasp, fingers opened fully, through
the library's grasp phase machine (approach, descend, close, lift, carry to the goal), so it
differs from the library's top grasps only in where the hand goes.

Network (Dex-Net 2.0, Mahler et al. 2017): a 32 x 32 crop of the height map centred on
the grasp and turned so its axis is the crop's rows, minus the fingertips' height; conv 7x7x64,
5x5x64, max-pool 2, 3x3x64, 3x3x64, max-pool 2, fc 1024; the fingertips' height through fc 16;
both into fc 1024, fc 2 (softmax: success).

Labels, analytic (Dex-Net's robust quality): on a training config the true object (the
simulator's collision geometry, by ray casting) under N_PERTURB perturbations of the grasp
(centre PERTURB_XY, angle PERTURB_THETA, height PERTURB_Z); a perturbed grasp holds when both
jaws, closing along the axis from fully open, meet the object inside the stroke, neither
finger lands on the object on the way down, the object under the hand's body is lower than
the fingers are long, and the contact line lies inside both contacts' friction cones, with the
pad-object friction of the world (vglb.objects.materials). Quality = the fraction that hold;
a grasp is labelled robust at ROBUST. Then fine-tuned on executed outcomes of its own grasps
on the training configs (the paper's planner was "fine-tuned on the same labels": the outcomes
of running grasps in this simulator).
"""
from __future__ import annotations

import time

import mujoco
import numpy as np
import torch
from scipy.ndimage import grey_closing, map_coordinates, sobel
from torch import nn

from vglb.behaviors.base import AbstractState, VisualPolicy
from vglb.behaviors.grasp import PlannedGrasp
from vglb.errors import VglbError
from vglb.paths import read_checkpoint, write_checkpoint
from vglb.perception.geometry import object_cloud
from vglb.sim.robot import FINGER_OPEN, FINGERTIP_BELOW_TCP, STROKE, hand_rotation
from vglb.world import TABLE_TOP

PLANNER_FORMAT, PLANNER_VERSION = "vglb grasp planner", 1

HM_RES = 0.004        # m per height-map cell
HM_CELLS = 96         # cells per side: 0.384 m around the object's centre
CROP = 32             # cells: 0.128 m, the open hand (8 cm) with a finger's width to spare each side
EDGE_SLOPE = 0.5      # rise per run: an edge of the height map (2 mm over a 4 mm cell)
ANTIPODAL_DEG = 30.0  # sampling: the two edges' directions within this of opposite
MAX_SPAN = STROKE - 0.005  # m: contact to contact, inside the open hand
TIP_DEPTH = (0.005, 0.035)  # m: the fingertips below the highest point between the jaws
TIP_MIN = 0.002       # m: the fingertips' lowest height above the table
# The hand's collision geometry in the TCP frame (tests/test_planners.py measures it on the model):
FINGER_SPAN = (0.040, 0.066)  # m: a fully open finger, from the centre along the closing axis
FINGER_HALF_WIDTH = 0.0105    # m: half a finger's width across it
HAND_HALF = (0.104, 0.032)    # m: the hand's body, half along the closing axis and across
HAND_ABOVE_TIP = 0.046        # m: the hand's body above the fingertips
CONTACT_ABOVE_TIP = 0.005  # m: where a pad meets the object, above its tip
N_PERTURB = 10
PERTURB_XY = 0.003    # m: the world's perception offset (vglb.behaviors.rollout.PERCEPTION_NOISE)
PERTURB_THETA = np.deg2rad(5.0)
PERTURB_Z = 0.003
ROBUST = 0.5
CEM = {"initial": 100, "iterations": 3, "samples": 50, "elite": 0.25, "components": 3}  # Dex-Net 2.1's steps, our sizes


# -- the height map and grasps on it ------------------------------------------------------------

class HeightMap:
    """hm[i, j]: height above the table of cell (i, j), i along world x, j along y; `origin` is the
    world xy of cell (0, 0)'s corner."""

    def __init__(self, heights: np.ndarray, origin: np.ndarray):
        self.heights, self.origin = heights.astype(np.float32), np.asarray(origin, float)

    @classmethod
    def from_views(cls, views: list[dict]) -> "HeightMap":
        pts, _, _ = object_cloud(views)  # ObjectNotSeen when the cameras miss it
        return cls.from_points(pts)

    @classmethod
    def from_points(cls, pts: np.ndarray) -> "HeightMap":
        origin = pts[:, :2].mean(0) - HM_RES * HM_CELLS / 2
        ij = np.floor((pts[:, :2] - origin) / HM_RES).astype(int)
        ok = np.all((ij >= 0) & (ij < HM_CELLS), axis=1)
        hm = np.zeros((HM_CELLS, HM_CELLS), np.float32)
        np.maximum.at(hm, (ij[ok, 0], ij[ok, 1]), np.maximum(pts[ok, 2] - TABLE_TOP, 0.0))
        return cls(grey_closing(hm, size=3), origin)

    def cells(self, xy: np.ndarray) -> np.ndarray:
        """Fractional cell coordinates of world points (..., 2), cell centres at whole numbers."""
        return (np.asarray(xy) - self.origin) / HM_RES - 0.5

    def world(self, cells: np.ndarray) -> np.ndarray:
        return self.origin + (np.asarray(cells, float) + 0.5) * HM_RES

    def sample(self, xy: np.ndarray) -> np.ndarray:
        c = self.cells(xy).reshape(-1, 2).T
        return map_coordinates(self.heights, c, order=1, mode="constant", cval=0.0).reshape(np.shape(xy)[:-1])

    def crops(self, grasps: np.ndarray) -> np.ndarray:
        """(N, CROP, CROP) crops centred on each grasp, rows along its axis, minus its tip height."""
        g = np.atleast_2d(grasps)
        k = (np.arange(CROP) - CROP / 2 + 0.5) * HM_RES
        a, b = np.meshgrid(k, k, indexing="ij")  # a along the axis, b across
        c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
        x = g[:, 0, None, None] + a * c[:, None, None] - b * s[:, None, None]
        y = g[:, 1, None, None] + a * s[:, None, None] + b * c[:, None, None]
        h = self.sample(np.stack([x, y], -1))
        return (h - g[:, 3, None, None]).astype(np.float32)


def antipodal_candidates(hm: HeightMap, rng: np.random.Generator, n: int) -> np.ndarray:
    """Up to n grasps (x, y, theta, tip height) across pairs of height-map edges whose uphill
    directions are opposite within ANTIPODAL_DEG and at most MAX_SPAN apart (Dex-Net 2.1's
    antipodal sampling on the depth image)."""
    h = hm.heights
    gx, gy = sobel(h, axis=0) / (8 * HM_RES), sobel(h, axis=1) / (8 * HM_RES)
    mag = np.hypot(gx, gy)
    edge = mag > EDGE_SLOPE
    starts = np.argwhere(edge)
    if not len(starts):
        return np.zeros((0, 4))
    starts = starts[rng.integers(len(starts), size=4 * n)]
    d = np.stack([gx[starts[:, 0], starts[:, 1]], gy[starts[:, 0], starts[:, 1]]], 1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    steps = np.arange(1, int(MAX_SPAN / HM_RES) + 1)
    q = np.rint(starts[:, None, :] + steps[None, :, None] * d[:, None, :]).astype(int)
    inside = np.all((q >= 0) & (q < HM_CELLS), axis=2)
    q = np.clip(q, 0, HM_CELLS - 1)
    qg = np.stack([gx[q[..., 0], q[..., 1]], gy[q[..., 0], q[..., 1]]], -1) / np.maximum(mag[q[..., 0], q[..., 1]], 1e-9)[..., None]
    opposite = (qg * d[:, None, :]).sum(-1) < -np.cos(np.deg2rad(ANTIPODAL_DEG))
    hit = inside & edge[q[..., 0], q[..., 1]] & opposite
    found = hit.any(1)
    if not found.any():
        return np.zeros((0, 4))
    first = hit.argmax(1)[found]
    p0, d = starts[found], d[found]
    p1 = q[found, first]
    centre = hm.world((p0 + p1) / 2)
    theta = np.mod(np.arctan2(d[:, 1], d[:, 0]), np.pi)
    t = np.linspace(0.0, 1.0, 9)
    top = hm.sample(hm.world(p0[:, None, :] + t[None, :, None] * (p1 - p0)[:, None, :])).max(1)
    tip = np.maximum(top - rng.uniform(*TIP_DEPTH, size=len(top)), TIP_MIN)
    return np.column_stack([centre, theta, tip])[:n]


# -- analytic labels on the true object ------------------------------------------------------------

class RayCaster:
    """Rays against the object's collision geoms only (group 0, not the world body's table)."""

    def __init__(self, env):
        self.model, self.data = env.model, env.data
        self.body = env.obj_body
        self.group = np.array([1, 0, 0, 0, 0, 0], np.uint8)
        self.mu = {}
        for g in range(self.model.ngeom):
            if self.model.geom_bodyid[g] == self.body:
                pair = self.model.pair(f"left_pad/{self.model.geom(g).name}")
                self.mu[g] = float(pair.friction[0])

    def cast(self, start, direction) -> tuple:
        """(distance or -1, unit normal, geom id) of the first object surface along the ray."""
        gid, n = np.array([-1], np.int32), np.zeros(3)
        dist = mujoco.mj_ray(self.model, self.data, np.asarray(start, float), np.asarray(direction, float),
                              self.group, 0, -1, gid, n)
        if gid[0] < 0 or self.model.geom_bodyid[gid[0]] != self.body:
            return -1.0, n, -1
        return dist, n, int(gid[0])


def grasp_holds(ray: RayCaster, g: np.ndarray) -> bool:
    """Whether the top-down grasp g = (x, y, theta, tip height) holds the object (see the module
    docstring: contact inside the stroke, collision-free descent, friction cones)."""
    x, y, th, tip = g
    a = np.array([np.cos(th), np.sin(th), 0.0])
    across = np.array([-a[1], a[0], 0.0])
    tip_z = TABLE_TOP + tip
    centre = np.array([x, y, tip_z + CONTACT_ABOVE_TIP])
    down = np.array([0.0, 0.0, -1.0])
    high = TABLE_TOP + 1.0  # rays down start clear of any object

    def top_over(points) -> float:  # the object's highest point over each (x, y), or the table
        tops = [high - d for d in (ray.cast([p[0], p[1], high], down)[0] for p in points) if d >= 0]
        return max(tops, default=TABLE_TOP)

    on_axis, off_axis = np.linspace(*FINGER_SPAN, 3), np.linspace(-FINGER_HALF_WIDTH, FINGER_HALF_WIDTH, 3)
    fingers = [centre + side * s * a + w * across for side in (-1, 1) for s in on_axis for w in off_axis]
    if top_over(fingers) > tip_z:  # a finger lands on the object on the way down
        return False
    body = [centre + s * a + w * across for s in np.linspace(-HAND_HALF[0], HAND_HALF[0], 9)
            for w in np.linspace(-HAND_HALF[1], HAND_HALF[1], 3)]
    if top_over(body) > tip_z + HAND_ABOVE_TIP:  # the hand's body meets the object before the fingers arrive
        return False
    jaws = jaw_contacts(ray, centre, a)
    return jaws is not None and in_friction_cones(ray, *jaws)


def jaw_contacts(ray: RayCaster, centre: np.ndarray, axis: np.ndarray):
    """Where two jaws, closing along `axis` from fully open about `centre`, meet the object:
    ((c1, n1, geom1), (c2, n2, geom2)), or None when either misses within the stroke."""
    d1, n1, g1 = ray.cast(centre - FINGER_OPEN * axis, axis)
    d2, n2, g2 = ray.cast(centre + FINGER_OPEN * axis, -axis)
    if d1 < 0 or d2 < 0 or d1 + d2 >= STROKE:
        return None
    return (centre - FINGER_OPEN * axis + d1 * axis, n1, g1), (centre + FINGER_OPEN * axis - d2 * axis, n2, g2)


def in_friction_cones(ray: RayCaster, jaw1: tuple, jaw2: tuple) -> bool:
    """Whether the line between the two contacts lies inside both contacts' friction cones
    (the world's pad friction of the piece each touches)."""
    (c1, n1, g1), (c2, n2, g2) = jaw1, jaw2
    line = (c2 - c1) / max(np.linalg.norm(c2 - c1), 1e-9)
    return bool(line @ -n1 >= np.cos(np.arctan(ray.mu[g1])) and -line @ -n2 >= np.cos(np.arctan(ray.mu[g2])))


def robust_quality(ray: RayCaster, grasps: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The fraction of N_PERTURB perturbations of each grasp that hold (Dex-Net's robust metric)."""
    q = np.zeros(len(grasps))
    for i, g in enumerate(grasps):
        noise = rng.normal(0.0, [PERTURB_XY, PERTURB_XY, PERTURB_THETA, PERTURB_Z], size=(N_PERTURB, 4))
        q[i] = np.mean([grasp_holds(ray, g + e) for e in noise])
    return q


# -- the network -----------------------------------------------------------------------------------

class GQCNN(nn.Module):
    """Dex-Net 2.0's GQ-CNN: P(success) of a grasp from its crop and its depth."""

    def __init__(self):
        super().__init__()
        self.image = nn.Sequential(
            nn.Conv2d(1, 64, 7, padding=3), nn.ReLU(), nn.Conv2d(64, 64, 5, padding=2), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(64, 64, 3, padding=1), nn.ReLU(), nn.Conv2d(64, 64, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Flatten(), nn.Linear(64 * (CROP // 4) ** 2, 1024), nn.ReLU())
        self.depth = nn.Sequential(nn.Linear(1, 16), nn.ReLU())
        self.head = nn.Sequential(nn.Linear(1024 + 16, 1024), nn.ReLU(), nn.Linear(1024, 2))
        # Dex-Net normalises inputs by the training set's statistics; kept with the weights
        self.register_buffer("norm", torch.tensor([0.0, 1.0, 0.0, 1.0]))

    def forward(self, crops: torch.Tensor, tips: torch.Tensor) -> torch.Tensor:
        m = self.norm
        x = self.image(((crops - m[0]) / m[1])[:, None])
        return self.head(torch.cat([x, self.depth(((tips - m[2]) / m[3])[:, None])], 1))

    def success(self, hm: HeightMap, grasps: np.ndarray, batch: int = 256) -> np.ndarray:
        if not len(grasps):
            return np.zeros(0)
        out = []
        with torch.no_grad():
            for i in range(0, len(grasps), batch):
                g = grasps[i:i + batch]
                logits = self(torch.as_tensor(hm.crops(g)), torch.as_tensor(g[:, 3], dtype=torch.float32))
                out.append(torch.softmax(logits, 1)[:, 1].numpy())
        return np.concatenate(out)


def save_planner(path, model: GQCNN, info: dict) -> None:
    write_checkpoint(path, {"format": PLANNER_FORMAT, "version": PLANNER_VERSION, "kind": "dexnet",
                            "state_dict": model.state_dict(), "info": info})


def load_planner(path, payload: dict | None = None) -> tuple:
    """(model, payload) of a checkpoint of `vglb train-planner --kind dexnet` (`payload`: the
    file's, when the caller has read it already)."""
    payload = read_checkpoint(path, "vglb grasp planner") if payload is None else payload
    if not isinstance(payload, dict) or payload.get("format") != PLANNER_FORMAT or payload.get("kind") != "dexnet":
        raise VglbError(f"{path} is not a vglb dexnet grasp planner checkpoint (vglb train-planner)")
    if payload.get("version") != PLANNER_VERSION:
        raise VglbError(f"{path} is a version {payload.get('version')} planner; this vglb reads version "
                        f"{PLANNER_VERSION}: train it again with 'vglb train-planner'")
    model = GQCNN()
    model.load_state_dict(payload["state_dict"])
    model.eval()
    return model, payload


# -- the policy ------------------------------------------------------------------------------------

def _fit_gmm(x: np.ndarray, k: int, rng: np.random.Generator, iters: int = 10) -> tuple:
    """A diagonal Gaussian mixture by EM: (weights (k,), means (k, d), variances (k, d))."""
    k = min(k, len(x))
    mu = x[rng.choice(len(x), k, replace=False)]
    floor = (np.var(x, 0) + 1e-8) * 1e-3 + 1e-10
    var = np.tile(np.var(x, 0) + floor, (k, 1))
    w = np.full(k, 1.0 / k)
    for _ in range(iters):
        ll = -0.5 * (((x[:, None] - mu[None]) ** 2) / var[None] + np.log(var[None])).sum(2) + np.log(w)[None]
        r = np.exp(ll - ll.max(1, keepdims=True))
        r /= r.sum(1, keepdims=True)
        n = r.sum(0) + 1e-9
        w = n / n.sum()
        mu = (r.T @ x) / n[:, None]
        var = (r.T @ x ** 2) / n[:, None] - mu ** 2 + floor
    return w, mu, var


def cem_plan(model: GQCNN, hm: HeightMap, rng: np.random.Generator) -> tuple:
    """Dex-Net 2.1's cross-entropy method: antipodal samples, then refit a Gaussian mixture to
    the top fraction and resample, CEM["iterations"] times. (best grasp or None, its P(success))."""
    g = antipodal_candidates(hm, rng, CEM["initial"])
    if not len(g):
        return None, 0.0
    p = model.success(hm, g)
    for _ in range(CEM["iterations"]):
        top = np.argsort(-p)[:max(2, int(np.ceil(CEM["elite"] * len(g))))]
        elite = g[top]
        w, mu, var = _fit_gmm(elite, CEM["components"], rng)
        comp = rng.choice(len(w), CEM["samples"], p=w)
        new = mu[comp] + rng.normal(size=(CEM["samples"], 4)) * np.sqrt(var[comp])
        new[:, 2] = np.mod(new[:, 2], np.pi)
        new[:, 3] = np.maximum(new[:, 3], TIP_MIN)
        g, p = np.concatenate([elite, new]), np.concatenate([p[top], model.success(hm, new)])
    best = int(np.argmax(p))
    return g[best], float(p[best])


class TopDownGrasp(PlannedGrasp):
    """A planned top-down grasp g = (x, y, theta, tip height), run by the library's phase machine."""

    name = "planned_top_grasp"

    def __init__(self, grasp: np.ndarray):
        self.grasp = np.asarray(grasp, float)

    def params(self) -> dict:
        return {"kind": "planned_top_grasp", "grasp": [round(float(v), 5) for v in self.grasp]}

    def plan(self, state: AbstractState):
        x, y, th, tip = self.grasp
        g = np.array([x, y, TABLE_TOP + tip + FINGERTIP_BELOW_TCP])
        # hand_rotation closes along (-sin eta, cos eta): axis angle theta is wrist yaw theta - 90 deg
        return g, np.array([0.0, 0.0, -1.0]), hand_rotation(np.array([0.0, 1.0, 0.0]), 90.0, np.rad2deg(th) - 90.0)


class PlannerPolicy(VisualPolicy):
    """A grasp planner as an evaluated method: at reset it sees all the protocol's cameras once
    and plans (timed: `plan_ms`), then runs the planned grasp; no grasp found is a failed
    episode (the hand stays where it is, open). Subclasses say how to plan."""

    task = "grasp"

    def plan_grasp(self, views: list[dict], rng) -> tuple:
        """(the grasp, a PlannedGrasp that runs it, P(success)); (None, None, 0.0) for none."""
        raise NotImplementedError

    def reset(self, state, cameras) -> None:
        t0 = time.perf_counter()
        self.grasp, self.inner, self.p_success = self.plan_grasp(cameras(), np.random.default_rng(self.seed))
        self.plan_ms = (time.perf_counter() - t0) * 1e3
        self.notes = {"unreached": [], "blocked": []}
        if self.inner is not None:
            self.inner.reset(state)
            self.notes = self.inner.notes
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(state.gripper_rot).reshape(9))
        self.hold = np.concatenate([state.gripper_pos, quat, [1.0]])

    def act(self, state, cameras) -> np.ndarray:
        return self.hold if self.inner is None else self.inner.act(state)

    @property
    def guard(self) -> tuple | None:
        """The planned grasp's guard (PlannedGrasp.guard); none while the hand holds still."""
        return None if self.inner is None else self.inner.guard

    def guard_stopped(self, force: float) -> None:
        self.inner.guard_stopped(force)


class DexNetPolicy(PlannerPolicy):
    """Dex-Net as an evaluated method: the height map of the cameras, CEM on the GQ-CNN."""

    def __init__(self, loaded: tuple, name: str = "dexnet", seed: int = 0):
        self.model, _ = loaded
        self.name, self.seed = name, int(seed)

    def params(self) -> dict:
        return {"kind": "dexnet", "cem": CEM}

    def plan_grasp(self, views: list[dict], rng) -> tuple:
        grasp, p = cem_plan(self.model, HeightMap.from_views(views), rng)
        return grasp, None if grasp is None else TopDownGrasp(grasp), p
