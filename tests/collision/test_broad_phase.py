"""The broad phase: the pairs it keeps are exactly those all-pairs finds within the distance.

On random worlds with many walls and long chains (links against walls, links against each
other), deterministically; and ``bench --hyper`` reports each row's kernel (the time inside
Pinocchio and coal) and the pairs evaluated.
"""

from __future__ import annotations

import math

import numpy as np

from toolkit.bench.hyper import HyperRecord, bench_hyper, format_hyper, targets
from toolkit.collision import CollisionScene
from toolkit.collision.broad_phase import (
    Boxes,
    ObstacleGrid,
    all_box_gaps,
    point_segment_distances,
    self_pair_rows,
)
from toolkit.description.arm_spec import planar_arm
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.obstacles import circle, polygon, rectangle
from toolkit.obstacles.shapes import Obstacle


def _chain(n: int, length: float = 1.0) -> object:
    spec = planar_arm(f"c{n}", [length / n] * n, [1.0 / n] * n, math.radians(170.0))
    return load(arm_urdf_string(spec))


def _walls(rng: np.random.Generator, count: int, extent: float, size: float) -> list[Obstacle]:
    """Thin rotated walls, some discs and triangles, and a few large slabs."""
    shapes: list[Obstacle] = []
    for k in range(count):
        center = rng.uniform(-extent, extent, 2)
        kind = k % 10
        if kind < 7:
            dims = (rng.uniform(0.3, 1.0) * size, rng.uniform(0.05, 0.3) * size)
            shapes.append(rectangle(center, dims, float(rng.uniform(-np.pi, np.pi)), f"w{k}"))
        elif kind < 9:
            shapes.append(circle(center, float(rng.uniform(0.1, 0.5) * size), f"d{k}"))
        else:
            corners = center + rng.uniform(-0.5, 0.5, (3, 2)) * size
            shapes.append(polygon(corners, f"t{k}"))
    shapes.append(rectangle((0.0, -1.3 * extent), (2.0 * extent, 0.2), 0.0, "floor"))
    return shapes


def _worlds() -> list[tuple[object, list[Obstacle], float]]:
    rng = np.random.default_rng(17)
    return [
        (_chain(40), _walls(rng, 150, 1.0, 0.08), 0.06),
        (_chain(100), _walls(rng, 300, 1.0, 0.05), 0.05),
        (_chain(60, 2.0), _walls(rng, 80, 2.0, 0.3), 0.2),
    ]


def test_the_broad_phase_keeps_exactly_the_pairs_within_the_distance() -> None:
    """near(d₀) with a cutoff ≥ d₀ gives the rows, distances and gradients of every pair."""
    rng = np.random.default_rng(5)
    compared = self_compared = 0
    for model, walls, cutoff in _worlds():
        exact = CollisionScene(model, walls, link_radius=0.004, self_contact=True)
        broad = CollisionScene(model, walls, link_radius=0.004, self_contact=True, cutoff=cutoff)
        within = 0.5 * cutoff
        for _ in range(3):
            q = rng.normal(0.0, 0.6, model.dof)  # type: ignore[attr-defined]
            a = Configuration(model, q, scene=exact)  # type: ignore[arg-type]
            b = Configuration(model, q, scene=broad)  # type: ignore[arg-type]
            full, near = exact.compute(a.data, q), broad.near(b.data, within)
            flat = full.distance.reshape(-1)
            np.testing.assert_array_equal(near.rows, np.flatnonzero(flat < within))
            np.testing.assert_allclose(near.row_distance, flat[near.rows], atol=1e-12)
            gradient = full.gradient.reshape(flat.size, -1)[near.rows]
            np.testing.assert_allclose(near.gradient, gradient, atol=1e-12)
            below = full.distance <= cutoff
            np.testing.assert_allclose(near.distance[below], full.distance[below], atol=1e-12)
            assert np.all(near.distance[~below] > cutoff)
            assert np.all(near.distance <= full.distance + 1e-12)
            mine = full.self_contact
            assert mine is not None
            acting = np.flatnonzero(mine.distance < np.minimum(within, exact.self_rest_distances))
            np.testing.assert_array_equal(near.self_rows, acting)
            np.testing.assert_allclose(near.self_gradient, mine.gradient[acting], atol=1e-12)
            compared += near.rows.size
            self_compared += acting.size
            # far fewer pairs than all of them went to coal
            assert broad.last_pairs[0] < 0.2 * flat.size
    assert compared >= 200 and self_compared >= 20


def test_the_grid_returns_what_all_pairs_returns() -> None:
    """Both lower bounds, tested pair by pair over every pair, against the grid's pairs."""
    rng = np.random.default_rng(9)
    for trial in range(6):
        count = int(rng.integers(50, 400))
        lo = rng.uniform(-3.0, 3.0, (count, 2))
        hi = lo + rng.uniform(0.0, 0.2, (count, 2)) * (1.0 + 10.0 * (rng.random((count, 1)) < 0.02))
        centers = 0.5 * (lo + hi)
        bounds = 0.5 * np.linalg.norm(hi - lo, axis=1)
        if trial == 5:  # a sparse world: two clusters thousands of metres apart
            lo[: count // 2] += 5000.0
            hi[: count // 2] += 5000.0
            centers[: count // 2] += 5000.0
        links = int(rng.integers(20, 101))
        a = rng.uniform(-3.0, 3.0, (links, 2))
        b = a + rng.normal(0.0, 0.05, (links, 2))
        radii = rng.uniform(0.001, 0.01, links)
        reach = float(rng.uniform(0.01, 0.2))
        half = float(np.max(0.5 * np.linalg.norm(b - a, axis=1) + radii))
        grid = ObstacleGrid(Boxes(lo, hi), centers, bounds, reach, half)
        boxes = Boxes(np.minimum(a, b) - radii[:, None], np.maximum(a, b) + radii[:, None])
        gaps = all_box_gaps(boxes, Boxes(lo, hi))
        link, obstacle = np.meshgrid(np.arange(links), np.arange(count), indexing="ij")
        circle_bound = point_segment_distances(
            centers[obstacle.reshape(-1)], a[link.reshape(-1)], b[link.reshape(-1)]
        ).reshape(links, count) - (bounds[None, :] + radii[:, None])
        expected = np.argwhere((gaps <= reach) & (circle_bound <= reach))
        found = grid.pairs(a, b, radii)
        np.testing.assert_array_equal(np.column_stack(found), expected)
        assert expected.shape[0] > 0 or trial == 5


def test_the_self_pairs_are_those_both_bounds_keep() -> None:
    """Both lower bounds of every self pair, tested pair by pair, against the rows kept."""
    rng = np.random.default_rng(12)
    for _ in range(5):
        links = int(rng.integers(10, 101))
        a = np.cumsum(rng.normal(0.0, 0.05, (links, 2)), axis=0)
        b = np.vstack([a[1:], a[-1:] + 0.05])
        radii = np.full(links, 0.01)
        bounds = 0.5 * np.linalg.norm(b - a, axis=1) + radii
        pairs = np.array([(i, j) for i in range(links) for j in range(i + 2, links)])
        reach = float(rng.uniform(0.01, 0.2))
        boxes = Boxes(np.minimum(a, b) - radii[:, None], np.maximum(a, b) + radii[:, None])
        gaps = all_box_gaps(boxes, boxes)
        centers = 0.5 * (a + b)
        expected = [
            k
            for k, (i, j) in enumerate(pairs.tolist())
            if gaps[i, j] <= reach
            and np.linalg.norm(centers[j] - centers[i]) - bounds[i] - bounds[j] <= reach
        ]
        rows = self_pair_rows(a, b, radii, bounds, pairs, reach)
        np.testing.assert_array_equal(rows, expected)
        assert rows.size and rows.size < len(pairs)


def test_the_broad_phase_is_deterministic() -> None:
    model, walls, cutoff = _worlds()[0]
    rng = np.random.default_rng(1)
    q = rng.normal(0.0, 0.6, model.dof)  # type: ignore[attr-defined]
    answers = []
    for _ in range(2):
        scene = CollisionScene(model, walls, link_radius=0.004, self_contact=True, cutoff=cutoff)  # type: ignore[arg-type]
        near = scene.near(Configuration(model, q, scene=scene).data, 0.03)  # type: ignore[arg-type]
        answers.append((near.rows.tolist(), near.row_distance.tolist(), near.self_rows.tolist()))
    assert answers[0] == answers[1]


def test_bench_hyper_reports_the_kernel_and_the_pairs() -> None:
    records = bench_hyper(3, sizes=(10,))
    assert {(r.level, r.solver) for r in records} == {
        ("velocity", "priority"),
        ("acceleration", "priority"),
        ("velocity", "hqp"),
    }
    for record in records:
        # the kernel is what solve's Pinocchio and coal calls cost from Python; the step is
        # the fused one (its C++ calls cost less, on the pairs its exact skip leaves), which
        # may take less than it
        assert 0.0 < record.kernel_us and 0.0 < record.step_us
        assert record.obstacle_pairs > 0 and record.self_pairs > 0
    text = format_hyper(records)
    assert "kernel [µs]" in text and "target evaluation / kernel" in text
    assert "target hqp / priority" in text
    found = targets(records)
    assert set(found) == {"evaluation / kernel", "hqp / priority"}
    assert all(math.isfinite(v) for v in found.values())
    assert isinstance(records[0], HyperRecord)
