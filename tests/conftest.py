"""Shared pytest set-up.

The pure-Python cores are imported straight from their source folders so unit tests
run without a colcon build; integration tests that need the built workspace use the
`ros_env` fixture from ``tests/ros_helpers.py``.
"""
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
for pkg in ("hsi_acquisition", "hsi_model", "hsi_analysis"):
    src = str(REPO / "ros_ws" / "src" / pkg)
    if src not in sys.path:
        sys.path.insert(0, src)
