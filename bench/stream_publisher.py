"""Bench peer: publish a 500 Hz, 6-device trial stream (pre-serialized) as fast as possible.

Devices: load cells (4 ch), force plate (6), accelerometers (2), trigger (1) as SampleBlocks
and two insoles of 960 sensels as InsoleFrameBlocks, ``--block`` samples per message. Bytes
are serialized once up front, so the publisher is not the bottleneck; every 2400 messages (400 per topic, within the depth) it
waits for acknowledgements so a reliable subscriber loses nothing.
"""
import argparse
import sys
import time

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.serialization import serialize_message

from hsi_acquisition.ros.qos import block_qos
from hsi_msgs.msg import InsoleFrameBlock, SampleBlock

DEVICES = {"load_cells": 4, "force_plate": 6, "accelerometers": 2, "trigger": 1}


def trial_stream(seconds: float, fs: float = 500.0, block: int = 10):
    """Yield (topic, msg class, serialized bytes) for a whole trial, in time order."""
    rng = np.random.default_rng(1)
    n_blocks = int(seconds * fs / block)
    for b in range(n_blocks):
        for dev, nch in DEVICES.items():
            m = SampleBlock(device=dev, trial_id="bench", first_index=b * block,
                            sample_rate_hz=fs, channel_names=[f"c{k}" for k in range(nch)],
                            units=["N"] * nch, n_samples=block,
                            data=rng.normal(size=block * nch).tolist())
            yield f"/hsi/raw/{dev}", SampleBlock, serialize_message(m)
        for foot in ("left", "right"):
            m = InsoleFrameBlock(foot=foot, trial_id="bench", first_index=b * block,
                                 frame_rate_hz=fs, rows=60, cols=16, n_frames=block,
                                 sensel_area_m2=2.6e-5, saturation_raw=255,
                                 data=rng.integers(0, 256, block * 960, dtype=np.uint8).tobytes())
            yield f"/hsi/raw/insole_{foot}", InsoleFrameBlock, serialize_message(m)


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--seconds", type=float, default=40.0)
    p.add_argument("--block", type=int, default=10)
    args = p.parse_args()
    msgs = list(trial_stream(args.seconds, block=args.block))
    rclpy.init()
    node = Node("bench_stream_publisher")
    pubs = {}
    for topic, cls, _ in msgs[:6]:
        pubs[topic] = node.create_publisher(cls, topic, block_qos())
    while any(p.get_subscription_count() < 1 for p in pubs.values()):
        time.sleep(0.05)
    time.sleep(0.5)
    t0 = time.perf_counter()
    for k, (topic, _, data) in enumerate(msgs, 1):
        pubs[topic].publish(data)
        if k % 2400 == 0:
            for pub in pubs.values():
                pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
    for pub in pubs.values():
        pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
    dt = time.perf_counter() - t0
    print(f"PUBLISHED {len(msgs)} {sum(len(d) for _, _, d in msgs)} {dt:.3f}", flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
