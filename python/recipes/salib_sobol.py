"""Sobol' indices of braking in a turn with SALib, beside slosh's own Saltelli design.

SALib samples (ProblemSpec.sample_sobol), `slosh evaluate` runs the whole matrix in one call,
SALib analyses (analyze_sobol); then `slosh run` of the same factors and ranges with
`method = "saltelli"` gives slosh's indices, and each S1 and ST is compared with its
counterpart: they agree when they differ by less than the 95 % interval of a difference,
sqrt(conf_salib^2 + conf_slosh^2). Exits 1 if any index disagrees.

    python python/recipes/salib_sobol.py --samples 1024
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from SALib import ProblemSpec

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import slosh  # noqa: E402

STUDY = ROOT / "studies" / "python" / "brake_turn.toml"
METRICS = ["lltr_max", "axle_load_min_rear"]  # how close a wheel comes to lifting; how far braking unloads the rear axle
FACTORS = {  # key: (lo, hi), uniform
    "maneuver.radius": (40.0, 120.0),
    "tank.fill": (0.3, 0.9),
    "maneuver.deceleration": (1.0, 2.5),
}


def slosh_saltelli(samples, resamples, binary, workdir):
    """slosh's indices: the study with a Saltelli design of the same factors appended."""
    factors = "\n".join(f'"{k}" = {{ uniform = [{lo!r}, {hi!r}] }}' for k, (lo, hi) in FACTORS.items())
    study = workdir / "saltelli.toml"
    study.write_text(
        STUDY.read_text()
        + f'\n[design]\nmethod = "saltelli"\nsamples = {samples}\nscrambles = 1\n'
        + f"\n[design.factors]\n{factors}\n"
        + f"\n[analysis]\nmetrics = {METRICS!r}\nresamples = {resamples}\nconfidence = 0.95\n".replace("'", '"')
    )
    out = workdir / "results"
    subprocess.run([binary, "run", str(study), "--out", str(out), "--quiet"], check=True)
    return pq.read_table(out / "sensitivity.parquet").to_pandas().set_index(["metric", "factor"])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=1024, help="N base points, a power of two (runs: 5 N each)")
    p.add_argument("--seed", type=int, default=1, help="seed of SALib's design and bootstrap (slosh's: the study's seed)")
    p.add_argument("--resamples", type=int, default=1000, help="bootstrap resamples of both analyses")
    p.add_argument("--binary", help="the slosh binary (default: $SLOSH_BIN, PATH, target/release)")
    a = p.parse_args()
    if a.samples < 2 or a.samples & (a.samples - 1):
        p.error("--samples: expected a power of two")
    binary = slosh.find_binary(a.binary)
    names = list(FACTORS)

    sp = ProblemSpec({"names": names, "bounds": [list(b) for b in FACTORS.values()], "outputs": METRICS})
    calls = []

    def f(X):
        calls.append(len(X))
        return slosh.evaluate(X, STUDY, names, METRICS, binary=binary)

    sp.sample_sobol(a.samples, calc_second_order=False, seed=a.seed)
    sp.evaluate(f)
    sp.analyze_sobol(calc_second_order=False, num_resamples=a.resamples, conf_level=0.95, seed=a.seed)
    print(f"salib_sobol: {STUDY.relative_to(ROOT)}, N = {a.samples}, "
          f"{len(sp.results)} runs in {len(calls)} call(s) of slosh evaluate")
    for m, y in zip(METRICS, sp.results.T):
        print(f"salib_sobol: {m}: mean {np.mean(y):.4f}, std {np.std(y):.4f}, "
              f"min {np.min(y):.4f}, max {np.max(y):.4f}")

    with tempfile.TemporaryDirectory() as tmp:
        ours = slosh_saltelli(a.samples, a.resamples, binary, Path(tmp))

    print(f"{'metric':<20}{'factor':<23}{'index':<6}{'SALib':>17}{'slosh':>18}{'|diff|':>9}{'bound':>9}")
    bad = 0
    for m in METRICS:
        for i, name in enumerate(names):
            for index in ("S1", "ST"):
                s, sc = sp.analysis[m][index][i], sp.analysis[m][index + "_conf"][i]
                o, oc = ours.loc[(m, name), index], ours.loc[(m, name), index + "_conf"]
                diff, bound = abs(s - o), float(np.hypot(sc, oc))
                ok = diff <= bound + 1e-12
                bad += not ok
                print(f"{m:<20}{name:<23}{index:<6}{s:>8.4f} ± {sc:.4f}{o:>9.4f} ± {oc:.4f}"
                      f"{diff:>9.4f}{bound:>9.4f}  {'agree' if ok else 'DISAGREE'}")
    n = 2 * len(names) * len(METRICS)
    if bad:
        print(f"salib_sobol: DISAGREE: {bad} of {n} indices differ by more than their 95 % intervals")
        sys.exit(1)
    print(f"salib_sobol: agree: all {n} indices within their 95 % intervals")


if __name__ == "__main__":
    main()
