#!/usr/bin/env python3
"""Charts of bench/speed_accuracy: one PNG per case, error against wall-clock time (log-log), one
curve per model; the cheapest run within the case's tolerance is marked.
usage: plot_speed_accuracy.py speed_accuracy.csv OUTDIR"""
import csv, os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

# the tolerance of each case: the one its tests use, or the one docs/speed-accuracy.md argues
TOL = {"hertz_impact": 0.01, "tube_ode": 1e-6, "kerf": 0.20,
       "poiseuille": 0.02,                                    # test: d/40 within 2 % (Morris: ~1 %)
       "dam_break": 0.3,                                      # Z units: ~10 % of Z over the points
       "taylor_bar_length": 0.02, "taylor_bar_foot": 0.05,    # the Taylor-bar test's bounds
       "nozzle_grain_exit": 0.05, "nozzle_water_exit": 0.05,  # 5 % of the study's speeds
       "nozzle_grain_vs_finest": 0.01,                        # 1 % of the finest one-way run
       "nozzle_window_water": 0.01,                           # SPH free jet: 1 % of its 600 m/s
       "kerf_fem_removal": 0.5}                               # FEM removal within a factor 1.5-2 of the law

rows = list(csv.DictReader(open(sys.argv[1])))
out = sys.argv[2]
for case in sorted({r["case"] for r in rows}):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    sub = [r for r in rows if r["case"] == case]
    best = None
    for model in sorted({r["model"] for r in sub}):
        pts = [(float(r["wall_s"]), max(float(r["error"]), 1e-17), r["resolution"]) for r in sub
               if r["model"] == model and r["error"] not in ("", "nan", "NaN")]
        pts.sort()
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=model)
        for w, e, res in pts:
            ax.annotate(res, (w, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
            if e <= TOL.get(case, 0) and (best is None or w < best[0]):
                best = (w, e, model, res)
    if case in TOL:
        ax.axhline(TOL[case], color="grey", ls="--", lw=0.8, label=f"tolerance {TOL[case]:g}")
    if best:
        ax.plot([best[0]], [best[1]], "k*", ms=14, label=f"cheapest within tolerance: {best[2]}, {best[3]}")
    ax.set_xlabel("wall-clock time per run (s)")
    ax.set_ylabel(sub[0]["error_metric"])
    ax.set_title(case)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"speed_accuracy_{case}.png"), dpi=120)
    plt.close(fig)
