"""The ``hsi`` command: one entry point for people.

Subcommands import their machinery lazily, so ``hsi info`` on a bag does not start ROS.
Errors of the bag tooling and bad input become one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .bag.errors import BagError


def _add_record(sub) -> None:
    p = sub.add_parser("record", help="record topics to MCAP trial bags")
    p.add_argument("-o", "--output", default="bags", help="folder for the bags (default: bags)")
    p.add_argument("--topics", nargs="*", default=[], help="topics to record (default: all)")
    p.add_argument("--regex", default=None, help="also record topics matching this regex")
    p.add_argument("--name", default=None, help="name of the bag when no trial events come")
    p.add_argument("--flush-period", type=float, default=0.5, help="seconds between flushes")
    p.add_argument("--end-grace", type=float, default=0.5,
                   help="seconds a trial bag stays open after the trial-end event")
    p.add_argument("--stop-after-trials", type=int, default=0,
                   help="exit after this many trials ended (0 = run until Ctrl-C)")
    p.add_argument("--duration", type=float, default=0.0, help="exit after this many seconds")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_record)


def _add_replay(sub) -> None:
    p = sub.add_parser("replay", help="publish a bag on its original topics")
    p.add_argument("bag", type=Path)
    p.add_argument("--rate", type=float, default=1.0, help="playback rate (1 = real time)")
    p.add_argument("--as-fast-as-possible", "--afap", action="store_true")
    p.add_argument("--loop", action="store_true")
    p.add_argument("--start-offset", type=float, default=0.0, help="seconds to skip")
    p.add_argument("--topics", nargs="*", default=[], help="topics to replay (default: all)")
    p.add_argument("--wait-subscribers", nargs="+", default=[], metavar="N|TOPIC=N",
                   type=_subscriber_wait_item,
                   help="before streaming, wait for N subscribers on every topic and/or "
                        "TOPIC=N on a topic (e.g. 1 /hsi/trial/events=3)")
    p.add_argument("--wait-timeout", type=float, default=10.0)
    p.add_argument("--clock-hz", type=float, default=100.0,
                   help="publish /clock at most this often in bag time (0: with every message)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_replay)


def _subscriber_wait_item(item: str) -> str:
    parse_subscriber_wait([item])  # raises argparse's error with the expected form
    return item


def _add_info(sub) -> None:
    p = sub.add_parser("info", help="describe a bag (topics, counts, rates, trial metadata)")
    p.add_argument("bag", type=Path)
    p.add_argument("--json", action="store_true")
    p.add_argument("--no-verify", action="store_true",
                   help="skip reading every chunk to check the data (faster on big bags)")
    p.set_defaults(func=_cmd_info)


def _add_repair(sub) -> None:
    p = sub.add_parser("repair", help="recover a bag whose recorder crashed")
    p.add_argument("bag", type=Path)
    p.add_argument("-o", "--output", type=Path, default=None,
                   help="recovered bag (default: BAG-repaired); the input is never changed")
    p.set_defaults(func=_cmd_repair)


def _add_launch(sub) -> None:
    p = sub.add_parser("launch", help="start a set of nodes from a launch YAML file")
    p.add_argument("file", type=Path)
    p.add_argument("--duration", type=float, default=0.0, help="stop all after this many seconds")
    p.set_defaults(func=_cmd_launch)


def _cmd_record(args) -> int:
    from .ros.recorder_node import run
    return run(args)


def _cmd_replay(args) -> int:
    from .ros.replayer_node import run
    args.wait_minimum, args.wait_per_topic = parse_subscriber_wait(args.wait_subscribers)
    return run(args)


def parse_subscriber_wait(items: list[str]) -> tuple[int, dict[str, int]]:
    """``["1", "/hsi/trial/events=3"]`` → (1, {"/hsi/trial/events": 3})."""
    minimum, per_topic = 0, {}
    for item in items:
        topic, sep, count = item.rpartition("=")
        if not count.isdigit() or (sep and not topic):
            raise argparse.ArgumentTypeError(
                f"{item!r} is neither a count nor TOPIC=COUNT (e.g. 1 or /hsi/trial/events=3)")
        if sep:
            per_topic[topic] = int(count)
        else:
            minimum = int(count)
    return minimum, per_topic


def _cmd_info(args) -> int:
    from .bag.info import summarize
    summary = summarize(args.bag, verify=not args.no_verify)
    print(summary.to_json() if args.json else summary.to_text())
    return 0


def _cmd_repair(args) -> int:
    from .bag.repair import repair_bag
    from .progress import Progress
    progress = Progress("repair", 100)
    result = repair_bag(args.bag, args.output,
                        progress=lambda done, total: progress.update(int(100 * done / max(total, 1))))
    note = f" ({result.reason})" if result.stopped_early else ""
    print(f"recovered {result.messages} messages on {result.topics} topics from {result.source} "
          f"into {result.output}{note}")
    return 0


def _cmd_launch(args) -> int:
    from .launcher import launch_file
    return launch_file(args.file, duration_s=args.duration)


# Subcommands that live in other packages: name -> (module, help)
EXTERNAL = {
    "simulate": ("hsi_model.cli_simulate", "run a bridge/pedestrian model scenario"),
    "analyze": ("hsi_analysis.cli_analyze", "analyse trial bags or a campaign"),
    "demo": ("hsi_acquisition.demo", "run the simulated-lab demo trial end to end"),
    "monitor": ("hsi_analysis.monitor", "live trial monitor in the terminal"),
    "daq-sim": ("hsi_acquisition.drivers.daq_sim", "stream a bag or the simulator as DAQ framing"),
    "import": ("hsi_acquisition.drivers.legacy_import", "import legacy trial files into bags"),
}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in EXTERNAL:
        import importlib
        module = importlib.import_module(EXTERNAL[argv[0]][0])
        return _guard(argv[0], lambda: module.main(argv[1:]))
    parser = argparse.ArgumentParser(prog="hsi", description="HSI Lab command line")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in (_add_record, _add_replay, _add_info, _add_repair, _add_launch):
        add(sub)
    for name, (_, help_text) in EXTERNAL.items():
        sub.add_parser(name, help=help_text, add_help=False)
    args = parser.parse_args(argv)
    return _guard(args.command, lambda: args.func(args))


def _user_errors() -> tuple[type[BaseException], ...]:
    """Each package's own error base: bad input the user can fix, printed as one line."""
    bases: list[type[BaseException]] = [BagError]
    for module, name in (("hsi_acquisition.drivers.errors", "DriverError"),
                         ("hsi_acquisition.sim.errors", "SimError"),
                         ("hsi_acquisition.processing.errors", "ProcessingError"),
                         ("hsi_model.errors", "ModelError"),
                         ("hsi_analysis.errors", "AnalysisError")):
        try:
            import importlib
            bases.append(getattr(importlib.import_module(module), name))
        except (ImportError, AttributeError):
            pass
    return tuple(bases)


def _guard(command: str, call) -> int:
    try:
        return int(call() or 0)
    except _user_errors() as exc:
        print(f"hsi {command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        return 0


if __name__ == "__main__":
    sys.exit(main())
