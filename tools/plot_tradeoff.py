#!/usr/bin/env python3
"""Plots of `phongsplat tradeoff`'s results.csv (the rows averaged over views, view == "all").

usage: plot_tradeoff.py RESULTS.csv OUT_DIR
Writes OUT_DIR/psnr_vs_splats.png, angle_vs_splats.png and psnr_vs_ms.png: one line per shading mode.
Needs matplotlib (Debian: python3-matplotlib)."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["view"] == "all"]
    if not rows:
        sys.exit(sys.argv[1] + ": no rows with view 'all'")
    os.makedirs(sys.argv[2], exist_ok=True)
    modes = sorted({r["mode"] for r in rows}, key=["flat", "gouraud", "phong"].index)
    plots = [("psnr_vs_splats", "splats", "psnr_db", "splats", "shading PSNR (dB), inside the silhouettes", True),
             ("angle_vs_splats", "splats", "median_normal_deg", "splats", "median normal angle (degrees)", True),
             ("psnr_vs_ms", "ms_frame", "psnr_db", "frame time (ms)", "shading PSNR (dB), inside the silhouettes", False)]
    for name, x, y, xlabel, ylabel, logx in plots:
        fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
        for mode in modes:
            pts = sorted((float(r[x]), float(r[y])) for r in rows if r["mode"] == mode)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=mode)
        if logx:
            ax.set_xscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(sys.argv[2], name + ".png"))
        plt.close(fig)


if __name__ == "__main__":
    main()
