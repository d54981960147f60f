"""P(wheel lift) on the winding road with OpenTURNS' subset sampling, beside slosh's own.

The mean speed is normal, N(66, 7) km/h, and the fill uniform on [0.3, 0.7]; a wheel lifts
when lltr_max reaches 1. OpenTURNS runs SubsetSampling over a PythonFunction whose
func_sample calls `slosh evaluate` once per sample it asks for (one call per level); then
`slosh run` of the same study with a `method = "subset"` design over the same distributions
gives slosh's estimate (rare_event.json). The two agree when their logarithms differ by less
than 1.96 sqrt(cov_ot^2 + cov_slosh^2). Exits 1 if they do not.

    python python/recipes/openturns_subset.py --samples 2000
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import openturns as ot

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import slosh  # noqa: E402

STUDY = ROOT / "studies" / "python" / "winding_speed.toml"
COLUMNS = ["maneuver.mean_speed_kmh", "tank.fill"]
SPEED = (66.0, 7.0)  # normal: mean, sd (km/h)
FILL = (0.3, 0.7)  # uniform
THRESHOLD = 1.0  # lltr_max >= 1: a wheel lifts
P0 = 0.1


def openturns_estimate(samples, seed, binary):
    calls = []

    def func_sample(X):
        calls.append(len(X))
        return slosh.evaluate(np.array(X), STUDY, COLUMNS, ["lltr_max"], binary=binary).tolist()

    g = ot.PythonFunction(len(COLUMNS), 1, func_sample=func_sample)
    inputs = ot.JointDistribution([ot.Normal(*SPEED), ot.Uniform(*FILL)])
    event = ot.ThresholdEvent(
        ot.CompositeRandomVector(g, ot.RandomVector(inputs)), ot.GreaterOrEqual(), THRESHOLD
    )
    ot.RandomGenerator.SetSeed(seed)
    algo = ot.SubsetSampling(event)
    algo.setConditionalProbability(P0)
    algo.setMaximumOuterSampling(1)
    algo.setBlockSize(samples)  # a level's samples in one func_sample call
    algo.run()
    r = algo.getResult()
    return r.getProbabilityEstimate(), r.getCoefficientOfVariation(), sum(calls), len(calls)


def slosh_estimate(samples, binary, workdir):
    study = workdir / "subset.toml"
    study.write_text(
        STUDY.read_text()
        + f'\n[design]\nmethod = "subset"\nmetric = "lltr_max"\nthreshold = {THRESHOLD!r}\n'
        + f"samples_per_level = {samples}\np0 = {P0!r}\n"
        + f'\n[design.factors]\n"{COLUMNS[0]}" = {{ normal = [{SPEED[0]!r}, {SPEED[1]!r}] }}\n'
        + f'"{COLUMNS[1]}" = {{ uniform = [{FILL[0]!r}, {FILL[1]!r}] }}\n'
    )
    out = workdir / "results"
    subprocess.run([binary, "run", str(study), "--out", str(out), "--quiet"], check=True)
    r = json.loads((out / "rare_event.json").read_text())
    return r["probability"], r["cov"], r["runs"], len(r["levels"])


def monte_carlo(runs, seed, binary):
    """Plain Monte Carlo of the same event: one call of slosh evaluate, Wilson 95 % interval."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.normal(*SPEED, runs), rng.uniform(*FILL, runs)])
    k = int(np.sum(slosh.evaluate(X, STUDY, COLUMNS, ["lltr_max"], binary=binary)[:, 0] >= THRESHOLD))
    z, ph = 1.96, k / runs
    mid, half = ph + z * z / (2 * runs), z * math.sqrt(ph * (1 - ph) / runs + z * z / (4 * runs * runs))
    return k, ph, (mid - half) / (1 + z * z / runs), (mid + half) / (1 + z * z / runs)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=2000, help="samples per level, both methods")
    p.add_argument("--seed", type=int, default=1, help="OpenTURNS' seed (slosh's: the study's)")
    p.add_argument("--mc", type=int, default=0, metavar="RUNS", help="also plain Monte Carlo with RUNS runs")
    p.add_argument("--binary", help="the slosh binary (default: $SLOSH_BIN, PATH, target/release)")
    a = p.parse_args()
    binary = slosh.find_binary(a.binary)

    p_ot, cov_ot, runs_ot, calls = openturns_estimate(a.samples, a.seed, binary)
    with tempfile.TemporaryDirectory() as tmp:
        p_sl, cov_sl, runs_sl, levels = slosh_estimate(a.samples, binary, Path(tmp))

    print(f"openturns_subset: P(lltr_max >= {THRESHOLD:g}) on {STUDY.relative_to(ROOT)}, "
          f"mean speed ~ N{SPEED} km/h, fill ~ U{FILL}, {a.samples} samples per level")
    for name, pf, cov, what in (
        ("OpenTURNS", p_ot, cov_ot, f"{runs_ot} runs in {calls} call(s) of slosh evaluate"),
        ("slosh", p_sl, cov_sl, f"{runs_sl} runs in {levels} levels"),
    ):
        lo, hi = pf * math.exp(-1.96 * cov), pf * math.exp(1.96 * cov)
        print(f"openturns_subset: {name:<9} P = {pf:.3e}  c.o.v. {cov:.3f}  "
              f"95 % band {lo:.3e} .. {hi:.3e}  ({what})")
    if a.mc:
        k, ph, lo, hi = monte_carlo(a.mc, a.seed, binary)
        print(f"openturns_subset: plain MC  P = {ph:.3e}  {k} of {a.mc} runs  "
              f"Wilson 95 % {lo:.3e} .. {hi:.3e}")
    gap = abs(math.log(p_ot / p_sl))
    bound = 1.96 * math.hypot(cov_ot, cov_sl)
    verdict = "agree" if gap <= bound else "DISAGREE"
    print(f"openturns_subset: {verdict}: |ln(P_ot / P_slosh)| = {gap:.3f}, "
          f"bound 1.96 sqrt(cov_ot^2 + cov_slosh^2) = {bound:.3f}")
    if verdict != "agree":
        sys.exit(1)


if __name__ == "__main__":
    main()
