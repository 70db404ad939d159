"""Can the Panda pinch a flat object slid to the table's edge in this scene? (issue 12's
slide-to-edge-then-pinch). The hand would hold the overhanging part from beside the edge at
table height: the TCP a few cm past the edge, pointing outward along the table, elevation
0-45 deg, either wrist yaw; at the side edge also from outside the table, pointing back in, and along the edge. Full IK solves (300 iterations) from the home posture and from 16
seeded random postures within the joint limits; reachable if any solve gets within IK's
tolerance, else the smallest position error. Run: .venv/bin/python results/selector_growth/table_edge_reach.py
"""
import json
from pathlib import Path

import numpy as np

from vglb.objects.catalogue import get_config
from vglb.sim.robot import HOME_Q, hand_rotation
from vglb.tasks.tabletop import GraspEnv
from vglb.world import TABLE_CENTRE, TABLE_HALF, TABLE_TOP

OVERHANG = 0.03  # m past the edge: where a plate slid half its rim width over would be held
HEIGHT = TABLE_TOP + 0.005


def main() -> dict:
    env = GraspEnv()
    env.reset(options={"config": get_config("grasp", "test", 0)})
    c = env.controller
    rng = np.random.default_rng(0)
    starts = [np.asarray(HOME_Q, float)] + [rng.uniform(c.lo, c.hi) for _ in range(16)]
    front = TABLE_CENTRE[0] + TABLE_HALF[0]  # the edge in front of the robot, x
    side = TABLE_CENTRE[1] + TABLE_HALF[1]   # the left edge, y
    targets = {f"front edge x={front:.2f} m": ([float(front + OVERHANG), 0.0, HEIGHT], (-1.0, 0.0, 0.0)),
               f"side edge y={side:.2f} m (at x=0.5)": ([0.5, float(side + OVERHANG), HEIGHT], (0.0, -1.0, 0.0)),
               # the same point with the hand coming from outside the table, pointing back in: the
               # pose that pinches a slid plate's sloped rim across its wall (its rim rises outward)
               f"side edge y={side:.2f} m (at x=0.5), from outside": ([0.5, float(side + OVERHANG), HEIGHT],
                                                                      (0.0, 1.0, 0.0)),
               # at the edge along it, the hand pointing away from the robot (+x): at wrist yaw 90
               # its fingers close vertically, across a slid plate's rim where it meets the edge
               f"side edge y={side:.2f} m (at x=0.5), along it": ([0.5, float(side), HEIGHT + 0.025],
                                                                   (-1.0, 0.0, 0.0))}
    # The reach along x at the same height, for scale.
    targets |= {f"x={x:.2f} m": ([x, 0.0, HEIGHT], (-1.0, 0.0, 0.0)) for x in (0.75, 0.8, 0.85)}
    out = {}
    for name, (pos, d) in targets.items():
        rows = []
        for gamma in (0.0, 30.0, 45.0):
            solves = [c.solve_ik(pos, hand_rotation(np.array(d), gamma, eta), q0=q0, iters=300)
                      for eta in (0.0, 90.0) for q0 in starts]
            best = min(solves, key=lambda r: (not r.reachable, r.pos_error))
            rows.append({"elevation_deg": gamma, "reachable": bool(best.reachable),
                         "position_error_mm": round(1000 * best.pos_error, 1)})
        out[name] = {"tcp": [round(v, 3) for v in pos], "solves": rows,
                     "reachable": any(r["reachable"] for r in rows)}
        print(name, out[name])
    return out


if __name__ == "__main__":
    result = main()
    (Path(__file__).parent / "table_edge_reach.json").write_text(json.dumps(result, indent=1) + "\n")
