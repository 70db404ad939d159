"""The wall-edge pinches (g37-g40) on baskets lying on their side, among train-xl's first 520
configs (never the test split): one rollout of each face's pinch per config (the labels' seed
of repeat 0, the default perception noise), the state from the ground truth (as labels are
collected) or from the config's five views (as `vglb evaluate` runs). Which face is the opening
is read off the config (the basket's +z axis after its flip and yaw), only to report it.
Run: .venv/bin/python results/selector_growth/wall_edge_probe.py [ground_truth|multiview]
"""
import json
import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from vglb.behaviors.base import StateSource
from vglb.behaviors.grasp import EDGE_FACES, WallEdgePinch
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import FLIPS, catalogue
from vglb.tasks import cached_env


def opening_face(cfg, box_yaw: float) -> str:
    w, x, y, z = FLIPS[cfg.flip]
    axis = (Rotation.from_euler("z", cfg.yaw, degrees=True) * Rotation.from_quat([x, y, z, w])).apply([0, 0, 1.0])
    du = axis[:2] @ [np.cos(box_yaw), np.sin(box_yaw)]
    dv = axis[:2] @ [-np.sin(box_yaw), np.cos(box_yaw)]
    return ("+u" if du > 0 else "-u") if abs(du) > abs(dv) else ("+v" if dv > 0 else "-v")


def main(source: str) -> dict:
    env = cached_env("grasp", "train-xl")
    configs = [c for c in catalogue("grasp", "train-xl")[:520]
               if c.category == "basket" and c.flip in ("x90", "x-90", "y90", "y-90")]
    rows = []
    for cfg in configs:
        env.reset(seed=0, options={"config": cfg})
        face = opening_face(cfg, StateSource("ground_truth").reset(env).oriented_box[2])
        row = {"config": cfg.id, "mesh_index": cfg.mesh_index, "flip": cfg.flip, "yaw": round(cfg.yaw),
               "handle": bool(cfg.shape().params["handle"]), "opening": face}
        for f in EDGE_FACES:
            b = WallEdgePinch(f)
            r = run_rollout(env, b, cfg, rollout_seed(cfg.id, b.name, 0), source=source)
            row[f] = r.reason
        rows.append(row)
        print(row, flush=True)
    at_opening = [r[r["opening"]] == "success" for r in rows]
    summary = {"source": source, "configs": len(rows), "success_at_the_opening_face": float(np.mean(at_opening)),
               "success_at_a_closed_face": float(np.mean([r[f] == "success" for r in rows for f in EDGE_FACES
                                                          if f != r["opening"]])),
               "some_face_succeeds": float(np.mean([any(r[f] == "success" for f in EDGE_FACES) for r in rows])),
               "rows": rows}
    return summary


if __name__ == "__main__":
    source = sys.argv[1] if len(sys.argv) > 1 else "ground_truth"
    out = main(source)
    (Path(__file__).parent / f"wall_edge_probe_{source}.json").write_text(json.dumps(out, indent=1) + "\n")
    print({k: v for k, v in out.items() if k != "rows"})
