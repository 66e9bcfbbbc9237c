#!/usr/bin/env python3
"""Plots of `kinoplan-bench plan` results: reads results.json, writes PNGs.

    python bench/plot_plan.py bench-plan/results.json [OUT_DIR]

- time_<scenario>.png: box plot of the first-solution time per planner (successful runs, i.e.
  exact plans that passed the independent re-check), log scale;
- success.png: success rate per scenario and planner (grouped bars);
- cost.png: box plots of the plan duration per scenario and planner.
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _safe(name):
    return name.replace("/", "-")


def _boxplot(ax, series, labels):
    # (the keyword for box labels changed name in matplotlib 3.9: set the ticks instead)
    ax.boxplot(series)
    ax.set_xticks(range(1, len(series) + 1))
    ax.set_xticklabels(labels)


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    path = argv[1]
    out_dir = argv[2] if len(argv) > 2 else os.path.dirname(os.path.abspath(path))
    with open(path) as f:
        data = json.load(f)
    scenarios = [s["name"] for s in data["scenarios"]]
    planners = []
    for row in data["summary"]:
        if row["planner"] not in planners:
            planners.append(row["planner"])
    runs = data["runs"]
    written = []

    for scenario in scenarios:
        series, labels = [], []
        for planner in planners:
            times = [r["first_solution_time"] for r in runs
                     if r["scenario"] == scenario and r["planner"] == planner and r["success"]]
            total = sum(1 for r in runs if r["scenario"] == scenario and r["planner"] == planner and r["applicable"])
            if total == 0:
                continue
            series.append(times if times else [float("nan")])
            labels.append(f"{planner}\n{len(times)}/{total}")
        if not series:
            continue
        fig, ax = plt.subplots(figsize=(1.6 + 1.4 * len(series), 4))
        _boxplot(ax, series, labels)
        ax.set_yscale("log")
        ax.set_ylabel("first solution time (s)")
        ax.set_title(scenario)
        ax.grid(True, axis="y", which="both", alpha=0.3)
        fig.tight_layout()
        name = os.path.join(out_dir, f"time_{_safe(scenario)}.png")
        fig.savefig(name, dpi=120)
        plt.close(fig)
        written.append(name)

    rate = {(r["scenario"], r["planner"]): r["success_rate"] for r in data["summary"] if r["applicable"]}
    fig, ax = plt.subplots(figsize=(2 + 1.5 * len(scenarios), 4))
    width = 0.8 / max(1, len(planners))
    for k, planner in enumerate(planners):
        xs = [i + (k - (len(planners) - 1) / 2) * width for i in range(len(scenarios))]
        ys = [100 * (rate.get((s, planner)) or 0.0) for s in scenarios]
        ax.bar(xs, ys, width=width, label=planner)
    ax.set_xticks(range(len(scenarios)))
    ax.set_xticklabels(scenarios, rotation=20, ha="right")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    ax.legend()
    fig.tight_layout()
    name = os.path.join(out_dir, "success.png")
    fig.savefig(name, dpi=120)
    plt.close(fig)
    written.append(name)

    fig, axes = plt.subplots(1, len(scenarios), figsize=(3 * len(scenarios), 4), squeeze=False)
    for ax, scenario in zip(axes[0], scenarios):
        series, labels = [], []
        for planner in planners:
            costs = [r["cost"] for r in runs
                     if r["scenario"] == scenario and r["planner"] == planner and r["success"]]
            series.append(costs if costs else [float("nan")])
            labels.append(planner)
        _boxplot(ax, series, labels)
        ax.set_title(scenario, fontsize=9)
        ax.tick_params(axis="x", rotation=45)
    axes[0][0].set_ylabel("plan duration (s)")
    fig.tight_layout()
    name = os.path.join(out_dir, "cost.png")
    fig.savefig(name, dpi=120)
    plt.close(fig)
    written.append(name)

    for name in written:
        print(name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
