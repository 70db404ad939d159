"""Calibration of the selector's scores (vglb.selector.calibration) on synthetic scores whose
true probabilities are known."""
import numpy as np
import pytest

from vglb.selector.calibration import (expected_calibration_error, fit_temperature, reliability, risk_coverage,
                                       sigmoid)


def test_ece_on_known_scores_is_the_known_value():
    # bin 0.8-0.9: 10 at 0.85, 6 succeed (|0.6 - 0.85| = 0.25); bin 0.2-0.3: 10 at 0.25, 1 succeeds (0.15)
    p = [0.85] * 10 + [0.25] * 10
    y = [1] * 6 + [0] * 4 + [1] * 1 + [0] * 9
    assert expected_calibration_error(p, y) == pytest.approx(0.5 * 0.25 + 0.5 * 0.15)
    assert [(b["n"], b["success_rate"]) for b in reliability(p, y)] == [(10, 0.1), (10, 0.6)]
    # probabilities that are the true rates: ECE is only the sampling noise, which shrinks with n
    rng = np.random.default_rng(0)
    q = rng.uniform(0, 1, 200_000)
    assert expected_calibration_error(q, rng.uniform(0, 1, q.size) < q) < 0.01
    assert expected_calibration_error(np.full(1000, 0.95), np.zeros(1000)) == pytest.approx(0.95)


def test_temperature_is_recovered_from_overconfident_scores():
    rng = np.random.default_rng(1)
    z = rng.normal(0, 4, 20_000)  # logits 2.5x too sharp: the true probability is sigmoid(z / 2.5)
    y = rng.uniform(0, 1, z.size) < sigmoid(z / 2.5)
    t = fit_temperature(z, y)
    assert t == pytest.approx(2.5, rel=0.05)
    assert expected_calibration_error(sigmoid(z / t), y) < expected_calibration_error(sigmoid(z), y) / 3


def test_risk_coverage_acts_on_the_most_confident_first():
    curve = risk_coverage([0.9, 0.2, 0.9, 0.6], [1, 0, 0, 1])
    assert [(c["threshold"], c["coverage"], c["success_rate"]) for c in curve] == [
        (0.9, 0.5, 0.5), (0.6, 0.75, round(2 / 3, 4)), (0.2, 1.0, 0.5)]
