#!/usr/bin/python3
"""Plots a hapfem-load run: pose -> force latency (p50, p99), contact-model inter-arrival p99
(jitter) and the server's step p99, per time window. Usage: plot_load.py RUN.json OUT.png
(Debian's python3-matplotlib, /usr/bin/python3)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

run = json.load(open(sys.argv[1]))
w = run["windows"]
t = [x["t_s"] for x in w]
fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
top.plot(t, [x["latency_p50_ms"] for x in w], label="pose -> force p50")
top.plot(t, [x["latency_p99_ms"] for x in w], label="pose -> force p99")
top.set_ylabel("latency, ms")
top.legend()
top.grid(alpha=0.3)
bottom.plot(t, [x["model_gap_p99_ms"] for x in w], label="contact-model gap p99 (jitter)")
bottom.plot(t, [x["server_step_p99_ms"] for x in w], label="server step p99")
bottom.set_ylabel("ms")
bottom.set_xlabel("time, s")
bottom.legend()
bottom.grid(alpha=0.3)
s = run["settings"]
totals = run["totals"]["latency_ms"]
fig.suptitle(f"hapfem-load: {s['haptic']} haptic ({s['motion']}), {s['viewers']} viewer; "
             f"latency p50 {totals['p50']:.2f} ms, p99 {totals['p99']:.2f} ms")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=100)
print(f"plot_load.py: wrote {sys.argv[2]}")
