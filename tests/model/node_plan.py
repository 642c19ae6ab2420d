"""Input streams fed to the model node by model_node_feeder.py (shared with the test).

A walker crossing the Monash span at 1.2 m/s with a harmonic force (pacing 1.87 Hz, the
3rd harmonic near f_1 = 5.57 Hz), 500 Hz, 10-sample blocks. The pacing is NaN for the first
second (the node must use the trial's target pacing meanwhile).
"""
import numpy as np

FS_HZ, BLOCK, MASS_KG, PACING_HZ = 500.0, 10, 76.0, 1.87


def walker_inputs(n_samples):
    t = np.arange(n_samples) / FS_HZ
    x = np.where((t > 0.5) & (t < 0.5 + 8.7 / 1.2), 1.2 * (t - 0.5), np.nan)
    g = np.where(np.isfinite(x), MASS_KG * 9.81 * (1 + 0.4 * np.cos(2 * np.pi * PACING_HZ * t)), 0.0)
    pacing = np.where(t < 1.0, np.nan, PACING_HZ)
    return x, g, pacing


def block(first, x, g, pacing, trial="t1", **bad):
    """One walker + grf pair (dicts of message fields); `bad` overrides fields."""
    sl = slice(first, first + BLOCK)
    w = dict(first_index=first, sample_rate_hz=FS_HZ, x_m=x[sl], on_bridge=np.isfinite(x[sl]),
             valid=np.isfinite(x[sl]), pacing_hz=float(pacing[first]), trial_id=trial)
    f = dict(first_index=first, sample_rate_hz=FS_HZ, bridge_force_n=g[sl],
             bridge_force_valid=np.ones(BLOCK, bool), trial_id=trial)
    for key, value in bad.items():
        target = w if key.startswith("w_") else f
        target[key[2:]] = value
    return [("walker", w), ("grf", f)]


def info(trial, preset="monash"):
    return [("info", dict(trial_id=trial, subject_mass_kg=MASS_KG, bridge_preset=preset,
                          target_pacing_hz=PACING_HZ, sample_rate_hz=FS_HZ)), ("start", dict(trial_id=trial))]


def good_plan(seconds=8.0):
    n = int(seconds * FS_HZ)
    x, g, p = walker_inputs(n)
    items = info("good")
    for s in range(0, n, BLOCK):
        items += block(s, x, g, p, "good")
    return items


def bad_plan():
    x, g, p = walker_inputs(4000)
    items = []
    for s in range(0, 50, BLOCK):                       # before any trial info
        items += block(s, x, g, p, "")
    items += info("bad")
    for s in range(0, 500, BLOCK):
        items += block(s, x, g, p, "bad")
    items += block(500, x, g, p, "bad", g_bridge_force_n=np.full(BLOCK, np.nan))   # NaN, flagged valid
    items += block(510, x, g, p, "bad", w_x_m=np.zeros(3))                           # bad lengths
    items += block(600, x, g, p, "bad")                                               # gap 520..599
    items += block(300, x, g, p, "bad")                                               # out of order
    items += block(610, x, g, p, "bad", w_sample_rate_hz=0.0, g_sample_rate_hz=0.0)  # no rate
    items += info("after", preset="atlantis")                                         # unknown preset
    for s in range(0, 1500, BLOCK):
        items += block(s, x, g, p, "after")
    return items


PLANS = {"good": good_plan, "bad": bad_plan}
