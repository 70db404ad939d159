"""6-DoF GraspNet (Mousavian, Eppner and Fox, ICCV 2019) in plain PyTorch, trained here: no
public weights. A variational sampler proposes hand poses around the object's point cloud, an
evaluator scores them, and gradient steps on the evaluator refine them.

Cloud: the object's points from the given cameras (vglb.perception.geometry.object_cloud),
N_POINTS of them, centred on their mean (the networks see the centred cloud; poses are
shifted back). Grasp: the hand's pose, TCP position t and rotation R (columns: hand x, the
fingers' closing axis y, the approach z, as vglb.sim.robot.hand_rotation), shown to the
networks as CONTROL_POINTS (fingertips, finger roots, palm, wrist) in the world.

Sampler: a conditional VAE. PointNet++ (vglb.baselines.pointnet2) over the cloud gives one
feature, squeezed to CLOUD_FEATURE and normalised; the encoder, an MLP of it and the grasp's
(quaternion, t / T_SCALE), a LATENT-d mean and log-variance; the decoder, an MLP of it and z, a
(quaternion, t / T_SCALE). (The original appends the grasp or z to every point and runs
PointNet++ for each; one shared pass lets a plan draw many samples for the cost of one.) Loss:
the L1 distance of the two grasps' control points (the nearer of the grasp and its flip) plus
KL_WEIGHT times the KL term, warmed up and with free bits. What the latent needs to be used
(measured on a bus's 99 robust poses, 600 steps: the control-point error stayed at the best
constant grasp's 0.041 m, even as a plain autoencoder, until the cloud's 512 features were
squeezed to 32 beside the grasp's 7 numbers, then 0.016-0.02; a first full run with 512 collapsed,
KL 0.05, every sample the mean grasp, inside the object): the squeeze, translations in units of
T_SCALE and a narrow starting posterior. Trained on robust grasps only, each step on
several clouds. Evaluator: PointNet++ over the cloud and the grasp's control points (a flag
tells them apart), to P(success); trained on robust and not robust grasps, perturbed
positives among the negatives as the original's hard negatives. Plan: SAMPLES from the prior, the
evaluator's best REFINED of them refined: REFINE_STEPS gradient steps of log P on (t, a
rotation vector), each kept only where it raises P.

Labels, analytic (as vglb.baselines.gqcnn's, in 6-DoF): on a training config's true object
(its convex collision pieces), a grasp holds when both jaws, closing along y from fully open,
meet the object within the stroke (ray casts at the pads' height), the contact line lies
inside both friction cones (the world's pad friction), no piece reaches into the open fingers'
or the hand's boxes (the Franka Hand's collision geometry, gqcnn's measured constants), and
the boxes are above the table; robust = the fraction of N_PERTURB perturbed poses that hold.
"""
from __future__ import annotations

import mujoco
import numpy as np
import torch
from scipy.spatial import ConvexHull
from torch import nn

from vglb.baselines.gqcnn import (FINGER_HALF_WIDTH, FINGER_SPAN, HAND_ABOVE_TIP, HAND_HALF, PLANNER_FORMAT,
                                  PLANNER_VERSION, PlannerPolicy, RayCaster, in_friction_cones, jaw_contacts)
from vglb.baselines.pointnet2 import SetAbstraction
from vglb.behaviors.base import AbstractState
from vglb.behaviors.grasp import PlannedGrasp
from vglb.errors import VglbError
from vglb.paths import read_checkpoint, write_checkpoint
from vglb.perception.geometry import object_cloud
from vglb.sim.robot import FINGER_OPEN, FINGERTIP_BELOW_TCP, STROKE
from vglb.world import TABLE_TOP

N_POINTS = 512  # the original's 1,024 halved for this CPU
LATENT = 2
KL_WEIGHT = 0.01  # as the original; reached after a linear warm-up over KL_WARMUP of the steps
KL_WARMUP = 0.3
POSTERIOR_LOGVAR0 = -4.0  # the encoder's log-variance at the start (the docstring says why these three)
CLOUD_FEATURE = 32
T_SCALE = 0.1     # m: the sampler sees and gives translations in this unit, as large as its other inputs
FREE_BITS = 0.5   # nats per latent dimension the KL term leaves free, against the posterior's collapse
HAND_HEIGHT = 0.092   # m: the hand's body along the approach (tests/test_planners.py measures it)
PAD_Z = FINGERTIP_BELOW_TCP - 0.010  # m along the approach from the TCP: where the pads meet the object
CONTROL_POINTS = np.array([  # TCP frame
    [0.0, FINGER_OPEN, FINGERTIP_BELOW_TCP], [0.0, -FINGER_OPEN, FINGERTIP_BELOW_TCP],
    [0.0, FINGER_OPEN, FINGERTIP_BELOW_TCP - HAND_ABOVE_TIP], [0.0, -FINGER_OPEN, FINGERTIP_BELOW_TCP - HAND_ABOVE_TIP],
    [0.0, 0.0, FINGERTIP_BELOW_TCP - HAND_ABOVE_TIP], [0.0, 0.0, FINGERTIP_BELOW_TCP - HAND_ABOVE_TIP - HAND_HEIGHT]])
N_PERTURB = 10
PERTURB_XYZ = 0.003    # m, as gqcnn's (the world's perception offset)
PERTURB_ROT = np.deg2rad(5.0)
ROBUST = 0.5
APPROACH_MAX_Z = -0.3  # the approach's vertical component at most this: the hand comes from above
SAMPLES, REFINED, REFINE_STEPS, REFINE_LR = 64, 8, 3, 0.01  # fewer than the original's, for this CPU


# -- poses ----------------------------------------------------------------------------------------

def quat_to_matrix(q: torch.Tensor) -> torch.Tensor:
    """(..., 4) wxyz (normalised here) -> (..., 3, 3)."""
    q = q / q.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    w, x, y, z = q.unbind(-1)
    return torch.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1).reshape(*q.shape[:-1], 3, 3)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).reshape(9))
    return q if q[0] >= 0 else -q


def control_points(R: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    """(B, 6, 3) world control points of poses R (B, 3, 3), t (B, 3)."""
    cp = torch.as_tensor(CONTROL_POINTS, dtype=R.dtype)
    return cp @ R.transpose(1, 2) + t[:, None]


def axis_angle(v: torch.Tensor) -> torch.Tensor:
    """(B, 3) rotation vectors -> (B, 3, 3) (Rodrigues)."""
    th = v.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    k = v / th
    K = torch.zeros(v.shape[0], 3, 3, dtype=v.dtype)
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K = K - K.transpose(1, 2)
    s, c = torch.sin(th)[..., None], torch.cos(th)[..., None]
    return torch.eye(3, dtype=v.dtype) + s * K + (1 - c) * K @ K


# -- analytic labels ----------------------------------------------------------------------------

class ObjectPieces:
    """The object's convex collision pieces as posed now: hull planes and vertices (world)."""

    def __init__(self, env):
        m, d = env.model, env.data
        self.planes, self.verts = [], []
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != env.obj_body or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH:
                continue
            mid = m.geom_dataid[g]
            v = m.mesh_vert[m.mesh_vertadr[mid]:m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
            w = v @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
            self.planes.append(ConvexHull(w).equations)
            self.verts.append(w)
        if not self.planes:
            raise VglbError("the object has no mesh collision pieces to label grasps on")
        self.all_verts = np.concatenate(self.verts)

    def any_inside(self, pts: np.ndarray) -> bool:
        return any(bool(np.any(np.all(pts @ p[:, :3].T + p[:, 3] <= 0.0, axis=1))) for p in self.planes)


def _boxes() -> list:
    """The open hand's boxes in the TCP frame: (lo, hi) of each finger and of the body."""
    top = FINGERTIP_BELOW_TCP - HAND_ABOVE_TIP
    fx = (-FINGER_HALF_WIDTH, FINGER_HALF_WIDTH)
    return [(np.array([fx[0], FINGER_SPAN[0], top]), np.array([fx[1], FINGER_SPAN[1], FINGERTIP_BELOW_TCP])),
            (np.array([fx[0], -FINGER_SPAN[1], top]), np.array([fx[1], -FINGER_SPAN[0], FINGERTIP_BELOW_TCP])),
            (np.array([-HAND_HALF[1], -HAND_HALF[0], top - HAND_HEIGHT]), np.array([HAND_HALF[1], HAND_HALF[0], top]))]


BOXES = _boxes()
_GRID = np.stack(np.meshgrid(*[np.linspace(0, 1, 5)] * 3, indexing="ij"), -1).reshape(-1, 3)


def collides(pieces: ObjectPieces, R: np.ndarray, t: np.ndarray) -> bool:
    """Whether the open hand at (R, t) meets the object or the table."""
    local = (pieces.all_verts - t) @ R  # the pieces' vertices in the TCP frame
    for lo, hi in BOXES:
        grid = (lo + _GRID * (hi - lo)) @ R.T + t  # the box's points, its corners among them
        if grid[:, 2].min() < TABLE_TOP or pieces.any_inside(grid):
            return True
        if np.any(np.all((local >= lo) & (local <= hi), axis=1)):
            return True
    return False


def pose_holds(ray: RayCaster, pieces: ObjectPieces, R: np.ndarray, t: np.ndarray) -> bool:
    """Whether the open hand at (R, t) closes on the object and holds it (the module docstring)."""
    if collides(pieces, R, t):
        return False
    jaws = pose_jaw_contacts(ray, R, t)
    return jaws is not None and in_friction_cones(ray, *jaws)


def pose_jaw_contacts(ray: RayCaster, R: np.ndarray, t: np.ndarray):
    """gqcnn.jaw_contacts of the hand at (R, t): closing along its y at the pads' height."""
    return jaw_contacts(ray, t + PAD_Z * R[:, 2], R[:, 1])


def _small_rotations(rng, n: int) -> np.ndarray:
    return axis_angle(torch.as_tensor(rng.normal(0.0, PERTURB_ROT, (n, 3)))).numpy()


def robust_quality(ray: RayCaster, pieces: ObjectPieces, poses: list, rng) -> np.ndarray:
    q = np.zeros(len(poses))
    for i, (R, t) in enumerate(poses):
        rots, shifts = _small_rotations(rng, N_PERTURB), rng.normal(0.0, PERTURB_XYZ, (N_PERTURB, 3))
        q[i] = np.mean([pose_holds(ray, pieces, dr @ R, t + dt) for dr, dt in zip(rots, shifts)])
    return q


def sample_poses(ray: RayCaster, centre: np.ndarray, rng, n: int, tries: int = 20) -> list:
    """Up to n antipodal 6-DoF hand poses on the true object: a surface point hit from a random
    direction, a closing axis within 15 deg of its inward normal, the far side along it within
    the stroke, a random approach about that axis from above, a random depth."""
    poses = []
    for _ in range(n * tries):
        if len(poses) >= n:
            break
        u = rng.normal(size=3)
        u[2] = abs(u[2])
        u /= np.linalg.norm(u)
        d, n1, _ = ray.cast(centre + 0.5 * u, -u)
        if d < 0:
            continue
        p1 = centre + 0.5 * u - d * u
        a = -n1 + rng.normal(0.0, np.tan(np.deg2rad(15.0)) / 2, 3)
        a /= np.linalg.norm(a)
        d2, _, _ = ray.cast(p1 + 0.3 * a, -a)
        if d2 < 0 or 0.3 - d2 > STROKE - 0.002 or 0.3 - d2 < 0.002:
            continue
        mid = p1 + a * (0.3 - d2) / 2
        e1 = np.cross(a, [0.0, 0.0, 1.0])
        if np.linalg.norm(e1) < 1e-6:
            e1 = np.cross(a, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        phi = rng.uniform(0, 2 * np.pi)
        z = np.cos(phi) * e1 + np.sin(phi) * e2
        if z[2] > APPROACH_MAX_Z:
            z = -z
            if z[2] > APPROACH_MAX_Z:
                continue
        R = np.column_stack([np.cross(a, z), a, z])
        t = mid - (PAD_Z + rng.uniform(-0.015, 0.015)) * z
        poses.append((R, t))
    return poses


# -- the networks ---------------------------------------------------------------------------------

def _backbone(c_in: int) -> nn.ModuleList:
    # PointNet++'s three levels at sizes of ours, small for this CPU: 64 centres within 3 cm, 16 within 8 cm
    return nn.ModuleList([SetAbstraction(64, 0.03, 32, c_in, (64, 64, 128)),
                          SetAbstraction(16, 0.08, 32, 128, (128, 128, 256)),
                          SetAbstraction(None, 0.0, 0, 256, (256, 512))])


def _run(layers, xyz, feats):
    for layer in layers:
        xyz, feats = layer(xyz, feats)
    return feats[:, 0]


def _mlp(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(c_in, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, c_out))


class GraspVAE(nn.Module):
    """The sampler: PointNet++ over the cloud once, to a feature its encoder (with the grasp)
    and decoder (with z) share, so one cloud's many samples cost one pass over the points."""

    def __init__(self):
        super().__init__()
        self.cloud = _backbone(0)
        self.squeeze = nn.Sequential(nn.Linear(512, CLOUD_FEATURE), nn.LayerNorm(CLOUD_FEATURE))
        self.encoder, self.decoder = _mlp(CLOUD_FEATURE + 7, 2 * LATENT), _mlp(CLOUD_FEATURE + LATENT, 7)
        with torch.no_grad():  # a narrow posterior to start, so z carries the grasp before the decoder learns to ignore it
            self.encoder[-1].bias[LATENT:] = POSTERIOR_LOGVAR0

    def features(self, cloud: torch.Tensor) -> torch.Tensor:
        return self.squeeze(_run(self.cloud, cloud, None))

    def encode(self, feat, q, t):
        return self.encoder(torch.cat([feat, q, t / T_SCALE], -1)).chunk(2, -1)

    def decode(self, feat, z):
        out = self.decoder(torch.cat([feat, z], -1))
        return out[:, :4], out[:, 4:] * T_SCALE


class GraspEvaluator(nn.Module):
    def __init__(self):
        super().__init__()
        self.net = _backbone(1)
        self.head = nn.Sequential(nn.Linear(512, 256), nn.ReLU(), nn.Linear(256, 1))

    def forward(self, cloud, R, t):
        cp = control_points(R, t)
        xyz = torch.cat([cloud, cp], 1)
        flag = torch.cat([torch.zeros(*cloud.shape[:2], 1), torch.ones(*cp.shape[:2], 1)], 1)
        return self.head(_run(self.net, xyz, flag))[:, 0]


FLIP = torch.diag(torch.tensor([-1.0, -1.0, 1.0]))  # the same grasp, turned 180 deg about the approach


def vae_loss(vae: GraspVAE, clouds: torch.Tensor, owner: torch.Tensor, R: torch.Tensor, t: torch.Tensor,
             kl_weight: float) -> tuple:
    """(loss, control-point L1, KL) of robust grasps (R, t) (B, ...) on the centred clouds
    (C, N, 3), grasp i on cloud owner[i]: the L1 to the nearer of the grasp and its flip, plus
    kl_weight times the KL of each latent dimension (batch mean), FREE_BITS of each not charged."""
    feat = vae.features(clouds)[owner]
    q = torch.as_tensor(np.stack([matrix_to_quat(r) for r in R.numpy()]), dtype=torch.float32)
    mu, logvar = vae.encode(feat, q, t)
    qh, th = vae.decode(feat, mu + torch.randn_like(mu) * (0.5 * logvar).exp())
    pred = control_points(quat_to_matrix(qh), th)
    err = torch.minimum((pred - control_points(R, t)).abs().sum(-1).mean(-1),
                        (pred - control_points(R @ FLIP, t)).abs().sum(-1).mean(-1)).mean()
    kl = (-0.5 * (1 + logvar - mu ** 2 - logvar.exp())).mean(0)
    return err + kl_weight * kl.clamp_min(FREE_BITS).sum(), err, kl.sum()


def prepare_cloud(points: np.ndarray, rng) -> tuple:
    """(the centred cloud (N_POINTS, 3) float32, its centre): points drawn with replacement
    when there are fewer."""
    idx = rng.choice(len(points), N_POINTS, replace=len(points) < N_POINTS)
    c = points[idx]
    centre = c.mean(0)
    return (c - centre).astype(np.float32), centre


def save_planner(path, vae: GraspVAE, evaluator: GraspEvaluator, info: dict) -> None:
    write_checkpoint(path, {"format": PLANNER_FORMAT, "version": PLANNER_VERSION, "kind": "graspnet_6dof",
                            "vae": vae.state_dict(), "evaluator": evaluator.state_dict(), "info": info})


def load_planner(path, payload: dict | None = None) -> tuple:
    """(sampler, evaluator, payload) of a `vglb train-planner --kind graspnet_6dof` checkpoint."""
    payload = read_checkpoint(path, "vglb grasp planner") if payload is None else payload
    if not isinstance(payload, dict) or payload.get("format") != PLANNER_FORMAT or payload.get("kind") != "graspnet_6dof":
        raise VglbError(f"{path} is not a vglb graspnet_6dof grasp planner checkpoint (vglb train-planner)")
    vae, ev = GraspVAE(), GraspEvaluator()
    vae.load_state_dict(payload["vae"])
    ev.load_state_dict(payload["evaluator"])
    return vae.eval(), ev.eval(), payload


def refine(evaluator: GraspEvaluator, cloud: torch.Tensor, R: torch.Tensor, t: torch.Tensor, score: torch.Tensor,
           steps: int = REFINE_STEPS) -> tuple:
    """Gradient ascent of log P on each pose's translation and a rotation vector: a step of
    REFINE_LR m and 0.05 rad along the gradient, kept only where it raises P. (R, t, P)."""
    for _ in range(steps):
        dt = torch.zeros_like(t, requires_grad=True)
        dr = torch.zeros(len(t), 3, requires_grad=True)
        logp = torch.nn.functional.logsigmoid(evaluator(cloud, axis_angle(dr) @ R, t + dt)).sum()
        gt, gr = torch.autograd.grad(logp, (dt, dr))
        with torch.no_grad():
            t2 = t + REFINE_LR * gt / gt.norm(dim=-1, keepdim=True).clamp_min(1e-9)
            R2 = axis_angle(0.05 * gr / gr.norm(dim=-1, keepdim=True).clamp_min(1e-9)) @ R
            s2 = torch.sigmoid(evaluator(cloud, R2, t2))
            better = s2 > score
            t, R = torch.where(better[:, None], t2, t), torch.where(better[:, None, None], R2, R)
            score = torch.where(better, s2, score)
    return R, t, score


def plan(vae: GraspVAE, evaluator: GraspEvaluator, points: np.ndarray, rng) -> tuple:
    """SAMPLES grasps from the prior; of those whose approach comes from above, the evaluator's
    best REFINED refined on it; the best of them: (R (3, 3), t (3,) world, P(success)), or
    (None, None, 0) when no sample comes from above."""
    cloud, centre = prepare_cloud(points, rng)
    one = torch.as_tensor(cloud)[None]
    gen = torch.Generator().manual_seed(int(rng.integers(2**31)))
    with torch.no_grad():
        q, t = vae.decode(vae.features(one).expand(SAMPLES, -1), torch.randn(SAMPLES, LATENT, generator=gen))
        R = quat_to_matrix(q)
        up = R[:, 2, 2] <= APPROACH_MAX_Z
        if not up.any():
            return None, None, 0.0
        R, t = R[up], t[up]
        score = torch.sigmoid(evaluator(one.expand(len(t), -1, -1), R, t))
        top = torch.argsort(score, descending=True)[:REFINED]
    R, t, score = refine(evaluator, one.expand(len(top), -1, -1), R[top], t[top], score[top])
    s = np.where((R[:, 2, 2] <= APPROACH_MAX_Z).numpy(), score.numpy(), -1.0)  # a step may have turned it
    best = int(np.argmax(s))
    if s[best] < 0:
        return None, None, 0.0
    return R[best].numpy().astype(float), t[best].numpy().astype(float) + centre, float(s[best])


class PoseGrasp(PlannedGrasp):
    """A planned 6-DoF hand pose, run by the library's phase machine (it comes in along z)."""

    name = "planned_pose_grasp"

    def __init__(self, R: np.ndarray, t: np.ndarray):
        self.R, self.t = np.asarray(R, float), np.asarray(t, float)

    def params(self) -> dict:
        return {"kind": "planned_pose_grasp", "t": [round(float(v), 5) for v in self.t],
                "R": [[round(float(v), 5) for v in row] for row in self.R]}

    def plan(self, state: AbstractState):
        return self.t.copy(), self.R[:, 2].copy(), self.R.copy()


class GraspNetPolicy(PlannerPolicy):
    """6-DoF GraspNet as an evaluated method: the cameras' object cloud, sampled, refined and
    scored poses; none from above is a failed episode."""

    def __init__(self, loaded: tuple, name: str = "graspnet_6dof", seed: int = 0):
        self.vae, self.evaluator, _ = loaded
        self.name, self.seed = name, int(seed)

    def params(self) -> dict:
        return {"kind": "graspnet_6dof", "samples": SAMPLES, "refined": REFINED, "refine_steps": REFINE_STEPS}

    def plan_grasp(self, views: list[dict], rng) -> tuple:
        R, t, p = plan(self.vae, self.evaluator, object_cloud(views)[0], rng)
        return (None, None, 0.0) if R is None else ((R, t), PoseGrasp(R, t), p)
