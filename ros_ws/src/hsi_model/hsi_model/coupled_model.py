"""Block-by-block stepping of a bridge loaded by walkers (any coupling of walker_coupling).

The base system's one-step matrices (time_stepping) are computed once. Per sample the
walker coupling is treated implicitly: with r the base prediction,
z_{k+1} = r + Γb Ps σ_{k+1} and σ_{k+1} = S z_{k+1} + R G_{k+1}, so only a small
(n_walkers × n_walkers) system is solved per sample. Without coupling (MF, EMF) the
step is the exact discrete-time solution for a force linear between samples.
Everything that depends only on the walker positions is evaluated for the whole block
at once; only the recursion itself runs sample by sample, with one of the equivalent
solvers of implicit_stepping (``solver``: "auto" picks the fastest for the system size).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import BlockError, ConfigurationError, require_positive
from .interface import ResponseBlock, WalkerBlock, as_walker_arrays
from .implicit_stepping import BridgeDofMsmd, RecursionInputs, closed_loop_run, general_run
from .time_stepping import DiagonalRecursion, step_matrices
from .walker_coupling import MovingSpringMassDamper, shape_rows

SOLVERS = ("auto", "general", "closed_loop", "bridge_dof")
# Above this many states + interactions the per-sample closed-loop matrices cost more
# than they save (their batch build is cubic in the size).
CLOSED_LOOP_MAX_SIZE = 64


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
    solver: "auto", or one of the equivalent implicit solvers "general" (reference),
    "closed_loop", "bridge_dof" (MSMD only); see implicit_stepping.
    """

    name: str
    bridge: object
    coupling: object
    output_points_m: np.ndarray
    fs_hz: float
    method: str = "exact"
    walker_speed_m_s: np.ndarray | None = None
    solver: str = "auto"
    _state: _State | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.fs_hz = require_positive("fs_hz", self.fs_hz)
        self.output_points_m = np.atleast_1d(np.asarray(self.output_points_m, dtype=float))
        span = self.bridge.span_m
        if np.any(~np.isfinite(self.output_points_m)) or np.any(self.output_points_m < 0) \
                or np.any(self.output_points_m > span):
            raise ConfigurationError(f"output_points_m must lie on the deck, 0..{span} m")
        m0, c0, k0 = self.coupling.base_matrices()
        self._c0, self._k0 = c0, k0
        nb = self.bridge.n_dof
        self._mb_inv = np.linalg.inv(m0[:nb, :nb])
        self._cb, self._kb = c0[:nb, :nb], k0[:nb, :nb]
        self._steps = step_matrices(m0, c0, k0, 1.0 / self.fs_hz, self.method)
        self._lti = DiagonalRecursion(self._steps.phi)
        self._n_dof = m0.shape[0]
        self._nb = self.bridge.n_dof
        self._out_rows = self.bridge.shape(self.output_points_m)        # (n_points, nb)
        if self.walker_speed_m_s is not None:
            self.walker_speed_m_s = np.atleast_1d(np.asarray(self.walker_speed_m_s, float))
        self.solver = self._choose_solver(str(self.solver))
        self._msmd = None
        if self.solver == "bridge_dof":
            _, k, c = self.coupling.body_parameters
            self._msmd = BridgeDofMsmd(self._steps, self._nb, k, c)

    def _choose_solver(self, solver: str) -> str:
        if solver not in SOLVERS:
            raise ConfigurationError(f"solver {solver!r} is unknown; choose one of {SOLVERS}")
        ns = int(self.coupling.n_interaction)
        msmd_ok = isinstance(self.coupling, MovingSpringMassDamper) and \
            BridgeDofMsmd.is_block_diagonal(self._steps, self._nb, ns)
        if solver == "bridge_dof" and not msmd_ok:
            raise ConfigurationError("solver 'bridge_dof' needs an MSMD coupling with a block-diagonal base step")
        if solver != "auto":
            return solver
        if ns == 0:
            return "general"                      # no interaction: the LTI recursion is used
        if 2 * self._n_dof + ns <= CLOSED_LOOP_MAX_SIZE:
            return "closed_loop"
        return "bridge_dof" if msmd_ok else "general"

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
        # Only the moving mass's Coriolis terms need the walker speed.
        v = self._speeds(x) if self.coupling.uses_speed else np.zeros_like(x)
        if self._msmd is not None:
            z_all, sigma_all, f_bridge = self._recurse_msmd(block.first_index, g, x)
        else:
            terms = self.coupling.terms(x, v)
            pg_force = (terms.pg @ g[..., None])[..., 0]
            z_all, sigma_all = self._recurse(block.first_index, g, pg_force, terms)
            nb = self._nb
            f_bridge = pg_force[:, :nb] + (terms.ps[:, :nb] @ sigma_all[..., None])[..., 0]
        self._state.last_x = x[-1].copy()
        self._state.last_v = v[-1].copy()
        return self._response(block, g, on, z_all, sigma_all, f_bridge)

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
            run = closed_loop_run if self.solver == "closed_loop" else general_run
            run(phi, z, sigma, RecursionInputs(drive, prev_ya, ya, y, terms.s, rg), start, z_all, sigma_all)
            z, sigma = z_all[-1], sigma_all[-1]
        s.z, s.sigma = z.copy(), sigma.copy()
        s.pg_force, s.ps = pg_force[-1].copy(), terms.ps[-1].copy()
        s.next_index = int(first_index) + n
        return z_all, sigma_all

    def _recurse_msmd(self, first_index, g, x):
        """The MSMD recursion in the bridge DOFs (BridgeDofMsmd); same state as _recurse."""
        st, nb, nw = self._steps, self._nb, self.n_walkers
        n, n_state = g.shape[0], 2 * self._n_dof
        phi_rows = shape_rows(self.bridge, x)                               # (n, nw, nb)
        pg_force = np.zeros((n, self._n_dof))
        pg_force[:, :nb] = (np.transpose(phi_rows, (0, 2, 1)) @ g[..., None])[..., 0]
        z_all, sigma_all = np.empty((n, n_state)), np.empty((n, nw))
        start = 0
        if self._state is None:
            # At rest with no interaction force (MSMD has R = 0).
            self._state = _State(np.zeros(n_state), np.zeros(nw), pg_force[0], np.zeros((self._n_dof, nw)),
                                 np.full(nw, np.nan), np.zeros(nw), first_index)
            z_all[0], sigma_all[0] = 0.0, 0.0
            start = 1
        s = self._state
        prev_pg = np.vstack([s.pg_force[None], pg_force[:-1]])
        drive = pg_force @ st.gamma_b.T + prev_pg @ st.gamma_a.T
        w_prev = -(s.ps[:nb] @ s.sigma)
        self._msmd.run(s.z, s.sigma, w_prev, phi_rows, drive[:, self._msmd._ib], start, z_all, sigma_all)
        # The state keeps Ps of the last sample, as the general path does.
        ps_last = np.zeros((self._n_dof, nw))
        ps_last[:nb] = -phi_rows[-1].T
        ps_last[nb:] = np.eye(nw)
        s.z, s.sigma = z_all[-1].copy(), sigma_all[-1].copy()
        s.pg_force, s.ps = pg_force[-1].copy(), ps_last
        s.next_index = int(first_index) + n
        f_bridge = pg_force[:, :nb] - (phi_rows.transpose(0, 2, 1) @ sigma_all[..., None])[..., 0]
        return z_all, sigma_all, f_bridge

    def _response(self, block, g, on, z_all, sigma_all, f_bridge) -> ResponseBlock:
        nd, nb = self._n_dof, self._nb
        d, dv = z_all[:, :nd], z_all[:, nd:]
        # The base system is block-diagonal (bridge, then any body masses): the bridge
        # acceleration needs only the bridge block.
        acc = (f_bridge - dv[:, :nb] @ self._cb.T - d[:, :nb] @ self._kb.T) @ self._mb_inv.T
        rows = self._out_rows.T
        contact = g - sigma_all if sigma_all.shape[1] == g.shape[1] else g.copy()
        contact = np.where(on, contact, 0.0)
        modal = d[:, :nb].copy() if hasattr(self.bridge, "modal_masses_kg") else None
        return ResponseBlock(first_index=int(block.first_index), fs_hz=self.fs_hz,
                             output_points_m=self.output_points_m.copy(),
                             displacement_m=d[:, :nb] @ rows, velocity_m_s=dv[:, :nb] @ rows,
                             acceleration_m_s2=acc @ rows, contact_force_n=contact,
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
