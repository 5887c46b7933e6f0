"""The blend baseline: confidences, the piecewise-linear arbitration and the mixed action."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from teaming.inference.blend import arbitration, blend, distance_confidence, margin_confidence


def test_distance_confidence_is_one_at_the_target_and_zero_past_the_threshold():
    np.testing.assert_allclose(distance_confidence([0.0, 0.05, 0.1, 0.3, math.inf], 0.1), [1.0, 0.5, 0.0, 0.0, 0.0])
    assert distance_confidence(0.025, 0.1) == pytest.approx(0.75)


def test_margin_confidence_is_the_lead_of_the_top_goal():
    assert margin_confidence([0.2, 0.5, 0.3]) == pytest.approx(0.2)
    assert margin_confidence([0.25] * 4) == 0.0
    assert margin_confidence([0.0, 1.0]) == 1.0
    assert margin_confidence([1.0]) == 1.0
    # With two goals it is the paper's max p - min p.
    assert margin_confidence([0.7, 0.3]) == pytest.approx(0.4)


@given(belief=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=8).filter(lambda b: sum(b) > 1e-3))
def test_margin_confidence_matches_sorting(belief):
    probabilities = np.array(belief) / np.sum(belief)
    ordered = np.sort(probabilities)[::-1]
    expected = ordered[0] - (ordered[1] if ordered.size > 1 else 0.0)
    assert margin_confidence(probabilities) == pytest.approx(expected, abs=1e-12)
    assert 0.0 <= margin_confidence(probabilities) <= 1.0


def test_arbitration_shape():
    conf = np.array([0.0, 0.2, 0.4, 0.7, 1.0])
    # Zero up to the threshold, then linear up to the cap at confidence 1.
    np.testing.assert_allclose(arbitration(conf, threshold=0.4, cap=0.6), [0.0, 0.0, 0.0, 0.3, 0.6])
    # The paper's figure: rising from 0 to 2/3 at confidence 0.5, then flat.
    np.testing.assert_allclose(arbitration(conf, 0.0, 2 / 3, full_confidence=0.5), [0.0, 4 / 15, 8 / 15, 2 / 3, 2 / 3])


@given(a=st.floats(0.0, 1.0), b=st.floats(0.0, 1.0), threshold=st.floats(0.0, 0.9), cap=st.floats(0.01, 1.0))
def test_arbitration_is_monotone_and_bounded(a, b, threshold, cap):
    low, high = sorted((a, b))
    alpha_low, alpha_high = arbitration(low, threshold, cap), arbitration(high, threshold, cap)
    assert 0.0 <= alpha_low <= alpha_high <= cap
    assert arbitration(1.0, threshold, cap) == pytest.approx(cap)


def test_blend_mixes_robot_and_user_actions():
    np.testing.assert_allclose(blend([1.0, 0.0], [0.0, 2.0], 0.25), [0.75, 0.5])
    np.testing.assert_allclose(blend([1.0, 0.0], [0.0, 2.0], 0.0), [1.0, 0.0])
    np.testing.assert_allclose(blend([1.0, 0.0], [0.0, 2.0], np.float64(1.0)), [0.0, 2.0])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: distance_confidence(0.1, 0.0), "threshold_m = 0.0"),
        (lambda: distance_confidence([0.1, math.nan], 0.2), "distance_m"),
        (lambda: distance_confidence(-0.1, 0.2), "distance_m"),
        (lambda: margin_confidence([]), "belief has shape"),
        (lambda: margin_confidence([0.5, 0.6]), "sum to 1"),
        (lambda: arbitration(0.5, threshold=1.0), r"arbitration threshold = 1.0: expected a number in \[0, 1\)"),
        (lambda: arbitration(0.5, cap=0.0), "arbitration cap"),
        (lambda: arbitration(0.5, threshold=0.6, full_confidence=0.5), "full_confidence = 0.5: expected > threshold"),
        (lambda: arbitration(1.5), "confidence"),
        (lambda: arbitration(math.nan), "confidence"),
        (lambda: blend([1.0], [1.0, 2.0], 0.5), "shape"),
        (lambda: blend([1.0], [1.0], 1.5), "blend alpha = 1.5"),
        (lambda: blend([1.0], [1.0], [0.5, 0.5]), "blend alpha has shape"),
        (lambda: blend([math.nan], [1.0], 0.5), "NaN"),
    ],
)
def test_bad_input_is_a_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()
