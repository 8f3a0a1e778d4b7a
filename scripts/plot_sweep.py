#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Plots of a recur3d sweep table (sweep.csv, written by `recur3d sweep`).

    plot_sweep.py SWEEP.csv --out DIR [--quiet]

The grid keys are the columns between "point" and "status"; the first is the curve parameter
(e.g. features.delta_m), the second (if any) runs along each curve (e.g. likelihood.lambda).
Writes DIR/compression_vs_inliers.png (compression rate against inliers at 2 sigma and at
sigma, one curve per value of the first key over the second) and DIR/bic_alphabet.png (BIC and
alphabet size against the first key, one curve per value of the second). Rows not "done" are
left out. Each PNG is written to a temporary name and renamed. Exit 1 with one line on stderr
for a missing or malformed table. Needs python3-matplotlib (Debian).
"""
import argparse
import csv
import os
import sys


def fail(message):
    print(f"plot_sweep.py: error: {message}", file=sys.stderr)
    sys.exit(1)


def read_table(path):
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or "point" not in rows[0] or "status" not in rows[0]:
        fail(f"{path}: expected a sweep table with columns point ... status ...")
    header = rows[0]
    keys = header[1:header.index("status")]
    if not keys:
        fail(f"{path}: no grid columns between point and status")
    table = []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            fail(f"{path}: line {n}: expected {len(header)} fields, found {len(row)}")
        record = dict(zip(header, row))
        if record["status"] == "done":
            table.append(record)
    return keys, table


def number(text):
    try:
        return float(text)
    except ValueError:
        return text


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, path)


def groups(table, key):
    """Rows grouped by the value of key, groups in order of first appearance."""
    out = {}
    for r in table:
        out.setdefault(r[key], []).append(r)
    return out


def plot_compression(keys, table, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2), dpi=120, sharey=True)
    along = keys[1] if len(keys) > 1 else None
    for ax, column, title in ((axes[0], "inliers_2sigma", "inliers at 2 sigma"),
                              (axes[1], "inliers", "inliers at sigma (paper)")):
        for value, rows in groups(table, keys[0]).items():
            if along:
                rows = sorted(rows, key=lambda r: number(r[along]))
            x = [100 * float(r[column]) for r in rows]
            y = [100 * float(r["compression_rate"]) for r in rows]
            line, = ax.plot(x, y, "-o", markersize=4, label=f"{keys[0]} = {value}")
            if along:
                for r, xi, yi in zip(rows, x, y):
                    ax.annotate(r[along], (xi, yi), textcoords="offset points", xytext=(4, 3),
                                fontsize=7, color=line.get_color())
        ax.set_xlabel(f"{title} [%]")
        ax.grid(True, alpha=0.3)
        ax.set_title(f"compression against {title}" + (f"\n(labels: {along})" if along else ""),
                     fontsize=9)
    axes[0].set_ylabel("compression rate [%] (lower is smaller)")
    axes[0].legend(fontsize=8, frameon=False)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)


def plot_bic(keys, table, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2), dpi=120)
    series = groups(table, keys[1]) if len(keys) > 1 else {"all": table}
    for value, rows in series.items():
        rows = sorted(rows, key=lambda r: number(r[keys[0]]))
        x = [number(r[keys[0]]) for r in rows]
        label = f"{keys[1]} = {value}" if len(keys) > 1 else None
        axes[0].plot(x, [float(r["bic"]) for r in rows], "-o", markersize=4, label=label)
        axes[1].plot(x, [int(r["alphabet_size"]) for r in rows], "-o", markersize=4, label=label)
    axes[0].set_ylabel("BIC of the final model")
    axes[1].set_ylabel("alphabet size |A|")
    from matplotlib.ticker import MaxNLocator

    axes[1].yaxis.set_major_locator(MaxNLocator(integer=True))  # |A| counts words
    for ax in axes:
        ax.set_xlabel(keys[0])
        ax.grid(True, alpha=0.3)
    if len(keys) > 1:
        axes[1].legend(fontsize=8, frameon=False)
    fig.tight_layout()
    save(fig, path)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("table", help="sweep.csv")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--quiet", action="store_true", help="do not print the written paths")
    args = parser.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
    except ImportError as e:
        fail(f"missing Python package ({e}); install python3-matplotlib")
    keys, table = read_table(args.table)
    if not table:
        fail(f"{args.table}: no finished points to plot")
    os.makedirs(args.out, exist_ok=True)
    paths = [os.path.join(args.out, "compression_vs_inliers.png"),
             os.path.join(args.out, "bic_alphabet.png")]
    plot_compression(keys, table, paths[0])
    plot_bic(keys, table, paths[1])
    if not args.quiet:
        for p in paths:
            print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
