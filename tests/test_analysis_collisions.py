"""The collision breakdown: counts, the GEE logistic model, Cochran's Q (chi-square and exact)."""

from __future__ import annotations

import math
from itertools import combinations, permutations, product

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps
from statsmodels.stats.contingency_tables import mcnemar

from analysis.collisions import cochran_q_exact_p, cochran_q_statistic, collision_analysis

CONDITIONS = ("fixed", "plan", "policy")


def episodes(collided: np.ndarray, conditions: tuple[str, ...] = CONDITIONS) -> pd.DataFrame:
    n, k = collided.shape
    return pd.DataFrame(
        {
            "participant": np.repeat(np.arange(n), k),
            "condition": np.tile(np.array(conditions, dtype=object), n),
            "collided": collided.astype(bool).ravel(),
        }
    )


def textbook_q(x: np.ndarray) -> float:
    """Cochran's Q = (k-1) [k sum C_j^2 - N^2] / [k N - sum R_i^2]."""
    k = x.shape[1]
    c, r, n = x.sum(axis=0), x.sum(axis=1), x.sum()
    return (k - 1) * (k * np.sum(c**2) - n**2) / (k * n - np.sum(r**2))


def brute_force_exact_p(x: np.ndarray) -> float:
    """P(Q >= Q_obs) over every within-row arrangement of each participant's outcomes."""
    n, k = x.shape
    q_obs = textbook_q(x)
    # Each distinct arrangement of a row's outcomes over the k conditions is equally likely.
    arrangements = [sorted({tuple(row[list(p)]) for p in permutations(range(k))}) for row in x]
    hits = total = 0
    for choice in product(*arrangements):
        q = textbook_q(np.array(choice))
        total += 1
        hits += q >= q_obs - 1e-9
    return hits / total


# 12 participants; a realistic pattern: policy never collides.
SEPARATED = np.array(
    [[1, 0, 0], [1, 1, 0], [0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0], [0, 0, 0], [1, 1, 0], [0, 0, 0], [1, 0, 0], [0, 1, 0]]
)
# 16 participants with collisions in every condition, so a logistic model has finite estimates.
MIXED = np.array(
    [
        [1, 0, 0], [1, 1, 0], [0, 0, 1], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 0], [0, 0, 0],
        [1, 1, 1], [0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 0], [1, 0, 1], [1, 0, 0],
    ]
)  # fmt: skip


def test_counts_per_condition() -> None:
    result = collision_analysis(episodes(SEPARATED), CONDITIONS, 0.05)
    counts = result.counts.set_index("condition")
    assert counts["collision"].to_dict() == {"fixed": 7, "plan": 5, "policy": 0}
    assert counts["no_collision"].to_dict() == {"fixed": 5, "plan": 7, "policy": 12}
    assert set(counts["trials"]) == {12}


def test_separation_is_said_plainly_and_cochran_is_given_instead() -> None:
    result = collision_analysis(episodes(SEPARATED), CONDITIONS, 0.05)
    assert not result.model_fitted and result.model.empty
    assert "policy had no trial with a collision" in result.model_message
    assert "perfect separation" in result.model_message
    q, df, p, exact = result.cochran
    assert q == pytest.approx(textbook_q(SEPARATED))
    assert df == 2 and p == pytest.approx(sps.chi2.sf(textbook_q(SEPARATED), 2))
    assert exact == pytest.approx(brute_force_exact_p(SEPARATED))
    assert "Cochran's Q(2)" in result.cochran_message and "exact permutation" in result.cochran_message


def test_gee_estimates_are_the_marginal_log_odds() -> None:
    # With condition as the only covariate and every participant in every condition,
    # the GEE solution reproduces each condition's observed proportion.
    result = collision_analysis(episodes(MIXED), CONDITIONS, 0.05)
    assert result.model_fitted, result.model_message
    share = MIXED.mean(axis=0)
    odds = share / (1 - share)
    np.testing.assert_allclose(result.model["odds_ratio"], [odds[0], odds[1] / odds[0], odds[2] / odds[0]], rtol=1e-6)
    assert (result.model["ci_low"] < result.model["odds_ratio"]).all()
    assert (result.model["odds_ratio"] < result.model["ci_high"]).all()
    assert "joint Wald test of condition: chi2(2)" in result.model_message


def test_mcnemar_pairs_with_holm() -> None:
    result = collision_analysis(episodes(MIXED), CONDITIONS, 0.05)
    raw = []
    for i, j in combinations(range(3), 2):
        a, b = MIXED[:, i].astype(bool), MIXED[:, j].astype(bool)
        table = [[np.sum(a & b), np.sum(a & ~b)], [np.sum(~a & b), np.sum(~a & ~b)]]
        raw.append(mcnemar(table, exact=True).pvalue)
    # Exact McNemar is the two-sided binomial test on the discordant pairs.
    first = result.pairs.iloc[0]
    n_discordant = first["collided_A_only"] + first["collided_B_only"]
    assert first["p_unc"] == pytest.approx(sps.binomtest(first["collided_A_only"], n_discordant).pvalue)
    np.testing.assert_allclose(result.pairs["p_unc"], raw)
    order = np.argsort(raw)
    holm = np.minimum(1, np.maximum.accumulate(np.array(raw)[order] * (3 - np.arange(3))))
    expected = np.empty(3)
    expected[order] = holm
    np.testing.assert_allclose(result.pairs["p_corr"], expected)


def test_two_conditions_q_is_mcnemar_chi_square() -> None:
    x = MIXED[:, :2]
    b, c = np.sum((x[:, 0] == 1) & (x[:, 1] == 0)), np.sum((x[:, 0] == 0) & (x[:, 1] == 1))
    assert cochran_q_statistic(x) == pytest.approx((b - c) ** 2 / (b + c))


def test_no_discordant_trial_gives_no_q() -> None:
    x = np.array([[1, 1, 1], [0, 0, 0], [0, 0, 0]])
    result = collision_analysis(episodes(x), CONDITIONS, 0.05)
    assert result.cochran is None
    assert "same outcome in every condition" in result.cochran_message
    assert math.isnan(cochran_q_statistic(x))


def test_no_collision_anywhere() -> None:
    result = collision_analysis(episodes(np.zeros((5, 3), dtype=int)), CONDITIONS, 0.05)
    assert not result.model_fitted and "fixed, plan, policy had no trial with a collision" in result.model_message
    assert result.cochran is None


@settings(max_examples=20, derandomize=True, deadline=None)
@given(st.lists(st.lists(st.integers(0, 1), min_size=3, max_size=3), min_size=2, max_size=5))
def test_exact_p_matches_brute_force(rows) -> None:
    x = np.array(rows)
    if math.isnan(cochran_q_statistic(x)):
        assert cochran_q_exact_p(x) is None
        return
    assert cochran_q_exact_p(x) == pytest.approx(brute_force_exact_p(x), abs=1e-12)
