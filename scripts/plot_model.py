#!/usr/bin/python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Plots of one recur3d model file, like the paper's figures.

    plot_model.py MODEL.h5 --out DIR [--label NAME] [--quiet]

writes DIR/NAME_bic.png (the BIC against the alphabet size over the accepted learning rounds,
like Fig. 4b) and DIR/NAME_instances.png (instances per word, sorted descending, like Fig. 6
right). NAME defaults to the model file's stem. Exit 1 with one line on stderr for a missing,
unreadable or foreign file. Needs python3-matplotlib, python3-h5py and python3-numpy (Debian).
"""
import argparse
import os
import sys

MODEL_FORMAT = "recur3d.model"


def fail(message):
    print(f"plot_model.py: error: {message}", file=sys.stderr)
    sys.exit(1)


def read_model(path):
    """The columns the plots need, checked; exits 1 on a missing or foreign file."""
    import h5py
    import numpy as np

    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: not an HDF5 file ({e})")
    with f:
        fmt = f.attrs.get("format")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        if fmt != MODEL_FORMAT:
            fail(f"{path}: expected root attribute format='{MODEL_FORMAT}', found {fmt!r}")
        needed = ["history/alphabet_size", "history/bic", "history/accepted_feature",
                  "history/round", "model/word", "alphabet/point_offsets"]
        for name in needed:
            if name not in f:
                fail(f"{path}: expected dataset /{name}, found none")
        history = {k: np.asarray(f["history/" + k][()]) for k in
                   ("round", "alphabet_size", "bic", "accepted_feature")}
        lengths = {k: v.shape for k, v in history.items()}
        if len({v for v in lengths.values()}) != 1 or any(len(s) != 1 for s in lengths.values()):
            fail(f"{path}: expected /history columns of one length, found shapes {lengths}")
        words = np.asarray(f["model/word"][()]).astype(np.int64)
        # point_offsets has |A| + 1 entries (CSR layout of the word points).
        alphabet_size = max(int(np.asarray(f["alphabet/point_offsets"]).shape[0]) - 1, 0)
        command = f.attrs.get("command", "")
        if isinstance(command, bytes):
            command = command.decode()
    return history, words, alphabet_size, command


def save(fig, path):
    tmp = path + ".tmp.png"
    fig.savefig(tmp)
    os.replace(tmp, path)


def whole_numbers(axis):
    """Ticks only at whole numbers: the axis counts words or instances."""
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def plot_bic(history, out_path, label):
    import matplotlib.pyplot as plt

    # Accepted rounds: round 0 (the empty alphabet) and every round that added a word.
    accepted = (history["accepted_feature"] >= 0) | (history["round"] == 0)
    size = history["alphabet_size"][accepted]
    bic = history["bic"][accepted]
    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=120)
    if size.size:
        ax.plot(size, bic, "-o", color="#1f5fbf", markersize=3, linewidth=1.5)
        # Words are only accepted when the BIC drops, so the last accepted round is the final
        # alphabet (before instance reduction).
        ax.plot(size[-1], bic[-1], "o", color="#e8b000", markersize=7,
                label=f"final: {int(size[-1])} words")
        ax.legend(loc="upper right", frameon=False)
    else:
        ax.text(0.5, 0.5, "no learning history (encoded model)", ha="center", va="center",
                transform=ax.transAxes)
    ax.set_xlabel("alphabet size |A|")
    whole_numbers(ax.xaxis)
    ax.set_ylabel("BIC")
    ax.set_title(f"{label}: BIC during learning")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, out_path)
    plt.close(fig)


def plot_instances(words, alphabet_size, out_path, label):
    import matplotlib.pyplot as plt
    import numpy as np

    if words.size and (words.min() < 0 or words.max() >= max(alphabet_size, 1)):
        fail(f"{out_path}: /model/word holds ids outside 0..{alphabet_size - 1}")
    counts = np.bincount(words, minlength=alphabet_size) if alphabet_size else np.zeros(0)
    counts = np.sort(counts)[::-1]
    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=120)
    if counts.size:
        colours = ["#e8b000"] + ["#2f6ee6"] * (counts.size - 1)  # most frequent yellow
        ax.bar(np.arange(1, counts.size + 1), counts, width=0.85, color=colours)
        ax.set_xlim(0.3, counts.size + 0.7)
    ax.set_xlabel("word (sorted by occurrence)")
    ax.set_ylabel("instances")
    whole_numbers(ax.xaxis)
    whole_numbers(ax.yaxis)
    ax.set_title(f"{label}: {int(words.size)} instances of {alphabet_size} words")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    save(fig, out_path)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", help="recur3d model file (.h5)")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--label", help="file name prefix and plot title (default: model stem)")
    parser.add_argument("--quiet", action="store_true", help="do not print the written paths")
    args = parser.parse_args(argv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import h5py  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        fail(f"missing Python package ({e}); install python3-matplotlib python3-h5py "
             "python3-numpy")
    label = args.label or os.path.splitext(os.path.basename(args.model))[0]
    history, words, alphabet_size, _ = read_model(args.model)
    os.makedirs(args.out, exist_ok=True)
    bic_path = os.path.join(args.out, f"{label}_bic.png")
    inst_path = os.path.join(args.out, f"{label}_instances.png")
    plot_bic(history, bic_path, label)
    plot_instances(words, alphabet_size, inst_path, label)
    if not args.quiet:
        print(bic_path)
        print(inst_path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
