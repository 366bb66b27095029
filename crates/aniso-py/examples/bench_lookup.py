"""Benchmark: e_star through a table for 10⁶ directions from Python (Table.lookup, including its
unit-length checks and the new output array) against the Rust batch
(ModulusTable::lookup_many on the same normals into a preallocated output, timed in Rust),
interleaved in one process; medians over the repetitions.

    python crates/aniso-py/examples/bench_lookup.py [--count 1000000] [--repeats 31]
"""

import argparse
import time

import numpy as np

import aniso_dem as ad
from aniso_dem import _aniso_dem

parser = argparse.ArgumentParser()
parser.add_argument("--count", type=int, default=1_000_000)
parser.add_argument("--repeats", type=int, default=31)
parser.add_argument("--material", default="zirconia")
args = parser.parse_args()

rng = np.random.default_rng(1)
n = rng.normal(size=(args.count, 3))
n /= np.linalg.norm(n, axis=1)[:, None]
table = ad.Material(args.material).table("truncated")
assert np.array_equal(table.lookup(n[:1000]), table.lookup(n[:1000]))

python_s, rust_s = [], []
for _ in range(args.repeats):
    t0 = time.perf_counter()
    table.lookup(n)
    python_s.append(time.perf_counter() - t0)
    rust_s.append(_aniso_dem._bench_rust_lookup(table, n, 1)[0])

py_med, rs_med = np.median(python_s), np.median(rust_s)
print(f"{args.count} directions, {args.material} truncated table, {args.repeats} repetitions")
print(f"Python Table.lookup: median {py_med * 1e3:.2f} ms ({py_med / args.count * 1e9:.2f} ns/direction),"
      f" range {min(python_s) * 1e3:.2f}-{max(python_s) * 1e3:.2f} ms")
print(f"Rust lookup_many:    median {rs_med * 1e3:.2f} ms ({rs_med / args.count * 1e9:.2f} ns/direction),"
      f" range {min(rust_s) * 1e3:.2f}-{max(rust_s) * 1e3:.2f} ms")
print(f"ratio of medians: {py_med / rs_med:.3f}")
