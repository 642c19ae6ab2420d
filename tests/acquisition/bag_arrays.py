"""Read a recorded trial bag back into whole-trial arrays (independent of the nodes' code:
plain rosbags decoding + reshaping by the message fields)."""
from collections import defaultdict

import numpy as np
from rosbags.highlevel import AnyReader


def read_trial(bag) -> dict:
    per_topic = defaultdict(list)
    events = []
    with AnyReader([bag]) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.msgtype == "hsi_msgs/msg/TrialEvent":
                events.append((int(msg.event), int(msg.sample_index)))
            elif conn.msgtype == "hsi_msgs/msg/TrialInfo":
                per_topic["info"].append(msg)
            else:
                per_topic[conn.topic].append(msg)
    out = {"events": events, "info": per_topic.pop("info", [None])[0]}
    for topic, msgs in per_topic.items():
        msgs.sort(key=lambda m: getattr(m, "first_index", getattr(m, "heel_strike_index", 0)))
        out[topic] = msgs
    return out


def stack_samples(msgs) -> np.ndarray:
    """SampleBlock list → (n, channels), checking the blocks are contiguous."""
    first = [int(m.first_index) for m in msgs]
    sizes = [int(m.n_samples) for m in msgs]
    assert all(a + n == b for a, n, b in zip(first, sizes, first[1:])), "blocks not contiguous"
    return np.vstack([np.asarray(m.data).reshape(m.n_samples, len(m.channel_names)) for m in msgs])


def concat_field(msgs, field: str) -> np.ndarray:
    return np.concatenate([np.asarray(getattr(m, field), dtype=float) for m in msgs])
