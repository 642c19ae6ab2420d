"""Load-cell layout: where each support cell sits under the deck.

Coordinates follow docs/CONTRACTS.md: x along the span from support A, y lateral from
the centreline, +y to the right of the walking direction. The layout is a parameter so a
rewired rig (cells swapped, a different numbering) needs a new layout, not new code.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import LayoutError, require_positive

DEFAULT_CHANNELS = ("lc1", "lc2", "lc3", "lc4")


@dataclass(frozen=True)
class LoadCellLayout:
    """Positions of the support load cells.

    Attributes:
        names: channel names in the column order of the ``load_cells`` device block.
        x_m: along-span position of each cell, m.
        y_m: lateral position of each cell (+ = right), m.
        inertial_x_m: along-span position of the resultant of the bridge inertial force
            (span centre for a symmetric first mode), m.
        inertial_y_m: lateral position of that resultant (centreline), m.
    """

    names: tuple[str, ...]
    x_m: tuple[float, ...]
    y_m: tuple[float, ...]
    inertial_x_m: float
    inertial_y_m: float = 0.0
    _xy: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.names)
        if n < 3:
            raise LayoutError(f"layout.names: need at least 3 load cells for a plane position, got {n}")
        if len(self.x_m) != n or len(self.y_m) != n:
            raise LayoutError(
                f"layout: names, x_m and y_m must have one entry per cell "
                f"(got {n}, {len(self.x_m)}, {len(self.y_m)})"
            )
        if len(set(self.names)) != n:
            raise LayoutError(f"layout.names: channel names must be unique, got {self.names}")
        xy = np.column_stack([np.asarray(self.x_m, float), np.asarray(self.y_m, float)])
        if not np.all(np.isfinite(xy)):
            raise LayoutError("layout.x_m/y_m: every cell position must be a finite number of metres")
        if not (np.isfinite(self.inertial_x_m) and np.isfinite(self.inertial_y_m)):
            raise LayoutError("layout.inertial_x_m/inertial_y_m must be finite metres")
        if len({(round(a, 9), round(b, 9)) for a, b in xy}) != n:
            raise LayoutError("layout: two cells share one position; give each cell its own (x, y)")
        # Moment equilibrium about two axes needs cells that span an area, not a line.
        centred = xy - xy.mean(axis=0)
        if np.linalg.matrix_rank(centred, tol=1e-9 * max(1.0, np.abs(xy).max())) < 2:
            raise LayoutError("layout: cells are collinear; a plane position needs cells spanning an area")
        object.__setattr__(self, "_xy", xy)

    @property
    def n_cells(self) -> int:
        return len(self.names)

    @property
    def positions_m(self) -> np.ndarray:
        """(n_cells, 2) array of (x, y), m (a copy)."""
        return self._xy.copy()


def default_layout(span_m: float, width_m: float, names: tuple[str, ...] = DEFAULT_CHANNELS) -> LoadCellLayout:
    """Layout of docs/CONTRACTS.md: lc1 (0,-W/2), lc2 (0,+W/2), lc3 (L,-W/2), lc4 (L,+W/2).

    Args:
        span_m: distance L between the support lines, m.
        width_m: distance W between the left and right cells, m.
        names: channel names in that order.
    """
    span = require_positive("span_m", span_m, "m")
    width = require_positive("width_m", width_m, "m")
    if len(names) != 4:
        raise LayoutError(f"default_layout: names must list 4 cells, got {len(names)}")
    half = width / 2.0
    return LoadCellLayout(
        names=tuple(names),
        x_m=(0.0, 0.0, span, span),
        y_m=(-half, half, -half, half),
        inertial_x_m=span / 2.0,
        inertial_y_m=0.0,
    )
