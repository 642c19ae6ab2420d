"""Test publisher process: feeds a node_plan to the model node over DDS and records what
comes back (predictions, system properties, diagnostics) into an .npz file.

usage: python model_node_feeder.py PLAN OUT.npz [block_period_s]
"""
import json
import sys
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from hsi_msgs.msg import GrfBlock, ModelPrediction, SystemProperties, TrialEvent, TrialInfo, WalkerState

from hsi_acquisition import messages as m
from hsi_acquisition.ros.qos import block_qos, latched_qos
from hsi_acquisition.topics import (DIAGNOSTICS, MODEL_PREDICTIONS, MODEL_SYSTEM, PROCESSED_GRF,
                                    PROCESSED_WALKER, TRIAL_EVENTS, TRIAL_INFO)
from node_plan import PLANS


def to_fields(kind, f):
    f = dict(f)
    for key in ("x_m", "bridge_force_n"):
        if key in f:
            f[key] = m.f64(f[key])
    for key in ("on_bridge", "valid", "bridge_force_valid"):
        if key in f:
            f[key] = m.bools(f[key])
    if kind in ("walker", "grf"):
        f["header"] = {"stamp": m.data_stamp(f["first_index"], f["sample_rate_hz"] or 1.0)}
    return f


def _spin_for(node, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.02)


def main():
    plan, out_path = sys.argv[1], sys.argv[2]
    period = float(sys.argv[3]) if len(sys.argv) > 3 else 0.005
    rclpy.init()
    node = rclpy.create_node("model_feeder")
    pubs = {"walker": (node.create_publisher(WalkerState, PROCESSED_WALKER, block_qos()), WalkerState),
            "grf": (node.create_publisher(GrfBlock, PROCESSED_GRF, block_qos()), GrfBlock),
            "info": (node.create_publisher(TrialInfo, TRIAL_INFO, latched_qos()), TrialInfo),
            "start": (node.create_publisher(TrialEvent, TRIAL_EVENTS, block_qos()), TrialEvent)}
    preds, systems, diags = [], [], []
    node.create_subscription(ModelPrediction, MODEL_PREDICTIONS, preds.append, block_qos())
    node.create_subscription(SystemProperties, MODEL_SYSTEM, systems.append, block_qos())
    # Deep enough that no early warning is pushed out while this feeder is busy sending.
    node.create_subscription(DiagnosticArray, DIAGNOSTICS, lambda msg: diags.extend(s.message for s in msg.status), 1000)
    deadline = time.monotonic() + 60
    ready = lambda: all(p.get_subscription_count() > 0 for p, _ in pubs.values()) and \
        node.count_publishers(MODEL_PREDICTIONS) > 0 and node.count_publishers(DIAGNOSTICS) > 0
    while not ready():
        rclpy.spin_once(node, timeout_sec=0.05)
        assert time.monotonic() < deadline, "model node not matched within 60 s"
    time.sleep(1.0)                     # let the reverse direction (node's publishers → us) match too
    sent = 0
    for kind, fields in PLANS[plan]():
        pub, cls = pubs[kind]
        if kind in ("info", "start"):
            # Topics are not ordered with each other: let the node finish the blocks before.
            _spin_for(node, 0.5)
        if kind == "start":
            fields = dict(fields, event=TrialEvent.START, sample_index=0)
        pub.publish(m.fill_message(cls(), to_fields(kind, fields)))
        sent += kind == "grf"
        if kind in ("info", "start"):
            # Trial info and events travel on other topics: let them land before the blocks.
            _spin_for(node, 0.3)
        elif kind == "grf":
            _spin_for(node, period)     # every callback that is ready, not just one
    quiet_until = time.monotonic() + 3.0
    last = len(preds)
    while time.monotonic() < quiet_until:
        rclpy.spin_once(node, timeout_sec=0.05)
        if len(preds) != last:
            last, quiet_until = len(preds), time.monotonic() + 3.0
    out = {}
    for k, p in enumerate(preds):
        out[f"p{k}_acc"] = np.asarray(p.acceleration_m_s2)
        out[f"p{k}_disp"] = np.asarray(p.displacement_m)
    meta = [dict(model=p.model, first_index=int(p.first_index), trial_id=p.trial_id, fs=p.sample_rate_hz,
                 x=p.output_x_m, force_source=p.force_source,
                 stamp=p.header.stamp.sec + 1e-9 * p.header.stamp.nanosec) for p in preds]
    sysmeta = [dict(model=s.model, sample_index=int(s.sample_index), f=s.frequency_hz, xi=s.damping_ratio)
               for s in systems]
    np.savez(out_path, meta=json.dumps(meta), systems=json.dumps(sysmeta), diags=json.dumps(diags), **out)
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
