#!/usr/bin/python3
"""Prints the Markdown tables of docs/PERFORMANCE.md from hapfem-bench JSON: a summary per mesh
size (the reference, the robust solver at its defaults on 1 and 2 threads, one group) and the
Fig. 1 matrix (median step per group count and bind mode).

Usage: scripts/perf_table.py bench.json   (Debian's /usr/bin/python3)
"""
import json
import sys


def config(r):
    if r["method"] == "corotated-reference":
        return "per-element corotated reference"
    groups = f"{r['groups']} group{'s' if r['groups'] > 1 else ''}"
    return f"robust, auto ({groups})" if r["mode"] == "robust-auto" else f"{r['mode']}, {groups}"


def summary(rows):
    reference = {r["tets"]: r for r in rows if r["method"] == "corotated-reference"}
    print("| tets | configuration | threads | median ms | p99 ms | max ms | floor ms | step / floor "
          "| reference / step | gap / size | tip vs reference | RSS MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if not (r["method"] == "corotated-reference" or r["mode"] == "robust-auto"
                or (r["mode"] == "robust" and r["groups"] == 1 and r["threads"] == 1)):
            continue
        ref = reference.get(r["tets"])
        grouped = r["method"] != "corotated-reference"
        cells = [str(r["tets"]), config(r), str(r["threads"]), f"{r['step_ms_median']:.3f}",
                 f"{r['step_ms_p99']:.3f}", f"{r['step_ms_max']:.3f}"]
        if grouped:
            cells += [f"{r['floor_ms']:.3f}", f"{r['step_ms_median'] / r['floor_ms']:.2f}",
                      f"{ref['step_ms_median'] / r['step_ms_median']:.1f}" if ref else "–",
                      f"{r['gap_rel']:.1e}",
                      f"{100 * abs(r['tip_z_at_reference_steps_m'] / ref['tip_z_at_reference_steps_m'] - 1):.2f}%"
                      if ref else "–"]
        else:
            cells += ["–"] * 5
        cells.append(f"{r['rss_kb'] / 1024:.0f}")
        print("| " + " | ".join(cells) + " |")


def matrix(rows):
    sizes = sorted({r["tets"] for r in rows})
    columns = sorted({(r["mode"], r["groups"]) for r in rows
                      if r["mode"] in ("robust", "faithful")}, key=lambda c: (c[0] != "robust", c[1]))
    print("| tets | " + " | ".join(f"{m} {g}" for m, g in columns) + " |")
    print("|---|" + "---|" * len(columns))
    for tets in sizes:
        cells = []
        for mode, groups in columns:
            hit = [r for r in rows if r["tets"] == tets and r["mode"] == mode
                   and r["groups"] == groups and r["threads"] == 1]
            cells.append(f"{hit[0]['step_ms_median']:.3f}" if hit else "–")
        print(f"| {tets} | " + " | ".join(cells) + " |")


def main(path):
    with open(path) as f:
        data = json.load(f)
    summary(data["rows"])
    print()
    matrix(data["rows"])
    h = data["headline"]
    print()
    print(f"Headline: {h['max_tets_1khz_1thread']} tets (1 thread), {h['max_tets_1khz_2threads']} "
          f"tets (2 threads) at p99 <= 0.9 ms; at 24k tets {h['speedup_vs_reference_24k']:.1f}x the "
          f"reference, tip {100 * h['tip_difference_vs_reference_24k']:.2f}% from it.")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
