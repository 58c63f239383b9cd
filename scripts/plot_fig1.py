#!/usr/bin/python3
"""Plots the paper's Fig. 1 from hapfem-bench JSON: step time against tets, per group count.

Usage: scripts/plot_fig1.py bench.json fig1.png   (Debian's python3-matplotlib, /usr/bin/python3)
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(json_path, png_path):
    with open(json_path) as f:
        rows = json.load(f)["rows"]
    fig, ax = plt.subplots(figsize=(11, 5.5))
    reference = sorted((r["tets"], r["step_ms_median"]) for r in rows if r["method"] == "corotated-reference")
    if reference:
        ax.plot(*zip(*reference), "k--o", label="per-element corotated (reference)")
    for mode, style in (("robust", "-"), ("faithful", ":")):
        groups = sorted({r["groups"] for r in rows if r["mode"] == mode})
        for g in groups:
            pts = sorted((r["tets"], r["step_ms_median"]) for r in rows
                         if r["mode"] == mode and r["groups"] == g and r["threads"] == 1)
            if pts:
                ax.plot(*zip(*pts), style, marker="s", label=f"{mode}, {g} group{'s' if g > 1 else ''}")
    auto = sorted((r["tets"], r["step_ms_median"], r["groups"]) for r in rows
                  if r["mode"] == "robust-auto" and r["threads"] == 1)
    if auto:
        ax.plot([a[0] for a in auto], [a[1] for a in auto], "b-", lw=2.5, alpha=0.5,
                label="robust, auto group count")
        floor = sorted((r["tets"], r["floor_ms"]) for r in rows
                       if r["mode"] == "robust-auto" and r["threads"] == 1)
        ax.plot(*zip(*floor), color="0.5", ls="--", lw=1, label="floor: one substitution (auto)")
        for tets, ms, g in auto:
            ax.annotate(f"{g}", (tets, ms), textcoords="offset points", xytext=(4, -10),
                        fontsize=7, color="b")
    ax.axhline(1.0, color="r", lw=0.8)
    ax.text(ax.get_xlim()[0], 1.05, "1 kHz", color="r")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("tetrahedra")
    ax.set_ylabel("median step time, ms (1 thread)")
    ax.set_title("Step time against mesh size (cantilever beam, dt = 1 ms)")
    ax.legend(fontsize=7, ncol=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.subplots_adjust(left=0.08, right=0.74, bottom=0.1, top=0.93)
    fig.savefig(png_path, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
