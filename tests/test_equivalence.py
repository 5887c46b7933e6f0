"""analysis.equivalence and the interval helpers of analysis.replication, against oracles."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pingouin
import pytest
from scipy import stats

from analysis.equivalence import MARGINS, null_metrics, paired_power, tost_pairs
from analysis.replication import mean_interval, wilson_interval
from teaming import paper

Z = 1.959963984540054  # the normal quantile of 0.975


def wilson_by_hand(k: int, n: int) -> tuple[float, float]:
    """Wilson (1927): (p + z^2/2n -/+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)."""
    p = k / n
    centre = p + Z**2 / (2 * n)
    half = Z * math.sqrt(p * (1 - p) / n + Z**2 / (4 * n**2))
    return (centre - half) / (1 + Z**2 / n), (centre + half) / (1 + Z**2 / n)


@pytest.mark.parametrize(("k", "n"), [(0, 10), (8, 10), (10, 10), (37, 100), (1, 3)])
def test_wilson_matches_the_formula(k: int, n: int) -> None:
    assert wilson_interval(k, n) == pytest.approx(wilson_by_hand(k, n), abs=1e-9)


def test_wilson_known_values() -> None:
    # 0 of 10: upper bound z^2 / (n + z^2); 8 of 10 worked on paper: (0.4902, 0.9433).
    assert wilson_interval(0, 10) == pytest.approx((0.0, Z**2 / (10 + Z**2)), abs=1e-9)
    assert wilson_interval(8, 10) == pytest.approx((0.4902, 0.9433), abs=1e-4)
    assert all(math.isnan(x) for x in wilson_interval(0, 0))


def test_mean_interval_is_students() -> None:
    mean, low, high = mean_interval([1.0, 2.0, 3.0, math.nan])
    half = 4.302652729911275 / math.sqrt(3)  # t(0.975, 2) * sd 1 / sqrt(3)
    assert (mean, low, high) == pytest.approx((2.0, 2.0 - half, 2.0 + half))
    assert math.isnan(mean_interval([5.0])[1]) and mean_interval([5.0])[0] == 5.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no spread: the interval is the value, and scipy is not asked (it warns)
        assert mean_interval([0.0, 0.0, 0.0]) == (0.0, 0.0, 0.0)


def _wide(rng: np.random.Generator, n: int, shift: float, noise: float) -> pd.DataFrame:
    base = rng.normal(50.0, 5.0, n)
    return pd.DataFrame({"fixed": base + noise * rng.normal(size=n), "plan": base + shift + noise * rng.normal(size=n),
                         "policy": base + noise * rng.normal(size=n)})


def test_tost_is_pingouins_and_the_two_one_sided_tests() -> None:
    wide = _wide(np.random.default_rng(3), 12, 1.0, 2.0)
    margin = 5.0
    result = tost_pairs(wide, margin)
    assert set(result) == {("fixed", "plan"), ("fixed", "policy"), ("plan", "policy")}
    for (a, b), p in result.items():
        assert p == pytest.approx(float(pingouin.tost(wide[a], wide[b], bound=margin, paired=True)["pval"].iloc[0]))
        d = (wide[a] - wide[b]).to_numpy()
        se = d.std(ddof=1) / math.sqrt(d.size)
        by_hand = max(stats.t.sf((d.mean() + margin) / se, d.size - 1), stats.t.cdf((d.mean() - margin) / se, d.size - 1))
        assert p == pytest.approx(by_hand, rel=1e-9)


def test_tost_rejects_a_shift_beyond_the_margin() -> None:
    wide = _wide(np.random.default_rng(4), 20, 10.0, 1.0)
    result = tost_pairs(wide, 5.0)
    assert result[("fixed", "plan")] > 0.5 and result[("fixed", "policy")] < 0.05


def test_power_is_the_paired_t_tests_for_the_margin() -> None:
    wide = _wide(np.random.default_rng(5), 15, 0.0, 3.0)
    sds = {pair: float((wide[pair[0]] - wide[pair[1]]).std(ddof=1)) for pair in tost_pairs(wide, 1.0)}
    expected = min(pingouin.power_ttest(d=2.0 / sd, n=15, alpha=0.05, contrast="paired") for sd in sds.values())
    assert paired_power(wide, 2.0) == pytest.approx(expected)
    assert paired_power(wide, 4.0) > paired_power(wide, 2.0)
    assert paired_power(wide.iloc[:6], 2.0) < paired_power(wide, 2.0)


def test_constant_differences_need_no_t() -> None:
    wide = pd.DataFrame({"fixed": [1.0, 2.0, 3.0], "plan": [1.5, 2.5, 3.5], "policy": [9.0, 10.0, 11.0]})
    result = tost_pairs(wide, 1.0)
    assert result[("fixed", "plan")] == 0.0 and result[("fixed", "policy")] == 1.0
    assert paired_power(wide, 1.0) == 1.0


def test_margins_are_for_the_two_nulls() -> None:
    assert null_metrics() == ("human_duration_s", "min_distance_m")
    assert set(MARGINS) == {o.metric for o in paper.OUTCOMES if o.id in (5, 6)}
    assert all(m > 0 for m in MARGINS.values())
