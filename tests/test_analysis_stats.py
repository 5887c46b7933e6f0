"""analysis.stats against independent computations (numpy/scipy/statsmodels) and on awkward data."""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps
from statsmodels.stats.multitest import multipletests

from analysis.stats import anova_table, complete_participants, posthoc_table, summary_table

# 8 participants x 3 conditions, built to violate sphericity: the uncorrected test
# is significant (p = 0.029) and the Greenhouse-Geisser corrected one is not.
NON_SPHERICAL = np.array(
    [[12, 14, 12], [13, 14, 11], [25, 25, 22], [10, 11, 12], [16, 17, 17], [28, 30, 18], [17, 18, 16], [17, 19, 12]],
    dtype=float,
)
# 10 participants x 4 conditions with a clear effect and no sphericity problem.
SPHERICAL_4 = np.array(
    [
        [4.5, 5.3, 6.0, 5.2], [6.6, 6.8, 8.2, 7.1], [5.1, 5.6, 6.8, 6.0], [6.4, 6.9, 8.7, 6.9],
        [4.6, 5.4, 7.3, 5.9], [6.0, 6.7, 8.4, 6.9], [5.0, 6.4, 7.0, 6.3], [4.6, 5.2, 6.6, 6.1],
        [5.7, 6.3, 7.3, 6.8], [5.6, 6.6, 7.5, 6.5],
    ]
)  # fmt: skip


def frame(matrix: np.ndarray, conditions: tuple[str, ...], metric: str = "y") -> pd.DataFrame:
    """The long episodes frame of a (participants, conditions) matrix."""
    n, k = matrix.shape
    return pd.DataFrame(
        {
            "participant": np.repeat(np.arange(n), k),
            "condition": np.tile(np.array(conditions, dtype=object), n),
            metric: matrix.ravel(),
        }
    )


def reference_rm_anova(y: np.ndarray) -> dict[str, float]:
    """One-way rm-ANOVA, Greenhouse-Geisser epsilon and Mauchly's test from the textbook formulas."""
    n, k = y.shape
    grand = y.mean()
    ss_cond = n * np.sum((y.mean(axis=0) - grand) ** 2)
    ss_subj = k * np.sum((y.mean(axis=1) - grand) ** 2)
    ss_error = np.sum((y - grand) ** 2) - ss_cond - ss_subj
    df1, df2 = k - 1, (k - 1) * (n - 1)
    f = (ss_cond / df1) / (ss_error / df2)
    # Orthonormal contrasts (Helmert-like, via QR of the centring matrix).
    centring = np.eye(k) - 1.0 / k
    q, _ = np.linalg.qr(centring)
    contrasts = q[:, : k - 1]
    s = contrasts.T @ np.cov(y, rowvar=False) @ contrasts
    eigen = np.linalg.eigvalsh(s)
    eps = eigen.sum() ** 2 / ((k - 1) * np.sum(eigen**2))
    p_dim = k - 1
    w = np.linalg.det(s) / (np.trace(s) / p_dim) ** p_dim
    chi2 = -(n - 1 - (2 * p_dim**2 + p_dim + 2) / (6 * p_dim)) * np.log(w)
    p_spher = sps.chi2.sf(chi2, p_dim * (p_dim + 1) / 2 - 1)
    return {
        "F": f,
        "df1": df1,
        "df2": df2,
        "p_unc": sps.f.sf(f, df1, df2),
        "eps": eps,
        "p_gg": sps.f.sf(f, eps * df1, eps * df2),
        "W": w,
        "p_spher": p_spher,
    }


def test_rm_anova_with_violated_sphericity_uses_greenhouse_geisser() -> None:
    conditions = ("fixed", "plan", "policy")
    expected = reference_rm_anova(NON_SPHERICAL)
    assert expected["p_spher"] < 0.05, "the data set is meant to violate sphericity"
    row = anova_table(frame(NON_SPHERICAL, conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "ok"
    assert row["F"] == pytest.approx(expected["F"], rel=1e-9)
    assert row["p_unc"] == pytest.approx(expected["p_unc"], rel=1e-9)
    assert row["eps"] == pytest.approx(expected["eps"], rel=1e-9)
    assert row["W_spher"] == pytest.approx(expected["W"], rel=1e-6)
    assert row["p_spher"] == pytest.approx(expected["p_spher"], rel=1e-6)
    assert bool(row["gg_corrected"])
    assert row["p"] == pytest.approx(expected["p_gg"], rel=1e-9)
    assert row["df1_used"] == pytest.approx(2 * expected["eps"])
    assert row["df2_used"] == pytest.approx(14 * expected["eps"])
    # Uncorrected it would be significant; corrected it is not.
    assert expected["p_unc"] < 0.05 < expected["p_gg"]
    assert not bool(row["significant"])
    assert "Greenhouse-Geisser" in row["test"] and "n.s." in row["test"]
    assert row["test"].startswith(f"F({2 * expected['eps']:.2f}, {14 * expected['eps']:.2f}) = {expected['F']:.3f}")


def test_rm_anova_without_violation_is_uncorrected_and_matches_textbook() -> None:
    conditions = ("a", "b", "c", "d")
    expected = reference_rm_anova(SPHERICAL_4)
    assert expected["p_spher"] > 0.05
    row = anova_table(frame(SPHERICAL_4, conditions), ["y"], 0.05, conditions).iloc[0]
    assert not bool(row["gg_corrected"])
    assert (row["df1"], row["df2"]) == (3, 27)
    assert row["F"] == pytest.approx(expected["F"], rel=1e-9)
    assert row["p"] == pytest.approx(expected["p_unc"], rel=1e-9)
    assert row["eps"] == pytest.approx(expected["eps"], rel=1e-9)
    assert bool(row["significant"])
    assert row["test"].startswith(f"F(3, 27) = {expected['F']:.3f}, p < 0.001")


def test_alpha_decides_the_sphericity_correction() -> None:
    # Mauchly p is 0.00034: at alpha 0.0001 sphericity is not rejected, so no correction.
    conditions = ("fixed", "plan", "policy")
    row = anova_table(frame(NON_SPHERICAL, conditions), ["y"], 0.0001, conditions).iloc[0]
    assert not bool(row["gg_corrected"])
    assert row["p"] == pytest.approx(reference_rm_anova(NON_SPHERICAL)["p_unc"], rel=1e-9)


def test_posthoc_matches_paired_t_tests_with_holm() -> None:
    conditions = ("a", "b", "c", "d")
    episodes = frame(SPHERICAL_4, conditions)
    anova = anova_table(episodes, ["y"], 0.05, conditions)
    pairs = posthoc_table(episodes, anova, 0.05, conditions)
    expected = [(i, j, sps.ttest_rel(SPHERICAL_4[:, i], SPHERICAL_4[:, j])) for i, j in combinations(range(4), 2)]
    holm = multipletests([t.pvalue for _, _, t in expected], method="holm")[1]
    assert list(zip(pairs["A"], pairs["B"])) == [(conditions[i], conditions[j]) for i, j, _ in expected]
    np.testing.assert_allclose(pairs["T"], [t.statistic for _, _, t in expected], rtol=1e-9)
    np.testing.assert_allclose(pairs["p_unc"], [t.pvalue for _, _, t in expected], rtol=1e-9)
    np.testing.assert_allclose(pairs["p_corr"], holm, rtol=1e-9)
    assert list(pairs["significant"]) == list(holm < 0.05)
    assert pairs.loc[0, "lower"] == "a"  # a has the smallest mean of all


def test_no_posthoc_without_a_significant_main_effect() -> None:
    conditions = ("fixed", "plan", "policy")
    episodes = frame(NON_SPHERICAL, conditions)
    anova = anova_table(episodes, ["y"], 0.05, conditions)
    assert posthoc_table(episodes, anova, 0.05, conditions).empty


def test_metric_constant_everywhere_has_no_f() -> None:
    conditions = ("fixed", "plan", "policy")
    row = anova_table(frame(np.zeros((6, 3)), conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "constant"
    assert "constant across conditions" in row["test"]
    assert math.isnan(row["F"]) and not bool(row["significant"])


def test_metric_constant_in_one_condition_still_gets_its_anova() -> None:
    # The paper's policy had 0% collision time in every trial (SD 0).
    conditions = ("fixed", "plan", "policy")
    y = NON_SPHERICAL.copy()
    y[:, 2] = 0.0
    expected = reference_rm_anova(y)
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "ok"
    assert row["F"] == pytest.approx(expected["F"], rel=1e-9)
    assert row["eps"] == pytest.approx(expected["eps"], rel=1e-9)
    summary = summary_table(frame(y, conditions), ["y"], conditions).set_index("condition")
    assert summary.loc["policy", "sd"] == 0.0 and summary.loc["policy", "mean"] == 0.0


def test_identical_conditions_in_posthoc_count_as_no_difference() -> None:
    conditions = ("fixed", "plan", "policy")
    y = np.column_stack([SPHERICAL_4[:, 0] + 3, np.zeros(10), np.zeros(10)])
    episodes = frame(y, conditions)
    anova = anova_table(episodes, ["y"], 0.05, conditions)
    pairs = posthoc_table(episodes, anova, 0.05, conditions).set_index(["A", "B"])
    assert pairs.loc[("plan", "policy"), "p_unc"] == 1.0
    assert not pairs.loc[("plan", "policy"), "significant"]
    assert pairs.loc[("fixed", "plan"), "significant"]


def test_a_single_pair_of_identical_conditions_is_no_difference() -> None:
    # pingouin leaves T and p out altogether when its only pair is two identical columns.
    from analysis.anova import metric_data, pair_rows

    conditions = ("policy_fast", "plan")
    (row,) = pair_rows(metric_data(frame(np.zeros((10, 2)), conditions), "y", conditions), 0.05)
    assert (row["A"], row["B"], row["T"], row["p_unc"], row["p_corr"]) == ("policy_fast", "plan", 0.0, 1.0, 1.0)
    assert not row["significant"] and row["lower"] == ""


def test_same_value_per_participant_is_no_effect() -> None:
    conditions = ("a", "b", "c")
    y = np.repeat(np.arange(5.0)[:, None], 3, axis=1)
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "constant within participants"


def test_exact_same_differences_are_an_infinite_f() -> None:
    conditions = ("a", "b", "c")
    y = np.arange(5.0)[:, None] + np.array([0.0, 1.0, 3.0])
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "no residual variance"
    assert math.isinf(row["F"]) and row["p"] == 0.0 and bool(row["significant"])


def test_two_participants_give_a_message_not_a_crash() -> None:
    conditions = ("fixed", "plan", "policy")
    row = anova_table(frame(NON_SPHERICAL[:2], conditions), ["y"], 0.05, conditions).iloc[0]
    assert row["status"] == "too few participants"
    assert "needs at least 3" in row["test"]


def test_condition_without_values_is_left_out_of_the_test() -> None:
    # A method that predicts nothing has NaN prediction accuracy in every trial.
    conditions = ("fixed", "plan", "policy")
    y = NON_SPHERICAL.copy()
    y[:, 0] = np.nan
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    expected = sps.ttest_rel(y[:, 1], y[:, 2])
    assert (row["k"], row["conditions"]) == (2, "plan;policy")
    assert row["F"] == pytest.approx(expected.statistic**2, rel=1e-9)  # F(1, n-1) = t^2
    assert row["p"] == pytest.approx(expected.pvalue, rel=1e-9)
    assert "no values for fixed" in row["test"]


def test_participant_with_a_missing_value_is_dropped_and_counted() -> None:
    conditions = ("fixed", "plan", "policy")
    y = SPHERICAL_4[:, :3].copy()
    y[4, 1] = np.nan
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    expected = reference_rm_anova(np.delete(y, 4, axis=0))
    assert (row["n_participants"], row["n_dropped"]) == (9, 1)
    assert row["F"] == pytest.approx(expected["F"], rel=1e-9)


def test_complete_participants_names_the_failed_trial() -> None:
    conditions = ("fixed", "plan", "policy")
    episodes = frame(SPHERICAL_4[:, :3], conditions)
    episodes = episodes[~((episodes["participant"] == 3) & (episodes["condition"] == "plan"))]
    failed = [{"participant": 3, "condition": "plan", "error": "RuntimeError: IK diverged\ntraceback..."}]
    kept, dropped = complete_participants(episodes, conditions, failed)
    assert sorted(kept["participant"].unique()) == [0, 1, 2, 4, 5, 6, 7, 8, 9]
    assert dropped.to_dict("records") == [{"participant": 3, "reason": "plan failed: RuntimeError: IK diverged"}]


@settings(max_examples=15, derandomize=True, deadline=None)
@given(
    offsets=st.lists(st.floats(-50, 50, allow_nan=False), min_size=8, max_size=8),
    scale=st.floats(0.01, 100),
    order=st.permutations(range(8)),
)
def test_anova_invariant_to_participant_offsets_scale_and_order(offsets, scale, order) -> None:
    """Adding a constant per participant, rescaling, or reordering participants changes nothing."""
    conditions = ("fixed", "plan", "policy")
    base = anova_table(frame(NON_SPHERICAL, conditions), ["y"], 0.05, conditions).iloc[0]
    y = (NON_SPHERICAL + np.array(offsets)[:, None]) * scale
    y = y[list(order)]
    row = anova_table(frame(y, conditions), ["y"], 0.05, conditions).iloc[0]
    for column in ("F", "p", "eps", "p_spher"):
        assert row[column] == pytest.approx(base[column], rel=1e-6, abs=1e-12)
    assert bool(row["gg_corrected"]) == bool(base["gg_corrected"])
