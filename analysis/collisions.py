"""Trials with and without a collision per condition, and tests of collided ~ condition.

The paper's subjective table (Sec. 5.1.6, [tab:subjective]) splits trials by whether a
collision occurred: fixed 12/26, plan 8/26, policy 0/26. Here the same breakdown, a
population-averaged logistic model (GEE, exchangeable within participant) where the
data allow it, and always Cochran's Q, the test for a binary outcome measured on
the same people in every condition (with its exact permutation p, which needs no
model and survives a condition without collisions), and exact McNemar pairs
(Holm) as its post-hoc.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from itertools import combinations

import numpy as np
import pandas as pd

from analysis import text

# statsmodels is imported inside the functions that use it: it takes seconds to load.


@dataclass(frozen=True)
class CollisionAnalysis:
    """The collision breakdown of one study (participants with every condition only).

    ``counts``: condition, no_collision, collision, trials. ``model``: term,
    odds_ratio, ci_low, ci_high, p (empty when not fitted; terms are each
    condition against ``reference``), with ``model_message`` saying why or the
    joint Wald test. ``cochran``: (Q, df, chi-square p, exact p or None) or None, ``cochran_message``
    the result or why there is none; ``pairs``: A, B, collided_A_only,
    collided_B_only, p_unc, p_corr, significant (exact McNemar, Holm).
    """

    counts: pd.DataFrame
    reference: str
    model: pd.DataFrame
    model_fitted: bool
    model_message: str
    cochran: tuple[float, int, float, float | None] | None
    cochran_message: str
    pairs: pd.DataFrame


def collided_matrix(episodes: pd.DataFrame, conditions: tuple[str, ...]) -> pd.DataFrame:
    """(n_participants, n_conditions) 0/1 frame: did that participant's trial collide."""
    wide = episodes.pivot(index="participant", columns="condition", values="collided")
    wide = wide.reindex(columns=list(conditions)).dropna()
    return wide.astype(bool).astype(int)


def collision_counts(matrix: pd.DataFrame) -> pd.DataFrame:
    """Per condition: trials without and with a collision, and all trials."""
    collided = matrix.sum(axis=0)
    trials = matrix.shape[0]
    return pd.DataFrame(
        {
            "condition": list(matrix.columns),
            "no_collision": (trials - collided).to_numpy(int),
            "collision": collided.to_numpy(int),
            "trials": np.full(matrix.shape[1], trials),
        }
    )


def _fit_gee(matrix: pd.DataFrame) -> tuple[pd.DataFrame, str]:
    import statsmodels.api as sm
    from statsmodels.tools.sm_exceptions import ConvergenceWarning, PerfectSeparationWarning

    n, k = matrix.shape
    y = matrix.to_numpy(float).ravel()  # participant-major, conditions in order
    groups = np.repeat(np.arange(n), k)
    condition = np.tile(np.arange(k), n)
    design = np.column_stack([np.ones(n * k)] + [(condition == j).astype(float) for j in range(1, k)])
    model = sm.GEE(y, design, groups=groups, family=sm.families.Binomial(), cov_struct=sm.cov_struct.Exchangeable())
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        warnings.simplefilter("error", PerfectSeparationWarning)
        warnings.simplefilter("ignore", RuntimeWarning)
        fit = model.fit()
    params, ci, p = np.asarray(fit.params), np.asarray(fit.conf_int()), np.asarray(fit.pvalues)
    if not (np.all(np.isfinite(params)) and np.all(np.isfinite(ci))):
        raise FloatingPointError("non-finite estimates")
    conditions = list(matrix.columns)
    table = pd.DataFrame(
        {
            "term": [f"odds of a collision with {conditions[0]}"]
            + [f"{c} vs {conditions[0]} (odds ratio)" for c in conditions[1:]],
            "odds_ratio": np.exp(params),
            "ci_low": np.exp(ci[:, 0]),
            "ci_high": np.exp(ci[:, 1]),
            "p": p,
        }
    )
    restriction = np.eye(k)[1:]
    wald = fit.wald_test(restriction, scalar=True)
    message = (
        f"GEE logistic model (exchangeable within participant), joint Wald test of condition: "
        f"chi2({k - 1}) = {float(wald.statistic):.3f}, {text.p_value(float(wald.pvalue))}"
    )
    return table, message


def _separation(matrix: pd.DataFrame) -> str:
    """Why a logistic model has no finite estimate, or "" when it has one."""
    collided = matrix.sum(axis=0)
    n = matrix.shape[0]
    none = [c for c in matrix.columns if collided[c] == 0]
    every = [c for c in matrix.columns if collided[c] == n]
    parts = []
    if none:
        parts.append(f"{', '.join(none)} had no trial with a collision")
    if every:
        parts.append(f"{', '.join(every)} collided in every trial")
    if parts:
        return f"{' and '.join(parts)} (perfect separation: the log-odds are infinite)"
    return ""


EXACT_STATES_MAX = 2_000_000
"""Largest table of column totals the exact Cochran's Q enumerates ((n + 1) ** k cells)."""


def cochran_q_statistic(x: np.ndarray) -> float:
    """Cochran's Q of an (n, k) 0/1 array (NaN when no row is discordant)."""
    x = np.asarray(x, dtype=float)
    k = x.shape[1]
    columns, rows, total = x.sum(axis=0), x.sum(axis=1), x.sum()
    denominator = k * total - np.sum(rows**2)
    if denominator == 0:
        return math.nan
    return float((k - 1) * (k * np.sum(columns**2) - total**2) / denominator)


def cochran_q_exact_p(x: np.ndarray) -> float | None:
    """Exact p of Cochran's Q by permutation within participants; None when too large to enumerate.

    Under "condition changes nothing" each participant's outcomes are
    exchangeable across conditions: a participant with r collisions has them in
    any r of the k conditions with equal chance. Q depends on the data only
    through the column totals, so their exact distribution (a convolution over
    participants) gives P(Q >= Q observed).
    """
    x = np.asarray(x, dtype=int)
    n, k = x.shape
    if (n + 1) ** k > EXACT_STATES_MAX:
        return None
    q_observed = cochran_q_statistic(x)
    if math.isnan(q_observed):
        return None
    dist = np.zeros((n + 1,) * k)
    dist[(0,) * k] = 1.0
    for r in x.sum(axis=1):
        subsets = list(combinations(range(k), int(r)))
        new = np.zeros_like(dist)
        for subset in subsets:
            target = tuple(slice(1, None) if j in subset else slice(None) for j in range(k))
            source = tuple(slice(None, -1) if j in subset else slice(None) for j in range(k))
            new[target] += dist[source]
        dist = new / len(subsets)
    columns = np.indices(dist.shape).reshape(k, -1).T.astype(float)
    probability = dist.reshape(-1)
    possible = probability > 0
    rows, total = x.sum(axis=1), float(x.sum())
    denominator = k * total - float(np.sum(rows.astype(float) ** 2))
    q = (k - 1) * (k * np.sum(columns[possible] ** 2, axis=1) - total**2) / denominator
    return float(min(1.0, probability[possible][q >= q_observed - 1e-9 * max(1.0, q_observed)].sum()))


def _cochran(matrix: pd.DataFrame, alpha: float) -> tuple[tuple[float, int, float, float | None] | None, str, pd.DataFrame]:
    from statsmodels.stats.contingency_tables import cochrans_q, mcnemar
    from statsmodels.stats.multitest import multipletests

    x = matrix.to_numpy(int)
    n, k = x.shape
    empty = pd.DataFrame(columns=["A", "B", "collided_A_only", "collided_B_only", "p_unc", "p_corr", "significant"])
    if n < 2:
        return None, f"Cochran's Q needs at least 2 participants with every condition ({n} here)", empty
    if np.all(x == x[:, :1]):
        return None, "Cochran's Q not computed: every participant had the same outcome in every condition (no discordant trials)", empty
    result = cochrans_q(x)
    q, df, p = float(result.statistic), int(result.df), float(result.pvalue)
    exact = cochran_q_exact_p(x)
    rows = []
    for i in range(k):
        for j in range(i + 1, k):
            a_only = int(np.sum((x[:, i] == 1) & (x[:, j] == 0)))
            b_only = int(np.sum((x[:, i] == 0) & (x[:, j] == 1)))
            both = int(np.sum((x[:, i] == 1) & (x[:, j] == 1)))
            neither = n - a_only - b_only - both
            p_pair = float(mcnemar([[both, a_only], [b_only, neither]], exact=True).pvalue)
            rows.append([matrix.columns[i], matrix.columns[j], a_only, b_only, p_pair])
    pairs = pd.DataFrame(rows, columns=["A", "B", "collided_A_only", "collided_B_only", "p_unc"])
    pairs["p_corr"] = multipletests(pairs["p_unc"].to_numpy(), method="holm")[1]
    pairs["significant"] = pairs["p_corr"] < alpha
    exact_text = "" if exact is None else f", exact permutation {text.p_value(exact)}"
    message = f"Cochran's Q({df}) = {q:.3f}, chi-square {text.p_value(p)}{exact_text} (n = {n} participants)"
    return (q, df, p, exact), message, pairs


def collision_analysis(episodes: pd.DataFrame, conditions: tuple[str, ...], alpha: float) -> CollisionAnalysis:
    """The collision breakdown and tests for ``episodes`` (column ``collided``) over ``conditions``."""
    from statsmodels.tools.sm_exceptions import ConvergenceWarning, PerfectSeparationError, PerfectSeparationWarning

    matrix = collided_matrix(episodes, conditions)
    counts = collision_counts(matrix)
    reference = conditions[0]
    separation = _separation(matrix)
    model = pd.DataFrame(columns=["term", "odds_ratio", "ci_low", "ci_high", "p"])
    fitted = False
    if matrix.shape[0] < 3:
        model_message = f"logistic model not fitted: {matrix.shape[0]} participant(s) with every condition"
    elif separation:
        model_message = f"logistic model not fitted: {separation}; Cochran's Q below tests the paired outcome instead"
    else:
        try:
            model, model_message = _fit_gee(matrix)
            fitted = True
        except (ConvergenceWarning, PerfectSeparationWarning, PerfectSeparationError, FloatingPointError, np.linalg.LinAlgError, ValueError) as error:
            model_message = f"logistic model not fitted: {type(error).__name__}: {error}".splitlines()[0]
    cochran, cochran_message, pairs = _cochran(matrix, alpha)
    return CollisionAnalysis(counts, reference, model, fitted, model_message, cochran, cochran_message, pairs)
