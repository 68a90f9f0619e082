#!/usr/bin/env python3
"""Entropy curves of a `csqmi compare` run, overlaid per policy (Charrow et al. 2015, Fig. 8).

usage: plot_compare.py OUT_DIR   (reads OUT_DIR/runs.json and OUT_DIR/seed*_*/metrics.csv,
writes OUT_DIR/entropy_compare.png)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"csqmi": "tab:blue", "frontier": "tab:red", "mi": "tab:green"}


def main(out):
    runs = json.load(open(os.path.join(out, "runs.json")))
    fig, ax = plt.subplots(figsize=(7, 4))
    seen = set()
    for r in runs:
        path = os.path.join(out, "seed%d_%s" % (r["seed"], r["policy"]), "metrics.csv")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        t = [float(x["time_s"]) for x in rows]
        h = [float(x["entropy_bits"]) for x in rows]
        label = r["policy"] if r["policy"] not in seen else None
        seen.add(r["policy"])
        ax.plot(t, h, color=COLORS.get(r["policy"], "black"), alpha=0.8, linewidth=1.0,
                linestyle="--" if r["cut_off"] else "-", label=label)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("entropy of the observable cells (bits)")
    ax.grid(True, alpha=0.3)
    ax.legend(title="policy (dashed: cut off)", fontsize=8)
    ax.set_title("%d runs" % len(runs), fontsize=10)
    tmp = os.path.join(out, "entropy_compare.tmp.png")
    fig.savefig(tmp, dpi=120, bbox_inches="tight")
    os.replace(tmp, os.path.join(out, "entropy_compare.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
