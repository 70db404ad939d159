"""The grasp planners' checkpoints and policies by kind (vglb train-planner --kind)."""
from __future__ import annotations

from vglb.baselines import gqcnn, graspnet
from vglb.errors import VglbError
from vglb.paths import read_checkpoint

LOADERS = {"dexnet": gqcnn.load_planner, "graspnet_6dof": graspnet.load_planner}
POLICIES = {"dexnet": gqcnn.DexNetPolicy, "graspnet_6dof": graspnet.GraspNetPolicy}


def load_grasp_planner(path) -> tuple:
    """(kind, what that kind's policy takes) of a `vglb train-planner` checkpoint."""
    payload = read_checkpoint(path, "vglb grasp planner")
    kind = payload.get("kind") if isinstance(payload, dict) and payload.get("format") == gqcnn.PLANNER_FORMAT else None
    if kind not in LOADERS:
        raise VglbError(f"{path} is not a vglb grasp planner checkpoint (vglb train-planner)")
    return kind, LOADERS[kind](path, payload)


def planner_policy(loaded: tuple, name: str, seed: int):
    kind, inner = loaded
    return POLICIES[kind](inner, name, seed)
