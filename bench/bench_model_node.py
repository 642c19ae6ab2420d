"""Latency of the model node over DDS (prints ratios; not a timed test).

The model node runs as its own process (own ROS_DOMAIN_ID, loopback only); this script
publishes walker-state + GRF blocks of 10 samples at 500 Hz (one pair every 20 ms, real
time) for ~20 s of a walker crossing the Monash bridge, and receives the predictions.
Latency = receive time of a ModelPrediction − publish time of its input block (the GRF
half, sent second). Target: p99 < 20 ms (one block period), every block answered.
Run: source scripts/env.sh && .venv/bin/python bench/bench_model_node.py
"""
import os
import sys
import threading
import time
from pathlib import Path

import machine_speed  # noqa: E402  (bench/, beside this script)

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "tests" / "model")]

import rclpy  # noqa: E402
from hsi_msgs.msg import GrfBlock, ModelPrediction, TrialEvent, TrialInfo, WalkerState  # noqa: E402

from hsi_acquisition import messages as m  # noqa: E402
from hsi_acquisition.ros.qos import block_qos, latched_qos  # noqa: E402
from hsi_acquisition.ros.spin import fast_executor  # noqa: E402
from hsi_acquisition.topics import (MODEL_PREDICTIONS, PROCESSED_GRF, PROCESSED_WALKER,  # noqa: E402
                                    TRIAL_EVENTS, TRIAL_INFO)
from model_node_feeder import to_fields  # noqa: E402
from node_plan import BLOCK, FS_HZ, MASS_KG, PACING_HZ, block, walker_inputs  # noqa: E402
from tests.ros_helpers import INSTALL, ros_env, start, stop  # noqa: E402

DURATION_S, TARGET_P99_S = float(os.environ.get("HSI_BENCH_DURATION_S", "20")), 0.020
N_MODELS = 4


def main() -> None:
    print(machine_speed.report(), flush=True)
    env = ros_env()
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    node_proc = start([str(INSTALL / "hsi_model" / "lib" / "hsi_model" / "model_node"), "--ros-args",
                       "--params-file", str(REPO / "ros_ws/src/hsi_model/config/model_node.yaml")], env)
    rclpy.init()
    node = rclpy.create_node("bench_model_feeder")
    try:
        run(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        stop(node_proc)


def run(node) -> None:
    pw = node.create_publisher(WalkerState, PROCESSED_WALKER, block_qos())
    pg = node.create_publisher(GrfBlock, PROCESSED_GRF, block_qos())
    pi = node.create_publisher(TrialInfo, TRIAL_INFO, latched_qos())
    pe = node.create_publisher(TrialEvent, TRIAL_EVENTS, block_qos())
    sent: dict[int, float] = {}
    lat: list[float] = []
    answered: set[tuple[str, int]] = set()

    def on_pred(msg):
        now = time.perf_counter()
        lat.append(now - sent[int(msg.first_index)])
        answered.add((msg.model, int(msg.first_index)))

    node.create_subscription(ModelPrediction, MODEL_PREDICTIONS, on_pred, block_qos())
    deadline = time.monotonic() + 60
    while not (pw.get_subscription_count() and pg.get_subscription_count() and pe.get_subscription_count()
               and node.count_publishers(MODEL_PREDICTIONS)):
        rclpy.spin_once(node, timeout_sec=0.05)
        assert time.monotonic() < deadline, "model node not matched within 60 s"
    time.sleep(1.0)
    pi.publish(m.fill_message(TrialInfo(), dict(trial_id="bench", subject_mass_kg=MASS_KG, bridge_preset="monash",
                                                target_pacing_hz=PACING_HZ, sample_rate_hz=FS_HZ)))
    pe.publish(m.fill_message(TrialEvent(), dict(trial_id="bench", event=TrialEvent.START, sample_index=0)))
    # Predictions are received by the C++ events executor on its own thread, the one
    # the nodes use: with rclpy's default executor here, waking this feeder for each of
    # the 4 predictions of a block cost more than the model node itself on a slow machine.
    executor = fast_executor()
    executor.add_node(node)
    stop = threading.Event()

    def receive():
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    receiver = threading.Thread(target=receive, daemon=True)
    receiver.start()
    time.sleep(0.5)
    n = int(DURATION_S * FS_HZ)
    x, g, p = walker_inputs(n + BLOCK)
    x = np.where(np.isfinite(x), x, np.nan)
    period = BLOCK / FS_HZ
    t0 = time.perf_counter()
    for k, s in enumerate(range(0, n, BLOCK)):
        (_, w), (_, f) = block(s, x, g, p, "bench")
        pw.publish(m.fill_message(WalkerState(), to_fields("walker", w)))
        sent[s] = time.perf_counter()
        pg.publish(m.fill_message(GrfBlock(), to_fields("grf", f)))
        next_t = t0 + (k + 1) * period
        if (left := next_t - time.perf_counter()) > 0:
            time.sleep(left)
    end = time.monotonic() + 3.0
    while time.monotonic() < end and len(answered) < N_MODELS * len(sent):
        time.sleep(0.02)
    stop.set()
    receiver.join()
    executor.shutdown()
    lat_ms = 1e3 * np.asarray(lat)
    p50, p99 = np.percentile(lat_ms, [50, 99])
    print(f"model node over DDS, {len(sent)} blocks of {BLOCK} samples at {FS_HZ:.0f} Hz ({DURATION_S:.0f} s), "
          f"{N_MODELS} models: {len(answered)}/{N_MODELS * len(sent)} predictions answered")
    print(f"latency p50 {p50:.2f} ms, p99 {p99:.2f} ms, max {lat_ms.max():.2f} ms; "
          f"target p99 < {1e3 * TARGET_P99_S:.0f} ms: ratio target/p99 = {1e3 * TARGET_P99_S / p99:.1f}x")


if __name__ == "__main__":
    main()
