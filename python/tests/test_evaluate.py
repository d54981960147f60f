"""slosh.evaluate against the binary: order, bit equality with `slosh run`, refusals.

    SLOSH_BIN=target/release/slosh python -m unittest discover -s python/tests
"""

import glob
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import slosh  # noqa: E402

# A winding road with a random speed profile (so that each run's seed matters), the modal
# slosh model; the grid study sweeps three keys, a categorical one among them (16 runs).
BASE = """
name = "python-test"
seed = 5
[tank]
fill = 0.5
slosh_model = "modal"
[maneuver]
kind = "winding-road"
road = "paper-583m"
mean_speed_kmh = 40.0
speed_cov = 0.1
correlation_length = 50.0
v_min_fraction = 0.2
"""
GRID = BASE.replace('seed = 5', 'seed = 5\nreplicates = 2') + """
[sweep]
"maneuver.mean_speed_kmh" = [35.0, 50.0]
"tank.cargo" = ["sloshing", "rigid"]
"tank.fill" = [0.4, 0.7]
"""
COLUMNS = ["maneuver.mean_speed_kmh", "tank.cargo", "tank.fill"]
METRICS = [
    "lltr_max", "lltr_front_max", "lltr_rear_max", "lltr_rear_mean", "t_peak",
    "axle_load_min_front", "axle_load_min_rear", "wheel_lift", "speed_mean",
]


class EvaluateTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = Path(cls.tmp.name)
        cls.base = d / "base.toml"
        cls.base.write_text(BASE)
        (d / "grid.toml").write_text(GRID)
        subprocess.run(
            [slosh.find_binary(), "run", str(d / "grid.toml"), "--out", str(d / "grid"),
             "--quiet"],
            check=True,
        )
        runs = pq.read_table(sorted(glob.glob(str(d / "grid" / "runs" / "*.parquet"))))
        cls.runs = runs.to_pandas().sort_values("run").reset_index(drop=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_matches_slosh_run_to_the_bit(self):
        runs = self.runs
        order = np.random.default_rng(1).permutation(len(runs))
        X = runs[COLUMNS].to_numpy(dtype=object)[order]
        seeds = runs["seed"].to_numpy()[order]
        Y = slosh.evaluate(X, self.base, COLUMNS, METRICS, seeds=seeds, ids=order)
        self.assertEqual(Y.shape, (len(runs), len(METRICS)))
        want = runs[METRICS].astype(float).to_numpy()[order]
        # Bit for bit: the same float64 values, and NaN where the parquet has none.
        self.assertTrue(np.array_equal(np.isnan(Y), np.isnan(want)))
        self.assertEqual(np.nan_to_num(Y).tobytes(), np.nan_to_num(want).tobytes())

    def test_order_follows_the_points(self):
        X = np.array([[r, f, a] for r in (50.0, 90.0) for f in (0.35, 0.8) for a in (1.2, 2.4)])
        columns = ["maneuver.radius", "tank.fill", "maneuver.deceleration"]
        brake = Path(__file__).resolve().parents[2] / "studies" / "python" / "brake_turn.toml"
        Y = slosh.evaluate(X, brake, columns, ["lltr_max", "axle_load_min_rear"])
        self.assertEqual(Y.shape, (8, 2))
        self.assertTrue(np.all(np.isfinite(Y)))
        self.assertGreater(np.ptp(Y[:, 0]), 0.0)
        order = np.array([5, 2, 7, 0, 3, 6, 1, 4])
        Z = slosh.evaluate(X[order], brake, columns, ["lltr_max", "axle_load_min_rear"])
        self.assertEqual(Z.tobytes(), Y[order].tobytes())

    def test_failed_run_is_nan(self):
        # Ten times sharper curves at 100 km/h: the roll plane diverges.
        road = Path(__file__).resolve().parents[2] / "studies" / "python" / "winding_speed.toml"
        X = np.array([[60.0, 1.0], [100.0, 0.1]])
        with self.assertWarnsRegex(RuntimeWarning, "diverged"):
            Y = slosh.evaluate(X, road, ["maneuver.mean_speed_kmh", "maneuver.radius_scale"],
                               ["lltr_max", "wheel_lift"])
        self.assertTrue(np.all(np.isfinite(Y[0])))
        self.assertTrue(np.all(np.isnan(Y[1])))

    def refused(self, *args, **kwargs):
        with self.assertRaises(slosh.SloshError) as caught:
            slosh.evaluate(*args, **kwargs)
        self.assertEqual(caught.exception.returncode, 2)
        return caught.exception.stderr

    def test_bad_input_raises_with_slosh_message(self):
        X = np.array([[40.0, 0.5]])
        message = self.refused(X, self.base, ["maneuver.mean_speed_kmh", "tank.nonsense"])
        self.assertIn("tank.nonsense", message)
        message = self.refused(X, self.base, ["maneuver.mean_speed_kmh", "tank.fill"],
                               ["lltr_max", "no_such_metric"])
        self.assertIn("no_such_metric", message)
        message = self.refused(np.array([[40.0, 1.5]]), self.base,
                               ["maneuver.mean_speed_kmh", "tank.fill"])
        self.assertIn("tank.fill", message)
        grid = Path(self.tmp.name) / "grid.toml"
        message = self.refused(X, grid, ["maneuver.mean_speed_kmh", "tank.fill"])
        self.assertIn("sweep", message)

    def test_binary_lookup(self):
        self.assertEqual(slosh.find_binary("/x/slosh"), "/x/slosh")
        saved = os.environ.get("SLOSH_BIN")
        os.environ["SLOSH_BIN"] = "/y/slosh"
        try:
            self.assertEqual(slosh.find_binary(), "/y/slosh")
        finally:
            if saved is None:
                del os.environ["SLOSH_BIN"]
            else:
                os.environ["SLOSH_BIN"] = saved


if __name__ == "__main__":
    unittest.main()
