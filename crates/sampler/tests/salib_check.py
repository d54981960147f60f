#!/usr/bin/env python3
"""Reference indices from SALib for the Rust tests in sensitivity.rs.

Usage: salib_check.py sobol|morris DIR

Reads what the Rust test wrote to DIR (meta.json, runs.csv, resamples.txt), puts the runs
in the order SALib expects from the labels each run carries (the rows arrive shuffled), runs
SALib, and writes DIR/salib.json. Besides SALib's own results it recomputes the bootstrap
intervals with SALib's estimator functions on the resample indices the Rust side drew, so
that the interval formula is checked too (SALib draws its own resamples otherwise).

Needs SALib (1.6) and numpy: pip install "SALib==1.6.0" numpy
"""

import csv
import json
import sys

import numpy as np
from scipy.stats import norm


def read(dir_):
    with open(f"{dir_}/meta.json") as f:
        meta = json.load(f)
    with open(f"{dir_}/runs.csv") as f:
        rows = list(csv.DictReader(f))
    resamples = np.loadtxt(f"{dir_}/resamples.txt", dtype=np.int64, ndmin=2)
    return meta, rows, resamples


def block_offset(label, d, second_order):
    """Position of a block within its base point: A, AB_0.., [BA_0..,] B."""
    k = 2 * d + 2 if second_order else d + 2
    if label == "A":
        return 0
    if label == "B":
        return k - 1
    kind, i = label.split("_")
    i = int(i)
    if kind == "AB":
        return 1 + i
    if kind == "BA" and second_order:
        return 1 + d + i
    raise ValueError(f"unexpected block {label!r}")


def sobol(dir_):
    from SALib.analyze import sobol as salib_sobol

    meta, rows, r = read(dir_)
    d, second = meta["factors"], meta["second_order"]
    names = [f"x{i}" for i in range(d)]
    problem = {"num_vars": d, "names": names, "bounds": [[0.0, 1.0]] * d}
    key = lambda row: (
        int(row["scramble"]),
        int(row["sample"]),
        block_offset(row["block"], d, second),
    )
    rows.sort(key=key)
    y = np.array([float(row["y"]) for row in rows])
    si = salib_sobol.analyze(
        problem, y, calc_second_order=second, num_resamples=10,
        conf_level=meta["confidence"], print_to_console=False, seed=1,
    )
    out = {"S1": list(si["S1"]), "ST": list(si["ST"])}
    if second:
        out["S2"] = [si["S2"][i, j] for i in range(d) for j in range(i + 1, d)]

    # Bootstrap intervals on the Rust side's resample indices, with SALib's estimators.
    # `r` is (resamples, bases); SALib indexes A[r] with r of shape (bases, resamples).
    y = (y - y.mean()) / y.std()
    n = y.size // (2 * d + 2 if second else d + 2)
    A, B, AB, BA = salib_sobol.separate_output_values(y, d, n, second)
    rr = r.T
    z = norm.ppf(0.5 + meta["confidence"] / 2)
    out["S1_conf"] = [
        z * salib_sobol.first_order(A[rr], AB[rr, j], B[rr]).std(ddof=1) for j in range(d)
    ]
    out["ST_conf"] = [
        z * salib_sobol.total_order(A[rr], AB[rr, j], B[rr]).std(ddof=1) for j in range(d)
    ]
    if second:
        out["S2_conf"] = [
            z * salib_sobol.second_order(A[rr], AB[rr, j], AB[rr, k], BA[rr, j], B[rr]).std(ddof=1)
            for j in range(d)
            for k in range(j + 1, d)
        ]
    return out


def morris(dir_):
    from SALib.analyze import morris as salib_morris

    meta, rows, r = read(dir_)
    d, levels = meta["factors"], meta["levels"]
    names = [f"x{i}" for i in range(d)]
    problem = {"num_vars": d, "names": names, "bounds": meta["bounds"]}
    rows.sort(key=lambda row: (int(row["trajectory"]), int(row["step"])))
    x = np.array([[float(row[n]) for n in names] for row in rows])
    y = np.array([float(row["y"]) for row in rows])
    si = salib_morris.analyze(
        problem, x, y, num_resamples=10, conf_level=meta["confidence"],
        print_to_console=False, num_levels=levels, seed=1,
    )
    out = {k: [float(v) for v in si[k]] for k in ("mu", "mu_star", "sigma")}
    # The interval of mu_star on the Rust side's resamples of trajectories.
    ee = salib_morris._compute_elementary_effects(
        x, y, d + 1, salib_morris._compute_delta(levels)
    )
    z = norm.ppf(0.5 + meta["confidence"] / 2)
    out["mu_star_conf"] = [
        z * np.abs(ee[j][r]).mean(axis=1).std(ddof=1) for j in range(d)
    ]
    return out


def main():
    method, dir_ = sys.argv[1], sys.argv[2]
    out = {"sobol": sobol, "morris": morris}[method](dir_)
    with open(f"{dir_}/salib.json", "w") as f:
        json.dump({k: [float(v) for v in vs] for k, vs in out.items()}, f)


if __name__ == "__main__":
    main()
