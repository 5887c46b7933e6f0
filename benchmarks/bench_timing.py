"""What the benchmark scripts share: one line naming the machine, and the time of one call."""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable


def machine(**versions: str) -> str:
    """One line naming the platform, processor, core count, Python and the given library versions."""
    processor = platform.processor() or platform.machine()
    libraries = "".join(f" | {name} {version}" for name, version in versions.items())
    return (f"{platform.platform()} | processor {processor} | {os.cpu_count()} cores | "
            f"Python {platform.python_version()}{libraries}")


def per_call_us(call: Callable[[], object], n_calls: int, repeats: int) -> tuple[float, float]:
    """Median and least, over ``repeats`` batches of ``n_calls`` (after one warm-up call), of
    the time of one call in microseconds."""
    call()
    timings = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(n_calls):
            call()
        timings.append((time.perf_counter() - start) / n_calls * 1e6)
    return statistics.median(timings), min(timings)
