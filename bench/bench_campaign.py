"""Campaigns at scale (issue 15): per-trial CPU of the full analysis — bag reading and
processing, the programme, the trial's share of the MSMD calibration and a 10^4-sample
Monte Carlo with amplitude-dependent properties — its projection to the 810-trial campaign
of 40-s trials on 2 cores against the < 10 min target, and the scale-out efficiency of
``hsi_model.fan_out`` from 1 to 2 local Dask workers (target >= 0.8).

Every figure is a ratio against a baseline measured in this run:
- Monte Carlo: the batched compiled kernel against the numpy kernel it replaced (the same
  realisations, constant properties, filtered), and with amplitude dependence on;
- scale-out: wall of the same trials on one local worker, then on two (the clusters are
  ``fan_out``'s own ``local_cluster``, started and warmed before the clock starts: start-up
  is printed apart);
- start-up: ``hsi info`` against a bare ``python -c pass``.

Run (be kind to the shared machine):  nice -n 10 .venv/bin/python bench/bench_campaign.py
    [--trials 6] [--samples 10000] [--real 50]
``--real N`` also runs one real N-trial campaign through ``hsi analyze --campaign``.
Bag generation is not timed.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from functools import partial
from multiprocessing import Pool
from pathlib import Path

import machine_speed  # noqa: E402  (bench/, beside this script)

import numpy as np

REPO = Path(__file__).resolve().parents[1]
for pkg in ("hsi_acquisition", "hsi_model", "hsi_analysis"):
    sys.path.insert(0, str(REPO / "ros_ws" / "src" / pkg))

FULL_TRIALS, FULL_CORES, TARGET_S = 810, 2, 600.0
SUBJECTS = 18   # the thesis' Monash campaign: 810 trials by 18 subjects (thesis 6.2)
FORTY_S = {"trial.free_decay_s": 13.4}  # BS walk + free decay + RS walk ≈ 40 s


def make_bag(args: tuple[Path, int]) -> Path:
    """Trial i of the bench campaign: subject i mod 18, of 50 + 5 (i mod 18) kg."""
    from hsi_model.sim.config import SimConfig
    from hsi_model.sim.trial import SimulatedTrial
    from hsi_model.sim.trial_bag import write_sim_trial_bag
    folder, i = args
    seed, subject = 100 + i, i % SUBJECTS
    config = SimConfig.from_params({**FORTY_S, "trial.trial_id": f"bench{seed:03d}",
                                    "subject.mass_kg": 50.0 + 5.0 * subject,
                                    "subject.subject_id": f"s{subject:02d}"})
    return write_sim_trial_bag(SimulatedTrial(config, seed), folder / f"bench{seed:03d}",
                               include_truth=False)


def error_models():
    from hsi_analysis.monte_carlo import ErrorModels
    from hsi_analysis.statistics import KdeErrorModel
    rng = np.random.default_rng(1)
    return ErrorModels(insole=KdeErrorModel.from_samples("insole", rng.normal(0.0, 0.08, 2000)),
                       frequency=KdeErrorModel.from_samples("f", rng.normal(0.0, 0.003, 60)),
                       damping=KdeErrorModel.from_samples("xi", rng.normal(0.0, 0.08, 60)))


def numpy_monte_carlo(inputs, errors, n_samples, seed=0, samples_per_pass=512):
    """The Monte Carlo as it was before the compiled kernel (constant properties, numpy
    kernel ``batched_peak_acceleration``, scipy filter per pass): the baseline."""
    from hsi_analysis.metrics import zero_phase_filter
    from hsi_analysis.monte_carlo import _bridge_draws, batched_peak_acceleration, decimation_factor
    rng = np.random.default_rng(seed)
    f_scale, xi_scale = _bridge_draws(errors, rng, n_samples, 1.0, 1.0)
    f_max = max(inputs.rs.frequency_hz, inputs.bs.frequency_hz) * float(f_scale.max())
    step = decimation_factor(inputs.fs_hz, f_max, 40)
    fs = inputs.fs_hz / step
    window = int(np.ceil(inputs.window / step))
    out = {}
    for name, load in (("rs", inputs.rs), ("bs", inputs.bs)):
        force = load.modal_force_n[::step]
        freq, xi = load.frequency_hz * f_scale, np.clip(load.damping_ratio * xi_scale, 0, 0.99)
        peaks = np.empty(n_samples)
        for first in range(0, n_samples, samples_per_pass):
            part = slice(first, min(first + samples_per_pass, n_samples))
            history = np.empty((force.size, part.stop - part.start))
            batched_peak_acceleration(force, freq[part], xi[part], inputs.modal_mass_kg,
                                      inputs.output_shape, fs, errors.insole, rng,
                                      history=history)
            peaks[part] = np.max(np.abs(zero_phase_filter(history, inputs.filter, fs)[:window]),
                                 axis=0)
        out[name] = peaks
    return out


def cpu_of(call):
    c0 = time.process_time()
    value = call()
    return value, time.process_time() - c0


def per_trial_cpu(bag: Path, samples: int) -> dict:
    """CPU seconds of each stage of one trial, in this process."""
    from hsi_analysis.bag_trial import load_trial_bag
    from hsi_analysis.campaign_calibration import trial_calibration
    from hsi_analysis.hsi_programme import ProgrammeOptions, analyze_trial
    from hsi_analysis.monte_carlo import monte_carlo_inputs, run_monte_carlo
    options = ProgrammeOptions()
    loaded, read = cpu_of(lambda: load_trial_bag(bag))
    result, programme = cpu_of(lambda: analyze_trial(loaded.record, options))
    _, calibration = cpu_of(lambda: trial_calibration(loaded.record, result, options))
    inputs = monte_carlo_inputs(loaded.record, result, options)
    errors = error_models()
    _, mc = cpu_of(lambda: run_monte_carlo(inputs, errors, samples, seed=1))
    constant = type(inputs)(**{**inputs.__dict__, "dependence": None})
    _, mc_constant = cpu_of(lambda: run_monte_carlo(constant, errors, samples, seed=1))
    _, mc_numpy = cpu_of(lambda: numpy_monte_carlo(constant, errors, samples, seed=1))
    data_s = loaded.processing.walker.force_n.size / loaded.record.fs_hz  # the whole trial
    return {"data_s": data_s, "read": read, "programme": programme, "calibration": calibration,
            "mc": mc, "mc_constant": mc_constant, "mc_numpy": mc_numpy}


def timed_campaign(bags, settings, scheduler) -> float:
    from hsi_analysis.campaign_trial import analyse_campaign_trial
    from hsi_model.fan_out import fan_out
    t0 = time.perf_counter()
    outcomes = fan_out(partial(analyse_campaign_trial, settings=settings), bags,
                       scheduler=scheduler, progress=False, label="bench")
    wall = time.perf_counter() - t0
    failed = [o.error for o in outcomes if not o.ok]
    assert not failed, failed
    return wall


def startup_s(cmd: list[str], repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    print(machine_speed.report(), flush=True)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=6,
                        help="trials of the measured subset (scale-out uses them too)")
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--real", type=int, default=0,
                        help="also run one real campaign of this many trials (e.g. 50)")
    args = parser.parse_args()
    from hsi_model.fan_out import local_cluster

    from hsi_analysis.campaign_trial import CampaignSettings, analyse_campaign_trial
    from hsi_analysis.hsi_programme import ProgrammeOptions

    with tempfile.TemporaryDirectory(prefix="hsi_bench_campaign_") as tmp:
        folder = Path(tmp)
        t_gen = time.perf_counter()
        with Pool(2) as pool:
            bags = pool.map(make_bag, [(folder, i) for i in
                                       range(max(args.trials, args.real, SUBJECTS))])
        print(f"(generated {len(bags)} bags in {time.perf_counter() - t_gen:.0f} s, not timed)",
              flush=True)
        subset = bags[:args.trials]

        # per-trial CPU, serially in this process (the first trial warms imports/kernels)
        per_trial_cpu(subset[0], 100)
        stages = [per_trial_cpu(b, args.samples) for b in subset[:3]]
        mean = {k: float(np.mean([s[k] for s in stages])) for k in stages[0]}
        stage_cpu = mean["read"] + mean["programme"] + mean["calibration"] + mean["mc"]
        print(f"per trial ({mean['data_s']:.0f} s of data, CPU s, mean of {len(stages)}): reading "
              f"+ processing {mean['read']:.2f}, programme {mean['programme']:.2f}, "
              f"calibration share {mean['calibration']:.2f}, Monte Carlo {args.samples} "
              f"amplitude-dependent {mean['mc']:.2f} -> {stage_cpu:.2f} CPU s per trial")
        # the workers' unit of work, in this process, on the trials the scale-out runs
        settings = CampaignSettings(ProgrammeOptions(), True, args.samples, error_models(),
                                    keep_series=False)
        unit = [cpu_of(partial(analyse_campaign_trial, b, settings))[1] for b in subset]
        trial_cpu = float(np.mean(unit))
        print(f"  the whole unit a worker runs (analyse_campaign_trial: the above, the trial "
              f"summary and the Monte Carlo's), mean of the {len(subset)} scale-out trials in "
              f"this process: {trial_cpu:.2f} CPU s (min {min(unit):.2f}, max {max(unit):.2f})")
        print(f"Monte Carlo {args.samples} samples, constant properties: numpy kernel (baseline) "
              f"{mean['mc_numpy']:.2f} s, compiled batch {mean['mc_constant']:.2f} s -> "
              f"{mean['mc_numpy'] / mean['mc_constant']:.1f}x; amplitude dependence costs "
              f"{mean['mc'] / mean['mc_constant']:.2f}x the constant-property batch", flush=True)

        # scale-out 1 -> 2 local workers, warm clusters
        from distributed import Client
        walls, startup, worker_cpu = {}, {}, {}
        for n in (1, 2):
            t0 = time.perf_counter()
            with local_cluster(n) as cluster, Client(cluster) as probe:  # as fan_out's
                timed_campaign(subset[:n], settings, cluster.scheduler_address)  # warm-up
                startup[n] = time.perf_counter() - t0
                before = probe.run(time.process_time)
                load = os.getloadavg()[0]
                walls[n] = timed_campaign(subset, settings, cluster.scheduler_address)
                after = probe.run(time.process_time)
                worker_cpu[n] = sum(after[w] - before[w] for w in after) / len(subset)
                print(f"  {n} worker(s): wall {walls[n]:.1f} s, workers' CPU "
                      f"{worker_cpu[n]:.2f} s per trial, load average {load:.1f} on "
                      f"{os.cpu_count()} cores", flush=True)
        efficiency = walls[1] / (2 * walls[2])
        print(f"scale-out on {len(subset)} trials: 1 worker {walls[1]:.1f} s, 2 workers "
              f"{walls[2]:.1f} s -> speed-up {walls[1] / walls[2]:.2f}, efficiency "
              f"{efficiency:.2f} per worker (target >= 0.8); CPU per trial on the workers "
              f"{worker_cpu[2]:.2f} s vs {trial_cpu:.2f} s in one process "
              f"({100 * (worker_cpu[2] / trial_cpu - 1):+.0f} %: the same trials' cost in a worker "
              "process); "
              f"cluster start + warm-up {startup[1]:.1f} s / {startup[2]:.1f} s, not in the "
              "walls. On a shared machine the wall efficiency also depends on how much of "
              "the second core the neighbours leave (load average above)", flush=True)

        # the client's own work at the end: the campaign calibration fit (bootstrap 100)
        from hsi_analysis.bag_trial import load_trial_bag
        from hsi_analysis.campaign_calibration import calibrate_from_trials, trial_calibration
        from hsi_analysis.hsi_programme import analyze_trial
        parts = []
        for b in bags[:SUBJECTS]:    # one trial of each subject: the fit's cost is per subject
            record = load_trial_bag(b).record
            parts.append(trial_calibration(record, analyze_trial(record), ProgrammeOptions()))
        _, fit_cpu = cpu_of(lambda: calibrate_from_trials(parts))
        n_subjects = len({p.subject_id for p in parts})

        # a measured speed-up above the core count is the shared machine's noise: cap at 1
        used = min(efficiency, 1.0)
        parallel = FULL_TRIALS * trial_cpu / (FULL_CORES * used)
        print(f"projection, {FULL_TRIALS} trials of 40 s on {FULL_CORES} cores: "
              f"{FULL_TRIALS} x {trial_cpu:.2f} CPU s / ({FULL_CORES} x {used:.2f}) = "
              f"{parallel / 60:.1f} min of trials (serial {FULL_TRIALS * trial_cpu / 60:.1f} min) "
              f"+ the client's calibration fit, {fit_cpu:.1f} CPU s here for {n_subjects} "
              f"subjects (once per campaign; grows with subjects, not trials) -> "
              f"{(parallel + fit_cpu) / 60:.1f} min; target < {TARGET_S / 60:.0f} min -> "
              f"{(parallel + fit_cpu) / TARGET_S:.2f} of the budget", flush=True)
        free = FULL_TRIALS * worker_cpu[2] / FULL_CORES + fit_cpu
        print(f"  on {FULL_CORES} free cores (the workers' measured CPU per trial, no "
              f"neighbours): {free / 60:.1f} min -> {free / TARGET_S:.2f} of the budget",
              flush=True)

        bare = startup_s([sys.executable, "-c", "pass"])
        hsi = REPO / "ros_ws" / "install" / "hsi_acquisition" / "lib" / "hsi_acquisition" / "hsi"
        if hsi.exists():
            info = startup_s([str(hsi), "info", str(bags[0])])
            print(f"start-up: python -c pass {bare:.2f} s, hsi info BAG {info:.2f} s (whole "
                  f"process, {info / bare:.1f}x the bare interpreter; target < 0.5 s)",
                  flush=True)

        if args.real:
            real = folder / "real"
            real.mkdir()
            for b in bags[:args.real]:
                b.rename(real / b.name)
            errors = folder / "errors.json"
            import json
            e = error_models()
            errors.write_text(json.dumps({"insole": e.insole.samples.tolist(),
                                          "frequency": e.frequency.samples.tolist(),
                                          "damping": e.damping.samples.tolist()}))
            cmd = [sys.executable, "-m", "hsi_analysis.cli_analyze", "--campaign", str(real),
                   "--no-report", "--quiet", "--monte-carlo", str(args.samples),
                   "--error-models", str(errors)]
            t0 = time.perf_counter()
            res = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.perf_counter() - t0
            print(res.stdout.strip().splitlines()[-1] if res.stdout.strip() else res.stderr[-800:])
            fanned = [line for line in res.stderr.splitlines() if "done in" in line]
            if fanned:  # the trials' part; the rest is start-up and the client's own work
                print(f"  trials fanned out: {fanned[-1].strip()}")
            print(f"real campaign: {args.real} trials by {min(args.real, SUBJECTS)} subjects, "
                  f"hsi analyze --campaign on the local cluster (start-up included): wall "
                  f"{wall:.0f} s = {wall / args.real:.2f} s per trial; {FULL_TRIALS} trials at "
                  f"this rate, every second of it scaled with the trials: "
                  f"{FULL_TRIALS * wall / args.real / 60:.1f} min (target < "
                  f"{TARGET_S / 60:.0f} min -> {FULL_TRIALS * wall / args.real / TARGET_S:.2f} "
                  "of the budget)", flush=True)
            match = re.search(r"done in ([0-9.]+) s", fanned[-1]) if fanned else None
            if match and args.real < FULL_TRIALS:
                fan = float(match.group(1))
                rest = wall - fan
                scaled = fan * FULL_TRIALS / args.real + rest
                print(f"  only the fan-out scaled ({fan:.1f} s x {FULL_TRIALS}/{args.real}) and "
                      f"the rest of the run once as measured ({rest:.1f} s: start-up, the "
                      f"files of every trial, the tables, the calibration fit): "
                      f"{scaled / 60:.1f} min -> {scaled / TARGET_S:.2f} of the budget",
                      flush=True)



if __name__ == "__main__":
    main()
