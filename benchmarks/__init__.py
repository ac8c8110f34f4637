"""Speed benchmarks, run by `make bench` (`python -m benchmarks [NAME ...]`).

Each `bench_<name>.py` module defines `run() -> list[Result]`. A benchmark reports its
measurement next to a reference measured in the same process (so ratios hold across machines),
and the goal it is held to.
"""
