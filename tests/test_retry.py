"""The informed retry (vglb.selector.retry): what a failed try showed changes the next choice."""
import numpy as np
import pytest

from vglb.labels.dataset import failure_fractions
from vglb.selector.retry import failure_evidence, next_behavior, retry_scores

NAMES = ["a", "b", "c"]


def rows(table: dict) -> list[dict]:
    """Label rows from {(config, behavior): reasons of its 2 repeats}."""
    return [{"config_id": c, "behavior": b, "successes": r.count("success"), "reasons": r}
            for (c, b), r in table.items()]


# Training labels: wherever `a` collides, `b` fails too and `c` succeeds; where `a` succeeds, so does `b`.
TABLE = {**{(f"x{i}", "a"): ["collision", "collision"] for i in range(6)},
         **{(f"x{i}", "b"): ["off_goal", "off_goal"] for i in range(6)},
         **{(f"x{i}", "c"): ["success", "success"] for i in range(6)},
         **{(f"y{i}", "a"): ["success", "success"] for i in range(6)},
         **{(f"y{i}", "b"): ["success", "success"] for i in range(6)},
         **{(f"y{i}", "c"): ["off_goal", "off_goal"] for i in range(6)}}
CONFIGS = [f"x{i}" for i in range(6)] + [f"y{i}" for i in range(6)]


def evidence() -> dict:
    fractions = failure_fractions(rows(TABLE), CONFIGS, NAMES, repeats=2)
    rates = np.array([[TABLE[(c, b)].count("success") / 2 for b in NAMES] for c in CONFIGS])
    return failure_evidence(rates, fractions, NAMES)


def test_after_a_collision_the_informed_retry_takes_what_succeeds_where_a_collides():
    scores = np.array([3.0, 2.0, 1.0])  # the new view still ranks a > b > c
    failed = [("a", "collision")]
    assert next_behavior(scores, NAMES, failed, None) == "b"  # blind: the next-best score
    assert next_behavior(scores, NAMES, failed, evidence()) == "c"


def test_evidence_is_neutral_where_it_has_no_record_and_never_repeats_a_try():
    e, scores = evidence(), np.array([3.0, 2.0, 1.0])
    # `a` never failed by not moving the object in training: nothing is learnt from it
    np.testing.assert_allclose(retry_scores(scores, NAMES, [("a", "not_moved")], e), scores)
    assert next_behavior(scores, NAMES, [("a", "not_moved")], e) == "b"
    assert next_behavior(scores, NAMES, [("a", "collision"), ("c", "off_goal")], e) == "b"
    assert next_behavior(scores, NAMES, [(n, "off_goal") for n in NAMES], e) is None


def test_failure_fractions_share_unrun_repeats_as_the_observed_failures():
    # 5 repeats, early stop after 2 failures: 1 success and 2 failures run, 2 not run (failures)
    r = [{"config_id": "x", "behavior": "a", "successes": 1, "reasons": ["success", "collision", "off_goal"]}]
    f = failure_fractions(r, ["x"], ["a"], repeats=5)
    assert f["collision"][0, 0] == pytest.approx(0.4) and f["off_goal"][0, 0] == pytest.approx(0.4)
    e = failure_evidence(np.array([[0.2]]), f, ["a"])
    assert set(e["given_failure"]["a"]) == {"collision", "off_goal"} and e["overall"] == [0.2]


def test_the_summary_sets_the_informed_retry_beside_the_blind_one():
    from vglb.evaluation.summary import _method_summary

    def row(blind, informed):
        def tries(outcomes, tag):
            return [{"behavior": "first" if i == 0 else f"{tag}{i}", "success": o,
                     "reason": "success" if o else "off_goal"} for i, o in enumerate(outcomes)]
        t = tries(blind, "b")
        return {"category": "cup", "methods": {"sel": {**t[0], "tries": t, "tries_informed": tries(informed, "i")}}}

    rows = [row((False, True), (False, False, False)), row((True,), (True,)), row((False, False, False), (False, True))]
    s = _method_summary(rows, "sel", None, tries=3)
    assert s["retry"] == {"1": round(1 / 3, 4), "2": round(2 / 3, 4), "3": round(2 / 3, 4)}
    assert s["retry_informed"]["2"] == round(2 / 3, 4) and s["retry_informed"]["1"] == round(1 / 3, 4)
    assert s["retry_informed_vs_blind"] == {"first_failures": 2, "second_choice_differs": 2, "only_informed": 1,
                                            "only_blind": 1}
