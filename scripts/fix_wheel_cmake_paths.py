"""Rewrite the ROS wheels' exported CMake include dirs to this machine's Python.

The PyPI wheels of ROS 2 Jazzy were built in a manylinux image; their exported CMake
targets (``share/*/cmake/*Export.cmake``) name that image's Python include dirs
(``/opt/python/cp311-cp311/...``). colcon builds of interface packages then fail to
find ``Python.h`` / numpy headers. This rewrites those paths to the local interpreter's
include dir and numpy's include dir (SPEC.md section 3). Idempotent.
"""
from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy

WHEEL_PREFIX = re.compile(r"/opt/python/cp3\d+-cp3\d+")


def local_paths() -> dict[str, str]:
    python_include = sysconfig.get_paths()["include"]
    return {
        "python_include": python_include,
        "numpy_include": numpy.get_include(),
    }


def rewrite(text: str, paths: dict[str, str]) -> str:
    text = re.sub(
        WHEEL_PREFIX.pattern + r"/lib/python3\.\d+/site-packages/numpy/_core/include",
        paths["numpy_include"], text)
    text = re.sub(WHEEL_PREFIX.pattern + r"/include/python3\.\d+", paths["python_include"], text)
    return text


def main(venv: str) -> int:
    paths = local_paths()
    changed = 0
    for cmake_file in Path(venv, "share").glob("*/cmake/*.cmake"):
        text = cmake_file.read_text()
        if "/opt/python/" not in text:
            continue
        cmake_file.write_text(rewrite(text, paths))
        changed += 1
    print(f"fix_wheel_cmake_paths: rewrote {changed} CMake files to {paths['python_include']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else sys.prefix))
