"""Benchmark: e_star through a table for 10⁶ directions from Python (Table.lookup with its
unit-length checks, into a new array and into a preallocated one with out=) against the Rust
batch (ModulusTable::lookup_many on the same normals into a preallocated output, timed in
Rust), interleaved in one process; medians over the repetitions.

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

out = np.empty(args.count)
times = {"Python Table.lookup(n)": [], "Python Table.lookup(n, out=out)": [], "Rust lookup_many": []}
for _ in range(args.repeats):
    t0 = time.perf_counter()
    table.lookup(n)
    t1 = time.perf_counter()
    table.lookup(n, out=out)
    t2 = time.perf_counter()
    times["Python Table.lookup(n)"].append(t1 - t0)
    times["Python Table.lookup(n, out=out)"].append(t2 - t1)
    times["Rust lookup_many"].append(_aniso_dem._bench_rust_lookup(table, n, 1)[0])
assert np.array_equal(out, table.lookup(n))

rust = np.median(times["Rust lookup_many"])
print(f"{args.count} directions, {args.material} truncated table, {args.repeats} repetitions")
for name, t in times.items():
    med = np.median(t)
    print(f"{name:32s} median {med * 1e3:6.2f} ms ({med / args.count * 1e9:5.2f} ns/direction), "
          f"range {min(t) * 1e3:.2f}-{max(t) * 1e3:.2f} ms, {med / rust:.3f}x the Rust batch")
