"""Test peer: publish one SampleBlock every 0.1 s on a topic, and print every 0.5 s how many
subscriptions the topic has ("subscribers N"), until stopped.

    python -m tests.nodes.steady_publisher /hsi/raw/load_cells
"""
import sys
import time

import numpy as np
import rclpy
from rclpy.node import Node

from hsi_acquisition.messages import fill_message, sample_block_fields
from hsi_acquisition.ros.qos import block_qos
from hsi_msgs.msg import SampleBlock


def main() -> int:
    topic = sys.argv[1]
    rclpy.init()
    node = Node("steady_publisher")
    pub = node.create_publisher(SampleBlock, topic, block_qos())
    k = 0
    try:
        while rclpy.ok():
            data = np.full((25, 1), float(k))
            pub.publish(fill_message(SampleBlock(), sample_block_fields(
                "load_cells", ["lc1"], ["N"], data, k * 25, 500.0, "t1")))
            if k % 5 == 0:
                print(f"subscribers {pub.get_subscription_count()}", flush=True)
            k += 1
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
