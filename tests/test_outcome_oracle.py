"""Oracle: the seven outcomes' verdicts against an independent judge written from the paper.

Javdani et al. (IJRR 2018), Sec. 5.1.6: a repeated-measures ANOVA of each measure over the
methods fixed, plan and policy (alpha 0.05, Greenhouse-Geisser where Mauchly's test rejects
sphericity), Holm-corrected paired t-tests after a significant main effect; the two fluency
measures (minimum distance, % of time under 8 cm) without the participants lost to Kinect
tracking; the collided trials of the subjective table counted over every participant. The
oracle below recomputes every verdict with numpy and scipy alone (no pingouin, no helper of
``analysis``) on synthetic episodes frames, some built so that the right verdict is known, and
checks that :func:`analysis.protocol.judge_measures` agrees.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import linalg, stats

from analysis.protocol import judge_measures

ALPHA = 0.05
THREE = ("fixed", "plan", "policy")
MARGIN = {"human_duration_s": 5.0, "min_distance_m": 0.02, "kinect_min_distance_m": 0.02}
"""The equivalence margins docs/validation.md states for the two nulls (5 s, 2 cm)."""
COLUMNS = {
    # measure set -> outcome -> column, as docs/validation.md ("How it is judged") states them.
    "paper": {1: "kinect_collision_pct", 2: "contact", 3: "robot_duration_s", 4: "idle_s",
              5: "human_duration_s", 6: "kinect_min_distance_m", 7: "total_duration_s"},
    "exact": {1: "collision_pct", 2: "collided", 3: "robot_duration_s", 4: "idle_s",
              5: "human_duration_s", 6: "min_distance_m", 7: "total_duration_s"},
}
FLUENCY = {1, 6}
"""The outcomes on the paper's fluency measures, the ones its tracking exclusion applies to."""


# ----------------------------------------------------------------------------- the oracle


def _wide(frame: pd.DataFrame, column: str) -> pd.DataFrame:
    """participants x (fixed, plan, policy), participants with a value in all three only."""
    wide = frame.pivot(index="participant", columns="condition", values=column).reindex(columns=list(THREE))
    return wide.astype(float).dropna()


def _rm_anova_p(x: np.ndarray) -> float:
    """One-way repeated-measures ANOVA p, Greenhouse-Geisser when Mauchly's p < alpha."""
    n, k = x.shape
    grand = x.mean()
    ss_condition = n * float(((x.mean(axis=0) - grand) ** 2).sum())
    ss_subject = k * float(((x.mean(axis=1) - grand) ** 2).sum())
    ss_error = float(((x - grand) ** 2).sum()) - ss_condition - ss_subject
    df1, df2 = k - 1, (k - 1) * (n - 1)
    f_value = (ss_condition / df1) / (ss_error / df2)
    contrasts = linalg.null_space(np.ones((1, k)))  # k x (k-1), orthonormal, orthogonal to the mean
    s = np.cov(x @ contrasts, rowvar=False)
    p = k - 1
    w = np.linalg.det(s) / (np.trace(s) / p) ** p
    if w <= 0:  # a singular covariance: sphericity cannot hold
        p_sphericity = 0.0
    else:
        chi2 = -(n - 1 - (2 * p**2 + p + 2) / (6 * p)) * math.log(w)
        p_sphericity = stats.chi2.sf(chi2, p * (p + 1) / 2 - 1)
    if p_sphericity < ALPHA:
        eps = np.trace(s) ** 2 / (p * np.trace(s @ s))
        return float(stats.f.sf(f_value, eps * df1, eps * df2))
    return float(stats.f.sf(f_value, df1, df2))


def _holm(p_values: list[float]) -> list[float]:
    order = np.argsort(p_values)
    m = len(p_values)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return list(adjusted)


def _holm_pairs(wide: pd.DataFrame) -> dict[frozenset, float]:
    pairs = [("fixed", "plan"), ("fixed", "policy"), ("plan", "policy")]
    # two identical columns do not differ at all (no t exists): p = 1
    raw = [1.0 if (wide[a] == wide[b]).all() else float(stats.ttest_rel(wide[a], wide[b]).pvalue) for a, b in pairs]
    return {frozenset(pair): p for pair, p in zip(pairs, _holm(raw))}


def _tost_p(a: np.ndarray, b: np.ndarray, margin: float) -> float:
    d = a - b
    low = stats.ttest_1samp(d, -margin, alternative="greater").pvalue
    high = stats.ttest_1samp(d, margin, alternative="less").pvalue
    return float(max(low, high))


def oracle_power(wide: pd.DataFrame, margin: float) -> float:
    """The smallest over pairs power of a two-sided paired t-test to find a mean difference of ``margin``."""
    n = len(wide)
    df = n - 1
    critical = stats.t.ppf(1 - ALPHA / 2, df)
    powers = []
    for a, b in [("fixed", "plan"), ("fixed", "policy"), ("plan", "policy")]:
        shift = margin / float((wide[a] - wide[b]).std(ddof=1)) * math.sqrt(n)
        powers.append(stats.nct.sf(critical, df, shift) + stats.nct.cdf(-critical, df, shift))
    return float(min(powers))


def _lower(wide: pd.DataFrame, lower: str, higher: str) -> str:
    """Paper's claim lower < higher: the direction, a significant main effect and a significant Holm pair."""
    if not wide[lower].mean() < wide[higher].mean():
        return "disagrees"
    if not _rm_anova_p(wide.to_numpy()) < ALPHA:
        return "disagrees"
    return "agrees" if _holm_pairs(wide)[frozenset((lower, higher))] < ALPHA else "disagrees"


def _null(wide: pd.DataFrame, margin: float) -> str:
    """Paper's null: no significant main effect and every pair equivalent within the margin."""
    if _rm_anova_p(wide.to_numpy()) < ALPHA:
        return "disagrees"
    worst = max(_tost_p(wide[a].to_numpy(), wide[b].to_numpy(), margin)
                for a, b in [("fixed", "plan"), ("fixed", "policy"), ("plan", "policy")])
    return "agrees" if worst < ALPHA else "not significant"


def oracle(episodes: pd.DataFrame, measures: str) -> dict[int, str]:
    """outcome id -> the verdict the paper's protocol gives on ``episodes`` in measure set ``measures``."""
    three = episodes[episodes["condition"].isin(THREE)]
    complete = three.groupby("participant")["condition"].nunique()
    three = three[three["participant"].isin(complete.index[complete == 3])]
    fluent = three
    if measures == "paper":
        lost = three.loc[three["tracking_excluded"].astype(bool), "participant"].unique()
        fluent = three[~three["participant"].isin(lost)]
    col = COLUMNS[measures]
    out: dict[int, str] = {}

    wide = _wide(fluent, col[1])
    out[1] = "disagrees" if wide["policy"].max() > 0 else _lower(wide, "policy", "plan")

    counts = three.groupby("condition")[col[2]].sum()
    ordered = counts["policy"] <= counts["plan"] <= counts["fixed"] and counts["policy"] < counts["fixed"]
    out[2] = "agrees" if ordered else "disagrees"

    out[3] = _lower(_wide(three, col[3]), "fixed", "plan")
    out[4] = _lower(_wide(three, col[4]), "policy", "fixed")
    out[5] = _null(_wide(three, col[5]), MARGIN[col[5]])
    out[6] = _null(_wide(fluent, col[6]), MARGIN[col[6]])
    total = _wide(three, col[7])
    out[7] = "agrees" if total["fixed"].mean() <= total["plan"].mean() else "disagrees"
    return out


def project(episodes: pd.DataFrame, measures: str) -> dict[int, str]:
    """outcome id -> the project's verdict."""
    return {v.outcome_id: v.verdict for v in judge_measures(episodes, measures).verdicts}


# ----------------------------------------------------------------------------- synthetic studies

PAPER_LIKE = {
    # column -> condition means (fixed, plan, policy) and the within-participant SD
    "robot_duration_s": ((46.4, 56.7, 64.6), 3.0),
    "human_duration_s": ((50.0, 50.0, 50.0), 0.8),
    "idle_s": ((1.6, 1.0, 0.4), 0.4),
    "min_distance_m": ((0.10, 0.10, 0.10), 0.002),
}


def study(seed: int, n: int = 26, means: dict | None = None, collision_pct=(0.8, 0.44, 0.0),
          contacts=(12, 8, 0), extra_condition: bool = False) -> pd.DataFrame:
    """An episodes frame of ``n`` participants x the three conditions (plus ``policy_fast``).

    ``means``: overrides of :data:`PAPER_LIKE`; ``collision_pct``: per condition the mean % under
    8 cm (uniform on [0, 2 mean], exactly 0 for a mean of 0), the same on both measures;
    ``contacts``: trials with a contact (and a collision) per condition, drawn at random.
    Participants differ by a common offset; nobody is excluded for tracking.
    """
    rng = np.random.default_rng(seed)
    spec = {**PAPER_LIKE, **(means or {})}
    conditions = (*THREE, "policy_fast") if extra_condition else THREE
    offset = {column: rng.normal(0, 4 * sd, n) for column, (_, sd) in spec.items()}
    touched = {c: set(rng.permutation(n)[:k]) for c, k in zip(THREE, contacts)}
    rows = []
    for ci, condition in enumerate(conditions):
        for p in range(n):
            row: dict = {"participant": p, "condition": condition}
            for column, (m, sd) in spec.items():
                mean = m[ci] if ci < 3 else m[2] * 0.7
                row[column] = mean + offset[column][p] + sd * rng.normal()
            pct = collision_pct[ci] if ci < 3 else 5.0
            row["collision_pct"] = float(rng.uniform(0, 2 * pct)) if pct > 0 else 0.0
            row["kinect_collision_pct"] = row["collision_pct"]
            row["kinect_min_distance_m"] = row["min_distance_m"] + 0.05
            row["total_duration_s"] = max(row["human_duration_s"], row["robot_duration_s"])
            hit = p in touched[condition] if ci < 3 else True
            row["contact"] = row["collided"] = bool(hit)
            row["untracked_pct"] = 5.0
            row["tracking_excluded"] = False
            rows.append(row)
    return pd.DataFrame(rows)


def verdicts_of(episodes: pd.DataFrame, measures: str = "paper") -> dict[int, str]:
    """The project's verdicts, after checking that the oracle gives the same ones."""
    expected, found = oracle(episodes, measures), project(episodes, measures)
    assert found == expected, f"{measures}: project {found} != oracle {expected}"
    return found


def _set(frame: pd.DataFrame, participant: int, condition: str, **values) -> pd.DataFrame:
    out = frame.copy()
    rows = (out["participant"] == participant) & (out["condition"] == condition)
    for column, value in values.items():
        out.loc[rows, column] = value
    return out


# ----------------------------------------------------------------------------- known verdicts


@pytest.mark.parametrize("measures", ["paper", "exact"])
def test_a_study_built_like_the_paper_reproduces_all_seven(measures: str) -> None:
    assert verdicts_of(study(0), measures) == dict.fromkeys(range(1, 8), "agrees")


def test_the_policy_touching_8_cm_once_breaks_outcome_1_only() -> None:
    touched = _set(study(0), 3, "policy", kinect_collision_pct=0.01)
    found = verdicts_of(touched)
    assert found[1] == "disagrees"
    assert all(found[i] == "agrees" for i in range(2, 8))


def test_a_policy_touch_by_a_participant_lost_to_tracking_does_not_count_on_the_paper_measures() -> None:
    episodes = _set(study(0), 3, "policy", kinect_collision_pct=0.01, collision_pct=0.01)
    episodes = _set(episodes, 3, "fixed", tracking_excluded=True, untracked_pct=40.0)
    assert verdicts_of(episodes, "paper")[1] == "agrees"
    assert verdicts_of(episodes, "exact")[1] == "disagrees"  # the exact measures exclude nobody


def test_policy_above_plan_is_a_reversed_direction() -> None:
    reversed_ = study(1, collision_pct=(0.8, 0.0, 0.44))
    assert verdicts_of(reversed_)[1] == "disagrees"


def test_the_policy_at_zero_without_a_significant_plan_difference_disagrees() -> None:
    # plan under 8 cm in two trials only, out of 26: same direction, no significant pair.
    episodes = study(2, collision_pct=(0.8, 0.0, 0.0))
    episodes = _set(_set(episodes, 0, "plan", kinect_collision_pct=0.1), 1, "plan", kinect_collision_pct=0.1)
    assert verdicts_of(episodes)[1] == "disagrees"


@pytest.mark.parametrize(("robot", "idle", "expected"), [
    ((56.7, 46.4, 64.6), (1.6, 1.0, 0.4), {3: "disagrees", 4: "agrees"}),  # fixed slower than plan
    ((46.4, 56.7, 64.6), (1.0, 1.0, 1.0), {3: "agrees", 4: "disagrees"}),  # no idle effect at all
    ((46.4, 56.7, 64.6), (0.4, 1.0, 1.6), {3: "agrees", 4: "disagrees"}),  # policy idles the most
])
def test_the_two_differences_follow_direction_and_significance(robot, idle, expected) -> None:
    episodes = study(3, means={"robot_duration_s": (robot, 3.0), "idle_s": (idle, 0.4)})
    found = verdicts_of(episodes)
    assert {i: found[i] for i in expected} == expected


def test_a_null_with_tiny_noise_and_many_participants_is_shown_equivalent() -> None:
    found = judge_measures(study(4, n=40), "paper")
    assert {v.outcome_id: v.verdict for v in found.verdicts if v.outcome_id in (5, 6)} == {5: "agrees", 6: "agrees"}
    assert verdicts_of(study(4, n=40)) == project(study(4, n=40), "paper")


def test_a_null_with_huge_noise_and_few_participants_is_not_significant_with_its_power() -> None:
    noisy = {"human_duration_s": ((50.0, 50.0, 50.0), 25.0), "min_distance_m": ((0.10, 0.10, 0.10), 0.05)}
    episodes = study(5, n=6, means=noisy, contacts=(3, 2, 0))
    assert {i: verdicts_of(episodes)[i] for i in (5, 6)} == {5: "not significant", 6: "not significant"}
    verdicts = {v.outcome_id: v for v in judge_measures(episodes, "paper").verdicts}
    for outcome, column in ((5, "human_duration_s"), (6, "kinect_min_distance_m")):
        power = oracle_power(_wide(episodes, column), MARGIN[column])
        assert verdicts[outcome].power == pytest.approx(power, rel=1e-6)
        assert verdicts[outcome].label == f"not significant (power {power:.2f})"


def test_a_real_effect_on_a_null_measure_disagrees() -> None:
    shifted = {"human_duration_s": ((60.0, 50.0, 50.0), 2.0)}
    assert verdicts_of(study(6, means=shifted))[5] == "disagrees"


@pytest.mark.parametrize(("contacts", "expected"), [
    ((12, 8, 0), "agrees"), ((8, 12, 0), "disagrees"), ((12, 8, 9), "disagrees"), ((5, 5, 5), "disagrees"),
])
def test_collided_trials_are_policy_fewest_fixed_most(contacts, expected) -> None:
    assert verdicts_of(study(7, contacts=contacts))[2] == expected


def test_collided_trials_count_every_participant_not_only_the_well_tracked() -> None:
    # fixed's contacts belong to participants lost to tracking: the paper counted them anyway (N = 26).
    episodes = study(8, contacts=(0, 0, 0))
    for p in range(3):
        episodes = _set(episodes, p, "fixed", contact=True, collided=True)
        episodes = _set(episodes, p, "plan", tracking_excluded=True, untracked_pct=35.0)
    assert verdicts_of(episodes)[2] == "agrees"


def test_total_time_fixed_no_longer_than_plan() -> None:
    fixed_slower = {"robot_duration_s": ((58.0, 56.7, 64.6), 3.0), "human_duration_s": ((40.0, 40.0, 40.0), 0.8)}
    assert verdicts_of(study(9))[7] == "agrees"
    assert verdicts_of(study(9, means=fixed_slower))[7] == "disagrees"


def test_another_condition_changes_no_verdict() -> None:
    alone, beside = study(10), study(10, extra_condition=True)
    assert verdicts_of(beside) == verdicts_of(alone)


def test_a_participant_missing_a_condition_is_left_out_of_every_outcome() -> None:
    episodes = study(11)
    episodes = episodes[~((episodes["participant"] == 0) & (episodes["condition"] == "plan"))]
    verdicts_of(episodes)
    assert judge_measures(episodes, "paper").n_participants == 25


# ----------------------------------------------------------------------------- random studies


def random_study(seed: int) -> pd.DataFrame:
    """A study whose effects, noise, size and tracking losses are all drawn: no verdict is built in."""
    rng = np.random.default_rng(10_000 + seed)
    n = int(rng.integers(5, 30))
    means = {
        "robot_duration_s": (tuple(50 + rng.normal(0, 5, 3)), float(rng.uniform(1, 8))),
        "human_duration_s": (tuple(50 + rng.normal(0, 2, 3)), float(rng.uniform(0.5, 6))),
        "idle_s": (tuple(1 + rng.normal(0, 0.5, 3)), float(rng.uniform(0.1, 1))),
        "min_distance_m": (tuple(0.1 + rng.normal(0, 0.01, 3)), float(rng.uniform(0.002, 0.03))),
    }
    collision = tuple(float(x) for x in rng.choice([0.0, 0.2, 0.5, 1.0], 3))
    contacts = tuple(int(x) for x in rng.integers(0, n, 3))
    episodes = study(int(rng.integers(1 << 30)), n, means, collision, contacts, extra_condition=bool(seed % 2))
    lost = rng.random(len(episodes)) < 0.05
    episodes.loc[lost, "tracking_excluded"] = True
    episodes.loc[lost, "untracked_pct"] = 30.0
    # the Kinect-like measures see the exact ones through noise
    episodes["kinect_min_distance_m"] += rng.normal(0, 0.01, len(episodes))
    episodes["kinect_collision_pct"] *= rng.random(len(episodes)) < 0.6
    return episodes


@pytest.mark.parametrize("seed", range(10))
def test_random_studies_get_the_oracles_verdicts(seed: int) -> None:
    episodes = random_study(seed)
    for measures in ("paper", "exact"):
        verdicts_of(episodes, measures)
