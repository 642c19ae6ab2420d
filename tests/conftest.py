"""Shared pytest set-up.

The pure-Python cores are imported straight from their source folders so unit tests
run without a colcon build; integration tests that need the built workspace use the
`ros_env` fixture from ``tests/ros_helpers.py``.
"""
import os
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))  # for `from tests.ros_helpers import ...`
for pkg in ("hsi_acquisition", "hsi_model", "hsi_analysis"):
    src = str(REPO / "ros_ws" / "src" / pkg)
    if src not in sys.path:
        sys.path.insert(0, src)

def _needs_ros_env() -> bool:
    return ((REPO / "ros_ws" / "install" / "setup.sh").is_file()
            and "hsi_msgs" not in os.environ.get("LD_LIBRARY_PATH", "")
            and not os.environ.get("HSI_CONFTEST_REEXEC"))


def pytest_configure(config):
    """ROS-typed tests need the built workspace on the environment *at process start* (the
    dynamic loader reads LD_LIBRARY_PATH only then). When pytest was not started from
    `./hsi test` (which sources scripts/env.sh), re-execute it once with that environment."""
    if not _needs_ros_env():
        return
    from tests.ros_helpers import _sourced_env
    capture = config.pluginmanager.getplugin("capturemanager")
    if capture is not None:
        capture.stop_global_capturing()
    env = dict(os.environ, **_sourced_env(), HSI_CONFTEST_REEXEC="1")
    os.execve(sys.executable, [sys.executable, "-m", "pytest", *sys.argv[1:]], env)
