#!/usr/bin/env python3
"""Explores fr_078 for 60 simulated seconds with the CSQMI policy and plots the entropy of the
observable cells against time (docs/python.md, the worked example).

  PYTHONPATH=build/python /usr/bin/python3 examples/python/entropy_curve.py --out entropy.png
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402

import csqmi  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default=str(REPO / "data" / "worlds" / "fr_078_tidyup.bt"))
    ap.add_argument("--out", default="entropy.png", help="PNG to write")
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated seconds")
    ap.add_argument("--cache", default="~/.cache/csqmi", help="observable-mask cache")
    args = ap.parse_args()

    world = csqmi.World(args.world, cache_dir=args.cache)
    # The sensor 0.5 m above a free floor cell, looking along +x (metres, radians).
    run = csqmi.explore(world, robot="ground", policy="csqmi", start=(-8.425, 3.275, 0.5, 0.0),
                        max_time_s=args.seconds, seed=1)
    t = run.metrics["time_s"]
    h = run.metrics["entropy_bits"]
    known = run.metrics["known_fraction"]

    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.plot(t, h / 1000.0, color="tab:blue", label="entropy of the observable cells")
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel("entropy [kbit]")
    ax2 = ax.twinx()
    ax2.plot(t, 100.0 * known, color="tab:orange", label="known fraction")
    ax2.set_ylabel("known [%]")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="center right")
    ax.set_title(f"fr_078, CSQMI policy: {run.stop_reason} at {run.end_time_s:.0f} s, "
                 f"{run.distance_m:.1f} m driven")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"entropy_bits {h[0]:.1f} {h[-1]:.1f} known {100 * known[-1]:.1f} % "
          f"{len(run.steps)} steps, wrote {args.out}")


if __name__ == "__main__":
    main()
