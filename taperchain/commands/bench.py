"""``taperchain bench``: speed benchmarks, reported as ratios measured in one run.

``--part discrete`` (default): the discrete kernels against a C++
transcription of the seed's program and scipy (discrete/bench.py).
"""
from __future__ import annotations

import json


def add_arguments(parser) -> None:
    parser.add_argument("--part", choices=("discrete",), default="discrete", help="which solver to benchmark")
    parser.add_argument("--quick", action="store_true", help="shorter runs, fewer repeats (a few seconds)")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")


def main(args) -> int:
    from discrete.bench import format_report, run_bench

    result = run_bench(quick=args.quick)
    print(json.dumps(result) if args.json else format_report(result))
    return 0
