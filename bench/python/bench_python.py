#!/usr/bin/env python3
"""Costs of the Python module (docs/python.md), Release build, medians of repeated runs:

1. OccupancyMap.probability on 1 M points against the C++ loop (bench_peer.cpp) on the same map
   and points, in the same process: time per point and their ratio (target: within 1.5x);
2. the fixed cost of a one-point call (probability of a (1, 3) array; target: within 2 us),
   next to the cost of an empty Python call for scale.

  PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py
"""
import argparse
import pathlib
import statistics
import tempfile
import time
import timeit

import numpy as np

import csqmi
import csqmi_bench_peer as peer

REPO = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=15)
    args = ap.parse_args()

    seq = REPO / "data" / "sequences" / "slambook2_living_room" / "pcd_stride2"
    m = csqmi.map_sequence(str(seq))
    with tempfile.TemporaryDirectory() as d:
        m.save(d + "/m.csqmi")
        pm = peer.load(d + "/m.csqmi")
    # Queries spread over the map's known bounds: a mix of known and unknown cells.
    c = np.vstack([m.free_centers(), m.occupied_centers()])
    lo, hi = c.min(axis=0), c.max(axis=0)
    rng = np.random.default_rng(1)
    pts = rng.uniform(lo, hi, size=(args.points, 3))
    out = np.empty(args.points)

    py_s, cpp_s = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        got = m.probability(pts)
        py_s.append(time.perf_counter() - t0)
        cpp_s.append(peer.probability_loop(pm, pts, out))
    np.testing.assert_array_equal(got, out)  # the same answers
    py_ns = statistics.median(py_s) / args.points * 1e9
    cpp_ns = statistics.median(cpp_s) / args.points * 1e9
    known = float(m.is_known(pts).mean())
    print(f"probability, {args.points} points ({100 * known:.0f} % in known cells), "
          f"median of {args.repeats}: Python {py_ns:.1f} ns/point, C++ loop {cpp_ns:.1f} "
          f"ns/point, ratio {py_ns / cpp_ns:.2f}")

    one = pts[:1].copy()
    n = 20000
    call = [timeit.timeit(lambda: m.probability(one), number=n) / n for _ in range(args.repeats)]
    empty = [timeit.timeit(lambda: None, number=n) / n for _ in range(args.repeats)]
    print(f"one-point call: median {statistics.median(call) * 1e6:.2f} us "
          f"(an empty Python lambda call: {statistics.median(empty) * 1e6:.2f} us)")


if __name__ == "__main__":
    main()
