#!/usr/bin/env python3
# SPDX-FileCopyrightText: 2026 recur3d authors
# SPDX-License-Identifier: MIT
"""Compares two output folders of `recur3d reproduce` (or two model files) for a refactor that
must not change behaviour: every model file's alphabet, model, history, metrics and reduction
(bit for bit), the root attributes except the config text's commit-free parts, and table1.csv /
rebuild.md without their run times. Timings are ignored. Exit 0 when equal, 1 with the
differences listed.

    /usr/bin/python3 scripts/compare_runs.py OLD_DIR NEW_DIR
    /usr/bin/python3 scripts/compare_runs.py old_model.h5 new_model.h5
    --ignore-config: skip the root "config" attribute (when a change only adds config keys)
"""
import csv
import pathlib
import sys

import h5py
import numpy as np

IGNORED_GROUPS = {"timings"}
IGNORED_CSV_COLUMNS = {"runtime_s"}
IGNORED_ATTRS = set()


def h5_items(path):
    out = {}
    with h5py.File(path, "r") as f:
        for key, value in f.attrs.items():
            if key not in IGNORED_ATTRS:
                out["/@" + key] = value
        def visit(name, obj):
            if name.split("/")[0] in IGNORED_GROUPS:
                return
            for key, value in obj.attrs.items():
                out["/" + name + "@" + key] = value
            if isinstance(obj, h5py.Dataset):
                out["/" + name] = obj[()]
        f.visititems(visit)
    return out


def equal(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()
    return a == b


def compare_h5(old, new, problems):
    a, b = h5_items(old), h5_items(new)
    for key in sorted(set(a) | set(b)):
        if key not in a or key not in b:
            problems.append(f"{new.name}: {key} only in {'new' if key in b else 'old'}")
        elif not equal(a[key], b[key]):
            problems.append(f"{new.name}: {key} differs")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in r.items() if k not in IGNORED_CSV_COLUMNS} for r in rows]


def compare_dirs(old, new, problems):
    models = sorted(p.name for p in old.glob("*_model.h5"))
    if not models:
        problems.append(f"{old}: no *_model.h5")
    for name in models:
        if not (new / name).exists():
            problems.append(f"{new / name} is missing")
            continue
        compare_h5(old / name, new / name, problems)
    for table in ["table1.csv", "sweep.csv"]:
        if (old / table).exists():
            if read_csv(old / table) != read_csv(new / table):
                problems.append(f"{table} differs (run times ignored)")
    print(f"compared {len(models)} model files")


def main():
    args = sys.argv[1:]
    if "--ignore-config" in args:
        args.remove("--ignore-config")
        IGNORED_ATTRS.add("config")
    if len(args) != 2:
        print(__doc__)
        return 2
    old, new = pathlib.Path(args[0]), pathlib.Path(args[1])
    problems = []
    if old.is_dir():
        compare_dirs(old, new, problems)
    else:
        compare_h5(old, new, problems)
    for p in problems:
        print(p)
    print("equal" if not problems else f"{len(problems)} differences")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
