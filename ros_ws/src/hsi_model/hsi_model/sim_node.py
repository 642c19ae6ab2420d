"""Simulated-lab node: publishes what the real lab's devices publish, from ``sim``.

Thin: the physics and devices are ``hsi_model.sim``; the message stream is
``sim.lab_messages.SimMessageBuilder``; this node paces that stream to the wall clock (``rate``
times real time, or as fast as the subscribers acknowledge with ``rate: 0``) and translates the
trial manager's services (``/hsi/trial/{start,stop,status}``, core: ``sim.trial_queue``). Parameters: the simulator's
sections (``bridge.*``, ``subject.*``, ``interaction.*``, ``trial.*``, ``insole.*``,
``noise.*``, ``lab.*``, see ``config/sim_monash.yaml``) plus the node's own below.
"""
from __future__ import annotations

import threading
import time

import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from hsi_msgs.msg import InsoleFrameBlock, SampleBlock, TrialEvent, TrialInfo
from hsi_msgs.srv import GetTrialStatus, StartTrial, StopTrial

from hsi_acquisition.messages import fill_message
from hsi_acquisition.ros.diagnostics import DiagnosticsReporter
from hsi_acquisition.ros.heap import release_free_heap
from hsi_acquisition.ros.qos import block_qos, latched_qos
from hsi_acquisition.ros.readiness import node_names, subscriber_readiness
from hsi_acquisition.ros.spin import run_node
from hsi_acquisition.topics import TRIAL_EVENTS

from .sim.config import SimConfig
from .sim.errors import SimError
from .sim.lab_messages import INSOLE_BLOCK, SAMPLE_BLOCK, TRIAL_EVENT_MSG, TRIAL_INFO_MSG, SimMessageBuilder
from .sim.trial import SimulatedTrial
from .sim.trial_queue import TrialPlan, TrialQueue, TrialRequest, planned_trials

SIM_SECTIONS = ("bridge", "subject", "interaction", "trial", "insole", "noise", "lab")
CLASSES = {SAMPLE_BLOCK: SampleBlock, INSOLE_BLOCK: InsoleFrameBlock,
           TRIAL_EVENT_MSG: TrialEvent, TRIAL_INFO_MSG: TrialInfo}
ACK_EVERY = 300
SETTLE_S = 0.3  # between a trial event and data, so every subscriber sees the event first
# the trial starts this long after every known subscriber is matched on both sides' view:
# a publisher sees a reader matched before that reader has matched the publisher
MATCH_SETTLE_S = 1.0


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim_lab", allow_undeclared_parameters=True,
                         automatically_declare_parameters_from_overrides=True)
        own = {"rate": 1.0, "seed": 1, "subject_masses_kg": Parameter.Type.DOUBLE_ARRAY,
               "trial_prefix": "", "start_delay_s": 1.0, "between_trials_s": 2.0,
               "wait_for_subscribers": 0, "wait_for_event_subscribers": 0, "publish_truth": True, "autostart": True,
               "exit_when_done": True}
        for name, default in own.items():
            if not self.has_parameter(name):
                self.declare_parameter(name, default)
        self.rate = float(self.get_parameter("rate").value)
        self.base_config = self._sim_config()
        self.pubs: dict[str, object] = {}
        self.diagnostics = DiagnosticsReporter(self, "sim_lab", depth=10)
        self.done = threading.Event()
        self.stopping = threading.Event()  # a stop signal: the worker ends before the node
        self.create_service(StartTrial, "/hsi/trial/start", self._on_start)
        self.create_service(StopTrial, "/hsi/trial/stop", self._on_stop)
        self.create_service(GetTrialStatus, "/hsi/trial/status", self._on_status)
        self.trials = TrialQueue(self.base_config, self._planned_trials()
                                 if self.get_parameter("autostart").value else [])
        self._worker = threading.Thread(target=self._run, daemon=True)
        self._worker.start()

    # -- configuration --------------------------------------------------------------------
    def _sim_config(self) -> SimConfig:
        params = {}
        for section in SIM_SECTIONS:
            for name, param in self.get_parameters_by_prefix(section).items():
                params[f"{section}.{name}"] = param.value
        return SimConfig.from_params(params)

    def _planned_trials(self) -> list[TrialPlan]:
        try:
            masses = list(self.get_parameter("subject_masses_kg").value or [])
        except ParameterUninitializedException:
            masses = []
        return planned_trials(self.base_config, masses, str(self.get_parameter("trial_prefix").value),
                              int(self.get_parameter("seed").value))

    # -- services -------------------------------------------------------------------------
    def _on_start(self, request, response):
        info = request.info
        req = TrialRequest(info.trial_id, info.subject_id, info.subject_mass_kg,
                           info.target_pacing_hz, int(info.seed))
        response.accepted, response.message = self.trials.request(req, f"trial_{int(time.time())}")
        return response

    def _on_stop(self, request, response):
        response.accepted, response.message = self.trials.stop()
        return response

    def _on_status(self, request, response):
        q = self.trials
        response.state, response.trial_id, response.sample_index = q.state, q.trial_id, int(q.sample_index)
        return response

    # -- streaming ------------------------------------------------------------------------
    def _publisher(self, topic: str, msgtype: str):
        if topic not in self.pubs:
            qos = latched_qos() if msgtype == TRIAL_INFO_MSG else block_qos()
            self.pubs[topic] = self.create_publisher(CLASSES[msgtype], topic, qos)
        return self.pubs[topic]

    def _run(self) -> None:
        try:
            self._run_trials()
        except Exception as exc:  # noqa: BLE001 - say why and exit, never hang the lab
            self._warn(f"trial streaming stopped: {type(exc).__name__}: {exc}")
        finally:
            self.done.set()

    def _run_trials(self) -> None:
        self.stopping.wait(float(self.get_parameter("start_delay_s").value))
        first = True
        while rclpy.ok() and not self.stopping.is_set():
            plan = self.trials.next_plan()
            if plan is None:
                if self.get_parameter("exit_when_done").value and not first:
                    break
                if self.get_parameter("exit_when_done").value and first and \
                        not self.get_parameter("autostart").value:
                    time.sleep(0.1)
                    continue
                time.sleep(0.1)
                continue
            if not first:
                time.sleep(float(self.get_parameter("between_trials_s").value))
            first = False
            try:
                self._stream(plan)
            except SimError as exc:
                self._warn(f"trial {plan.trial_id} not simulated: {exc}")
            release_free_heap()   # the trial's arrays are gone: keep the RSS flat

    def _stream(self, plan: TrialPlan) -> None:
        trial = SimulatedTrial(plan.config, seed=plan.seed)
        builder = SimMessageBuilder(trial, include_truth=bool(self.get_parameter("publish_truth").value),
                                    trial_id=plan.trial_id)
        stream = builder.messages()
        fs = trial.info.fs_hz
        # Create every publisher before the trial starts so discovery is done by then.
        for topic, msgtype in SimMessageBuilder(trial, builder.include_truth, plan.trial_id).publications():
            self._publisher(topic, msgtype)
        self._wait_for_subscribers()
        self.trials.begin(plan)
        self.get_logger().info(f"trial {plan.trial_id}: {trial.n_samples / fs:.1f} s of data, "
                               f"subject {plan.config.subject.mass_kg:.0f} kg at "
                               f"{plan.config.subject.pacing_hz} Hz, rate {self.rate or 'max'}")
        wall0, sent, last_index = None, 0, 0
        for topic, msgtype, index, fields in stream:
            if self.stopping.is_set():
                return
            if self.trials.stop_requested and msgtype != TRIAL_EVENT_MSG:
                continue
            if msgtype == TRIAL_EVENT_MSG and fields["event"] == 3:
                time.sleep(SETTLE_S)
            if wall0 is None and msgtype == SAMPLE_BLOCK:
                time.sleep(SETTLE_S)
                wall0 = time.monotonic()
            if wall0 is not None and self.rate > 0:
                delay = wall0 + index / fs / self.rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            pub = self._publisher(topic, msgtype)
            pub.publish(fill_message(CLASSES[msgtype](), fields))
            sent += 1
            last_index = max(last_index, index)
            self.trials.sample_index = last_index
            if self.rate <= 0 and sent % ACK_EVERY == 0:
                self._wait_acked()
        self._wait_acked()
        self.trials.finish()
        self.get_logger().info(f"trial {plan.trial_id} finished: {sent} messages")

    def _wait_for_subscribers(self) -> None:
        """Hold the trial until ``wait_for_subscribers`` subscriptions match every raw topic and
        ``wait_for_event_subscribers`` match the trial events (a START nobody heard would
        leave the recorder without its trial bag)."""
        wanted = int(self.get_parameter("wait_for_subscribers").value)
        wanted_events = int(self.get_parameter("wait_for_event_subscribers").value)
        if wanted <= 0 and wanted_events <= 0:
            return
        topics = [t for t in self.pubs if t.startswith("/hsi/raw/") or t == TRIAL_EVENTS]
        per_topic = {TRIAL_EVENTS: wanted_events} if TRIAL_EVENTS in self.pubs else {}
        deadline = time.monotonic() + 30.0
        matched_since = None
        while time.monotonic() < deadline and not self.stopping.is_set():
            known = {t: node_names(self.get_subscriptions_info_by_topic(t)) for t in topics}
            if subscriber_readiness(known, wanted, per_topic).ready and \
                    self._publishers_matched(wanted, wanted_events):
                matched_since = matched_since or time.monotonic()
                if time.monotonic() - matched_since >= MATCH_SETTLE_S:
                    return
            else:
                matched_since = None
            time.sleep(0.05)
        if not self.stopping.is_set():
            self._warn("not every subscriber matched within 30 s; starting the trial anyway")

    def _publishers_matched(self, wanted: int, wanted_events: int) -> bool:
        """This node's publishers have matched (DDS level, not only known to the graph) the
        wanted event subscribers, and at least one subscriber on each raw topic.

        With the graph check alone, a CI run of the demo had every downstream node begin
        the trial at its third block: their START came after the first processed blocks
        (the comparison reset on it and found the predictions at block 50, the bag held
        none before it), as when a reader matches the writer late and gets the event only
        when the reliable protocol resends it. Counts, not every known subscription: a
        listener with incompatible QoS is never matched and must not hold the trial."""
        for topic, pub in self.pubs.items():
            need = wanted_events if topic == TRIAL_EVENTS else \
                (1 if wanted > 0 and topic.startswith("/hsi/raw/") else 0)
            if pub.get_subscription_count() < need:
                return False
        return True

    def stop(self) -> None:
        """Before the node is destroyed: the streaming thread stops publishing."""
        self.stopping.set()
        self._worker.join(timeout=2.0)

    def _wait_acked(self) -> None:
        for pub in self.pubs.values():
            if self.stopping.is_set():
                return
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=5.0))

    def _warn(self, text: str) -> None:
        self.diagnostics.warn(text)


def main(args=None) -> int:
    holder: list[SimNode] = []

    def make() -> SimNode:
        holder.append(SimNode())
        return holder[0]
    return run_node(make, args, make_executor=lambda: MultiThreadedExecutor(num_threads=2),
                    until=lambda: bool(holder) and holder[0].done.is_set(),
                    on_stop=lambda node: node.stop())


if __name__ == "__main__":
    raise SystemExit(main())
