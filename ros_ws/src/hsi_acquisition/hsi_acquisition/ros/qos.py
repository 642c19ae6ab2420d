"""QoS of HSI Lab topics (SPEC §8): sensor blocks RELIABLE with seconds of keep-last depth,
trial info TRANSIENT_LOCAL so late joiners (recorder, model node) still get it."""
from __future__ import annotations

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)

from ..topics import TRIAL_INFO

# 50 s of 10-sample blocks at 500 Hz: a stalled subscriber loses nothing for a while.
BLOCK_DEPTH = 2500


def block_qos(depth: int = BLOCK_DEPTH) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def latched_qos(depth: int = 10) -> QoSProfile:
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def qos_for_topic(topic: str) -> QoSProfile:
    return latched_qos() if topic == TRIAL_INFO else block_qos()


def matching_subscription_qos(publisher_infos, depth: int = BLOCK_DEPTH) -> QoSProfile:
    """A subscription QoS every discovered publisher is compatible with.

    Reliable only if every publisher is reliable (a reliable reader hears nothing from a
    best-effort writer); transient-local only if every publisher offers it.
    """
    infos = list(publisher_infos)
    reliable = bool(infos) and all(
        i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    latched = bool(infos) and all(
        i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
