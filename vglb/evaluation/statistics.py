"""Statistics of executed evaluations: confidence intervals, paired comparisons, view invariance."""
from __future__ import annotations

from math import comb

import numpy as np


def wilson(successes: int, n: int, z: float = 1.96) -> list:
    """95% Wilson score interval of a success rate."""
    if n == 0:
        return [0.0, 0.0]
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return [round(float(centre - half), 4), round(float(centre + half), 4)]


def mcnemar(rows: list[dict], a: str, b: str) -> dict:
    """Paired comparison of two methods on the same configs: configs only a solves, only b
    solves, and the exact two-sided McNemar p-value."""
    x = sum(r["methods"][a]["success"] and not r["methods"][b]["success"] for r in rows)
    y = sum(r["methods"][b]["success"] and not r["methods"][a]["success"] for r in rows)
    n, k = x + y, min(x, y)
    p = min(1.0, 2 * sum(comb(n, i) for i in range(k + 1)) / 2**n) if n else 1.0
    return {f"only_{a}": x, f"only_{b}": y, "p_value": round(p, 4)}


def code_invariance(rows_a: list[dict], rows_b: list[dict], name: str) -> dict | None:
    """How view-invariant a selector's object code is: the mean distance between one config's
    codes under two camera protocols, over the mean distance between different configs' codes."""
    a = {r["config_id"]: r["codes"].get(name) for r in rows_a}
    b = {r["config_id"]: r["codes"].get(name) for r in rows_b}
    ids = [i for i in a if a[i] is not None and b.get(i) is not None]
    if len(ids) < 2:
        return None
    x, y = np.array([a[i] for i in ids]), np.array([b[i] for i in ids])
    d = np.linalg.norm(x[:, None] - y[None], axis=-1)
    same, other = float(np.diag(d).mean()), float(d[~np.eye(len(ids), dtype=bool)].mean())
    return {"same_object": round(same, 4), "different_objects": round(other, 4), "ratio": round(same / other, 4),
            "n_configs": len(ids)}
