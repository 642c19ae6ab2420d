"""How fast this machine is right now, printed by every bench beside its ratios.

The targets in the issues that are absolute (× real time, milliseconds, share of the cores)
move with the machine: the shared 2-core VMs here have run the same code 3–4× apart from
one day to the next. Two fixed workloads, timed at the start of each bench, make figures
from different days comparable: a pure-Python loop (what node callbacks and per-block
bookkeeping cost) and small numpy matrix-vector products (what the model recursions cost).
"""
import time

import numpy as np


def python_loop_ns_per_iter(n: int = 1_000_000) -> float:
    t0 = time.perf_counter()
    total = 0
    for i in range(n):
        total += i
    return (time.perf_counter() - t0) / n * 1e9


def small_matvec_us(n: int = 20_000, size: int = 23) -> float:
    """np.dot of a size×size matrix and a vector (the closed-loop MSMD step of one sample)."""
    rng = np.random.default_rng(0)
    m, v = rng.normal(size=(size, size)), rng.normal(size=size)
    dot = np.dot
    t0 = time.perf_counter()
    for _ in range(n):
        dot(m, v)
    return (time.perf_counter() - t0) / n * 1e6


def report() -> str:
    loop = min(python_loop_ns_per_iter() for _ in range(3))
    matvec = min(small_matvec_us() for _ in range(3))
    return (f"machine now: Python loop {loop:.0f} ns/iteration, numpy 23x23 matvec {matvec:.2f} us "
            f"(best of 3; lower is faster)")


if __name__ == "__main__":
    print(report())
