"""Monte Carlo propagation of measurement and model errors into the Δ metrics (thesis 4.5.2).

Each sample draws, from non-parametric KDE error models (``statistics.KdeErrorModel``):
- a relative error of the bridge frequency and of its damping, ε = (X − X_BM)/X (eq 4.8), so
  the sampled property is X = X_BM/(1 − ε), shared by the RS and BS simulations of the sample;
- a relative insole error per time sample for each surface's force, G = G_TS (1 + ε_i)
  (eq 4.9–4.10).
It then simulates R_RS and R_BS and forms Δ_S2HI, Δ_H2SI (eq 4.11–4.12) against the measured R_M.

10⁴ samples per trial need a batched kernel: the model library steps one system at a time,
so this module steps the single-mode MF model (thesis eq 4.3) for all samples together with
the exact first-order-hold discretisation of each sample's (f, ξ), and filters them together
(``simulate_peaks``, compiled in ``monte_carlo_kernel``). Its agreement with ``hsi_model``'s
MF and cycle-by-cycle models run one sample at a time is a unit test.

Same response as the deterministic programme, so the distribution is centred on its Δ: the
loads are the programme's own BS and RS walker inputs (instrument and force model as
analysed, ``TrialSeries.inputs``); with amplitude-dependent properties (the programme's
default) each sample's bridge follows ξ(a), f(a) of the trial's free decay cycle by cycle at
its own response amplitude (thesis 6.5.1, eq 6.15), the curves scaled by the sampled errors;
with constant properties it takes the programme's (f, ξ) scaled by them. Every sampled
response passes through the programme's zero-phase filter before its peak is read over the
programme's window.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from scipy.signal import sosfilt_zi
from scipy.special import ndtri

from hsi_acquisition.processing.acceleration import design_filter
from hsi_model import bridge_preset, modal_bridge_of
from hsi_model.amplitude_dependent import AmplitudeDependence

from .errors import AnalysisInputError, require
from .hsi_programme import (ProgrammeOptions, TrialResult, _rs_segment, bs_force, hsi_deltas,
                            resolve_instrument)
from .metrics import FilterSpec, filter_for_bridge
from .response_simulation import continuous_walker, fit_trajectory, tabulate_dependence
from .statistics import KdeErrorModel, density_mode, probability_not_positive
from .trial_record import TrialRecord


@dataclass(frozen=True)
class ErrorModels:
    """KDE error models; None = that error is not sampled."""

    insole: KdeErrorModel | None = None
    frequency: KdeErrorModel | None = None
    damping: KdeErrorModel | None = None


@dataclass(frozen=True)
class SurfaceLoad:
    """A walker's generalised modal force φ1(x(t)) G(t) (N) and its nominal bridge mode."""

    modal_force_n: np.ndarray
    frequency_hz: float
    damping_ratio: float


@dataclass(frozen=True)
class MonteCarloInputs:
    """Everything one trial's Monte Carlo needs (single-mode MF, thesis eq 4.3–4.5)."""

    fs_hz: float
    modal_mass_kg: float
    output_shape: float
    window: int
    rs: SurfaceLoad
    bs: SurfaceLoad
    r_m: float
    filter: FilterSpec | None = None
    # ξ(a), f(a) of the trial's free decay when the programme ran amplitude-dependent
    # (each sample's bridge then follows its own response, cycle by cycle), and |φ| at the
    # antinode, where the table's amplitude is read
    dependence: AmplitudeDependence | None = None
    peak_shape: float = 1.0


@dataclass(frozen=True)
class MonteCarloResult:
    """Sampled responses and Δs, and the summaries reported per trial (thesis Fig 4.21)."""

    r_rs: np.ndarray
    r_bs: np.ndarray
    delta_s2hi: np.ndarray
    delta_h2si: np.ndarray
    delta_hsi: np.ndarray

    def summary(self) -> dict:
        return {
            "n_samples": int(self.r_rs.size),
            "r_rs_mean": float(self.r_rs.mean()), "r_bs_mean": float(self.r_bs.mean()),
            "delta_s2hi_mode": density_mode(self.delta_s2hi),
            "delta_h2si_mode": density_mode(self.delta_h2si),
            "delta_hsi_mode": density_mode(self.delta_hsi),
            "p_s2hi_not_positive": probability_not_positive(self.delta_s2hi),
            "p_h2si_not_positive": probability_not_positive(self.delta_h2si),
        }


def monte_carlo_inputs(record: TrialRecord, result: TrialResult,
                       options: ProgrammeOptions | None = None) -> MonteCarloInputs:
    """The trial's loads as the programme applied them (``result.series.inputs``), else the
    continuous moving force of the BS instrument and the RS walk."""
    options = options or ProgrammeOptions()
    preset = bridge_preset(record.bridge_preset)
    fs = record.fs_hz
    spec = options.filter or filter_for_bridge(preset.name)
    series = result.series
    dependence, peak_shape = None, 1.0
    if options.amplitude_dependent and result.decay is not None:
        # the table the programme's MF runs stepped with (hsi_programme._decay_dependence)
        curve = result.decay.damping_curve
        dependence = tabulate_dependence(curve, result.decay.frequency_curve,
                                         curve.amplitude_min, curve.amplitude_max)
        span = modal_bridge_of(preset, 1)
        peak_shape = float(np.max(np.abs(span.shape(np.linspace(0, span.span_m, 1001))[:, 0])))
    if series is not None and series.inputs:
        bridge = modal_bridge_of(preset, 1)

        def applied(key):
            force, position = (np.asarray(v, float) for v in series.inputs[key])
            force, position = force.reshape(force.shape[0], -1), position.reshape(force.shape[0], -1)
            on = np.isfinite(position)
            phi = np.where(on, bridge.shape(np.where(on, position, 0.0).reshape(-1))[:, 0]
                           .reshape(position.shape), 0.0)
            f, xi = result.sim_properties[key]
            return SurfaceLoad(np.sum(phi * np.where(on, force, 0.0), axis=1), f, xi)

        return MonteCarloInputs(
            fs_hz=fs, modal_mass_kg=float(bridge.modal_masses_kg[0]),
            output_shape=float(bridge.shape(np.array([preset.accelerometer_x_m]))[0, 0]),
            window=series.n_window, rs=applied("RS"), bs=applied("BS"), r_m=result.r_m,
            filter=spec, dependence=dependence, peak_shape=peak_shape)
    on, off = record.on_bridge_index, record.off_bridge_index
    trajectory = fit_trajectory(record.walker_position_m, fs, on, off)
    window = min(record.n_samples - on, off - on + int(round(options.tail_s * fs)))
    bridge = modal_bridge_of(preset, 1)

    def load(force, key):
        g, x = continuous_walker(force, trajectory, window, preset.span_m)
        phi = bridge.shape(x)[:, 0]
        f, xi = result.sim_properties[key]
        return SurfaceLoad(phi * g, f, xi)

    rs_force, _, _ = _rs_segment(record, off - on)
    instrument = resolve_instrument(record, options)
    return MonteCarloInputs(
        fs_hz=fs, modal_mass_kg=float(bridge.modal_masses_kg[0]),
        output_shape=float(bridge.shape(np.array([preset.accelerometer_x_m]))[0, 0]),
        window=window, rs=load(rs_force, "RS"),
        bs=load(bs_force(record, instrument)[on:off], "BS"), r_m=result.r_m,
        dependence=dependence, peak_shape=peak_shape)


def _step_coefficients(frequency_hz: np.ndarray, damping: np.ndarray, mass_kg: float,
                       dt_s: float):
    """Φ (N,2,2), Γa, Γb (N,2) of q̈ + 2ξωq̇ + ω²q = u/M for u linear over each step.

    expm([[A h, B h, 0], [0, 0, 1], [0, 0, 0]]) holds Φ, the hold integral and the ramp
    integral; scipy's expm works on the whole stack of samples at once.
    """
    n = frequency_hz.size
    omega = 2 * np.pi * frequency_hz
    aug = np.zeros((n, 4, 4))
    aug[:, 0, 1] = dt_s
    aug[:, 1, 0] = -omega ** 2 * dt_s
    aug[:, 1, 1] = -2 * damping * omega * dt_s
    aug[:, 1, 2] = dt_s / mass_kg
    aug[:, 2, 3] = 1.0
    e = scipy.linalg.expm(aug)
    phi = e[:, :2, :2]
    g_ramp = e[:, :2, 3]
    g_zoh = e[:, :2, 2]
    return phi, g_zoh - g_ramp, g_ramp


def batched_peak_acceleration(modal_force_n: np.ndarray, frequency_hz: np.ndarray,
                              damping_ratio: np.ndarray, modal_mass_kg: float,
                              output_shape: float, fs_hz: float,
                              force_error: KdeErrorModel | None = None,
                              rng: np.random.Generator | None = None,
                              chunk: int = 256, history: np.ndarray | None = None) -> np.ndarray:
    """max_t |φ_out q̈(t)| for each of N (f, ξ) samples under the same modal force history,
    each sample's force multiplied by (1 + ε_i) with ε_i drawn per time sample if given.
    ``history`` (n_t, N), if given, receives φ_out q̈(t) of every sample."""
    f = np.asarray(frequency_hz, dtype=float)
    xi = np.asarray(damping_ratio, dtype=float)
    require(f.shape == xi.shape and f.ndim == 1, "frequency_hz/damping_ratio",
            "shapes differ", "pass two 1-D arrays, one entry per sample")
    require(bool(np.all(f > 0) and np.all(xi >= 0) and np.all(xi < 1)), "frequency_hz/damping_ratio",
            "non-physical samples", "clip the error draws so f > 0 and 0 <= ξ < 1")
    u_all = np.asarray(modal_force_n, dtype=float)
    phi, ga, gb = _step_coefficients(f, xi, modal_mass_kg, 1.0 / fs_hz)
    p00, p01, p10, p11 = phi[:, 0, 0], phi[:, 0, 1], phi[:, 1, 0], phi[:, 1, 1]
    ga0, ga1, gb0, gb1 = ga[:, 0], ga[:, 1], gb[:, 0], gb[:, 1]
    omega = 2 * np.pi * f
    k_over = omega ** 2
    c_over = 2 * xi * omega
    q = np.zeros(f.size)
    v = np.zeros(f.size)
    inv_m = 1.0 / modal_mass_kg
    peak = np.zeros(f.size)
    t0, t1, acc = np.empty(f.size), np.empty(f.size), np.empty(f.size)
    u_prev = np.full(f.size, u_all[0]) if u_all.size else np.zeros(f.size)
    for start in range(0, u_all.size, chunk):
        block = u_all[start:start + chunk]
        if force_error is not None:
            scale = 1.0 + force_error.draw(rng, (block.size, f.size))
            u_block = block[:, None] * scale
        else:
            u_block = np.broadcast_to(block[:, None], (block.size, f.size))
        first = 1 if start == 0 else 0
        if start == 0:
            u_prev = u_block[0].copy()
            np.maximum(peak, np.abs(u_prev * inv_m), out=peak)  # at rest: q̈ = u/M
            if history is not None:
                history[0] = u_prev * inv_m * output_shape
        for k in range(first, block.size):
            u = u_block[k]
            # in-place arithmetic: this loop runs ~10^4 times on arrays of 10^4 samples
            np.multiply(p00, q, out=t0)
            t0 += p01 * v
            t0 += ga0 * u_prev
            t0 += gb0 * u
            np.multiply(p10, q, out=t1)
            t1 += p11 * v
            t1 += ga1 * u_prev
            t1 += gb1 * u
            q, t0 = t0, q
            v, t1 = t1, v
            np.multiply(u, inv_m, out=acc)
            acc -= c_over * v
            acc -= k_over * q
            if history is not None:
                np.multiply(acc, output_shape, out=history[start + k])
            np.abs(acc, out=acc)
            np.maximum(peak, acc, out=peak)
            u_prev = u
    return peak * abs(output_shape)


def _bridge_draws(errors: ErrorModels, rng, n: int, f0: float, xi0: float):
    eps_f = errors.frequency.draw(rng, n) if errors.frequency else np.zeros(n)
    eps_xi = errors.damping.draw(rng, n) if errors.damping else np.zeros(n)
    if np.any(eps_f >= 1) or np.any(eps_xi >= 1):
        raise AnalysisInputError("frequency/damping error models: draws >= 1 make X = X_BM/(1−ε)"
                                 " infinite; the relative errors must stay well below 1")
    return 1.0 / (1.0 - eps_f), 1.0 / (1.0 - eps_xi)


def decimation_factor(fs_hz: float, frequency_hz: float, min_samples_per_cycle: int) -> int:
    """Largest step-down of the sample rate that keeps ``min_samples_per_cycle`` per mode
    cycle; at N the peak read between samples is low by at most 1 − cos(π/N) (0.3 % at 40,
    0.05 % at 100). Subsampling also drops footfall detail of the discrete loads: on a
    simulated Monash trial (500 Hz) a step of 2 (N = 40) moved R_RS −0.12 %, R_BS +0.13 % and
    Δ_S2HI −0.5 %, which is why run_monte_carlo asks for 100."""
    return max(1, int(fs_hz // (min_samples_per_cycle * frequency_hz)))


@functools.lru_cache(maxsize=1)
def normal_quantile_table(size: int = 1 << 16) -> np.ndarray:
    """Φ⁻¹((m + ½)/size), m = 0 … size−1: the standard normal the compiled kernel draws by
    inverse transform (linear between cells; |z| ≤ 4.33 at 2^16 cells, i.e. the kernel's
    Gaussian is cut where 1.5e-5 of its mass lies beyond, each side)."""
    return np.ascontiguousarray(ndtri((np.arange(size) + 0.5) / size))


def simulate_peaks(modal_force_n, frequency_hz: float, damping_ratio: float,
                   modal_mass_kg: float, output_shape: float, fs_hz: float,
                   f_scale, xi_scale, *, dependence: AmplitudeDependence | None = None,
                   peak_shape: float = 1.0, filter: FilterSpec | None = None,
                   n_window: int | None = None, force_error: KdeErrorModel | None = None,
                   rng: np.random.Generator | None = None, force_scale=None,
                   chunk: int = 64, coefficient_refine: int = 4) -> np.ndarray:
    """Peak |φ_out q̈| (through ``filter``, over the first ``n_window`` samples) of N
    realisations of the single-mode MF model under one modal force, all at once.

    Realisation j: f = f_scale[j]·f(a), ξ = xi_scale[j]·ξ(a) from ``dependence`` cycle by
    cycle (thesis eq 6.15), else f_scale[j]·frequency_hz, xi_scale[j]·damping_ratio
    (ξ clipped to [0, 0.99]); force u(t)(1 + ε_j(t)) with ε_j drawn per time sample from
    ``force_error`` inside the kernel (each realisation its own stream, seeded from ``rng``;
    ``monte_carlo_kernel.kde_draw``), or ``force_scale`` (n_t, N) given. With a dependence
    the step coefficients at each peak are read off a table at ``coefficient_refine``
    points per cell of the ξ(a), f(a) table (``monte_carlo_kernel.coefficient_table``);
    0 computes them exactly at every peak. Compiled kernel: ``monte_carlo_kernel``; the
    same numbers as running each realisation through ``hsi_model``'s cycle-by-cycle MF
    and ``zero_phase_filter`` one by one (unit test). ``simulate_load_peaks`` runs several
    loads on the same realisations.

    References
    ----------
    Thesis eq 4.3, 4.8–4.10, 6.15.
    """
    if force_scale is not None:
        force_scale = np.asarray(force_scale, dtype=float)
        size = np.asarray(modal_force_n).size
        require(force_scale.shape == (size, np.size(f_scale)), "force_scale",
                f"shape {force_scale.shape}", f"pass ({size}, {np.size(f_scale)})")
    return simulate_load_peaks(
        [(modal_force_n, frequency_hz, damping_ratio)], modal_mass_kg, output_shape, fs_hz,
        f_scale, xi_scale, dependence=dependence, peak_shape=peak_shape, filter=filter,
        n_window=n_window, force_error=force_error, rng=rng, force_scale=force_scale,
        chunk=chunk, coefficient_refine=coefficient_refine)[0]


def _work(buffers: dict, name: str, shape: tuple[int, int]) -> np.ndarray:
    """A C-contiguous work array of ``shape``, allocated once per (name, shape)."""
    key = (name, shape)
    if key not in buffers:
        buffers[key] = np.empty(shape)
    return buffers[key]


def simulate_load_peaks(loads, modal_mass_kg: float, output_shape: float, fs_hz: float,
                        f_scale, xi_scale, *, dependence: AmplitudeDependence | None = None,
                        peak_shape: float = 1.0, filter: FilterSpec | None = None,
                        n_window: int | None = None,
                        force_error: KdeErrorModel | None = None,
                        rng: np.random.Generator | None = None, force_scale=None,
                        chunk: int = 64, coefficient_refine: int = 4) -> list[np.ndarray]:
    """``simulate_peaks`` for several ``loads`` — (modal force (n_t,), f Hz, ξ) each, e.g. a
    trial's RS and BS walks — on the same bridge realisations: one peak array per load.
    The realisations go chunk by chunk through every load, so a chunk's coefficient table
    (it depends on the bridge draws, not on the load) is built once and is still in cache.
    ``force_scale`` (one load only) as in ``simulate_peaks``."""
    from . import monte_carlo_kernel as kernel  # numba: compiled on first use, cached

    f_scale = np.ascontiguousarray(f_scale, dtype=float)
    xi_scale = np.ascontiguousarray(xi_scale, dtype=float)
    require(f_scale.ndim == 1 and f_scale.shape == xi_scale.shape, "f_scale/xi_scale",
            "shapes differ", "pass two 1-D arrays, one entry per realisation")
    require(bool(np.all(f_scale > 0) and np.all(xi_scale >= 0)), "f_scale/xi_scale",
            "non-physical samples", "clip the error draws so f > 0 and ξ >= 0")
    forces = [np.ascontiguousarray(force, dtype=float) for force, _, _ in loads]
    for u in forces:
        require(u.ndim == 1 and u.size >= 2, "modal_force_n", f"shape {u.shape}",
                "pass the modal force history, at least 2 samples")
    require(force_scale is None or len(forces) == 1, "force_scale", "given for several loads",
            "pass force_scale with one load only")
    if dependence is not None:
        table = (np.ascontiguousarray(dependence.amplitude_m_s2, dtype=float),
                 np.ascontiguousarray(dependence.damping_ratios, dtype=float),
                 np.ascontiguousarray(dependence.frequencies_hz, dtype=float))
    else:
        table = (np.zeros(1), np.zeros(1), np.zeros(1))
    sos = zi = None
    if filter is not None and filter.kind != "none":
        sos = design_filter(filter, fs_hz)
        sos, zi = kernel.padded_sections(sos, sosfilt_zi(sos))
    kde = (np.zeros(1), 0.0) if force_error is None else \
        (np.ascontiguousarray(force_error.samples, dtype=float), float(force_error.bandwidth))
    normal = normal_quantile_table()
    no_scale = np.ones((1, 1))
    tabulated = dependence is not None and coefficient_refine > 0
    outs = [np.empty(f_scale.size) for _ in forces]
    buffers: dict = {}      # work arrays reused by every chunk of the same shape
    for first in range(0, f_scale.size, chunk):
        part = slice(first, min(first + chunk, f_scale.size))
        n_j = part.stop - part.start
        grid, coefs = kernel.coefficient_table(
            f_scale[part], xi_scale[part], *table, coefficient_refine, 1.0 / modal_mass_kg,
            1.0 / fs_hz) if tabulated else (np.zeros(1), np.zeros((1, 1, 1)))
        inv_step = kernel.inverse_spacing(grid) if tabulated else 0.0
        for u, (_, frequency_hz, damping_ratio), out in zip(forces, loads, outs):
            states = np.zeros(n_j, dtype=np.uint64)
            scale = no_scale
            if force_scale is not None:
                mode, scale = kernel.SCALE_GIVEN, np.ascontiguousarray(force_scale[:, part])
            elif force_error is not None:
                mode = kernel.SCALE_DRAWN
                states = rng.integers(0, 2 ** 64, size=n_j, dtype=np.uint64, endpoint=False)
            else:
                mode = kernel.SCALE_NONE
            history = _work(buffers, "history", (u.size, n_j))
            kernel.responses(u, mode, scale, states, *kde, normal, f_scale[part],
                             xi_scale[part], *table, dependence is not None,
                             float(frequency_hz), float(damping_ratio), 1.0 / modal_mass_kg,
                             float(output_shape), float(peak_shape), 1.0 / fs_hz, history,
                             tabulated, grid, coefs, inv_step)
            window = u.size if n_window is None else int(n_window)
            if sos is None:
                kernel.peaks(history, window, out[part])
            else:
                padlen = min(int(3.0 * fs_hz), u.size - 1)  # as zero_phase_filter
                forward = _work(buffers, "forward", (u.size + 2 * padlen, n_j))
                kernel.filtered_peaks(history, window, sos, zi, padlen, out[part], forward)
    return outs


def run_monte_carlo(inputs: MonteCarloInputs, errors: ErrorModels, n_samples: int = 10_000,
                    seed: int = 0, min_samples_per_cycle: int = 100) -> MonteCarloResult:
    """Seeded Monte Carlo of R_RS, R_BS and the Δs of one trial (thesis 4.5.2).

    The loads are stepped at a reduced rate (``decimation_factor``): the exact first-order-hold
    step stays exact for the (smooth, < 15 Hz) walking force and the cost drops in proportion.
    With ``inputs.dependence`` every sample's bridge follows its own response amplitude,
    cycle by cycle, as the programme's MF runs do (``simulate_peaks``).
    """
    require(n_samples >= 1, "n_samples", f"got {n_samples}", "use at least 1 sample")
    rng = np.random.default_rng(seed)
    f_scale, xi_scale = _bridge_draws(errors, rng, n_samples, 1.0, 1.0)
    if inputs.dependence is not None:
        f_top = float(np.max(inputs.dependence.frequencies_hz))
    else:
        f_top = max(inputs.rs.frequency_hz, inputs.bs.frequency_hz)
    step = decimation_factor(inputs.fs_hz, f_top * float(f_scale.max()), min_samples_per_cycle)
    forces = [(load.modal_force_n[:inputs.window:step] if inputs.filter is None
               else load.modal_force_n[::step], load.frequency_hz, load.damping_ratio)
              for load in (inputs.rs, inputs.bs)]
    r_rs, r_bs = simulate_load_peaks(
        forces, inputs.modal_mass_kg, inputs.output_shape, inputs.fs_hz / step, f_scale,
        xi_scale, dependence=inputs.dependence, peak_shape=inputs.peak_shape,
        filter=inputs.filter, n_window=int(np.ceil(inputs.window / step)),
        force_error=errors.insole, rng=rng)
    s2hi, h2si, hsi, _ = hsi_deltas(inputs.r_m, r_rs, r_bs)
    return MonteCarloResult(r_rs, r_bs, s2hi, h2si, hsi)
