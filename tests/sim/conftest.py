"""Shared simulated trials for the sim tests (each takes about a second to generate)."""
import dataclasses

import pytest

from hsi_acquisition.sim import NoiseConfig, SimConfig, SimulatedTrial, record_trial

QUIET = NoiseConfig(load_cell_n=0.0, force_plate_n=0.0, force_plate_nm=0.0, accelerometer_m_s2=0.0,
                    trigger_v=0.0, torsion_ratio=0.0)


def quiet_config(**sections) -> SimConfig:
    """Monash preset without measurement noise, sections overridden by keyword."""
    return dataclasses.replace(SimConfig(noise=QUIET), **sections)


@pytest.fixture(scope="session")
def quiet_msmd():
    """Noise-free resonant Monash trial, calibrated MSMD walker (thesis 7.5)."""
    trial = SimulatedTrial(quiet_config(), seed=3)
    return trial, record_trial(trial)


@pytest.fixture(scope="session")
def quiet_mf():
    """The same walk with HSI off (plain moving force)."""
    cfg = quiet_config(interaction=dataclasses.replace(SimConfig().interaction, hsi=False))
    trial = SimulatedTrial(cfg, seed=3)
    return trial, record_trial(trial)


@pytest.fixture(scope="session")
def noisy_trial():
    """Default configuration (noise on), seed 5."""
    trial = SimulatedTrial(SimConfig(), seed=5)
    return trial, record_trial(trial)
