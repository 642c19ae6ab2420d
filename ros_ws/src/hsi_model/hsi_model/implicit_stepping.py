"""Per-sample solvers of the implicitly coupled walker step (used by CoupledBridgeModel).

All three solve the same discrete equations, for samples k = start … n−1:

    r_k     = Φ z_{k−1} + d_k + Γa Ps_{k−1} σ_{k−1}          (prediction, forces held linearly)
    σ_k     = S_k z_k + R_k G_k,   z_k = r_k + Γb Ps_k σ_k    (walker interaction, implicit)

i.e. σ_k = (I − S_k Γb Ps_k)⁻¹ (S_k r_k + R_k G_k). They differ only in how the work is
arranged, so they agree to round-off (tests/model/test_fast_paths.py ties them together):

* ``general_run`` — the reference: the small n_s × n_s solve, sample by sample.
* ``closed_loop_run`` — folds the solve into one (2n+n_s)² matrix per sample, computed for
  the whole block at once; the recursion is then one matrix–vector product per sample.
  Best for few walkers.
* ``BridgeDofMsmd`` — MSMD only (thesis 2.3.4, eq 2.37–2.40). The base system is the
  bridge plus free body masses, so its step matrices are block-diagonal, and the
  interaction enters the bridge only through w = Φᵀσ (n_b values). The n_w × n_w
  matrix I − SΓbPs is diagonal plus rank n_b: a·I + U Φᵀ with a per walker constant;
  it is solved through w by an n_b × n_b system (Woodbury form). Best for crowds.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .time_stepping import StepMatrices


@dataclass
class RecursionInputs:
    """Everything a solver needs for one block (n samples, 2n_dof states, n_s interactions).

    drive (n, 2n_dof): Γa Pg G_{k−1} + Γb Pg G_k; hold0 (2n_dof, n_s): Γa Ps of the sample
    before the block; ya, y (n, 2n_dof, n_s): Γa Ps_k and Γb Ps_k; s (n, n_s, 2n_dof): S_k;
    rg (n, n_s): R_k G_k.
    """

    drive: np.ndarray
    hold0: np.ndarray
    ya: np.ndarray
    y: np.ndarray
    s: np.ndarray
    rg: np.ndarray


def general_run(phi: np.ndarray, z: np.ndarray, sigma: np.ndarray, inp: RecursionInputs,
                start: int, z_all: np.ndarray, sigma_all: np.ndarray) -> None:
    """Reference solver: fills z_all[start:], sigma_all[start:] sample by sample."""
    ns = inp.s.shape[1]
    lhs_inv = np.linalg.inv(np.eye(ns)[None] - inp.s @ inp.y)
    for k in range(start, z_all.shape[0]):
        hold = inp.hold0 if k == 0 else inp.ya[k - 1]
        r = phi @ z + inp.drive[k] + hold @ sigma
        sigma = lhs_inv[k] @ (inp.s[k] @ r + inp.rg[k])
        z = r + inp.y[k] @ sigma
        z_all[k], sigma_all[k] = z, sigma


def closed_loop_run(phi: np.ndarray, z: np.ndarray, sigma: np.ndarray, inp: RecursionInputs,
                    start: int, z_all: np.ndarray, sigma_all: np.ndarray) -> None:
    """Same result as general_run, with ζ_k = [z_k; σ_k] = M_k ζ_{k−1} + e_k.

    With L_k = (I − S_k Y_k)⁻¹ and P_k = [I + Y_k L_k S_k; L_k S_k]:
    M_k = P_k [Φ, Γa Ps_{k−1}] and e_k = P_k d_k + [Y_k; I] L_k R_k G_k.
    """
    n, ns = z_all.shape[0], inp.s.shape[1]
    if n <= start:
        return
    nz = z.size
    sl = slice(start, n)
    s, y = inp.s[sl], inp.y[sl]
    lhs_inv = _batched_inverse(np.eye(ns)[None] - s @ y)
    ls = lhs_inv @ s                                               # (m, ns, nz)
    mk = n - start
    p = np.empty((mk, nz + ns, nz))
    p[:, :nz] = _outer_sum(y, ls)
    p[:, :nz] += np.eye(nz)
    p[:, nz:] = ls
    hold = np.concatenate([inp.hold0[None], inp.ya[:-1]], axis=0)[sl]
    m = np.empty((mk, nz + ns, nz + ns))
    # P_k Φ for all k as one matrix product (Φ is the same for every sample).
    m[:, :, :nz] = (p.reshape(-1, nz) @ phi).reshape(mk, nz + ns, nz)
    m[:, :, nz:] = p @ hold
    lrg = (lhs_inv @ inp.rg[sl][..., None])[..., 0]
    e = (p @ inp.drive[sl][..., None])[..., 0]
    e[:, :nz] += (y @ lrg[..., None])[..., 0]
    e[:, nz:] += lrg
    zeta = np.concatenate([z, sigma])
    rows, dot = [None] * mk, np.dot
    # Python lists of row views and np.dot: the cheapest per-sample call sequence in numpy.
    for k, (mat, off) in enumerate(zip(list(m), list(e))):
        zeta = dot(mat, zeta)
        zeta += off
        rows[k] = zeta
    out = np.array(rows)
    z_all[sl], sigma_all[sl] = out[:, :nz], out[:, nz:]


def _batched_inverse(a: np.ndarray) -> np.ndarray:
    """Inverse of each (n_s × n_s) matrix; a reciprocal for one walker (much cheaper)."""
    return 1.0 / a if a.shape[-1] == 1 else np.linalg.inv(a)


def _outer_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for batches with a short inner dimension (few walkers), where numpy's batched
    matmul is slow: a sum of broadcast outer products gives the same numbers."""
    inner = a.shape[-1]
    if inner > 4:
        return a @ b
    out = a[..., :, 0, None] * b[..., None, 0, :]
    for j in range(1, inner):
        out += a[..., :, j, None] * b[..., None, j, :]
    return out


class BridgeDofMsmd:
    """MSMD crowd solver in the bridge DOFs (see module docstring).

    State ordering z = [q (n_b); y (n_w); q̇ (n_b); ẏ (n_w)] as in MovingSpringMassDamper.
    Walker i: σ_i = k_i(φ_iᵀq − y_i) + c_i(φ_iᵀq̇ − ẏ_i), force −φ_i σ_i on the bridge and
    +σ_i on its body. With e = S r, a_i = 1 + k_i γb_y,i + c_i γb_v,i and U = S_b Γb_B:
    (I + Φᵀ diag(1/a) U) w = Φᵀ diag(1/a) e,  σ = (e − U w) / a.
    """

    def __init__(self, steps: StepMatrices, n_bridge_dof: int, stiffness_n_m: np.ndarray,
                 damping_n_s_m: np.ndarray) -> None:
        nb, nw = int(n_bridge_dof), int(np.size(stiffness_n_m))
        nd = nb + nw
        ib = np.r_[0:nb, nd:nd + nb]
        iy, iv = np.arange(nb, nd), np.arange(nd + nb, 2 * nd)
        phi, ga, gb = steps.phi, steps.gamma_a, steps.gamma_b
        self.nb, self.nw, self.nd = nb, nw, nd
        self._ib, self._iy, self._iv = ib, iy, iv
        self.phi_b = phi[np.ix_(ib, ib)]
        self.ga_b, self.gb_b = ga[ib, :nb], gb[ib, :nb]
        w = np.arange(nw)
        # Free body mass i: a 2×2 step of its own (identical for every walker of equal mass).
        self.p_yy, self.p_yv = phi[iy, iy], phi[iy, iv]
        self.p_vy, self.p_vv = phi[iv, iy], phi[iv, iv]
        self.ga_y, self.ga_v = ga[iy, nb + w], ga[iv, nb + w]
        self.gb_y, self.gb_v = gb[iy, nb + w], gb[iv, nb + w]
        self.k = np.asarray(stiffness_n_m, float)
        self.c = np.asarray(damping_n_s_m, float)
        self.a = 1.0 + self.k * self.gb_y + self.c * self.gb_v

    @staticmethod
    def is_block_diagonal(steps: StepMatrices, n_bridge_dof: int, n_walkers: int) -> bool:
        """True when the base step has no bridge–body or body–body terms (it should)."""
        nb, nd = n_bridge_dof, n_bridge_dof + n_walkers
        owner = np.r_[np.zeros(nb, int), np.arange(1, n_walkers + 1)]
        owner = np.r_[owner, owner]                      # displacements then velocities
        same = owner[:, None] == owner[None, :]
        force_owner = owner[:nd]
        same_f = owner[:, None] == force_owner[None, :]
        return bool(np.all(steps.phi[~same] == 0) and np.all(steps.gamma_a[~same_f] == 0)
                    and np.all(steps.gamma_b[~same_f] == 0))

    def run(self, z: np.ndarray, sigma: np.ndarray, w_prev: np.ndarray, phi_rows: np.ndarray,
            drive_b: np.ndarray, start: int, z_all: np.ndarray, sigma_all: np.ndarray) -> None:
        """Fill z_all[start:], sigma_all[start:]; phi_rows (n, n_w, n_b) mode-shape rows,
        drive_b (n, 2n_b) bridge part of d_k, w_prev = Φᵀσ of the sample before start."""
        n = z_all.shape[0]
        if n <= start:
            return
        sl = slice(start, n)
        ph = phi_rows[sl]
        ph_t = np.transpose(ph, (0, 2, 1))                               # (m, nb, nw)
        sb = np.concatenate([self.k[None, :, None] * ph, self.c[None, :, None] * ph], axis=2)
        u = sb @ self.gb_b                                                # (m, nw, nb)
        pa = ph_t / self.a[None, None, :]                                 # Φᵀ diag(1/a)
        kin = np.linalg.inv(np.eye(self.nb)[None] + pa @ u)
        q = kin @ pa                                                      # (m, nb, nw)
        gab = np.concatenate([self.gb_b, self.ga_b], axis=0)              # both Γ applied to w
        nb2 = 2 * self.nb
        zb, y, v = z[self._ib], z[self._iy], z[self._iv]
        hold = self.ga_b @ w_prev
        out_b = np.empty((n - start, nb2))
        out_y = np.empty((n - start, self.nw))
        out_v = np.empty((n - start, self.nw))
        out_s = np.empty((n - start, self.nw))
        for j in range(n - start):
            rb = self.phi_b @ zb + drive_b[start + j] - hold
            ry = self.p_yy * y + self.p_yv * v + self.ga_y * sigma
            rv = self.p_vy * y + self.p_vv * v + self.ga_v * sigma
            e = sb[j] @ rb - self.k * ry - self.c * rv
            w = q[j] @ e
            sigma = (e - u[j] @ w) / self.a
            gw = gab @ w
            zb = rb - gw[:nb2]
            hold = gw[nb2:]
            y = ry + self.gb_y * sigma
            v = rv + self.gb_v * sigma
            out_b[j], out_y[j], out_v[j], out_s[j] = zb, y, v, sigma
        z_all[sl, self._ib] = out_b
        z_all[sl, self._iy] = out_y
        z_all[sl, self._iv] = out_v
        sigma_all[sl] = out_s
