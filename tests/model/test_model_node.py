"""The model node as a real process over DDS, fed by a real publisher process.

Its predictions must equal an offline ModelBank run on the same inputs (to round-off),
every block must be answered, and bad input (no trial info, NaN force, bad lengths, gap,
out-of-order block, zero rate, unknown preset) must give warnings on /hsi/diagnostics
while later good blocks are still answered.
"""
import json
from pathlib import Path

import numpy as np
import pytest

import node_plan as plan
from hsi_model.model_bank import DEFAULT_MODELS, ModelBank, ModelBankConfig
from tests.ros_helpers import INSTALL, REPO, python_module, ros_env, start, stop, workspace_built

pytestmark = pytest.mark.skipif(not workspace_built(), reason="ROS workspace not built")

NODE = INSTALL / "hsi_model" / "lib" / "hsi_model" / "model_node"
PARAMS = REPO / "ros_ws" / "src" / "hsi_model" / "config" / "model_node.yaml"
FEEDER = Path(__file__).with_name("model_node_feeder.py")


def run_node_with(plan_name, tmp_path):
    env = ros_env()
    env["PYTHONPATH"] = f"{FEEDER.parent}:{env.get('PYTHONPATH', '')}"
    node_log = tmp_path / "node.log"
    node = start([str(NODE), "--ros-args", "--params-file", str(PARAMS)], env, node_log)
    out = tmp_path / f"{plan_name}.npz"
    try:
        feeder = start(python_module("model_node_feeder", plan_name, str(out)), env, tmp_path / "feeder.log")
        rc = feeder.wait(timeout=240)
        assert rc == 0, (tmp_path / "feeder.log").read_text()
        assert node.poll() is None, f"model node died:\n{node_log.read_text()[-3000:]}"
    finally:
        stop(node)
    data = np.load(out)
    meta = json.loads(str(data["meta"]))
    preds = {(p["trial_id"], p["model"], p["first_index"]): (data[f"p{k}_acc"], data[f"p{k}_disp"], p)
             for k, p in enumerate(meta)}
    return preds, json.loads(str(data["systems"])), json.loads(str(data["diags"])), node_log


def offline(trial, first_indices, n_samples=4000):
    """ModelBank run by hand on the same masked inputs (positive up)."""
    x, g, p = plan.walker_inputs(max(n_samples, max(first_indices) + plan.BLOCK))
    bank = ModelBank(ModelBankConfig("monash", plan.MASS_KG, target_pacing_hz=plan.PACING_HZ))
    out = {}
    for s in first_indices:
        sl = slice(s, s + plan.BLOCK)
        force = np.where(np.isfinite(g[sl]), g[sl], np.nan)
        res = bank.step_predictions(s, plan.FS_HZ, force, x[sl], p[s])
        for name, pred in res.items():
            out[(trial, name, s)] = pred
    return out


def assert_equal_to_offline(preds, ref):
    worst = 0.0
    for key, want in ref.items():
        assert key in preds, f"no prediction for {key}"
        acc, disp, _ = preds[key]
        scale = max(1e-3, np.max(np.abs(want.acceleration_m_s2)))
        worst = max(worst, np.max(np.abs(acc - want.acceleration_m_s2)) / scale)
        np.testing.assert_allclose(acc, want.acceleration_m_s2, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(disp, want.displacement_m, rtol=0,
                                   atol=1e-12 * max(1e-9, np.max(np.abs(want.displacement_m))))
    return worst


def test_node_predictions_equal_offline_bank_every_block(tmp_path):
    preds, systems, diags, _ = run_node_with("good", tmp_path)
    n = int(8.0 * plan.FS_HZ)
    firsts = list(range(0, n, plan.BLOCK))
    ref = offline("good", firsts, n)
    names = [s.name for s in DEFAULT_MODELS]
    assert len(preds) == len(firsts) * len(names)           # one per model per block, no more
    worst = assert_equal_to_offline(preds, ref)
    print(f"{len(preds)} predictions, worst relative difference to offline {worst:.1e}")
    acc, _, meta = preds[("good", "MF_measured", 2000)]
    assert meta["fs"] == plan.FS_HZ and meta["x"] == pytest.approx(4.35)
    assert meta["stamp"] == pytest.approx(2000 / plan.FS_HZ)   # data time, not wall time
    assert meta["force_source"] == "measured_bs"
    # The walker is on the deck: a real response, not zeros.
    assert np.max(np.abs(preds[("good", "MSMD_calibrated", 2000)][0])) > 1e-3
    msmd = [s for s in systems if s["model"] == "MSMD_calibrated"]
    # tracked every 0.1 s of data time (model_node.yaml tracking_interval_s), at block ends
    every = int(round(0.1 * plan.FS_HZ))
    assert len(msmd) == n // every
    gaps = np.diff([s["sample_index"] for s in msmd])
    assert np.all(gaps == every)
    mid = min(msmd, key=lambda s: abs(s["sample_index"] / plan.FS_HZ - (0.5 + 4.35 / 1.2)))
    # Off the deck: the bare bridge. At mid-span the calibrated body (f_p = f_1/3, α < 1) sits
    # below the bridge mode, which it pushes up in frequency and damps (thesis 2.5.2, 7.5).
    assert msmd[0]["f"] == pytest.approx(5.57, rel=1e-9) and msmd[0]["xi"] == pytest.approx(0.006, rel=1e-6)
    assert mid["f"] > 5.57 and mid["xi"] > 0.006
    assert not any("dropped" in d for d in diags)


def test_node_survives_bad_input_and_answers_later_blocks(tmp_path):
    preds, _, diags, node_log = run_node_with("bad", tmp_path)
    text = "\n".join(diags)
    for expected in ("no trial info yet", "non-finite bridge_force_n", "block 510 dropped",
                     "gap of 90 samples", "block 300 dropped: out of order", "not a positive rate",
                     "'atlantis' is unknown"):
        assert expected in text, f"no diagnostic containing {expected!r}:\n{text}"
    # Before any trial info: answered with the default preset/mass.
    assert ("", "MF_measured", 40) in preds
    # Trial "bad": good blocks match the offline bank; the NaN block is answered (no force)
    # and the block after the gap is answered.
    assert_equal_to_offline(preds, offline("bad", list(range(0, 500, plan.BLOCK))))
    assert ("bad", "MF_code", 500) in preds and ("bad", "MSMD_calibrated", 600) in preds
    # Dropped blocks get no answer (the repeated block 300 was answered once, above: a second
    # answer would have replaced it and failed the offline comparison).
    for bad_index in (510, 610):
        assert all(("bad", name, bad_index) not in preds for name in ("MF_code", "EMF"))
    # After the unknown preset (fallback monash) and START: every block answered, equal offline.
    worst = assert_equal_to_offline(preds, offline("after", list(range(0, 1500, plan.BLOCK))))
    print(f"{len(diags)} diagnostics; after-restart worst relative difference {worst:.1e}")
    assert "Traceback" not in node_log.read_text()
