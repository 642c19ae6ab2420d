"""Shared set-ups of the hsi_model tests: the thesis 2.5 example (50 m, 2 Hz, 500 kg/m)."""
import numpy as np

from hsi_model import (FEBridge, ModalBridge, PedestrianParams, WalkerBlock,
                       fourier_walking_force, make_model)

SPAN_M, F1_HZ, MASS_KG_M, XI = 50.0, 2.0, 500.0, 0.005
WALKER = PedestrianParams(mass_kg=73.85, frequency_hz=2.2, damping_ratio=0.3)
SPEED_M_S, PACING_HZ = 1.25, 2.0


def modal_example(n_modes=10):
    return ModalBridge.simply_supported(SPAN_M, MASS_KG_M, F1_HZ, n_modes, XI)


def fe_example(n_elements=10):
    return FEBridge.from_frequency(SPAN_M, MASS_KG_M, F1_HZ, n_elements=n_elements,
                                   damping_ratio=XI, rayleigh_modes=(1, 3))


def crossing(fs_hz, duration_factor=1.1):
    """Single walker crossing at 1.25 m/s, Young DLFs, pacing 2 Hz (thesis 2.5.3)."""
    t = np.arange(0.0, duration_factor * SPAN_M / SPEED_M_S, 1.0 / fs_hz)
    x = SPEED_M_S * t
    x[x > SPAN_M] = np.nan
    g = fourier_walking_force(t, WALKER.weight_n, PACING_HZ, "young")
    return t, g[:, None], x[:, None]


def run(kind, bridge, fs_hz, g, x, points=(SPAN_M / 2,), **opts):
    model = make_model(kind, bridge, list(points), fs_hz, [WALKER], **opts)
    return model.step(WalkerBlock(0, fs_hz, g, x))
