"""The streaming interface shared by every structure model (see docs/CONTRACTS.md).

Models are stepped block by block: a WalkerBlock goes in, a ResponseBlock comes out.
Blocks must be contiguous in sample index; a model keeps its state between blocks so
that stepping block by block equals one offline run over the whole record.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .errors import BlockError


@dataclass
class WalkerBlock:
    """Driving input of a block of samples.

    first_index: sample index of row 0 since the trial trigger.
    fs_hz: sample rate, Hz.
    force_n: (n, n_walkers) vertical driving force G(t) of each walker (or foot), N.
    position_m: (n, n_walkers) along-span position, m; NaN = not on the bridge.
    lateral_m: (n, n_walkers) optional lateral position, m; ignored by beam models.
    """

    first_index: int
    fs_hz: float
    force_n: np.ndarray
    position_m: np.ndarray
    lateral_m: np.ndarray | None = None

    @property
    def n_samples(self) -> int:
        return int(np.shape(self.force_n)[0])


@dataclass
class ResponseBlock:
    """Bridge response over one block (SI units, one row per sample)."""

    first_index: int
    fs_hz: float
    output_points_m: np.ndarray
    displacement_m: np.ndarray
    velocity_m_s: np.ndarray
    acceleration_m_s2: np.ndarray
    contact_force_n: np.ndarray
    modal_displacement: np.ndarray | None = None


class StructureModel(Protocol):
    """Anything that can be stepped block by block."""

    name: str

    def step(self, block: WalkerBlock) -> ResponseBlock: ...

    def reset(self) -> None: ...


def as_walker_arrays(block: WalkerBlock, n_walkers: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Return (force, position) as float (n, n_walkers) arrays, checking their shapes.

    A 1-D force/position is read as a single walker. Raises BlockError on a mismatch.
    """
    force = np.asarray(block.force_n, dtype=float)
    pos = np.asarray(block.position_m, dtype=float)
    if force.ndim == 1:
        force = force[:, None]
    if pos.ndim == 1:
        pos = pos[:, None]
    if force.ndim != 2 or force.shape != pos.shape:
        raise BlockError(
            f"WalkerBlock.force_n {force.shape} and position_m {pos.shape} must both be "
            "(n_samples, n_walkers); pass one column per walker"
        )
    if n_walkers is not None and force.shape[1] != n_walkers:
        raise BlockError(
            f"WalkerBlock has {force.shape[1]} walker columns but the model was built for "
            f"{n_walkers}; give one PedestrianParams per column"
        )
    return force, pos
