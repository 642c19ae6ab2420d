"""Spin a node with rclpy's C++ events executor where available.

The default Python executor rebuilds its wait set for every callback; at the hundreds of
block messages per second a live trial brings, that overhead is most of a node's CPU. The
events executor dispatches callbacks from C++ and cuts it several-fold.
"""
from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException


def fast_executor():
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except ImportError:
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()


def spin_node(node) -> None:
    """Spin until Ctrl-C / SIGTERM / shutdown, then destroy the node and shut rclpy down."""
    executor = fast_executor()
    executor.add_node(node)
    try:
        # spin_once in a loop (as the recorder does): rclpy.ok() is checked between calls
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
