"""Minimum-jerk hand paths: quintic polynomials with general boundary conditions.

The simulated participant's reaches follow the minimum-jerk profile of Flash &
Hogan (1985): rest to rest, the position is ``p0 + (p1 - p0) s(tau)`` with
``s = 10 tau^3 - 15 tau^4 + 6 tau^5`` and peak speed ``1.875 d / T`` at ``T / 2``.
When a reach is re-planned mid-flight (a change of mind, a switch, a retreat) the
new path starts from the hand's current position, velocity and acceleration, which
is the minimum-jerk solution with general boundary conditions: a quintic in time.
The functions are pure numpy and work on any number of spatial dimensions; the
classes at the end are the participant's hand motions in 3-D, each answering
``position(t_s)`` and ``state(t_s)`` (position, velocity, acceleration).
``position`` runs every control tick, so it works on plain floats (numpy costs
about a microsecond per operation on a 3-vector); its operations are the same,
in the same order, as the array formulas', so both give the same bits.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Peak speed of a rest-to-rest minimum-jerk reach, in units of distance / duration.
MINIMUM_JERK_PEAK_SPEED_FACTOR = 1.875


def minimum_jerk_peak_speed_mps(distance_m: float, duration_s: float) -> float:
    """Peak speed (m/s) of a rest-to-rest minimum-jerk reach: ``1.875 d / T``, reached at ``T / 2``."""
    if duration_s <= 0.0:
        raise ValueError(f"duration_s = {duration_s!r}: expected a duration > 0 s")
    return MINIMUM_JERK_PEAK_SPEED_FACTOR * float(distance_m) / float(duration_s)


def minimum_jerk_position(
    start: ArrayLike, end: ArrayLike, duration_s: float, t_s: ArrayLike
) -> NDArray[np.float64]:
    """Rest-to-rest minimum-jerk position (m) at times ``t_s`` (clamped to ``[0, T]``).

    ``start`` and ``end`` have shape ``(d,)``; ``t_s`` is a scalar or shape ``(n,)``;
    the result has shape ``(d,)`` or ``(n, d)``.
    """
    if duration_s <= 0.0:
        raise ValueError(f"duration_s = {duration_s!r}: expected a duration > 0 s")
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    tau = np.clip(np.asarray(t_s, dtype=float) / duration_s, 0.0, 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    return start + np.multiply.outer(s, end - start)


def quintic_coefficients(
    start: ArrayLike,
    start_velocity: ArrayLike,
    start_acceleration: ArrayLike,
    end: ArrayLike,
    end_velocity: ArrayLike,
    end_acceleration: ArrayLike,
    duration_s: float,
) -> NDArray[np.float64]:
    """Coefficients ``c`` (shape ``(6, d)``) of ``p(t) = sum_i c[i] t**i`` on ``[0, T]``.

    ``p`` meets the given position (m), velocity (m/s) and acceleration (m/s^2) at
    ``t = 0`` and ``t = T`` (each boundary value has shape ``(d,)``); among all paths
    that do, it is the one of least integrated squared jerk.
    """
    if duration_s <= 0.0:
        raise ValueError(f"duration_s = {duration_s!r}: expected a duration > 0 s")
    p0, v0, a0, p1, v1, a1 = (
        np.asarray(x, dtype=float)
        for x in (start, start_velocity, start_acceleration, end, end_velocity, end_acceleration)
    )
    T = float(duration_s)
    dp = p1 - p0
    c3 = (20.0 * dp - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T**2) / (2.0 * T**3)
    c4 = (-30.0 * dp + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T**2) / (2.0 * T**4)
    c5 = (12.0 * dp - 6.0 * (v1 + v0) * T + (a1 - a0) * T**2) / (2.0 * T**5)
    return np.stack([p0, v0, 0.5 * a0, c3, c4, c5])


def quintic_state(
    coefficients: NDArray[np.float64], t_s: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Position (m), velocity (m/s) and acceleration (m/s^2), each ``(d,)``, at time ``t_s``.

    ``coefficients`` is the ``(6, d)`` array of ``quintic_coefficients``; ``t_s`` is
    measured from the start of the segment and is not clamped.
    """
    c = coefficients
    t = float(t_s)
    position = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
    velocity = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])))
    acceleration = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]))
    return position, velocity, acceleration


def quintic_position(coefficients: NDArray[np.float64], t_s: float) -> NDArray[np.float64]:
    """Position (m), shape ``(d,)``, of the quintic at time ``t_s`` from its start (not clamped)."""
    c = coefficients
    t = float(t_s)
    return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))


def bump(tau: float) -> tuple[float, float, float]:
    """Bell ``b(tau) = 64 tau^3 (1 - tau)^3`` and its first two derivatives in ``tau``.

    ``b`` is 1 at ``tau = 1/2`` and 0 outside ``[0, 1]``; its value, slope and
    curvature vanish at both ends, so adding ``b(t / T) * offset`` to a path bows it
    sideways without changing its boundary position, velocity or acceleration.
    """
    if tau <= 0.0 or tau >= 1.0:
        return 0.0, 0.0, 0.0
    u = 1.0 - tau
    value = 64.0 * tau**3 * u**3
    slope = 192.0 * tau**2 * u**2 * (u - tau)
    curvature = 384.0 * tau * u * (u * u - 3.0 * tau * u + tau * tau)
    return value, slope, curvature


_ZERO3 = np.zeros(3)
_ZERO3.setflags(write=False)


class ReachPath:
    """A quintic from a hand state (position, velocity, acceleration at ``t0_s``) to rest at ``end``
    after ``duration_s``, plus ``bump(tau) * bow`` (``bow`` (3,) m or None); still at ``end`` after."""

    def __init__(self, t0_s: float, start: ArrayLike, velocity: ArrayLike, acceleration: ArrayLike,
                 end: ArrayLike, duration_s: float, bow: ArrayLike | None = None) -> None:
        self.t0_s, self.duration_s, self.end_s = t0_s, duration_s, t0_s + duration_s
        self.end = np.array(end, dtype=float)
        self.coefficients = quintic_coefficients(start, velocity, acceleration, self.end, _ZERO3, _ZERO3,
                                                 duration_s)
        self.bow = None if bow is None else np.array(bow, dtype=float)
        self._axes = self.coefficients.T.tolist()  # per axis, the six coefficients as floats
        self._bow = None if bow is None else self.bow.tolist()

    def position(self, t_s: float) -> NDArray:
        """Hand position (3,) m at time ``t_s``."""
        if t_s >= self.end_s:
            return self.end.copy()
        tau_s = max(t_s - self.t0_s, 0.0)
        t = float(tau_s)
        x, y, z = (c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
                   for c0, c1, c2, c3, c4, c5 in self._axes)
        if self._bow is not None:
            b = bump(tau_s / self.duration_s)[0]
            bx, by, bz = self._bow
            x, y, z = x + b * bx, y + b * by, z + b * bz
        return np.array((x, y, z))

    def state(self, t_s: float) -> tuple[NDArray, NDArray, NDArray]:
        """Position (m), velocity (m/s), acceleration (m/s^2), each (3,), at time ``t_s``."""
        if t_s >= self.end_s:
            return self.end, _ZERO3, _ZERO3
        tau_s = max(t_s - self.t0_s, 0.0)
        p, v, a = quintic_state(self.coefficients, tau_s)
        if self.bow is not None:
            b, db, ddb = bump(tau_s / self.duration_s)
            p = p + b * self.bow
            v = v + (db / self.duration_s) * self.bow
            a = a + (ddb / self.duration_s**2) * self.bow
        return p, v, a


class TyingLoops:
    """Tying motion from ``t0_s``: circles of radius ``amplitude_m`` at ``frequency_hz`` in the
    y-z plane, starting and passing through ``centre`` (3,) m, their size growing from zero
    over ``ramp_s`` by a minimum-jerk ramp, so the hand starts from rest without a jump."""

    end_s = math.inf

    def __init__(self, t0_s: float, centre: ArrayLike, amplitude_m: float, frequency_hz: float,
                 ramp_s: float) -> None:
        self.t0_s, self.centre = t0_s, np.array(centre, dtype=float)
        self.amplitude_m, self.omega = amplitude_m, 2.0 * math.pi * frequency_hz
        self.ramp_s = ramp_s
        self._centre = self.centre.tolist()

    def _ramp(self, t_s: float) -> tuple[float, float]:
        """(time since the start s, the minimum-jerk ramp g of the loop size in [0, 1])."""
        tau_s = max(t_s - self.t0_s, 0.0)
        r = min(tau_s / self.ramp_s, 1.0)
        return tau_s, r**3 * (10.0 - 15.0 * r + 6.0 * r * r)

    def _terms(self, t_s: float) -> tuple[float, float, float, NDArray, NDArray, NDArray]:
        tau_s, g = self._ramp(t_s)
        r = min(tau_s / self.ramp_s, 1.0)
        dg = (30.0 * r * r * (1.0 - r) ** 2) / self.ramp_s if r < 1.0 else 0.0
        ddg = (60.0 * r * (1.0 - r) * (1.0 - 2.0 * r)) / self.ramp_s**2 if r < 1.0 else 0.0
        w, phi = self.omega, self.omega * tau_s
        s, c = math.sin(phi), math.cos(phi)
        loop = np.array([0.0, s, 1.0 - c])
        d_loop = w * np.array([0.0, c, s])
        dd_loop = w * w * np.array([0.0, -s, c])
        return g, dg, ddg, loop, d_loop, dd_loop

    def position(self, t_s: float) -> NDArray:
        """Hand position (3,) m at time ``t_s``."""
        tau_s, g = self._ramp(t_s)
        phi = self.omega * tau_s
        size = self.amplitude_m * g
        x, y, z = self._centre
        return np.array((x + size * 0.0, y + size * math.sin(phi), z + size * (1.0 - math.cos(phi))))

    def state(self, t_s: float) -> tuple[NDArray, NDArray, NDArray]:
        """Position (m), velocity (m/s), acceleration (m/s^2), each (3,), at time ``t_s``."""
        g, dg, ddg, loop, d_loop, dd_loop = self._terms(t_s)
        A = self.amplitude_m
        return (self.centre + A * g * loop,
                A * (dg * loop + g * d_loop),
                A * (ddg * loop + 2.0 * dg * d_loop + g * dd_loop))


class StillHand:
    """The hand held still at ``point`` (3,) m."""

    end_s = -math.inf

    def __init__(self, point: ArrayLike) -> None:
        self.end = np.array(point, dtype=float)

    def position(self, t_s: float) -> NDArray:
        """Hand position (3,) m (the same at every time)."""
        return self.end.copy()

    def state(self, t_s: float) -> tuple[NDArray, NDArray, NDArray]:
        """Position (3,) m and zero velocity and acceleration."""
        return self.end, _ZERO3, _ZERO3
