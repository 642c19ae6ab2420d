"""Block-by-block stepping equals one offline run, to round-off, for every model."""
import numpy as np
import pytest

from hsi_model import WalkerBlock, make_model
from hsi_model.amplitude_dependent import AmplitudeDependence, CycleByCycleModalModel
from hsi_model.model_bank import ModelBank, ModelBankConfig

from helpers import SPAN_M, WALKER, crossing, fe_example, modal_example

FS = 50.0
CASES = [("MF", "modal", {}), ("MF", "fe", {}), ("MM", "modal", {}), ("MM", "fe", {"coriolis": False}),
         ("MSMD", "modal", {}), ("MSMD", "fe", {"method": "newmark"}),
         ("EMF", "modal", {"pacing_hz": 2.0}), ("EMF", "fe", {"equivalent_damping": 0.008})]


def split_run(model, g, x, sizes):
    parts, start = [], 0
    for n in sizes:
        parts.append(model.step(WalkerBlock(start, FS, g[start:start + n], x[start:start + n])))
        start += n
    return parts


@pytest.mark.parametrize("kind,bridge,opts", CASES)
def test_streaming_equals_offline(kind, bridge, opts):
    _, g, x = crossing(FS)
    br = modal_example(5) if bridge == "modal" else fe_example(8)
    offline = make_model(kind, br, [SPAN_M / 2, SPAN_M / 4], FS, [WALKER], **opts).step(WalkerBlock(0, FS, g, x))
    rng = np.random.default_rng(1)
    sizes = list(rng.integers(1, 60, size=200))
    sizes = [s for s in np.cumsum(sizes) if s < g.shape[0]]
    sizes = np.diff(np.concatenate([[0], sizes, [g.shape[0]]])).astype(int)
    parts = split_run(make_model(kind, br, [SPAN_M / 2, SPAN_M / 4], FS, [WALKER], **opts), g, x, sizes)
    for field in ("displacement_m", "velocity_m_s", "acceleration_m_s2", "contact_force_n"):
        streamed = np.concatenate([getattr(p, field) for p in parts])
        ref = getattr(offline, field)
        err = np.max(np.abs(streamed - ref)) / np.max(np.abs(ref))
        assert err < 1e-10, f"{field}: relative difference {err:.2e}"
    print(f"{kind}/{bridge}: {len(sizes)} blocks, streamed == offline")


def test_cycle_by_cycle_streaming_equals_offline():
    _, g, x = crossing(FS)
    dep = AmplitudeDependence(np.array([0.0, 0.5, 2.0]), np.array([0.004, 0.006, 0.01]), np.array([2.0, 1.99, 1.97]))
    make = lambda: CycleByCycleModalModel("cbc", modal_example(1), [SPAN_M / 2], FS, dep)
    ref = make().step(WalkerBlock(0, FS, g, x)).acceleration_m_s2
    parts = split_run(make(), g, x, [37] * (g.shape[0] // 37) + [g.shape[0] % 37])
    assert np.max(np.abs(np.concatenate([p.acceleration_m_s2 for p in parts]) - ref)) < 1e-10 * np.max(np.abs(ref))


def test_model_bank_streaming_equals_offline():
    fs = 200.0
    t = np.arange(0, 6.0, 1 / fs)
    x = np.where((t > 0.5) & (t < 0.5 + 8.7 / 1.2), 1.2 * (t - 0.5), np.nan)
    g = np.where(np.isfinite(x), 750 * (1 + 0.4 * np.cos(2 * np.pi * 1.87 * t)), np.nan)
    ref = ModelBank(ModelBankConfig("monash", 76.0)).step(0, fs, g, x, 1.87)
    bank = ModelBank(ModelBankConfig("monash", 76.0))
    got = {k: [] for k in ref}
    for s in range(0, t.size, 25):
        out = bank.step(s, fs, g[s:s + 25], x[s:s + 25], 1.87)
        for k in out:
            got[k].append(out[k])
    for k in ref:
        assert np.max(np.abs(np.concatenate(got[k]) - ref[k])) < 1e-10 * np.max(np.abs(ref[k])), k
