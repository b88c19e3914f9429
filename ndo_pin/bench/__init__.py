"""What ``python -m ndo_pin bench`` measures, one module per section.

``updates``: µs per observer update against one ABA call; ``engine``: one closed-loop case,
the engine against the loop before it; ``certify``: certify and design_gain wall times
against ``certify_before`` (the old search, a yardstick only); ``batch``: ``estimate``
against the per-sample update loop. Yardsticks, not part of the library's API.
"""

from ndo_pin.bench.batch import BatchBench, bench_batch, format_batch, synthetic_log
from ndo_pin.bench.certify import CertifyRow, bench_certify, format_certify
from ndo_pin.bench.engine import EngineBench, bench_engine, format_engine
from ndo_pin.bench.updates import BenchRow, bench_model, format_table

__all__ = [
    "BatchBench",
    "BenchRow",
    "CertifyRow",
    "EngineBench",
    "bench_batch",
    "bench_certify",
    "bench_engine",
    "bench_model",
    "format_batch",
    "format_certify",
    "format_engine",
    "format_table",
    "synthetic_log",
]
