"""Live per-trial insole chain for both feet: buffer → calibrate → zero → force → health.

Kept apart from the Processor so the insole state (buffer, offsets, factors, row
activity) has one owner. Never raises on data; problems come back as warning strings.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .config import ProcessingConfig
from .errors import ProcessingError
from .footsteps import FEET, Footstep, FootstepDetector
from .insole_calibration import InsoleCalibration, calibrate_insoles
from .insoles import RowActivity, dead_rows, raw_sum, saturated_share, swing_offset_raw, to_newtons, zeroed

MAX_BUFFER_S = 60.0


@dataclass
class InsoleOutput:
    """Per-block insole result: forces (n, 2) left/right, validity (n, 2), new steps."""

    force_n: np.ndarray
    valid: np.ndarray
    steps: list[Footstep] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


class InsoleStream:
    """Streaming insole processing for one trial (see module doc)."""

    def __init__(self, config: ProcessingConfig) -> None:
        self._cfg = config
        self.reset()

    def reset(self) -> None:
        self.calibration: InsoleCalibration | None = None
        self._buffer: list[np.ndarray] = []
        self._buffer_start: int | None = None
        self._next_index: int | None = None
        self._activity: dict[str, RowActivity] = {}
        self._dead: dict[str, np.ndarray] = {}
        self._max_raw = {foot: 0.0 for foot in FEET}
        self.max_saturated_share = {foot: 0.0 for foot in FEET}
        self._detectors: dict[str, FootstepDetector] | None = None
        self._warned: set[str] = set()

    def _warn_once(self, key: str, text: str, out: list[str]) -> None:
        if key not in self._warned:
            self._warned.add(key)
            out.append(text)

    def process(self, frames: dict[str, np.ndarray | None], first_index: int, n: int) -> InsoleOutput:
        warnings: list[str] = []
        raw = np.full((n, 2), np.nan)
        for j, foot in enumerate(FEET):
            f = frames.get(foot)
            if f is None:
                self._warn_once(f"missing_{foot}", f"insole_{foot}: no frames received — check the insole and its receiver", warnings)
                continue
            f = np.asarray(f)
            if f.ndim != 3 or f.shape[0] != n:
                self._warn_once(
                    f"shape_{foot}",
                    f"insole_{foot}: frames of shape {f.shape} do not match the {n}-sample DAQ block — check insole sync",
                    warnings,
                )
                continue
            raw[:, j] = raw_sum(f)
            self._health(foot, f, raw[:, j], warnings)
        if self._next_index is not None and first_index != self._next_index:
            self._buffer, self._buffer_start = [], None
            if self._detectors:
                for det in self._detectors.values():
                    det.reset()
        self._next_index = first_index + n
        steps: list[Footstep] = []
        if self.calibration is None:
            steps = self._buffer_and_calibrate(raw, first_index, warnings)
            force = np.full((n, 2), np.nan)
            if self.calibration is not None:
                force = self._to_force(raw)
        else:
            force = self._to_force(raw)
            for j, foot in enumerate(FEET):
                steps += self._detectors[foot].update(force[:, j], first_index)
        valid = np.isfinite(force)
        for j, foot in enumerate(FEET):
            if self._dead.get(foot, np.zeros(0)).size:
                valid[:, j] = False
        steps.sort(key=lambda s: s.heel_strike_s)
        return InsoleOutput(force, valid, steps, warnings)

    def _to_force(self, raw: np.ndarray) -> np.ndarray:
        cal = self.calibration
        out = np.empty_like(raw)
        for j in range(2):
            out[:, j] = to_newtons(zeroed(raw[:, j], cal.offset_raw[j]), cal.raw_per_n[j])
        out[~np.isfinite(raw)] = np.nan
        return out

    def _buffer_and_calibrate(self, raw: np.ndarray, first_index: int, warnings: list[str]) -> list[Footstep]:
        if self._buffer_start is None:
            self._buffer_start = first_index
        self._buffer.append(raw)
        buf = np.concatenate(self._buffer)
        fs = self._cfg.fs_hz
        if buf.shape[0] > MAX_BUFFER_S * fs:
            drop = buf.shape[0] - int(MAX_BUFFER_S * fs)
            buf = buf[drop:]
            self._buffer = [buf]
            self._buffer_start += drop
        if buf.shape[0] < self._cfg.insole_calibration_s * fs or not np.all(np.any(np.isfinite(buf), axis=0)):
            return []
        try:
            self.calibration = self._calibrate(buf, warnings)
        except ProcessingError as exc:
            self._warn_once("calibration_wait", f"insoles: calibration not possible yet ({exc})", warnings)
            return []
        if self.calibration is None:
            return []
        threshold = max(self._cfg.contact_threshold_n, 0.05 * self._cfg.subject_weight_n)
        self._detectors = {foot: FootstepDetector(foot, fs, threshold) for foot in FEET}
        force = self._to_force(buf)
        steps: list[Footstep] = []
        for j, foot in enumerate(FEET):
            steps += self._detectors[foot].update(force[:, j], self._buffer_start)
        self._buffer = []
        return steps

    def _calibrate(self, buf: np.ndarray, warnings: list[str]) -> InsoleCalibration | None:
        given = self._cfg.insole_raw_per_n
        if given is not None:
            offsets = (swing_offset_raw(buf[:, 0]), swing_offset_raw(buf[:, 1]))
            return InsoleCalibration(offsets, (float(given[0]), float(given[1])))
        if not self._cfg.subject_mass_kg > 0:
            self._warn_once(
                "no_mass",
                "insoles: subject_mass_kg is 0 and no insole_raw_per_n given — set the subject mass in the trial info; "
                "insole forces and footsteps stay blank",
                warnings,
            )
            return None
        return calibrate_insoles(
            buf[:, 0], buf[:, 1], self._cfg.fs_hz, self._cfg.subject_mass_kg, self._cfg.insole_min_strides
        )

    def _health(self, foot: str, frames: np.ndarray, raw: np.ndarray, warnings: list[str]) -> None:
        share = saturated_share(frames)
        if share.size:
            peak = float(share.max())
            self.max_saturated_share[foot] = max(self.max_saturated_share[foot], peak)
            if peak > self._cfg.saturation_share_limit:
                self._warn_once(
                    f"sat_{foot}",
                    f"insole_{foot}: {100 * peak:.1f} % of sensels at 255 (saturated) — check the sensor range / calibration",
                    warnings,
                )
        if frames.shape[0] == 0:
            return
        self._max_raw[foot] = max(self._max_raw[foot], float(np.max(raw)))
        # Frames with the foot clearly loaded (half of the heaviest load so far) show which rows respond.
        loaded = raw >= 0.5 * self._max_raw[foot]
        act = self._activity.setdefault(foot, RowActivity.empty(frames.shape[1]))
        if act.row_max.size != frames.shape[1]:
            return
        act.add(frames, loaded)
        rows = dead_rows(act)
        if rows.size and foot not in self._dead:
            self._dead[foot] = rows
            warnings.append(
                f"insole_{foot}: rows {rows.tolist()} never respond under load (dead sensels) — replace or re-calibrate "
                f"the insole; insole_{foot} force marked invalid"
            )
