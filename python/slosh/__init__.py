"""Call `slosh evaluate` from Python: a matrix of points in, a matrix of run metrics out.

    import numpy as np, slosh
    X = np.array([[60.0, 0.5, 2.0], [90.0, 0.7, 1.5]])
    Y = slosh.evaluate(X, "studies/python/brake_turn.toml",
                       ["maneuver.radius", "tank.fill", "maneuver.deceleration"],
                       ["lltr_max", "axle_load_min_rear"])
    # Y.shape == (2, 2); row i holds the metrics of point i

Every call runs the `slosh` binary once, with the points as CSV on its standard input and
the metrics as CSV on its standard output; the model itself lives only in the binary. See
docs/python.md.
"""

import csv
import io
import math
import os
import shutil
import signal
import subprocess
import warnings
from pathlib import Path

import numpy as np

__all__ = ["evaluate", "find_binary", "points_csv", "SloshError"]


class SloshError(RuntimeError):
    """`slosh evaluate` failed: it exited non-zero, was killed (it crashed, or ran past the
    timeout) or could not be started. `stderr` holds the binary's message (what it wrote
    before it stopped), `returncode` its exit code (2 for bad input: an unknown column or
    metric, a value out of range, ...; minus the signal's number when a signal killed it;
    None when it never ran or was killed at the timeout), `timed_out` whether the timeout
    killed it."""

    def __init__(self, command, returncode, stderr, *, reason=None, timed_out=False):
        self.command = command
        self.returncode = returncode
        self.stderr = stderr
        self.timed_out = timed_out
        message = stderr.strip() or "(no message)"
        if reason is None:
            reason = (
                f"slosh exited with code {returncode}"
                if returncode
                else "slosh evaluate gave unexpected output"
            )
        super().__init__(f"{reason}: {message}")


def _signal_name(number):
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def find_binary(binary=None):
    """The `slosh` binary: `binary` if given, else $SLOSH_BIN, else `slosh` on PATH, else
    this repository's target/release/slosh."""
    if binary is not None:
        return str(binary)
    if os.environ.get("SLOSH_BIN"):
        return os.environ["SLOSH_BIN"]
    on_path = shutil.which("slosh")
    if on_path:
        return on_path
    built = Path(__file__).resolve().parents[2] / "target" / "release" / "slosh"
    if built.is_file():
        return str(built)
    raise FileNotFoundError(
        "no slosh binary: pass binary=, set SLOSH_BIN, put slosh on PATH or build "
        f"{built} (cargo build --release)"
    )


def _cell(value):
    """One CSV field: floats by repr() (shortest round trip, so the binary reads the same
    bits), integers as integers, level names (tank.cargo = "rigid") as they are."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def points_csv(X, columns, *, seeds=None, ids=None):
    """The points file of `slosh evaluate --points` (and of a `method = "points"` design):
    a header row of study keys (plus `id` and `seed` when given), then one row per point."""
    if isinstance(X, np.ndarray) and X.ndim != 2:
        raise ValueError(f"X: expected a 2-D array of points, got shape {X.shape}")
    rows = list(X)
    columns = list(columns)
    for name in ("id", "seed"):
        if name in columns:
            raise ValueError(f"columns: {name!r} is given by the {name}s= argument")
    for i, row in enumerate(rows):
        if len(row) != len(columns):
            raise ValueError(
                f"X: row {i} has {len(row)} values for {len(columns)} columns"
            )
    extra = []
    for name, values in (("id", ids), ("seed", seeds)):
        if values is not None:
            values = list(values)
            if len(values) != len(rows):
                raise ValueError(
                    f"{name}s: {len(values)} values for {len(rows)} points"
                )
            extra.append((name, values))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _ in extra] + columns)
    for i, row in enumerate(rows):
        writer.writerow([_cell(v[i]) for _, v in extra] + [_cell(v) for v in row])
    return out.getvalue()


#: Seconds `evaluate` waits for the binary before it kills it (one hour); pass
#: `timeout=None` to wait without a limit.
DEFAULT_TIMEOUT = 3600.0


def _positive_threads(threads):
    """`threads` as an int >= 1, or ValueError (before any binary runs: `--threads 0`
    would be refused by slosh only after it started)."""
    if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)):
        raise ValueError(f"threads: expected a whole number >= 1, got {threads!r}")
    if threads < 1:
        raise ValueError(f"threads: expected a whole number >= 1, got {threads}")
    return int(threads)


def _positive_timeout(timeout):
    """`timeout` in seconds (a number > 0) or None, else ValueError."""
    if timeout is None:
        return None
    if isinstance(timeout, (bool, np.bool_)) or not isinstance(
        timeout, (int, float, np.integer, np.floating)
    ):
        raise ValueError(f"timeout: expected seconds (a number > 0) or None, got {timeout!r}")
    if not timeout > 0:
        raise ValueError(f"timeout: expected seconds (a number > 0) or None, got {timeout}")
    return None if math.isinf(timeout) else float(timeout)


def _number(field):
    return math.nan if field == "" else float(field)


def evaluate(
    X,
    study,
    columns,
    metrics=("lltr_max",),
    *,
    seeds=None,
    ids=None,
    threads=None,
    binary=None,
    timeout=DEFAULT_TIMEOUT,
):
    """Run the study at each point of X and return its metrics.

    X        n points by len(columns) values (a 2-D array, or rows of values with level
             names for categorical keys such as tank.cargo)
    study    a study file without [sweep] and [design]: everything but the factors
    columns  the study keys of X's columns, e.g. ["maneuver.radius", "tank.fill"]
    metrics  run columns of slosh's runs parquet (lltr_max, axle_load_min_rear, wheel_lift..)
    seeds    optional u64 seed per point (else slosh derives it from the study seed and the
             row index)
    ids      optional id per point (checked against slosh's output)
    threads  worker threads of the binary (a whole number >= 1; default: all cores)
    timeout  seconds to wait for the binary (default DEFAULT_TIMEOUT, one hour; None waits
             without a limit); past it the binary is killed and SloshError raised

    Returns a float array of shape (n, len(metrics)), row i for point i; booleans are 1/0.
    A run that failed numerically gives NaN, with a RuntimeWarning carrying slosh's message.
    Raises SloshError (with slosh's message) when slosh refuses the input, fails, crashes,
    runs past the timeout or cannot be started; ValueError for bad arguments (threads < 1,
    a timeout that is not a positive number), before the binary runs.
    """
    metrics = [metrics] if isinstance(metrics, str) else list(metrics)
    if not metrics:
        raise ValueError("metrics: expected at least one metric")
    if threads is not None:
        threads = _positive_threads(threads)
    timeout = _positive_timeout(timeout)
    text = points_csv(X, columns, seeds=seeds, ids=ids)
    n = len(X)
    if n == 0:
        return np.empty((0, len(metrics)))
    command = [
        find_binary(binary),
        "evaluate",
        str(study),
        "--points",
        "-",
        "--metrics",
        ",".join(metrics),
        "--out",
        "-",
        "--quiet",
    ]
    if threads is not None:
        command += ["--threads", str(threads)]
    try:
        # On the timeout, subprocess.run kills the binary (SIGKILL) and reaps it before it
        # raises: a hung binary leaves nothing running.
        done = subprocess.run(
            command, input=text, capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired as e:
        stderr = e.stderr or ""
        if isinstance(stderr, bytes):
            stderr = stderr.decode(errors="replace")
        raise SloshError(
            command,
            None,
            stderr,
            reason=f"slosh did not finish within {timeout:g} s (timeout=) and was killed",
            timed_out=True,
        ) from None
    except OSError as e:
        raise SloshError(
            command, None, str(e), reason=f"slosh could not be started ({command[0]})"
        ) from None
    if done.returncode < 0:
        raise SloshError(
            command,
            done.returncode,
            done.stderr,
            reason=f"slosh was killed by {_signal_name(-done.returncode)}",
        )
    # Exit code 1 with a table: some runs failed numerically (their metrics are empty).
    partial = done.returncode == 1 and done.stdout.startswith("id")
    if done.returncode != 0 and not partial:
        raise SloshError(command, done.returncode, done.stderr)
    if partial:
        warnings.warn(f"slosh: {done.stderr.strip()}", RuntimeWarning, stacklevel=2)
    reader = csv.reader(io.StringIO(done.stdout))
    header = next(reader, None)
    if header != ["id"] + metrics:
        raise SloshError(command, 0, f"unexpected output header {header!r}")
    rows = list(reader)
    want = [_cell(v) for v in ids] if ids is not None else [str(i) for i in range(n)]
    got = [r[0] for r in rows]
    if got != want:
        raise SloshError(command, 0, f"output has ids {got[:5]}.. for points {want[:5]}..")
    try:
        values = [[_number(f) for f in r[1:]] for r in rows]
    except ValueError as e:
        raise ValueError(f"metrics: evaluate() returns numbers; {e}") from None
    return np.array(values, dtype=float).reshape(n, len(metrics))
