#!/usr/bin/env python3
"""Plots the soak runs (docs/reliability.md, "Soak"): resident memory against the map's own size.

  plot_soak.py map SOAK_MAP_CSV OUT.png         soak_map: RSS, map bytes, RSS - map vs frame
  plot_soak.py explore SOAK_EXPLORE_CSV OUT.png soak_explore: RSS and map bytes vs simulated time

Writes OUT.png through a temporary and os.replace (never a half-written image).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MIB = 1048576.0


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, out):
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, out)


def plot_map(rows, out):
    frame = [int(r["frame"]) for r in rows]
    rss = [int(r["rss_bytes"]) / MIB for r in rows]
    peak = [int(r["peak_rss_bytes"]) / MIB for r in rows]
    mp = [int(r["map_bytes"]) / MIB for r in rows]
    over = [a - b for a, b in zip(rss, mp)]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(frame, rss, label="resident (RSS)")
    ax.plot(frame, peak, "--", label="peak RSS")
    ax.plot(frame, mp, label="map (memoryBytes)")
    ax.plot(frame, over, label="RSS - map")
    ax.set_xlabel("frames integrated")
    ax.set_ylabel("MiB")
    ax.set_title("soak_map: memory while mapping %d frames" % frame[-1])
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save(fig, out)


def plot_explore(rows, out):
    t = [float(r["t_total_s"]) / 60.0 for r in rows]
    rss = [int(r["rss_bytes"]) / MIB for r in rows]
    mp = [int(r["map_bytes"]) / MIB for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(t, rss, label="resident (RSS)")
    ax.plot(t, mp, label="map of the current run")
    starts = [t[i] for i in range(len(rows)) if i == 0 or rows[i]["run"] != rows[i - 1]["run"]]
    for x in starts:
        ax.axvline(x, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel("simulated time, all runs (min); grey lines: a new run starts")
    ax.set_ylabel("MiB")
    ax.set_title("soak_explore: %d runs, %.0f simulated minutes" % (len(starts), t[-1]))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save(fig, out)


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("map", "explore"):
        sys.exit(__doc__)
    rows = read(sys.argv[2])
    if not rows:
        sys.exit("plot_soak.py: %s has no rows" % sys.argv[2])
    (plot_map if sys.argv[1] == "map" else plot_explore)(rows, sys.argv[3])


if __name__ == "__main__":
    main()
