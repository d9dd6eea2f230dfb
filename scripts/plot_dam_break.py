#!/usr/bin/env python3
"""Chart of examples/dam_break: surge front Z = front / a against T = t sqrt(2 g / a), with the
Martin & Moyce (1952) measurements (docs/reference-data.md).
usage: plot_dam_break.py OUTDIR  (reads OUTDIR/front.csv, writes OUTDIR/front.png)"""
import csv, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "front.csv"))))
T = [float(r["T"]) for r in rows]
Z = [float(r["Z"]) for r in rows]
MM = [(0.832, 1.217), (1.997, 2.292), (3.345, 4.134), (5.091, 6.980), (6.822, 9.986), (9.237, 13.970)]
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(T, Z, "-", label="awj SPH")
ax.plot([p[0] for p in MM], [p[1] for p in MM], "ks", label="Martin & Moyce (1952)")
ax.set_xlim(0, max(T) * 1.05)
ax.set_ylim(0, max(Z) * 1.2)
ax.set_xlabel("T = t sqrt(2 g / a)")
ax.set_ylabel("Z = front / a")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "front.png"), dpi=120)
