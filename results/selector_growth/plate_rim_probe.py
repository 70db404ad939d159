"""Can the Franka Hand pinch a plate's sloped rim from the table? (issue 12: flat objects.)
A probe, not a library behavior: on the upright plates among train-xl's first 520 configs
(never the test split), the fingers close along the rim wall's normal, coming in along the
wall from outside: elevation = the rim's slope (the top band's reach toward +y against the
bottom band's), tips 12 mm past the edge, opened 35 % (1.4 cm a side) or less as the table
allows. One rollout each (seed 1, no perception noise); what stopped it and what the robot
touched when it stopped.
Run: .venv/bin/python results/selector_growth/plate_rim_probe.py [N]
"""
import json
import sys
from pathlib import Path

import mujoco
import numpy as np

from vglb.behaviors.grasp import PlannedGrasp
from vglb.behaviors.rollout import StateSource
from vglb.objects.catalogue import catalogue
from vglb.sim.robot import FINGERTIP_BELOW_TCP, hand_rotation
from vglb.tasks import cached_env

DEPTH, OPENING, HALF_WALL = 0.012, 0.35, 0.0025


class SlopedRimPinch(PlannedGrasp):
    def __init__(self):
        self.name, self.eta = "probe_sloped_rim_pinch", 0.0

    def params(self) -> dict:
        return {"kind": "probe"}

    def turned(self, degrees: float):
        return None

    def plan(self, state):
        pts = state.object_points
        top = pts[pts[:, 2] > pts[:, 2].max() - 0.004]
        bottom = pts[pts[:, 2] < pts[:, 2].min() + 0.004]
        cx, reach = (top[:, 0].min() + top[:, 0].max()) / 2, top[:, 1].max()
        run = reach - bottom[:, 1].max()
        self.elevation = float(np.clip(np.degrees(np.arctan2(top[:, 2].max() - bottom[:, 2].mean(), run)), 10, 60))
        e = np.deg2rad(self.elevation)
        approach = -np.array([0.0, np.cos(e), np.sin(e)])   # in along the wall, from outside
        normal = np.array([0.0, -np.sin(e), np.cos(e)])     # the wall's upper normal
        g = np.array([cx, reach, top[:, 2].max()]) + (DEPTH - FINGERTIP_BELOW_TCP) * approach - HALF_WALL * normal
        return g, approach, hand_rotation(np.array([0.0, 1.0, 0.0]), self.elevation, 0.0)

    def reset(self, state) -> None:
        super().reset(state)
        self.opening = min(self.opening, OPENING)


def main(n: int) -> list:
    configs = [c for c in catalogue("grasp", "train-xl")[:520] if c.category == "plate" and c.flip == "none"][:n]
    env = cached_env("grasp", "train-xl")
    rows = []
    for cfg in configs:
        b = SlopedRimPinch()
        env.reset(seed=1, options={"config": cfg})
        state = StateSource("ground_truth", noise=0.0, noise_rng=np.random.default_rng(1)).reset(env)
        b.reset(state)
        for _ in range(400):
            _, _, terminated, _, info = env.step(b.act(state))
            if terminated:
                break
        m, touching = env.model, set()  # the model is rebuilt per object
        for c in env.data.contact[:env.data.ncon]:
            a, z = (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g]) for g in (c.geom1, c.geom2))
            if "panda" in f"{a}{z}":
                touching.add(f"{a}-{z}")
        rows.append({"config": cfg.id, "mesh_index": cfg.mesh_index, "elevation_deg": round(b.elevation),
                     "phase": b.phase, "failure": info.get("failure"), "success": bool(info.get("is_success")),
                     "robot_contacts": sorted(touching)})
        print(rows[-1])
    return rows


if __name__ == "__main__":
    rows = main(int(sys.argv[1]) if len(sys.argv) > 1 else 12)
    (Path(__file__).parent / "plate_rim_probe.json").write_text(json.dumps(rows, indent=1) + "\n")
