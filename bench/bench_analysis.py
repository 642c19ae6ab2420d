"""Analysis speed: one 40-s trial (BS + RS) against real time, and a 50-trial campaign with a
10^4-sample Monte Carlo per trial.

Run: .venv/bin/python bench/bench_analysis.py [--trials 50] [--samples 10000]
The synthetic trials' "measured" response comes from hsi_model's MF model (no HSI), so the
benchmark measures cost, not physics.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for pkg in ("hsi_model", "hsi_analysis"):
    sys.path.insert(0, str(REPO / "ros_ws" / "src" / pkg))

from hsi_model import WalkerBlock, bridge_preset, make_model  # noqa: E402

from hsi_analysis import (ErrorModels, KdeErrorModel, ProgrammeOptions, TrialRecord,  # noqa: E402
                          analyze_trial, monte_carlo_inputs, run_monte_carlo)

G = 9.81


def synthetic_trial(mass_kg: float, seed: int, duration_s: float = 40.0, fs: float = 500.0,
                    preset_name: str = "monash") -> TrialRecord:
    """A 40-s trial: lead-in, crossing at ~1.2 m/s, free decay; RS walk of the same length."""
    rng = np.random.default_rng(seed)
    preset = bridge_preset(preset_name)
    pacing = 1.87 + rng.normal(0, 0.01)
    speed = 1.2 + rng.normal(0, 0.03)
    dlfs = np.array([0.4, 0.1, 0.06 * (1 - 0.2 * rng.random()), 0.05])
    n = int(duration_s * fs)
    on = int(2 * fs)
    off = on + int(preset.span_m / speed * fs)
    t = np.arange(n) / fs
    k = np.arange(1, dlfs.size + 1)
    force = mass_kg * G * (1 + np.cos(2 * np.pi * pacing * np.multiply.outer(t - t[on], k)) @ dlfs)
    position = np.full(n, np.nan)
    position[on:off] = speed * (t[on:off] - t[on])
    bs_force = np.where(np.isfinite(position), force, 0.0)
    model = make_model("MF", preset.modal_bridge(1), [preset.accelerometer_x_m], fs)
    acc = model.step(WalkerBlock(0, fs, bs_force[:, None], position[:, None])).acceleration_m_s2[:, 0]
    acc = acc + rng.normal(0, 0.005, n)
    rs_force = mass_kg * G * (1 + np.cos(2 * np.pi * pacing * np.multiply.outer(t[:n // 2], k))
                              @ np.array([0.4, 0.1, 0.06, 0.05]))
    return TrialRecord(trial_id=f"bench{seed}", fs_hz=fs, subject_mass_kg=mass_kg,
                       bridge_preset=preset_name, bs_force_n=bs_force, walker_position_m=position,
                       acceleration_m_s2=acc, on_bridge_index=on, off_bridge_index=off,
                       rs_force_n=rs_force, bs_pacing_hz=pacing, rs_pacing_hz=pacing,
                       subject_id=f"s{seed % 10}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    parser.add_argument("--samples", type=int, default=10_000)
    args = parser.parse_args()

    record = synthetic_trial(80.0, 0)
    options = ProgrammeOptions()
    analyze_trial(record, options)  # warm-up (imports, caches)
    start = time.perf_counter()
    result = analyze_trial(record, options)
    one = time.perf_counter() - start
    real = record.n_samples / record.fs_hz + record.rs_force_n.size / record.fs_hz
    print(f"one trial: {real:.0f} s of data (BS {record.n_samples / record.fs_hz:.0f} s + RS "
          f"{record.rs_force_n.size / record.fs_hz:.0f} s) analysed in {one:.2f} s -> "
          f"{real / one:.1f}x real time (target >= 10x); "
          f"{len(result.r_cm)} code models + MSMD + EMF + RS + BS simulated")

    rng = np.random.default_rng(1)
    errors = ErrorModels(insole=KdeErrorModel.from_samples("insole", rng.normal(0.0, 0.08, 2000)),
                         frequency=KdeErrorModel.from_samples("f", rng.normal(0.0, 0.003, 60)),
                         damping=KdeErrorModel.from_samples("xi", rng.normal(0.0, 0.08, 60)))
    records = [synthetic_trial(50.0 + 2.0 * i, 100 + i) for i in range(args.trials)]
    t_programme = t_mc = 0.0
    for i, rec in enumerate(records):
        t0 = time.perf_counter()
        res = analyze_trial(rec, options)
        t1 = time.perf_counter()
        mc = run_monte_carlo(monte_carlo_inputs(rec, res, options), errors, args.samples, seed=i)
        mc.summary()
        t2 = time.perf_counter()
        t_programme += t1 - t0
        t_mc += t2 - t1
    data_s = sum(r.n_samples + r.rs_force_n.size for r in records) / 500.0
    total = t_programme + t_mc
    print(f"campaign: {args.trials} trials ({data_s:.0f} s of data), programme {t_programme:.1f} s,"
          f" Monte Carlo {args.samples} samples/trial {t_mc:.1f} s "
          f"({t_mc / args.trials:.2f} s/trial), total {total:.1f} s -> {data_s / total:.1f}x real time")


if __name__ == "__main__":
    main()
