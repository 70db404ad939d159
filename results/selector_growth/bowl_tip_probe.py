"""Can the hand tip an upside-down bowl over, to grasp it then? (issue 12's tip-then-grasp.)
A probe, not a library behavior: on the first 6 upside-down bowls among train-xl's first 520
configs (never the test split), the closed fingers push the bowl's top (4 mm under its highest
point, from 2 cm off its -y side) 12 cm along +y at 0.1 m/s; how far it slid and how far its
axis tipped. Run: .venv/bin/python results/selector_growth/bowl_tip_probe.py
"""
import json
from pathlib import Path

import mujoco
import numpy as np
from vglb.behaviors.base import StateSource, goto
from vglb.objects.catalogue import catalogue
from vglb.sim.robot import FINGERTIP_BELOW_TCP, hand_rotation
from vglb.tasks import cached_env
env = cached_env("grasp", "train-xl")
cfgs = [c for c in catalogue("grasp", "train-xl")[:520] if c.category == "bowl" and c.flip == "x180"][:6]
quat = np.zeros(4); mujoco.mju_mat2Quat(quat, hand_rotation(np.array([0, 1.0, 0]), 90.0, 0.0).reshape(9))
rows = []
for cfg in cfgs:
    env.reset(seed=0, options={"config": cfg})
    src = StateSource("ground_truth"); st = src.reset(env)
    pts = st.object_points; lo, hi = pts.min(0), pts.max(0); c = (lo + hi) / 2
    tip = np.array([c[0], lo[1] - 0.02, hi[2] - 0.004 + FINGERTIP_BELOW_TCP])
    z0 = env.data.xmat[env.obj_body].reshape(3, 3)[:, 2].copy(); p0 = env.object_pos().copy()
    cmd = st.gripper_pos.copy(); phase = "over"; n = 0; tilt = 0.0; fail = None
    for t in range(150):
        n += 1
        if phase == "over":
            cmd, ok = goto(cmd, st.gripper_pos, tip + [0, 0, 0.05], 0.02, 0.01)
            if ok or n > 40: phase, n = "down", 0
        elif phase == "down":
            cmd, ok = goto(cmd, st.gripper_pos, tip, 0.01, 0.01)
            if ok or n > 15: phase, n = "push", 0
        else:
            cmd, ok = goto(cmd, st.gripper_pos, tip + [0, 0.12, 0], 0.004, 0.01)
        _, _, term, _, info = env.step(np.concatenate([cmd, quat, [-1.0]])); st = src.state(env)
        z = env.data.xmat[env.obj_body].reshape(3, 3)[:, 2]
        tilt = max(tilt, float(np.degrees(np.arccos(np.clip(z @ z0, -1.0, 1.0)))))
        if term: fail = info.get("failure"); break
    moved = float(np.linalg.norm(env.object_pos()[:2] - p0[:2]))
    rows.append({"mesh_index": cfg.mesh_index, "rim_radius_over_height": round(float((hi[0] - lo[0]) / 2 / (hi[2] - lo[2])), 2),
                 "slid_m": round(moved, 3), "max_tilt_deg": round(tilt, 1), "failure": fail})
    print(rows[-1], flush=True)
(Path(__file__).parent / "bowl_tip_probe.json").write_text(json.dumps(rows, indent=1) + "\n")
