"""Objects wider than the Franka Hand's stroke, before and after real sizes (issue 42).

For every grasp config of every split (push configs share the same object draws: scale, flip
and yaw come from one (split, category, mesh, copy) stream for both tasks, so push's
fractions are grasp's without the plates), the object in its resting pose (the config's flip,
then yaw) is projected on the table plane and its width measured in every direction (the
minimum over the edge normals of the projection's convex hull). It is "wider than the stroke"
when even that minimum exceeds 80 mm, the Franka Hand's stroke (2 x 40 mm): no top-down grasp
closes on it anywhere.

"Before" is the catalogue of a git revision (default HEAD, the supplement's factors multiplied
onto the generators' real sizes), measured in a temporary worktree of that revision; "after" is
the working tree's. Also reported: the masses of the scaled objects against MASS_RANGES of the
working tree (the cited masses; they bound the canonical shapes, not the scaled copies).

    .venv/bin/python results/world4_sizes/report.py            # writes sizes.md and sizes.json here
    .venv/bin/python results/world4_sizes/report.py --measure out.json   # one tree (the importable vglb)
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

STROKE = 0.080  # m: the Franka Hand's stroke, 2 x 40 mm (vglb physics-facts: gap 80.1 mm)
SPLITS = ("test", "train", "train-xl", "train-everyday")
HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _rot(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def min_width(xy: np.ndarray) -> float:
    """The smallest width of a point set in the plane, over all directions (rotating calipers:
    the minimum is across one of its convex hull's edges)."""
    from scipy.spatial import ConvexHull

    h = xy[ConvexHull(xy).vertices]
    e = np.roll(h, -1, 0) - h
    n = np.c_[-e[:, 1], e[:, 0]] / np.linalg.norm(e, axis=1)[:, None]
    p = h @ n.T
    return float((p.max(0) - p.min(0)).min())


def measure(out: str) -> None:
    from vglb.objects.catalogue import FLIPS, catalogue
    from vglb.objects.generators import shape_mass

    rows = []
    for split in SPLITS:
        for c in catalogue("grasp", split):
            shape = c.shape()
            yaw = np.radians(c.yaw)
            turn = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
            r = turn @ _rot(FLIPS[c.flip])  # flipped in the object frame, then turned about world z
            v = shape.vertices @ r.T
            rows.append(dict(split=split, category=c.category, seed=c.shape_seed, copy=c.copy, flip=c.flip,
                             scale=list(c.scale), extents=[float(x) for x in shape.extents],
                             min_width=min_width(v[:, :2]), mass=float(shape_mass(shape))))
    import vglb

    print(f"measured {len(rows)} configs of {Path(vglb.__file__).parent}", file=sys.stderr)
    Path(out).write_text(json.dumps(rows))


def _run(tree: Path, out: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(tree))
    subprocess.run([sys.executable, str(HERE / "report.py"), "--measure", str(out)], check=True, env=env, cwd=tree)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--measure", help="measure the importable vglb's catalogue into this json, and stop")
    ap.add_argument("--before", default="HEAD", help="the git revision measured as 'before' (default HEAD)")
    args = ap.parse_args()
    if args.measure:
        return measure(args.measure)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "base"
        rev = subprocess.run(["git", "rev-parse", args.before], cwd=ROOT, check=True, capture_output=True,
                             text=True).stdout.strip()
        subprocess.run(["git", "worktree", "add", "--detach", str(base), rev], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            _run(base, tmp / "before.json")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=True)
        _run(ROOT, tmp / "after.json")
        before, after = (json.loads((tmp / f).read_text()) for f in ("before.json", "after.json"))
    sys.path.insert(0, str(ROOT))
    from vglb.objects.generators import MASS_RANGES

    def table(rows):
        out = {}
        for r in rows:
            d = out.setdefault(r["split"], {}).setdefault(r["category"], dict(n=0, wide=0, mass_out=0, widths=[],
                                                                                 masses=[]))
            lo, hi = MASS_RANGES[r["category"]]
            d["n"] += 1
            d["wide"] += r["min_width"] > STROKE
            d["mass_out"] += not lo <= r["mass"] <= hi
            d["widths"].append(r["min_width"])
            d["masses"].append(r["mass"])
        return out

    tb, ta = table(before), table(after)
    summary = {}
    lines = ["# Objects wider than the stroke, before and after real sizes (issue 42)", "",
             f"Made by `results/world4_sizes/report.py` (before: {args.before} = {rev[:10]}; after: the working "
             "tree). Per category and split of the grasp catalogue, the fraction of objects whose width on the "
             f"table, in their resting pose (flip, then yaw), exceeds {STROKE * 1000:.0f} mm (the Franka Hand's "
             "stroke) in every direction; the range of that minimum width in mm; and the objects whose mass lies "
             "outside MASS_RANGES (the cited masses of the real objects). Push configs share these object draws "
             "(the same categories less plates).", ""]
    for split in SPLITS:
        lines += [f"## {split}", "",
                  "| category | n | wider than stroke, before | after | min width mm, before | after "
                  "| mass outside cited, before | after | mass kg, after |",
                  "|---|---|---|---|---|---|---|---|---|"]
        tot = dict(n=0, wb=0, wa=0, mb=0, ma=0)
        for cat, a in ta.get(split, {}).items():
            b = tb.get(split, {}).get(cat)
            if b is None or b["n"] != a["n"]:
                raise SystemExit(f"{split}/{cat}: before and after differ in count")
            summary.setdefault(split, {})[cat] = dict(n=a["n"], wide_before=b["wide"], wide_after=a["wide"],
                                                      mass_out_before=b["mass_out"], mass_out_after=a["mass_out"])
            tot["n"] += a["n"]
            tot["wb"] += b["wide"]
            tot["wa"] += a["wide"]
            tot["mb"] += b["mass_out"]
            tot["ma"] += a["mass_out"]
            w = lambda d: f"{1000 * min(d['widths']):.0f}-{1000 * max(d['widths']):.0f}"  # noqa: E731
            lines.append(f"| {cat} | {a['n']} | {b['wide'] / b['n']:.2f} ({b['wide']}) | {a['wide'] / a['n']:.2f} "
                         f"({a['wide']}) | {w(b)} | {w(a)} | {b['mass_out']} | {a['mass_out']} | "
                         f"{min(a['masses']):.3f}-{max(a['masses']):.3f} |")
        lines += [f"| **all** | {tot['n']} | {tot['wb'] / tot['n']:.2f} ({tot['wb']}) | {tot['wa'] / tot['n']:.2f} "
                  f"({tot['wa']}) | | | {tot['mb']} | {tot['ma']} | |", ""]
    (HERE / "sizes.md").write_text("\n".join(lines))
    (HERE / "sizes.json").write_text(json.dumps(dict(before=args.before, before_rev=rev, stroke_m=STROKE,
                                                     splits=summary), indent=1) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
