"""Executed success per mesh group of an external-mesh evaluation: the named pybullet_data
objects (duck, mug, ...) and its procedural random_urdfs, per view protocol. Run:
`.venv/bin/python results/external_by_mesh.py results/eval_grasp_external/ data/labels/w3/grasp_external`
(the labels' configs.jsonl names each config's mesh)."""
import gzip
import json
import sys
from collections import defaultdict
from pathlib import Path


def main(eval_dir: str, labels: str) -> None:
    mesh = {}
    for line in (Path(labels) / "configs.jsonl").read_text().splitlines():
        c = json.loads(line)
        mesh[c["id"]] = c["mesh"]["path"].split("pybullet_data/")[-1]
    p = Path(eval_dir) / "records.jsonl"
    text = p.read_text() if p.exists() else gzip.decompress((Path(eval_dir) / "records.jsonl.gz").read_bytes()).decode()
    table = defaultdict(lambda: defaultdict(list))
    for line in text.splitlines():
        r = json.loads(line)
        group = "random_urdfs" if mesh[r["config_id"]].startswith("random_urdfs/") else "named objects"
        for method, m in r["methods"].items():
            table[(r["protocol"], group)][method].append(bool(m["success"]))
            tries = m.get("tries")
            if tries:
                table[(r["protocol"], group)]["selector_3d within 3 tries"].append(any(t["success"] for t in tries))
    for (protocol, group), methods in sorted(table.items()):
        n = len(next(iter(methods.values())))
        print(f"{protocol:7s} {group:14s} ({n} configs): " +
              ", ".join(f"{k} {sum(v) / len(v):.3f}" for k, v in methods.items()))


if __name__ == "__main__":
    main(*sys.argv[1:3])
