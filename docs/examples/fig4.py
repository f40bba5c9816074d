#!/usr/bin/env python3
"""Fig. 4 of the paper redrawn from a fig4 run's records (not from its report's CSV).

    PYTHONPATH=build/python python3 docs/examples/fig4.py out/fig4 fig4.png

For each level of oscillation (the maximum number of hidden goals, 1..6) and each measure (θ, β),
the fig4 pipeline's select steps chose one plan per candidate set: EXPD-SELECT (the highest
predicted θ or β), RAND-SELECT and ORACLE-SELECT (the highest ground truth).  The Selection
records (selected_{by}_{level}.rec) carry the chosen plan's ground truth θ*, β*; the Score
records of all candidates (candidate_scores_{level}.rec) give the mean over every candidate, the
dashed line.  Bars: the mean over candidate sets, whiskers: the standard error.
tests/python/test_example.py runs this script on a small fig4 run.
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import explica  # noqa: E402

METHODS = [("expd", "EXPD-SELECT"), ("rand", "RAND-SELECT"), ("oracle", "ORACLE-SELECT")]


def load(run):
    """The selections and candidate scores of a fig4 run as two DataFrames with a `level` column."""
    selections, scores = [], []
    for level in range(1, 7):
        for by in ("theta", "beta"):
            path = run / f"selected_{by}_{level}.rec"
            if path.exists():
                selections.append(explica.to_dataframe(path).assign(level=level, measure=by))
        path = run / f"candidate_scores_{level}.rec"
        if path.exists():
            scores.append(explica.to_dataframe(path).assign(level=level))
    if not selections:
        sys.exit(f"{run}: no selected_*_*.rec files (run `explica run fig4` first)")
    return pd.concat(selections, ignore_index=True), pd.concat(scores, ignore_index=True)


def draw(selections, scores, output):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, by, symbol in zip(axes, ("theta", "beta"), ("θ", "β")):
        truth = f"{by}_true"
        chosen = selections[selections.measure == by]
        # Mean and standard error of the chosen plan's ground truth, per level and method.
        table = chosen.groupby(["level", "method"])[truth].agg(["mean", "sem"]).unstack("method")
        levels = list(table.index)
        width = 0.8 / len(METHODS)
        for i, (method, name) in enumerate(METHODS):
            if ("mean", method) not in table.columns:
                continue
            x = [l + (i - 1) * width for l in levels]
            ax.bar(x, table[("mean", method)], width, yerr=table[("sem", method)].fillna(0), label=name, capsize=2)
        average = scores.groupby("level")[truth].mean()
        ax.plot(list(average.index), list(average.values), "k--", linewidth=1, label="all candidates")
        ax.set_xlabel("level of oscillation (max. hidden goals)")
        ax.set_title(f"ground truth {symbol}* of the selected plan")
        ax.set_xticks(levels)
    axes[0].set_ylabel("mean over candidate sets")
    axes[0].set_ylim(0, 1.05)
    axes[1].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    return table


def main(argv):
    run = pathlib.Path(argv[1] if len(argv) > 1 else "out/fig4")
    output = argv[2] if len(argv) > 2 else "fig4.png"
    selections, scores = load(run)
    draw(selections, scores, output)
    summary = selections.groupby(["measure", "level", "method"]).agg(
        sets=("candidate_set", "nunique"), theta_true=("theta_true", "mean"), beta_true=("beta_true", "mean"))
    print(summary.to_string())
    print(f"wrote {output}")


if __name__ == "__main__":
    main(sys.argv)
