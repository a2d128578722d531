"""Curved paths and timing laws: endpoints, shapes, and derivatives against finite differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.finite_differences import assert_jacobian
from toolkit.errors import InputError
from toolkit.trajectories import (
    TIMING_LAWS,
    CircularArc,
    Path,
    Polyline,
    Spline,
    straight_line,
    timing,
)
from toolkit.trajectories.timing import positions

WAYPOINTS = [(0.0, 0.0), (0.4, 0.1), (0.6, 0.5), (0.3, 0.8)]


def _paths(law: str) -> list[Path]:
    return [
        straight_line((0.1, 0.2), (0.5, -0.3), 2.0, law),  # type: ignore[arg-type]
        CircularArc(np.array([0.2, 0.1]), 0.3, 0.2, 2.5, 2.0, law),  # type: ignore[arg-type]
        CircularArc(np.array([0.0, 0.0]), 1.0, math.pi, 0.5, 2.0, law),  # type: ignore[arg-type]
        Polyline(np.array(WAYPOINTS), 2.0, law),  # type: ignore[arg-type]
        Spline(np.array(WAYPOINTS), 2.0, law),  # type: ignore[arg-type]
    ]


@pytest.mark.parametrize("law", TIMING_LAWS)
def test_velocity_and_acceleration_are_the_derivatives_of_position(law: str) -> None:
    times = (0.13, 0.37, 0.71, 1.05, 1.46, 1.83)  # no corner and no ramp switch exactly
    for path in _paths(law):
        assert isinstance(path, Path)
        for t in times:
            x = np.array([t])
            position, velocity = path.position, path.velocity
            assert_jacobian(lambda s, f=position: f(s[0]), path.velocity(t)[:, None], x, 1e-7)
            assert_jacobian(lambda s, f=velocity: f(s[0]), path.acceleration(t)[:, None], x, 1e-6)


class _OwnPath:
    """A path of a user's own: the three methods of the protocol, no ``sample``."""

    start, end, duration = np.zeros(2), np.ones(2), 1.0

    def position(self, t: float) -> np.ndarray:
        return np.array([t, t * t])

    def velocity(self, t: float) -> np.ndarray:
        return np.array([1.0, 2.0 * t])

    def acceleration(self, t: float) -> np.ndarray:
        return np.array([0.0, 2.0])


@pytest.mark.parametrize("law", TIMING_LAWS)
def test_one_sample_equals_the_three_methods(law: str) -> None:
    from toolkit.trajectories.base import sample

    for path in [*_paths(law), _OwnPath()]:
        for t in (-0.5, 0.0, 0.37, 1.0, 1.46, 2.0, 2.5):
            r, rd, rdd = sample(path, t)
            np.testing.assert_array_equal(r, path.position(t))
            np.testing.assert_array_equal(rd, path.velocity(t))
            np.testing.assert_array_equal(rdd, path.acceleration(t))


@pytest.mark.parametrize("law", TIMING_LAWS)
def test_timing_laws_run_from_rest_to_rest(law: str) -> None:
    assert timing(0.0, 3.0, law)[0] == 0.0 and timing(3.0, 3.0, law)[0] == pytest.approx(1.0)
    if law != "linear":
        assert timing(0.0, 3.0, law)[1] == 0.0 and timing(3.0, 3.0, law)[1] == pytest.approx(0.0)
    s = [timing(t, 3.0, law)[0] for t in np.linspace(0.0, 3.0, 50)]
    assert np.all(np.diff(s) > 0.0)
    assert timing(-1.0, 3.0, law) == (0.0, 0.0, 0.0) and timing(4.0, 3.0, law) == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("law", TIMING_LAWS)
def test_positions_are_the_laws_values_on_an_array(law: str) -> None:
    # before 0, every corner of the trapezoid (t = 0.75, 2.25 of T = 3), after T
    times = np.concatenate([[-1.0, 0.75, 2.25, 3.0, 4.0], np.linspace(0.0, 3.0, 4097)])
    expected = np.array([timing(float(t), 3.0, law)[0] for t in times])
    np.testing.assert_allclose(positions(times, 3.0, law), expected, rtol=4e-16, atol=4e-16)
    with pytest.raises(InputError, match="profile must be one of"):
        positions(times, 3.0, "quintic")


def test_trapezoidal_speed_is_flat_in_the_middle() -> None:
    # α = 1/4 of T = 4 accelerating: peak speed 1/((1 - α) T) = 1/3, reached at t = 1
    for t in (1.0, 2.0, 3.0):
        assert timing(t, 4.0, "trapezoidal")[1] == pytest.approx(1.0 / 3.0)
    assert timing(0.5, 4.0, "trapezoidal")[2] == pytest.approx(1.0 / 3.0)


def test_arc_stays_on_its_circle_and_sweeps_its_angles() -> None:
    arc = CircularArc(np.array([1.0, -1.0]), 0.5, 0.0, math.pi / 2, 1.0)
    assert np.allclose(arc.start, (1.5, -1.0)) and np.allclose(arc.end, (1.0, -0.5))
    for t in np.linspace(0.0, 1.0, 11):
        assert np.linalg.norm(arc.position(t) - (1.0, -1.0)) == pytest.approx(0.5)


def test_polyline_passes_its_corners_at_rest_in_proportion_to_the_lengths() -> None:
    line = Polyline(np.array([(0.0, 0.0), (1.0, 0.0), (1.0, 3.0)]), 4.0)
    assert np.allclose(line.position(1.0), (1.0, 0.0))
    assert np.allclose(line.velocity(1.0), 0.0)
    assert np.allclose(line.position(2.5), (1.0, 1.5))
    assert np.allclose(line.end, (1.0, 3.0))


def test_spline_interpolates_its_waypoints() -> None:
    spline = Spline(np.array(WAYPOINTS), 1.0, "linear")
    chords = np.linalg.norm(np.diff(np.array(WAYPOINTS), axis=0), axis=1)
    knots = np.concatenate([[0.0], np.cumsum(chords)]) / chords.sum()
    for knot, point in zip(knots, WAYPOINTS, strict=True):
        assert np.allclose(spline.position(float(knot)), point)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: CircularArc(np.zeros(2), -1.0, 0.0, 1.0, 1.0), "radius"),
        (lambda: CircularArc(np.zeros(2), 1.0, 1.0, 1.0, 1.0), "differ"),
        (lambda: Polyline(np.array([(0.0, 0.0)]), 1.0), "at least 2"),
        (lambda: Polyline(np.array([(0.0, 0.0), (0.0, 0.0)]), 1.0), "differ"),
        (lambda: Spline(np.array([(0.0, 0.0), (1.0, 0.0)]), 1.0), "at least 3"),
        (lambda: Spline(np.array(WAYPOINTS), 1.0, "quintic"), "profile"),  # type: ignore[arg-type]
        (lambda: Spline(np.array(WAYPOINTS), 0.0), "positive"),
    ],
)
def test_bad_paths_are_refused(make, words: str) -> None:
    with pytest.raises(InputError, match=words):
        make()
