"""Test peer: subscribe raw to topics and write what arrives, in arrival order.

Each line: ``topic<TAB>hex of the serialized message``. Exits after ``--expect`` messages
or ``--timeout`` seconds. Prints READY once its subscriptions exist.
"""
import argparse
import sys
import time

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from hsi_acquisition.bag.types import ros_message_class


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--out", required=True)
    p.add_argument("--expect", type=int, required=True)
    p.add_argument("--timeout", type=float, default=60.0)
    p.add_argument("topics", nargs="+", help="topic=pkg/msg/Type")
    args = p.parse_args()
    rclpy.init()
    node = Node("order_subscriber")
    received = []
    for spec in args.topics:
        topic, msgtype = spec.split("=")
        latched = topic == "/hsi/trial/info"
        qos = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                         else DurabilityPolicy.VOLATILE)
        node.create_subscription(ros_message_class(msgtype), topic,
                                 lambda data, t=topic: received.append((t, data)), qos, raw=True)
    print("READY", flush=True)
    deadline = time.monotonic() + args.timeout
    while len(received) < args.expect and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    with open(args.out, "w") as f:
        for topic, data in received:
            f.write(f"{topic}\t{bytes(data).hex()}\n")
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
