"""Bench: recorder throughput and replay speed (issue 2). Prints ratios; not a timed test.

1. Recorder: a 40-s, 500 Hz, 6-device trial stream (2 insoles of 960 sensels) published as
   fast as possible over DDS into `hsi record`; sustained messages/s and MB/s over the
   recorder's own receive timestamps, loss = published - recorded. Baseline: the plain
   rosbags Writer (same MCAP + zstd settings) fed the same bytes in-process.
   Target: ratio >= 0.5, zero loss.
2. Replay as fast as possible of that trial bag into a subscriber: x real time, zero loss.
   Target >= 20x.

Run: source scripts/env.sh && python bench/bench_bag.py
"""
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import machine_speed  # noqa: E402  (bench/, beside this script)

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

SECONDS = 40.0


def env():
    e = dict(os.environ)
    e["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    e["ROS_DOMAIN_ID"] = str(random.randrange(150, 230))
    return e


def plain_writer_rate(msgs, out: Path) -> tuple[float, float]:
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    from hsi_acquisition.bag.types import project_typestore
    store = project_typestore()
    t0 = time.perf_counter()
    w = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    w.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    w.open()
    conns = {}
    for k, (topic, cls, data) in enumerate(msgs):
        if topic not in conns:
            conns[topic] = w.add_connection(topic, f"hsi_msgs/msg/{cls.__name__}", typestore=store)
        w.write(conns[topic], k * 1000, data)
    w.close()
    dt = time.perf_counter() - t0
    return len(msgs) / dt, sum(len(d) for _, _, d in msgs) / dt / 1e6


def main() -> int:
    print(machine_speed.report(), flush=True)
    from bench.stream_publisher import trial_stream
    from hsi_acquisition.bag.reader import BagReader
    msgs = list(trial_stream(SECONDS))
    tmp = Path(tempfile.mkdtemp(prefix="hsi_bench_bag_"))
    base_rate, base_mb = plain_writer_rate(msgs, tmp / "plain")
    print(f"plain rosbags Writer (in-process): {base_rate:9.0f} msg/s  {base_mb:7.1f} MB/s")

    e = env()
    hsi = str(REPO / "ros_ws/install/hsi_acquisition/lib/hsi_acquisition/hsi")
    rec = subprocess.Popen([hsi, "record", "-o", str(tmp / "bags"), "--name", "trial",
                            "--regex", "^/hsi/raw/", "--quiet"], env=e, start_new_session=True,
                           stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    pub = subprocess.run([sys.executable, "-m", "bench.stream_publisher", "--seconds", str(SECONDS)],
                         env=e, cwd=REPO, capture_output=True, text=True, check=True)
    published = int(pub.stdout.split()[1])
    pub_rate = published / float(pub.stdout.split()[3])
    print(f"publisher (pre-serialized, one process):  {pub_rate:9.0f} msg/s offered")
    time.sleep(1.0)
    os.killpg(rec.pid, signal.SIGINT)
    rec.wait(timeout=60)
    bag = tmp / "bags" / "trial"
    with BagReader(bag) as reader:
        stamps = [m.timestamp_ns for m in reader.messages()]
        size = sum(len(m.data) for m in reader.messages())
    span = (stamps[-1] - stamps[0]) / 1e9
    rate, mb = len(stamps) / span, size / span / 1e6
    lost = published - len(stamps)
    print(f"hsi record over DDS:               {rate:9.0f} msg/s  {mb:7.1f} MB/s  "
          f"lost {lost} of {published}")
    print(f"RATIO recorder / plain writer (msg/s): {rate / base_rate:.2f}   (target >= 0.5, zero loss)")
    print(f"RATIO recorder / real-time need:       {rate / (published / SECONDS):.1f}x")

    out = tmp / "received.tsv"
    topics = [f"/hsi/raw/{d}=hsi_msgs/msg/SampleBlock" for d in
              ("load_cells", "force_plate", "accelerometers", "trigger")]
    topics += [f"/hsi/raw/insole_{f}=hsi_msgs/msg/InsoleFrameBlock" for f in ("left", "right")]
    sub = subprocess.Popen([sys.executable, "-m", "tests.nodes.order_subscriber", "--out", str(out),
                            "--expect", str(len(stamps)), "--timeout", "300", *topics],
                           env=e, cwd=REPO, stdout=subprocess.PIPE, text=True)
    assert sub.stdout.readline().strip() == "READY"
    t0 = time.perf_counter()
    rep = subprocess.run([hsi, "replay", str(bag), "--afap", "--wait-subscribers", "1"],
                         env=e, check=True, capture_output=True, text=True)
    sub.wait(timeout=300)
    wall = time.perf_counter() - t0
    streaming = float(rep.stderr.split("streamed in ")[1].split(" s")[0])
    received = len(out.read_text().splitlines())
    print(f"replay --afap: {received} of {len(stamps)} received in {wall:.2f} s "
          f"(includes process start and discovery)")
    print(f"RATIO replay speed / real time (streaming): {SECONDS / streaming:.1f}x   (target >= 20x, "
          f"zero loss: {'yes' if received == len(stamps) else 'NO'})")
    print(f"RATIO replay speed / real time (whole command incl. start-up and discovery): "
          f"{SECONDS / wall:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
