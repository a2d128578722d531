r"""The broad phase of the collision scene: which pairs of bodies may be within a distance.

Every body is reduced to its axis-aligned bounding box in the plane, [lo, hi]. The gap of
two boxes,

.. math:: g = \big\|\max(0,\ lo_b - hi_a,\ lo_a - hi_b)\big\|_2

(componentwise max), is a lower bound of the distance of the bodies inside them, so every
pair of bodies closer than a distance c has g ≤ c.

Links against obstacles: the obstacles are fixed, so :class:`ObstacleGrid` files them once
in a uniform grid — each obstacle in every cell whose box, grown by c and by the largest
half-size h of a link's box, its box meets. A link's box lies within h of its centre, so
every obstacle within c of the link is filed in the one cell that holds that centre: a
query reads one cell per link and tests what it holds (the box gap, then the distance of
the link's segment to the obstacle's bounding circle, less both radii: a second lower
bound). Each obstacle is filed once per cell and each link reads one cell, so no pair comes
twice, and the pairs come out link-major, ascending.

Links against each other: the self pairs (at most n(n − 1)/2) are tested pair by pair (the
box gap and the gap of the bounding circles).

Both are vectorised in numpy over every link (or self pair) at once. What each costs,
measured in the horn at n = 100, is on ``docs/howto/hyper-redundant.md``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Most obstacle entries the grid files (all cells together); coarser cells beyond.
MAX_ENTRIES = 250_000
#: Most cells the grid has (a sparse world gets coarser cells).
MAX_CELLS = 1_000_000


class Boxes(NamedTuple):
    """Axis-aligned boxes in the plane.

    Attributes:
        lo: (k, 2) lower corners [m].
        hi: (k, 2) upper corners [m].
    """

    lo: np.ndarray
    hi: np.ndarray


def box_gaps(a: Boxes, b: Boxes, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The gap g of boxes ``first[k]`` of ``a`` and ``second[k]`` of ``b`` [m] (0 if they meet)."""
    # (np.take: row gathers of a 2-D array by fancy indexing are ten times slower)
    lo_a, hi_a = np.take(a.lo, first, axis=0), np.take(a.hi, first, axis=0)
    lo_b, hi_b = np.take(b.lo, second, axis=0), np.take(b.hi, second, axis=0)
    gap = np.maximum(np.maximum(lo_b - hi_a, lo_a - hi_b), 0.0)
    gap *= gap
    return np.sqrt(gap[:, 0] + gap[:, 1])


def all_box_gaps(a: Boxes, b: Boxes) -> np.ndarray:
    """(len(a), len(b)) the gap of every pair of boxes [m], all pairs at once."""
    gap = np.maximum(
        np.maximum(b.lo[None, :, :] - a.hi[:, None, :], a.lo[:, None, :] - b.hi[None, :, :]), 0.0
    )
    return np.sqrt(np.einsum("abk,abk->ab", gap, gap))


def point_segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k,) the distance of each point to its segment [a, b] (rows of equal length) [m]."""
    axis = b - a
    squared = axis[:, 0] * axis[:, 0] + axis[:, 1] * axis[:, 1]
    offset = points - a
    along = offset[:, 0] * axis[:, 0] + offset[:, 1] * axis[:, 1]
    t = np.clip(along / np.where(squared > 0.0, squared, 1.0), 0.0, 1.0)
    x = offset[:, 0] - t * axis[:, 0]
    y = offset[:, 1] - t * axis[:, 1]
    return np.sqrt(x * x + y * y)


def _ragged(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(owner, rank) of the entries of rows of ``counts`` entries each, row after row."""
    total = int(counts.sum())
    owner = np.repeat(np.arange(counts.size), counts)
    starts = np.cumsum(counts) - counts
    return owner, np.arange(total) - np.take(starts, owner)


class ObstacleGrid:
    """Fixed obstacles filed in a uniform grid for links within a distance (module docstring).

    Args:
        boxes: The obstacles' boxes.
        centers: (O, 2) the obstacles' bounding-circle centres [m].
        bounds: (O,) their bounding-circle radii [m].
        reach: c [m], the distance the links are queried for.
        link_half: h, the largest half-size of a link's box about its segment's midpoint [m].
    """

    def __init__(
        self,
        boxes: Boxes,
        centers: np.ndarray,
        bounds: np.ndarray,
        reach: float,
        link_half: float,
    ) -> None:
        self.boxes = Boxes(
            np.ascontiguousarray(boxes.lo, dtype=float).reshape(-1, 2),
            np.ascontiguousarray(boxes.hi, dtype=float).reshape(-1, 2),
        )
        self.centers = np.ascontiguousarray(centers, dtype=float).reshape(-1, 2)
        self.bounds = np.ascontiguousarray(bounds, dtype=float).reshape(-1)
        self.reach = float(reach)
        self.link_half = float(link_half)
        count = self.boxes.lo.shape[0]
        grow = self.reach + self.link_half
        if count:
            low = self.boxes.lo.min(axis=0) - grow
            high = self.boxes.hi.max(axis=0) + grow
        else:
            low, high = np.zeros(2), np.zeros(2)
        span = high - low
        cell = max(2.0 * self.link_half, 1e-9 * max(1.0, float(np.max(np.abs(span)))))
        while True:
            shape = np.floor(span / cell).astype(np.int64) + 1
            first = np.floor((self.boxes.lo - grow - low) / cell).astype(np.int64)
            last = np.floor((self.boxes.hi + grow - low) / cell).astype(np.int64)
            first = np.clip(first, 0, shape - 1)
            last = np.clip(last, 0, shape - 1)
            entries = int(np.prod(last - first + 1, axis=1).sum()) if count else 0
            if entries <= MAX_ENTRIES and int(np.prod(shape)) <= MAX_CELLS:
                break
            cell *= 2.0
        #: The grid's lower corner [m], cell size [m] and (columns, rows).
        self.origin = low
        self.cell = float(cell)
        self.shape = shape
        width = last[:, 0] - first[:, 0] + 1 if count else np.zeros(0, dtype=np.int64)
        height = last[:, 1] - first[:, 1] + 1 if count else np.zeros(0, dtype=np.int64)
        owner, rank = _ragged(width * height)
        tall = np.take(height, owner)
        cells = (np.take(first[:, 0], owner) + rank // tall) * shape[1] + (
            np.take(first[:, 1], owner) + rank % tall
        )
        order = np.lexsort((owner, cells))
        #: The obstacles of every cell, cell after cell, each cell's ascending.
        self.items = owner[order]
        #: Where each cell's obstacles start in :attr:`items` (one more entry at the end).
        self.starts = np.searchsorted(cells[order], np.arange(int(np.prod(shape)) + 1))

    def cells_of(self, points: np.ndarray) -> np.ndarray:
        """(k,) the cell of each point, −1 outside the grid (no obstacle within reach)."""
        index = np.floor((points - self.origin) / self.cell).astype(np.int64)
        inside = np.all((index >= 0) & (index < self.shape), axis=1)
        cells = index[:, 0] * self.shape[1] + index[:, 1]
        return np.where(inside, cells, -1)

    def pairs(
        self, a: np.ndarray, b: np.ndarray, radii: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(link, obstacle) of every pair both lower bounds keep within :attr:`reach`.

        Args:
            a: (L, 2) one end of each link's segment, plane coordinates [m].
            b: (L, 2) the other end [m].
            radii: (L,) the links' radii, grown by any padding wanted [m].

        Returns:
            Link and obstacle indices, link-major, ascending.
        """
        empty = np.zeros(0, dtype=np.int64)
        if not (a.shape[0] and self.items.size):
            return empty, empty
        cells = self.cells_of(0.5 * (a + b))
        inside = cells >= 0
        safe = np.where(inside, cells, 0)
        begin = np.take(self.starts, safe)
        counts = np.where(inside, np.take(self.starts, safe + 1) - begin, 0)
        link, rank = _ragged(counts)
        obstacle = np.take(self.items, np.take(begin, link) + rank)
        grow = radii[:, None]
        links = Boxes(np.minimum(a, b) - grow, np.maximum(a, b) + grow)
        keep = box_gaps(links, self.boxes, link, obstacle) <= self.reach
        link, obstacle = link[keep], obstacle[keep]
        bound = point_segment_distances(
            np.take(self.centers, obstacle, axis=0),
            np.take(a, link, axis=0),
            np.take(b, link, axis=0),
        )
        bound -= np.take(self.bounds, obstacle) + np.take(radii, link)
        keep = bound <= self.reach
        return link[keep], obstacle[keep]


def self_pair_rows(
    a: np.ndarray,
    b: np.ndarray,
    radii: np.ndarray,
    bounds: np.ndarray,
    pairs: np.ndarray,
    reach: float,
) -> np.ndarray:
    """Indices of the self pairs (rows of ``pairs``) both lower bounds keep within ``reach``.

    Args:
        a: (L, 2) one end of each link's segment, plane coordinates [m].
        b: (L, 2) the other end [m].
        radii: (L,) the links' radii, grown by any padding wanted [m].
        bounds: (L,) the links' bounding-circle radii (half-length + radius, grown) [m].
        pairs: (P, 2) the links (i, j) of each self pair.
        reach: c [m].

    Returns:
        Ascending row indices into ``pairs``.
    """
    if not pairs.size:
        return np.zeros(0, dtype=np.int64)
    first, second = pairs[:, 0], pairs[:, 1]
    grow = radii[:, None]
    links = Boxes(np.minimum(a, b) - grow, np.maximum(a, b) + grow)
    box = box_gaps(links, links, first, second)
    centers = 0.5 * (a + b)
    offset = np.take(centers, second, axis=0) - np.take(centers, first, axis=0)
    circle = np.sqrt(offset[:, 0] * offset[:, 0] + offset[:, 1] * offset[:, 1])
    circle -= np.take(bounds, first) + np.take(bounds, second)
    return np.flatnonzero((box <= reach) & (circle <= reach))
