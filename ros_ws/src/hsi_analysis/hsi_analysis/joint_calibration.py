"""Joint calibration of the MSMD walker: β and the damping law ξ_p = a ln m_p + b fitted
together over every subject of a campaign, with bootstrap intervals (beyond thesis 7.4).

The thesis (7.4.2–7.4.3) fits one (β, ξ_p) to all subjects (eq 7.16), then, at β_op, one
ξ_p per subject and a log law through those optima (eq 7.17). The objective's valley is long
and diagonal (Fig 7.10): one damping for all subjects is the wrong model when the walkers'
damping depends on their mass, so the (β, ξ_p) optimum drifts along the valley and the law
fitted at that β inherits the drift. Here the model being calibrated is the law itself:

    J(β, a, b) = Σ_i E_i(β, a ln m_i + b)²,   E_i from eq 7.13–7.15 (subject means).

E_i(β, ξ_p) is the subject's relative error of its mean MSMD response; each trial's MSMD
response R_j(β, ξ_p) is computed once on a (β, ξ_p) grid (the calibration surface) and
interpolated by a bicubic spline, so the fit and its bootstrap cost no further simulation.
β is profiled on a fine grid (for each β, (a, b) by non-linear least squares), then refined.

Intervals: the subjects are resampled with replacement and the fit repeated (percentile
bootstrap, 95 %); the law's interval is reported as ξ_p bands over the subjects' mass range.

A campaign cannot determine the fit when it has too few subjects (β, a, b need at least four
subject means), when its masses span too little (the law's slope is then set by noise), when
the optimum lies on the edge of the β range, or when the bootstrap interval of β is wide.
``calibrate_jointly`` then raises :class:`CalibrationUndetermined` (too few subjects/mass
range) or returns a result with ``determined = False`` and the reasons, never a silent
grid-edge answer.

References
----------
Thesis eq 7.13–7.17 (objective and law); 7.4.1 (ranges β ∈ [0.5, 1.5], ξ_p ∈ [0, 0.6]).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import BSpline, RectBivariateSpline
from scipy.optimize import least_squares, minimize_scalar

from .errors import CalibrationError

#: Fewest subjects for three parameters (β, a, b) from subject means, with one to spare.
MIN_SUBJECTS = 4
#: Smallest ln(m_max/m_min): a law's slope from a narrower mass range is set by noise.
MIN_LOG_MASS_RANGE = float(np.log(1.5))
#: Widest 95 % bootstrap interval of β accepted as "determined" (half the searched range).
MAX_BETA_INTERVAL = 0.5


class CalibrationUndetermined(CalibrationError):
    """The campaign cannot determine the MSMD calibration; the message says why and what to
    add (more subjects, a wider mass range)."""


@dataclass(frozen=True)
class CalibrationSurface:
    """Each trial's filtered peak MSMD response R_j(β, ξ_p), m/s², on a grid.

    ``responses`` (n_trials, n_beta, n_xi); ``measured`` (n_trials,) R_M; ``subject_ids`` /
    ``subject_masses_kg`` per trial.
    """

    betas: np.ndarray
    damping_ratios: np.ndarray
    responses: np.ndarray
    measured: np.ndarray
    trial_subjects: list[str]
    trial_masses_kg: np.ndarray

    def subjects(self) -> tuple[list[str], np.ndarray, list[np.ndarray]]:
        ids = sorted(set(self.trial_subjects))
        groups = [np.array([j for j, s in enumerate(self.trial_subjects) if s == sid])
                  for sid in ids]
        masses = np.array([self.trial_masses_kg[g[0]] for g in groups])
        return ids, masses, groups

    def subject_surfaces(self) -> tuple[np.ndarray, np.ndarray]:
        """(R̄_i^M (n_subjects,), R̄_i^MSMD(β, ξ) (n_subjects, n_beta, n_xi)), eq 7.13–7.14."""
        _, _, groups = self.subjects()
        r_m = np.array([self.measured[g].mean() for g in groups])
        r_msmd = np.array([self.responses[g].mean(axis=0) for g in groups])
        return r_m, r_msmd

    def to_dict(self) -> dict:
        return {"betas": self.betas.tolist(), "damping_ratios": self.damping_ratios.tolist(),
                "responses": self.responses.tolist(), "measured": self.measured.tolist(),
                "trial_subjects": list(self.trial_subjects),
                "trial_masses_kg": self.trial_masses_kg.tolist()}


def calibration_surface(trials, betas=None, damping_ratios=None) -> CalibrationSurface:
    """R_j(β, ξ_p) of every ``calibration.CalibrationTrial`` on the grid (defaults: β 0.5–1.5
    by 0.05, ξ_p 0–0.6 by 0.05, the thesis' ranges, 7.4.1)."""
    if not trials:
        raise CalibrationError("trials: empty campaign; pass at least one CalibrationTrial")
    betas, xis = grid(betas, damping_ratios)
    responses = np.array([trial_responses(t, betas, xis) for t in trials])
    return CalibrationSurface(betas, xis, responses,
                              np.array([t.measured_peak_m_s2 for t in trials]),
                              [t.subject_id for t in trials],
                              np.array([t.subject_mass_kg for t in trials]))


def grid(betas=None, damping_ratios=None) -> tuple[np.ndarray, np.ndarray]:
    """The (β, ξ_p) grid of a calibration surface (defaults as ``calibration_surface``)."""
    betas = np.linspace(0.5, 1.5, 21) if betas is None else np.asarray(betas, float)
    xis = np.linspace(0.0, 0.6, 13) if damping_ratios is None else np.asarray(damping_ratios,
                                                                                float)
    if betas.size < 4 or xis.size < 4:
        raise CalibrationError("betas/damping_ratios: need at least 4 values each for the "
                               "bicubic calibration surface")
    return betas, xis


def trial_responses(trial, betas, damping_ratios) -> np.ndarray:
    """One trial's R_j(β, ξ_p) (n_beta, n_xi): its row of the surface, computable on its own
    (a campaign's workers compute them trial by trial); the whole grid at once where the
    trial offers it (``msmd_peaks``)."""
    if hasattr(trial, "msmd_peaks"):
        return np.asarray(trial.msmd_peaks(betas, damping_ratios), dtype=float)
    return np.array([[trial.msmd_peak(b, x) for x in damping_ratios] for b in betas])


@dataclass(frozen=True)
class Interval:
    """95 % percentile bootstrap interval."""

    low: float
    high: float

    def to_list(self) -> list[float]:
        return [self.low, self.high]


@dataclass(frozen=True)
class JointCalibration:
    """β and ξ_p = log_slope·ln(m_p) + log_intercept fitted jointly (see module docstring).

    ``subject_optimal_damping``: each subject's own ξ_p^op at the fitted β (zero of E_i,
    thesis 7.4.3), for comparison with the law; ``subject_errors``: E_i at the fit.
    ``damping_band_masses_kg`` / ``damping_band``: the law's 95 % band (n_masses, 2).
    """

    beta: float
    log_slope: float
    log_intercept: float
    objective: float
    subject_ids: list[str]
    subject_masses_kg: np.ndarray
    subject_optimal_damping: np.ndarray
    subject_errors: np.ndarray
    beta_interval: Interval
    slope_interval: Interval
    intercept_interval: Interval
    damping_band_masses_kg: np.ndarray
    damping_band: np.ndarray
    n_bootstrap: int
    determined: bool
    reasons: list[str] = field(default_factory=list)

    def damping_for(self, mass_kg) -> np.ndarray | float:
        return self.log_slope * np.log(mass_kg) + self.log_intercept

    def message(self) -> str:
        law = (f"beta = {self.beta:.3f} [{self.beta_interval.low:.3f}, "
               f"{self.beta_interval.high:.3f}], xi_p = {self.log_slope:.3f} ln m "
               f"{self.log_intercept:+.3f} over {len(self.subject_ids)} subjects")
        if self.determined:
            return f"joint MSMD calibration: {law}"
        return f"joint MSMD calibration NOT determined ({'; '.join(self.reasons)}): {law}"

    def to_dict(self) -> dict:
        return {"beta": self.beta, "log_slope": self.log_slope,
                "log_intercept": self.log_intercept, "objective": self.objective,
                "subject_ids": list(self.subject_ids),
                "subject_masses_kg": self.subject_masses_kg.tolist(),
                "subject_optimal_damping": self.subject_optimal_damping.tolist(),
                "subject_errors": self.subject_errors.tolist(),
                "beta_interval": self.beta_interval.to_list(),
                "slope_interval": self.slope_interval.to_list(),
                "intercept_interval": self.intercept_interval.to_list(),
                "damping_band_masses_kg": self.damping_band_masses_kg.tolist(),
                "damping_band": self.damping_band.tolist(), "n_bootstrap": self.n_bootstrap,
                "determined": self.determined, "reasons": list(self.reasons)}


class _SubjectErrors:
    """E_i(β, ξ) of each subject from bicubic splines of R̄_i^MSMD over the grid.

    The subjects' splines interpolate on the same (β, ξ) grid, so they share their knots
    and differ only in their coefficients C_i: R̄_i(β, ξ) = Bβ(β)ᵀ C_i Bξ(ξ) with the
    B-spline bases Bβ, Bξ. The fit evaluates every subject at one β at a time, so
    Bβ(β)ᵀ C_i is formed once per β for all subjects and each call is one basis
    evaluation at the subjects' ξ (one scipy call per subject per evaluation was 3/4 of the
    campaign fit's time; a unit test holds the two to RectBivariateSpline.ev).
    """

    def __init__(self, surface: CalibrationSurface):
        r_m, r_msmd = surface.subject_surfaces()
        self.r_m = np.asarray(r_m, dtype=float)
        self.beta_range = (float(surface.betas[0]), float(surface.betas[-1]))
        self.xi_range = (float(surface.damping_ratios[0]), float(surface.damping_ratios[-1]))
        self.splines = [RectBivariateSpline(surface.betas, surface.damping_ratios, r, kx=3, ky=3)
                        for r in r_msmd]
        t_beta, t_xi = self.splines[0].get_knots()
        # interpolating splines on one grid: the knots are the grid's (checked, not assumed)
        if not all(np.array_equal(k, t_beta) and np.array_equal(l, t_xi)
                   for k, l in (s.get_knots() for s in self.splines)):
            raise CalibrationError("calibration surface: the subjects' splines have different "
                                   "knots; build every subject's surface on the same grid")
        n_beta, n_xi = t_beta.size - 4, t_xi.size - 4
        self._coefficients = np.stack([s.get_coeffs().reshape(n_beta, n_xi)
                                       for s in self.splines])
        self._basis_beta = BSpline(t_beta, np.eye(n_beta), 3)
        self._basis_xi = BSpline(t_xi, np.eye(n_xi), 3)
        self._xi_scan = np.linspace(*self.xi_range, 241)
        self._scan_basis = self._basis_xi(self._xi_scan)
        self._at_beta: tuple[float, np.ndarray] | None = None
        # zero_damping by (β, subject): every bootstrap resample profiles the same β grid
        self._zero_damping: dict[tuple[float, int], float] = {}

    def responses_at(self, beta: float) -> np.ndarray:
        """(subjects, n_ξ) spline coefficients in ξ of every subject's R̄_i(β, ·)."""
        beta = float(beta)
        if self._at_beta is None or self._at_beta[0] != beta:
            self._at_beta = (beta, np.einsum("k,ikl->il", self._basis_beta(beta),
                                             self._coefficients))
        return self._at_beta[1]

    def mean_responses(self, beta: float, xis: np.ndarray, subjects: np.ndarray) -> np.ndarray:
        """R̄_i(β, ξ_n) of subject subjects[n] at xis[n] (ξ inside the grid)."""
        rows = self.responses_at(beta)[np.asarray(subjects, dtype=int)]
        return np.einsum("nl,nl->n", self._basis_xi(np.asarray(xis, dtype=float)), rows)

    def errors(self, beta: float, xis: np.ndarray, subjects: np.ndarray) -> np.ndarray:
        """E_i for the given subject indices at β and their ξ_i; a ξ outside the grid is held
        at the edge and penalised by its distance (the spline is not trusted beyond it)."""
        lo, hi = self.xi_range
        xis = np.asarray(xis, dtype=float)
        clipped = np.clip(xis, lo, hi)
        r_m = self.r_m[np.asarray(subjects, dtype=int)]
        return (r_m - self.mean_responses(beta, clipped, subjects)) / r_m \
            + 10.0 * (xis - clipped)

    def zero_damping(self, beta: float, i: int) -> float:
        """ξ where E_i(β, ξ) = 0 (thesis 7.4.3 per-subject optimum), else where |E_i| is least."""
        key = (float(beta), int(i))
        if key not in self._zero_damping:
            self._zero_damping[key] = self._zero_damping_at(*key)
        return self._zero_damping[key]

    def _zero_damping_at(self, beta: float, i: int) -> float:
        xs = self._xi_scan
        e = (self.r_m[i] - self._scan_basis @ self.responses_at(beta)[i]) / self.r_m[i]
        cross = np.flatnonzero(np.sign(e[:-1]) * np.sign(e[1:]) <= 0)
        if cross.size == 0:
            return float(xs[np.argmin(np.abs(e))])
        c = cross[np.argmin(np.abs(e[cross]))]
        e0, e1 = e[c], e[c + 1]
        return float(xs[c] if e0 == e1 else xs[c] + (xs[c + 1] - xs[c]) * e0 / (e0 - e1))


class _Stacked:
    """Several calibration quantities at once: each surface's E_i, divided by its noise
    scale, stacked into one residual vector (same subjects in every surface)."""

    def __init__(self, surfaces: list[CalibrationSurface], scales: list[float]):
        self.parts = [_SubjectErrors(s) for s in surfaces]
        self.scales = [float(w) for w in scales]
        self.beta_range = (max(p.beta_range[0] for p in self.parts),
                           min(p.beta_range[1] for p in self.parts))
        self.xi_range = (max(p.xi_range[0] for p in self.parts),
                         min(p.xi_range[1] for p in self.parts))

    def errors(self, beta, xis, subjects):
        return np.concatenate([p.errors(beta, xis, subjects) / w
                               for p, w in zip(self.parts, self.scales)])

    def zero_damping(self, beta, i):
        return float(np.mean([p.zero_damping(beta, i) for p in self.parts]))


def _law_at(model: _SubjectErrors, beta: float, log_m: np.ndarray, subjects: np.ndarray,
            start: np.ndarray) -> tuple[np.ndarray, float]:
    fit = least_squares(lambda p: model.errors(beta, p[0] * log_m + p[1], subjects), start,
                        method="lm", xtol=1e-10, ftol=1e-12)
    return fit.x, float(np.sum(fit.fun ** 2))


def _fit(model: _SubjectErrors, log_m: np.ndarray, subjects: np.ndarray,
         n_profile: int = 41) -> tuple[float, np.ndarray, float]:
    """Profile β on a grid (inner fit of (a, b) warm-started along it), refine the best."""
    betas = np.linspace(*model.beta_range, n_profile)
    centre = log_m.mean()

    def start_at(beta):
        xi_op = np.array([model.zero_damping(beta, i) for i in subjects])
        if np.ptp(log_m) > 0:
            return np.polyfit(log_m - centre, xi_op, 1)
        return np.array([0.0, float(xi_op.mean())])

    # the law is fitted about the mean log-mass, where slope and intercept are uncorrelated
    centred = log_m - centre
    values, params = [], []
    for beta in betas:
        p, v = _law_at(model, beta, centred, subjects, start_at(beta))
        values.append(v)
        params.append(p)
    k = int(np.argmin(values))
    lo, hi = betas[max(k - 1, 0)], betas[min(k + 1, betas.size - 1)]
    best = {"beta": betas[k], "p": params[k], "v": values[k]}

    def profile(beta):
        p, v = _law_at(model, beta, centred, subjects, params[k])
        if v < best["v"]:
            best.update(beta=beta, p=p, v=v)
        return v

    if hi > lo:
        minimize_scalar(profile, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
    slope, mid = best["p"]
    return float(best["beta"]), np.array([slope, mid - slope * centre]), float(best["v"])


def check_campaign(subject_masses_kg: np.ndarray) -> None:
    """Raise :class:`CalibrationUndetermined` if the subjects cannot determine β and the law."""
    n = np.asarray(subject_masses_kg).size
    if n < MIN_SUBJECTS:
        raise CalibrationUndetermined(
            f"campaign: {n} subject(s); the joint fit of beta and xi_p = a ln m + b needs at "
            f"least {MIN_SUBJECTS} subjects of different mass — add subjects")
    span = float(np.log(np.max(subject_masses_kg) / np.min(subject_masses_kg)))
    if span < MIN_LOG_MASS_RANGE:
        raise CalibrationUndetermined(
            f"campaign: subject masses {np.min(subject_masses_kg):.0f}–"
            f"{np.max(subject_masses_kg):.0f} kg span too little (m_max/m_min = "
            f"{np.exp(span):.2f} < {np.exp(MIN_LOG_MASS_RANGE):.1f}) to fit the slope of "
            "xi_p = a ln m + b — add lighter or heavier subjects")


def calibrate_jointly(surface: CalibrationSurface | list[CalibrationSurface],
                      n_bootstrap: int = 200, seed: int = 0, n_band: int = 9,
                      noise_scales: list[float] | None = None) -> JointCalibration:
    """Fit β, a, b jointly over all subjects, with subject-bootstrap intervals.

    Several surfaces (e.g. the peak response and the force band, ``force_calibration``) are
    fitted together, each subject's E_i divided by that quantity's noise scale
    (``noise_scales``, default 1 each): two quantities whose valleys cross pin β where one
    alone leaves it free along its valley.
    """
    surfaces = surface if isinstance(surface, list) else [surface]
    ids, masses, _ = surfaces[0].subjects()
    for other in surfaces[1:]:
        if other.subjects()[0] != ids:
            raise CalibrationError("surfaces: they hold different subjects; build every "
                                   "calibration surface from the same trials")
    check_campaign(masses)
    model = _Stacked(surfaces, noise_scales or [1.0] * len(surfaces)) if len(surfaces) > 1 \
        else _SubjectErrors(surfaces[0])
    surface = surfaces[0]
    log_m = np.log(masses)
    every = np.arange(masses.size)
    beta, (slope, intercept), value = _fit(model, log_m, every)
    rng = np.random.default_rng(seed)
    boot = []
    for _ in range(int(n_bootstrap)):
        pick = rng.integers(0, masses.size, masses.size)
        if np.unique(masses[pick]).size < 3:
            continue  # a resample without three distinct masses cannot fit a law
        b, p, _ = _fit(model, log_m[pick], pick, n_profile=21)
        boot.append((b, p[0], p[1]))
    boot = np.array(boot) if boot else np.full((1, 3), np.nan)
    band_m = np.linspace(masses.min(), masses.max(), n_band)
    curves = boot[:, 1:2] * np.log(band_m)[None, :] + boot[:, 2:3]
    band = np.column_stack([np.nanpercentile(curves, 2.5, axis=0),
                            np.nanpercentile(curves, 97.5, axis=0)])

    def interval(col):
        return Interval(float(np.nanpercentile(boot[:, col], 2.5)),
                        float(np.nanpercentile(boot[:, col], 97.5)))

    beta_iv = interval(0)
    reasons = []
    step = surface.betas[1] - surface.betas[0]
    if beta <= model.beta_range[0] + 0.5 * step or beta >= model.beta_range[1] - 0.5 * step:
        reasons.append(f"beta = {beta:.3f} lies on the edge of the searched range "
                       f"{model.beta_range}")
    if not np.isfinite(beta_iv.high - beta_iv.low) or beta_iv.high - beta_iv.low > MAX_BETA_INTERVAL:
        reasons.append(f"the 95 % interval of beta [{beta_iv.low:.3f}, {beta_iv.high:.3f}] is "
                       f"wider than {MAX_BETA_INTERVAL}; more subjects or trials are needed")
    xi_fit = slope * log_m + intercept
    if np.any(xi_fit < model.xi_range[0]) or np.any(xi_fit > model.xi_range[1]):
        reasons.append("the fitted law leaves the searched xi_p range "
                       f"{model.xi_range} within the subjects' masses")
    first = model.parts[0] if isinstance(model, _Stacked) else model
    optimal = np.array([first.zero_damping(beta, i) for i in every])
    errors = first.errors(beta, xi_fit, every)
    return JointCalibration(beta, float(slope), float(intercept), value, ids, masses, optimal,
                            errors, beta_iv, interval(1), interval(2), band_m, band,
                            int(boot.shape[0]), not reasons, reasons)


__all__ = ["CalibrationSurface", "CalibrationUndetermined", "Interval", "JointCalibration",
           "MIN_LOG_MASS_RANGE", "MIN_SUBJECTS", "calibrate_jointly", "calibration_surface",
           "check_campaign", "grid", "trial_responses"]
