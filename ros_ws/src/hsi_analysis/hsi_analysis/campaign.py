"""Campaign tables from a list of TrialResults, and their CSV/JSON writers.

Table shapes follow the thesis: per-trial responses by subject and pacing (Tables 4.1, 4.3,
4.4), t-test/F-test p-values between groups (Tables 4.5, 5.5–5.9), mean Δs per subject
(Tables 4.6, 6.3) and the calibration validation (Table 7.4).
"""
from __future__ import annotations

import csv
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .errors import AnalysisInputError, ReportError
from .hsi_programme import TrialResult
from .statistics import f_test_variances, t_test_equal_variances


@dataclass(frozen=True)
class Table:
    """A named table: column names and rows of plain values."""

    name: str
    columns: list[str]
    rows: list[list]

    def to_dict(self) -> dict:
        return {"name": self.name, "columns": self.columns, "rows": self.rows}


def _group(results: list[TrialResult]) -> dict[tuple[str, float], list[TrialResult]]:
    if not results:
        raise AnalysisInputError("results: empty campaign; pass at least one TrialResult")
    groups: dict[tuple[str, float], list[TrialResult]] = {}
    for r in results:
        # trials group by the metronome's target pacing (thesis Tables 4.1-4.6); the
        # measured pacing scatters between repeats, so it is only the fallback
        pacing = r.target_pacing_hz if np.isfinite(r.target_pacing_hz) else r.bs_pacing_hz
        key = (r.subject_id or r.trial_id, round(float(pacing), 2))
        groups.setdefault(key, []).append(r)
    return dict(sorted(groups.items(), key=lambda kv: (kv[1][0].subject_mass_kg, kv[0][1])))


def response_table(results: list[TrialResult], metric: str = "r_m") -> Table:
    """a_max per trial and mean, by subject and pacing (Tables 4.1 / 4.3 / 4.4 for r_m/r_rs/r_bs)."""
    groups = _group(results)
    width = max(len(g) for g in groups.values())
    rows = []
    for (subject, pacing), group in groups.items():
        values = [float(getattr(r, metric)) for r in group]
        rows.append([subject, round(group[0].mass_ratio * 100, 3), pacing]
                    + values + [None] * (width - len(values)) + [float(np.mean(values))])
    return Table(f"{metric}_by_trial", ["subject", "mass_ratio_percent", "pacing_hz"]
                 + [f"trial_{i + 1}" for i in range(width)] + ["mean"], rows)


def delta_table(results: list[TrialResult]) -> Table:
    """Mean Δs and R_M/R_RS per subject and pacing (Tables 4.6, 6.3), from mean responses."""
    rows = []
    for (subject, pacing), group in _group(results).items():
        r_m = np.mean([r.r_m for r in group])
        r_rs = np.mean([r.r_rs for r in group])
        r_bs = np.mean([r.r_bs for r in group])
        s2hi, h2si = (r_rs - r_bs) / r_m, (r_bs - r_m) / r_m
        rows.append([subject, round(group[0].mass_ratio * 100, 3), pacing, float(s2hi),
                     float(h2si), float(s2hi + h2si), float(r_m / r_rs)])
    return Table("hsi_deltas", ["subject", "mass_ratio_percent", "pacing_hz", "delta_s2hi",
                                "delta_h2si", "delta_hsi", "rm_over_rrs"], rows)


def hypothesis_table(results: list[TrialResult]) -> Table:
    """t-test p-values of S2HI (R_RS vs R_BS) and H2SI (R_BS vs R_M) per group (Table 4.5)."""
    rows = []
    for (subject, pacing), group in _group(results).items():
        if len(group) < 2:
            rows.append([subject, pacing, None, None])
            continue
        rs, bs, m = ([getattr(r, k) for r in group] for k in ("r_rs", "r_bs", "r_m"))
        rows.append([subject, pacing, _p(t_test_equal_variances, rs, bs),
                     _p(t_test_equal_variances, bs, m)])
    return Table("hsi_t_tests", ["subject", "pacing_hz", "p_s2hi", "p_h2si"], rows)


def dlf_table(results: list[TrialResult]) -> Table:
    """Per harmonic: t- and F-test p-values between BS and RS DLFs and mean ΔDLF% (Tables 5.5–5.9)."""
    bs = np.array([r.dlf_bs for r in results])
    rs = np.array([r.dlf_rs for r in results])
    rows = []
    for k in range(bs.shape[1]):
        delta = 100 * (bs[:, k].mean() - rs[:, k].mean()) / rs[:, k].mean()
        rows.append([k + 1, _p(t_test_equal_variances, bs[:, k], rs[:, k]),
                     _p(f_test_variances, bs[:, k], rs[:, k]), float(delta)])
    return Table("dlf_tests", ["harmonic", "p_t_test", "p_f_test", "delta_dlf_percent"], rows)


def _p(test, a, b):
    try:
        return test(a, b).p_value
    except AnalysisInputError:
        return None  # constant samples: no test possible


def validation_table_rows(rows) -> Table:
    """Calibration validation rows (``calibration.ValidationRow``) as Table 7.4."""
    columns = ["subject_id", "subject_mass_kg", "mass_ratio", "damping_ratio", "e_mf",
               "e_msmd", "e_emf"]
    return Table("msmd_validation", columns, [[asdict(r)[c] for c in columns] for r in rows])


def campaign_tables(results: list[TrialResult]) -> list[Table]:
    return [response_table(results, "r_m"), response_table(results, "r_rs"),
            response_table(results, "r_bs"), delta_table(results), hypothesis_table(results),
            dlf_table(results)]


def write_csv(table: Table, path: Path) -> Path:
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(table.columns)
            writer.writerows(table.rows)
    except OSError as exc:
        raise ReportError(f"{path}: cannot write table ({exc}); check the output folder") from exc
    return path


def write_json(data, path: Path) -> Path:
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(data, indent=2, default=_plain))
    except OSError as exc:
        raise ReportError(f"{path}: cannot write JSON ({exc}); check the output folder") from exc
    return path


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def write_campaign(results: list[TrialResult], folder: Path) -> list[Path]:
    """Every table as CSV plus one JSON with all trial numbers and tables."""
    folder = Path(folder)
    tables = campaign_tables(results)
    paths = [write_csv(t, folder / f"{t.name}.csv") for t in tables]
    paths.append(write_json({"trials": [r.to_dict() for r in results],
                             "tables": [t.to_dict() for t in tables]}, folder / "campaign.json"))
    return paths
