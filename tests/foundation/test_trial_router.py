"""Trial routing of the recorder (pure): one bag per trial, one per run without events."""
import pytest

from tests.ros_helpers import workspace_built

pytestmark = pytest.mark.skipif(not workspace_built(), reason="workspace not built: run ./hsi test")


def _enc(store, msgtype, **fields):
    """Serialize the fixture message of ``msgtype`` with some fields changed (rclpy CDR)."""
    from rclpy.serialization import serialize_message

    from hsi_acquisition.bag.types import ros_message_class
    from hsi_acquisition.tools.block_publisher import fill
    from hsi_acquisition.tools.sample_messages import sample_fields
    values = sample_fields(msgtype.split("/")[-1], 0)
    values.update(fields)
    return serialize_message(fill(ros_message_class(msgtype)(), values))


def test_router_splits_trials_and_keeps_untrialled_messages(tmp_path):
    from hsi_acquisition.bag.reader import BagReader
    from hsi_acquisition.bag.trial_router import TrialRouter
    from hsi_acquisition.bag.types import project_typestore
    store = project_typestore()
    router = TrialRouter(tmp_path, store, run_name="idle", end_grace_ns=100)
    info = _enc(store, "hsi_msgs/msg/TrialInfo", trial_id="S01_T1")
    block = _enc(store, "hsi_msgs/msg/SampleBlock")
    t = 0

    def ev(kind, trial):
        return _enc(store, "hsi_msgs/msg/TrialEvent", trial_id=trial, event=kind)

    router.on_message("/hsi/raw/load_cells", "hsi_msgs/msg/SampleBlock", t, block, now_ns=0)
    router.on_message("/hsi/trial/info", "hsi_msgs/msg/TrialInfo", 1, info, now_ns=1)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 2, ev(0, "S01_T1"), now_ns=2)
    for k in range(5):
        router.on_message("/hsi/raw/load_cells", "hsi_msgs/msg/SampleBlock", 3 + k, block, now_ns=3)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 9, ev(3, "S01_T1"), now_ns=9)
    router.on_message("/hsi/raw/load_cells", "hsi_msgs/msg/SampleBlock", 10, block, now_ns=50)
    router.tick(now_ns=500)  # grace over: trial bag closed
    router.on_message("/hsi/raw/load_cells", "hsi_msgs/msg/SampleBlock", 11, block, now_ns=600)
    router.close()
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["S01_T1", "idle", "idle_1"]
    with BagReader(tmp_path / "S01_T1") as bag:
        topics = [m.topic for m in bag.messages()]
        custom = bag.custom_data()
    # info copied in first, start event, 5 blocks, end event, 1 in-flight block in the grace
    assert topics[0] == "/hsi/trial/info" and topics.count("/hsi/raw/load_cells") == 6
    assert topics.count("/hsi/trial/events") == 2
    assert custom["hsi.trial_id"] == "S01_T1" and custom["hsi.bridge_preset"] == "monash"
    with BagReader(tmp_path / "idle") as bag:
        assert [m.topic for m in bag.messages()] == ["/hsi/raw/load_cells", "/hsi/trial/info"]
    with BagReader(tmp_path / "idle_1") as bag:
        assert len(list(bag.messages())) == 1


def _router_and_messages(tmp_path):
    from hsi_acquisition.bag.trial_router import TrialRouter
    from hsi_acquisition.bag.types import project_typestore
    store = project_typestore()
    router = TrialRouter(tmp_path, store, run_name="idle", end_grace_ns=100)

    def info(trial):
        return _enc(store, "hsi_msgs/msg/TrialInfo", trial_id=trial)

    def ev(kind, trial):
        return _enc(store, "hsi_msgs/msg/TrialEvent", trial_id=trial, event=kind)
    return router, info, ev


def test_trial_info_before_start_goes_to_its_trial_bag_only(tmp_path):
    from hsi_acquisition.bag.reader import BagReader
    router, info, ev = _router_and_messages(tmp_path)
    router.on_message("/hsi/trial/info", "hsi_msgs/msg/TrialInfo", 1, info("S01_T1"), now_ns=1)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 2, ev(0, "S01_T1"), now_ns=2)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 3, ev(3, "S01_T1"), now_ns=3)
    router.tick(now_ns=500)
    router.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["S01_T1"]  # no run bag for the info
    with BagReader(tmp_path / "S01_T1") as bag:
        topics = [m.topic for m in bag.messages()]
    assert topics == ["/hsi/trial/info", "/hsi/trial/events", "/hsi/trial/events"]


def test_unclaimed_trial_info_is_kept_in_the_run_bag(tmp_path):
    from hsi_acquisition.bag.reader import BagReader
    router, info, ev = _router_and_messages(tmp_path)
    # info of a trial that never starts, then another trial starts: the first info is kept
    router.on_message("/hsi/trial/info", "hsi_msgs/msg/TrialInfo", 1, info("S09_T9"), now_ns=1)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 2, ev(0, "S01_T1"), now_ns=2)
    router.on_message("/hsi/trial/events", "hsi_msgs/msg/TrialEvent", 3, ev(3, "S01_T1"), now_ns=3)
    router.tick(now_ns=500)
    # and an info nobody claims before the recorder stops
    router.on_message("/hsi/trial/info", "hsi_msgs/msg/TrialInfo", 4, info("S02_T1"), now_ns=600)
    router.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["S01_T1", "idle", "idle_1"]
    with BagReader(tmp_path / "idle") as bag:
        stamps = [m.timestamp_ns for m in bag.messages()]
    with BagReader(tmp_path / "idle_1") as bag:
        stamps_1 = [m.timestamp_ns for m in bag.messages()]
    with BagReader(tmp_path / "S01_T1") as bag:
        topics = [m.topic for m in bag.messages()]
    assert stamps == [1] and stamps_1 == [4]
    assert topics == ["/hsi/trial/events", "/hsi/trial/events"]
