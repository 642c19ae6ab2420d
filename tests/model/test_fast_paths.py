"""The fast implicit solvers equal the reference per-sample solve (same discrete equations)."""
import numpy as np
import pytest

from helpers import WALKER, crossing, fe_example, modal_example
from hsi_model import WalkerBlock, make_model
from hsi_model.crowds import deterministic_crowd

FS = 200.0


def _stream(model, g, x, block=17):
    outs = [model.step(WalkerBlock(s, FS, g[s:s + block], x[s:s + block])) for s in range(0, g.shape[0], block)]
    return (np.vstack([o.acceleration_m_s2 for o in outs]), np.vstack([o.displacement_m for o in outs]),
            np.vstack([o.contact_force_n for o in outs]))


def _assert_same(fast, ref):
    for a, b in zip(fast, ref):
        scale = np.max(np.abs(b))
        assert scale > 0
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("kind", ["MF", "MSMD", "MM", "EMF"])
@pytest.mark.parametrize("formulation", ["modal", "fe"])
def test_compiled_equals_numpy_reference_single_walker(kind, formulation):
    _, g, x = crossing(FS, 1.1)
    g = g.copy()
    g[1000:1030] = np.nan       # no usable force: the walker counts as off the deck
    bridge = modal_example(6) if formulation == "modal" else fe_example(6)
    opts = {"pacing_hz": 2.0} if kind == "EMF" else {}
    peds = None if kind == "MF" else [WALKER]
    ref = _stream(make_model(kind, bridge, [25.0], FS, peds, solver="general", **opts), g, x)
    fast_model = make_model(kind, bridge, [25.0], FS, peds, **opts)
    assert fast_model.solver == "compiled"
    _assert_same(_stream(fast_model, g, x), ref)


def test_compiled_equals_numpy_reference_several_walkers():
    """Three walkers: the compiled kernel's n_s × n_s elimination against numpy's inverse."""
    crowd = deterministic_crowd(3, WALKER, 1.25)
    t = np.arange(0.0, 30.0, 1 / FS)
    g, x = crowd.forces(t), crowd.positions(t, 50.0)
    assert np.max(np.sum(np.isfinite(x), axis=1)) == 3
    for kind in ("MM", "MSMD"):
        ref = _stream(make_model(kind, modal_example(4), [25.0], FS, crowd.pedestrians, solver="general"), g, x)
        fast = _stream(make_model(kind, modal_example(4), [25.0], FS, crowd.pedestrians, solver="compiled"), g, x)
        _assert_same(fast, ref)


def test_bridge_dof_msmd_equals_general_crowd_on_fe_bridge():
    crowd = deterministic_crowd(12, WALKER, 1.25)
    t = np.arange(5.0, 25.0, 1 / FS)
    g, x = crowd.forces(t), crowd.positions(t, 50.0)
    assert np.sum(np.isfinite(x[-1])) > 3          # several walkers on the deck at once
    fe = fe_example(8)
    ref = _stream(make_model("MSMD", fe, [12.5, 25.0], FS, crowd.pedestrians, solver="general"), g, x)
    fast_model = make_model("MSMD", fe, [12.5, 25.0], FS, crowd.pedestrians, solver="bridge_dof")
    _assert_same(_stream(fast_model, g, x), ref)
    auto = make_model("MSMD", fe, [12.5, 25.0], FS, crowd.pedestrians)
    assert auto.solver == "bridge_dof"


@pytest.mark.parametrize("formulation", ["modal", "fe"])
def test_bridge_dof_msmd_woodbury_form_more_walkers_than_bridge_dofs(formulation):
    """More walkers on the deck than bridge DOFs: the n_b × n_b (Woodbury) solve is used."""
    crowd = deterministic_crowd(30, WALKER, 1.25)
    t = np.arange(10.0, 30.0, 1 / FS)
    g, x = crowd.forces(t), crowd.positions(t, 50.0)
    bridge = modal_example(3) if formulation == "modal" else fe_example(2)
    assert np.max(np.sum(np.isfinite(x), axis=1)) > bridge.n_dof
    ref = _stream(make_model("MSMD", bridge, [12.5, 25.0], FS, crowd.pedestrians, solver="general"), g, x)
    fast = _stream(make_model("MSMD", bridge, [12.5, 25.0], FS, crowd.pedestrians, solver="bridge_dof"), g, x)
    _assert_same(fast, ref)
