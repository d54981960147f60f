"""Braking in a turn through UQpy's RunModel, checked against slosh evaluate directly.

UQpy draws a Monte-Carlo sample of turn radius, fill and deceleration (MonteCarloSampling),
and RunModel runs a PythonModel whose function calls `slosh evaluate`. RunModel calls a
PythonModel once per sample, so this is one call of slosh per point; the same points in one
call of slosh.evaluate must give the same values to the bit. Exits 1 if they differ.

    python python/recipes/uqpy_runmodel.py --samples 100
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))
import slosh  # noqa: E402

STUDY = ROOT / "studies" / "python" / "brake_turn.toml"
COLUMNS = ["maneuver.radius", "tank.fill", "maneuver.deceleration"]
METRIC = "lltr_max"


def peak_lltr(sample, binary=None):
    """The model UQpy runs: one point (a 1 x 3 array) in, its peak LLTR out."""
    return slosh.evaluate(np.atleast_2d(sample), STUDY, COLUMNS, [METRIC], binary=binary)[0, 0]


def main():
    from UQpy.distributions import Uniform
    from UQpy.run_model.RunModel import RunModel
    from UQpy.run_model.model_execution.PythonModel import PythonModel
    from UQpy.sampling import MonteCarloSampling

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=100, help="Monte-Carlo points (one slosh call each)")
    p.add_argument("--seed", type=int, default=1, help="UQpy's random_state")
    p.add_argument("--binary", help="the slosh binary (default: $SLOSH_BIN, PATH, target/release)")
    a = p.parse_args()
    binary = slosh.find_binary(a.binary)

    # radius 40-120 m, fill 0.3-0.9, deceleration 1-2.5 m/s^2 (UQpy's Uniform is loc, scale)
    inputs = [Uniform(loc=40.0, scale=80.0), Uniform(loc=0.3, scale=0.6), Uniform(loc=1.0, scale=1.5)]
    mc = MonteCarloSampling(distributions=inputs, nsamples=a.samples, random_state=a.seed)
    model = PythonModel(model_script=Path(__file__).name, model_object_name="peak_lltr", binary=binary)
    run = RunModel(model=model, samples=mc.samples)
    y_uqpy = np.array(run.qoi_list, dtype=float)

    y_direct = slosh.evaluate(mc.samples, STUDY, COLUMNS, [METRIC], binary=binary)[:, 0]
    print(f"uqpy_runmodel: {METRIC} of {STUDY.relative_to(ROOT)} at {a.samples} Monte-Carlo points")
    for name, y, calls in (("RunModel", y_uqpy, a.samples), ("direct", y_direct, 1)):
        print(f"uqpy_runmodel: {name:<8} mean {np.mean(y):.6f}  std {np.std(y, ddof=1):.6f}  "
              f"min {np.min(y):.6f}  max {np.max(y):.6f}  ({calls} call(s) of slosh evaluate)")
    if y_uqpy.tobytes() == y_direct.tobytes():
        print(f"uqpy_runmodel: identical: all {a.samples} values equal to the bit")
    else:
        n = int(np.sum(y_uqpy != y_direct))
        print(f"uqpy_runmodel: DIFFER: {n} of {a.samples} values")
        sys.exit(1)


if __name__ == "__main__":
    main()
