"""Block-by-block stepping of a bridge loaded by walkers (any coupling of walker_coupling).

The base system's one-step matrices (time_stepping) are computed once. Per sample the
walker coupling is treated implicitly: with r the base prediction,
z_{k+1} = r + Γb Ps σ_{k+1} and σ_{k+1} = S z_{k+1} + R G_{k+1}, so only a small
(n_walkers × n_walkers) system is solved per sample. Without coupling (MF, EMF) the
step is the exact discrete-time solution for a force linear between samples.
Everything that depends only on the walker positions is evaluated for the whole block
at once; only the recursion itself runs sample by sample.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import BlockError, ConfigurationError, require_positive
from .interface import ResponseBlock, WalkerBlock, as_walker_arrays
from .time_stepping import DiagonalRecursion, step_matrices


@dataclass
class _State:
    z: np.ndarray
    sigma: np.ndarray
    pg_force: np.ndarray          # Pg G of the last sample, base DOFs
    ps: np.ndarray                # Ps of the last sample (n_dof, n_s)
    last_x: np.ndarray
    last_v: np.ndarray
    next_index: int


@dataclass
class CoupledBridgeModel:
    """A StructureModel: bridge + walkers coupled as `coupling` says.

    output_points_m: positions where displacement, velocity and acceleration are returned.
    method: "exact" (first-order-hold state space) or "newmark" (average acceleration).
    walker_speed_m_s: optional known speed per walker for the moving-mass Coriolis terms;
    otherwise the speed is the backward difference of the positions.
    """

    name: str
    bridge: object
    coupling: object
    output_points_m: np.ndarray
    fs_hz: float
    method: str = "exact"
    walker_speed_m_s: np.ndarray | None = None
    _state: _State | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.fs_hz = require_positive("fs_hz", self.fs_hz)
        self.output_points_m = np.atleast_1d(np.asarray(self.output_points_m, dtype=float))
        span = self.bridge.span_m
        if np.any(~np.isfinite(self.output_points_m)) or np.any(self.output_points_m < 0) \
                or np.any(self.output_points_m > span):
            raise ConfigurationError(f"output_points_m must lie on the deck, 0..{span} m")
        m0, c0, k0 = self.coupling.base_matrices()
        self._m0_inv = np.linalg.inv(m0)
        self._c0, self._k0 = c0, k0
        self._steps = step_matrices(m0, c0, k0, 1.0 / self.fs_hz, self.method)
        self._lti = DiagonalRecursion(self._steps.phi)
        self._n_dof = m0.shape[0]
        self._nb = self.bridge.n_dof
        self._out_rows = self.bridge.shape(self.output_points_m)        # (n_points, nb)
        if self.walker_speed_m_s is not None:
            self.walker_speed_m_s = np.atleast_1d(np.asarray(self.walker_speed_m_s, float))

    @property
    def n_walkers(self) -> int:
        return int(self.coupling.n_walkers)

    def reset(self) -> None:
        """Back to rest, ready for a block starting at any index."""
        self._state = None

    @property
    def next_index(self) -> int | None:
        """Sample index the next block must start at (None before the first block)."""
        return None if self._state is None else self._state.next_index

    def state_vector(self) -> np.ndarray | None:
        """Copy of the state [d; ḋ] of the base DOFs at the last sample stepped."""
        return None if self._state is None else self._state.z.copy()

    def step(self, block: WalkerBlock) -> ResponseBlock:
        force, pos = as_walker_arrays(block, self.n_walkers)
        self._check_block(block)
        n = force.shape[0]
        if n == 0:
            return self._empty(block)
        on = np.isfinite(pos) & np.isfinite(force) & (pos >= 0) & (pos <= self.bridge.span_m)
        g = np.where(on, force, 0.0)
        x = np.where(on, pos, np.nan)
        v = self._speeds(x)
        terms = self.coupling.terms(x, v)
        pg_force = np.einsum("kdw,kw->kd", terms.pg, g)
        z_all, sigma_all = self._recurse(block.first_index, g, pg_force, terms)
        self._state.last_x = x[-1].copy()
        self._state.last_v = v[-1].copy()
        return self._response(block, g, on, z_all, sigma_all, pg_force, terms)

    # -- internals -------------------------------------------------------------------

    def _check_block(self, block: WalkerBlock) -> None:
        if abs(float(block.fs_hz) - self.fs_hz) > 1e-9 * self.fs_hz:
            raise BlockError(f"WalkerBlock.fs_hz={block.fs_hz} differs from the model's fs_hz={self.fs_hz}; "
                             "build the model at the data's sample rate")
        if self._state is not None and int(block.first_index) != self._state.next_index:
            raise BlockError(f"WalkerBlock.first_index={block.first_index} but the model expects "
                             f"{self._state.next_index}; blocks must be contiguous (reset() to restart)")

    def _speeds(self, x: np.ndarray) -> np.ndarray:
        if self.walker_speed_m_s is not None:
            return np.broadcast_to(self.walker_speed_m_s, x.shape).copy()
        nw = x.shape[1]
        prev_x = np.full(nw, np.nan) if self._state is None else self._state.last_x
        prev_v = np.zeros(nw) if self._state is None else self._state.last_v
        xx = np.vstack([prev_x[None], x])
        v = np.diff(xx, axis=0) * self.fs_hz
        # Where no backward difference exists (walker just stepped on) keep the last speed.
        seed = np.vstack([prev_v[None], v])
        valid = np.isfinite(seed)
        valid[0] = True
        idx = np.maximum.accumulate(np.where(valid, np.arange(seed.shape[0])[:, None], 0), axis=0)
        v = np.take_along_axis(np.where(np.isfinite(seed), seed, 0.0), idx, axis=0)[1:]
        return v

    def _recurse(self, first_index, g, pg_force, terms):
        st = self._steps
        n, ns = g.shape[0], terms.ps.shape[2]
        n_state = 2 * self._n_dof
        z_all = np.empty((n, n_state))
        sigma_all = np.empty((n, ns))
        y = st.gamma_b @ terms.ps                                # Γb Ps_k
        ya = st.gamma_a @ terms.ps                               # Γa Ps_k
        rg = np.einsum("ksw,kw->ks", terms.r, g)
        start = 0
        if self._state is None:
            sigma0 = rg[0]                                      # at rest: S z = 0
            self._state = _State(np.zeros(n_state), sigma0, pg_force[0], terms.ps[0],
                                 np.full(g.shape[1], np.nan), np.zeros(g.shape[1]), first_index)
            z_all[0], sigma_all[0] = 0.0, sigma0
            start = 1
        s = self._state
        # drive_k = Γa Pg G_{k-1} + Γb Pg G_k: the walker forces held linearly over step k.
        prev_pg = np.vstack([s.pg_force[None], pg_force[:-1]])
        drive = pg_force @ st.gamma_b.T + prev_pg @ st.gamma_a.T
        prev_ya = st.gamma_a @ s.ps
        phi = st.phi
        z, sigma = s.z, s.sigma
        if ns == 0:
            if n > start:
                z_all[start:] = self._lti.run(z, drive[start:])
                z = z_all[-1]
        else:
            lhs_inv = np.linalg.inv(np.eye(ns)[None] - terms.s @ y)
            for k in range(start, n):
                hold = prev_ya if k == 0 else ya[k - 1]
                r = phi @ z + drive[k] + hold @ sigma
                sigma = lhs_inv[k] @ (terms.s[k] @ r + rg[k])
                z = r + y[k] @ sigma
                z_all[k], sigma_all[k] = z, sigma
        s.z, s.sigma = z.copy(), sigma.copy()
        s.pg_force, s.ps = pg_force[-1].copy(), terms.ps[-1].copy()
        s.next_index = int(first_index) + n
        return z_all, sigma_all

    def _response(self, block, g, on, z_all, sigma_all, pg_force, terms) -> ResponseBlock:
        nd, nb = self._n_dof, self._nb
        d, dv = z_all[:, :nd], z_all[:, nd:]
        f = pg_force + np.einsum("kds,ks->kd", terms.ps, sigma_all)
        acc = (f - dv @ self._c0.T - d @ self._k0.T) @ self._m0_inv.T
        rows = self._out_rows.T
        contact = g - sigma_all if sigma_all.shape[1] == g.shape[1] else g.copy()
        contact = np.where(on, contact, 0.0)
        modal = d[:, :nb].copy() if hasattr(self.bridge, "modal_masses_kg") else None
        return ResponseBlock(first_index=int(block.first_index), fs_hz=self.fs_hz,
                             output_points_m=self.output_points_m.copy(),
                             displacement_m=d[:, :nb] @ rows, velocity_m_s=dv[:, :nb] @ rows,
                             acceleration_m_s2=acc[:, :nb] @ rows, contact_force_n=contact,
                             modal_displacement=modal)

    def _empty(self, block) -> ResponseBlock:
        npnt, nw = self.output_points_m.size, self.n_walkers
        e = np.zeros((0, npnt))
        return ResponseBlock(int(block.first_index), self.fs_hz, self.output_points_m.copy(),
                             e, e.copy(), e.copy(), np.zeros((0, nw)), None)

    def coupled_matrices(self, x_m: np.ndarray, v_m_s: np.ndarray | None = None):
        """Full M, C, K of the coupled system with walkers at x_m (for property tracking)."""
        x = np.atleast_1d(np.asarray(x_m, dtype=float))
        v = np.zeros_like(x) if v_m_s is None else np.atleast_1d(np.asarray(v_m_s, float))
        return self.coupling.coupled_matrices(x, v)
