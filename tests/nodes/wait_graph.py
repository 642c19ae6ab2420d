"""Test helper: wait until topics have at least the given publishers and subscribers.

    python -m tests.nodes.wait_graph /hsi/processed/grf=1:2 /hsi/model/predictions=1:1

Exits 0 when every condition holds (then waits `--settle` s more for the matching to
complete between the other processes), 1 on timeout.
"""
import argparse
import sys
import time

import rclpy
from rclpy.node import Node


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("conditions", nargs="+", help="TOPIC=PUBLISHERS:SUBSCRIBERS")
    p.add_argument("--timeout", type=float, default=60.0)
    p.add_argument("--settle", type=float, default=1.0)
    args = p.parse_args()
    wanted = []
    for c in args.conditions:
        topic, counts = c.split("=")
        pubs, subs = (int(v) for v in counts.split(":"))
        wanted.append((topic, pubs, subs))
    rclpy.init()
    node = Node("wait_graph")
    deadline = time.monotonic() + args.timeout
    try:
        while time.monotonic() < deadline:
            if all(node.count_publishers(t) >= np_ and node.count_subscribers(t) >= ns
                   for t, np_, ns in wanted):
                time.sleep(args.settle)
                return 0
            time.sleep(0.1)
        state = {t: (node.count_publishers(t), node.count_subscribers(t)) for t, _, _ in wanted}
        print(f"wait_graph: timed out; (publishers, subscribers) = {state}", flush=True)
        return 1
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
