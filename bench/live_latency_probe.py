"""Bench peer: timestamps, on one clock, the arrival of raw blocks, model predictions and
comparison updates, by sample index. Writes a JSON of arrival times at exit."""
import argparse
import json
import time

import rclpy
from rclpy.node import Node

from hsi_acquisition.ros.qos import block_qos
from hsi_msgs.msg import ComparisonMetrics, ModelPrediction, SampleBlock


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--out", required=True)
    p.add_argument("--duration", type=float, default=60.0)
    args = p.parse_args()
    rclpy.init()
    node = Node("latency_probe")
    raw, pred, cmp_ = {}, {}, []
    node.create_subscription(SampleBlock, "/hsi/raw/load_cells",
                             lambda m: raw.setdefault(int(m.first_index), time.monotonic()), block_qos())
    node.create_subscription(ModelPrediction, "/hsi/model/predictions",
                             lambda m: pred.setdefault(f"{m.model}:{m.first_index}", (
                                 time.monotonic(), int(m.first_index) + len(m.acceleration_m_s2) - 1)),
                             block_qos())
    node.create_subscription(ComparisonMetrics, "/hsi/live/comparison",
                             lambda m: cmp_.append((m.model, int(m.sample_index), time.monotonic())),
                             block_qos())
    print("READY", flush=True)
    t_end = time.monotonic() + args.duration
    while time.monotonic() < t_end:
        rclpy.spin_once(node, timeout_sec=0.05)
    with open(args.out, "w") as f:
        json.dump({"raw": raw, "pred": pred, "cmp": cmp_}, f)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
