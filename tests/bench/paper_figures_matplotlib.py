#!/usr/bin/env python3
"""The plotting script a user would otherwise write: the six paper figures from a run's
trajectory.csv with pandas and matplotlib, as boomsim draws them (same curves, titles, labels,
legends, grid, a transient zoom inset on Figs. 1, 2, 4 and 6, the path's start and end marks
on Fig. 3), 1600x1000 pixels at 200 dpi, each as PNG and SVG. figures_bench runs it whole (a
process: python's start, the imports, the drawing, the files) beside `boomsim figures`.

usage: /usr/bin/python3 tests/bench/paper_figures_matplotlib.py RUN_DIR OUT_DIR
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas  # noqa: E402

BLUE, GREY = "#0072b2", "#555555"


def time_figure(t, curves, title, ylabel, zoom):
    fig, ax = plt.subplots(figsize=(8, 5), dpi=200)
    for y, label, dashed in curves:
        ax.plot(t, y, "--" if dashed else "-", color=GREY if dashed else BLUE, label=label,
                linewidth=1.2)
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if zoom:  # the first second, where the transient is
        inset = ax.inset_axes([0.55, 0.12, 0.4, 0.35])
        first = t <= 1.0
        for y, _, dashed in curves:
            inset.plot(t[first], y[first], "--" if dashed else "-",
                       color=GREY if dashed else BLUE, linewidth=1.0)
        inset.grid(True, alpha=0.3)
        inset.tick_params(labelsize=6)
    return fig


def main():
    run, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    d = pandas.read_csv(os.path.join(run, "trajectory.csv"))
    t = d["t"]
    figures = {
        "fig1_theta2_tracking": time_figure(
            t, [(d["theta2"], r"$\theta_2$", False), (d["r2"], r"$r_2$ (reference)", True)],
            r"Fig. 1  Tracking of $\theta_2$", r"$\theta_2$ [rad]", True),
        "fig2_theta2_error": time_figure(
            t, [(d["theta2"] - d["r2"], r"$e_{\theta_2}$", False)],
            r"Fig. 2  Tracking error of $\theta_2$", r"$e_{\theta_2} = \theta_2 - r_2$ [rad]",
            True),
        "fig4_platform_x_error": time_figure(
            t, [(d["x"] - d["x_ref"], "$e_x$", False)],
            "Fig. 4  Horizontal error of the work platform", "$e_x = x - x_{ref}$ [m]", True),
        "fig5_q11": time_figure(t, [(d["q11"], "$q_{11}$", False)],
                                "Fig. 5  Modal coordinate $q_{11}$", "$q_{11}$ [m]", False),
        "fig6_Q2": time_figure(t, [(d["Q2"], "$Q_2$", False)],
                               "Fig. 6  Generalized force $Q_2$", "$Q_2$ [N m]", True),
    }
    fig, ax = plt.subplots(figsize=(8, 5), dpi=200)
    ax.plot(d["x"], d["y"], "-", color=BLUE, label="platform", linewidth=1.2)
    ax.plot(d["x_ref"], d["y_ref"], "--", color=GREY, label="reference", linewidth=1.2)
    ax.plot(d["x"].iloc[0], d["y"].iloc[0], "o", color=BLUE, label="start")
    ax.plot(d["x"].iloc[-1], d["y"].iloc[-1], "s", color=BLUE, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Fig. 3  Path of the work platform")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    figures["fig3_platform_path"] = fig
    for name, fig in figures.items():
        for ext in ("png", "svg"):
            fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=200)
        plt.close(fig)


if __name__ == "__main__":
    main()
