"""slosh.evaluate when the binary fails: a message, a crash, a hang (killed at the timeout),
a binary that cannot start, and arguments refused before any binary runs. The binaries here
are small shell scripts standing in for slosh, so these tests need no build.

    python -m unittest discover -s python/tests
"""

import os
import stat
import sys
import tempfile
import time
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import slosh  # noqa: E402

X = np.array([[60.0, 0.5]])
COLUMNS = ["maneuver.radius", "tank.fill"]


class FailureTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)
        self.ran = self.dir / "ran"

    def tearDown(self):
        self.tmp.cleanup()

    def binary(self, body):
        """A stand-in for slosh: a shell script that first leaves a mark that it ran."""
        path = self.dir / "slosh"
        path.write_text(f"#!/bin/sh\ntouch '{self.ran}'\n{body}\n")
        path.chmod(path.stat().st_mode | stat.S_IXUSR)
        return path

    def evaluate(self, binary, **kwargs):
        with self.assertRaises(slosh.SloshError) as caught:
            slosh.evaluate(X, "study.toml", COLUMNS, binary=binary, **kwargs)
        return caught.exception

    def test_exit_code_and_message_are_passed_on(self):
        e = self.evaluate(self.binary("echo 'study.toml: tank.fill: expected 0-1' >&2; exit 2"))
        self.assertEqual(e.returncode, 2)
        self.assertFalse(e.timed_out)
        self.assertIn("tank.fill: expected 0-1", e.stderr)
        self.assertIn("tank.fill: expected 0-1", str(e))
        self.assertIn("code 2", str(e))

    def test_crash_names_the_signal_and_keeps_the_message(self):
        e = self.evaluate(self.binary("echo 'thread main panicked' >&2; kill -SEGV $$"))
        self.assertEqual(e.returncode, -11)
        self.assertIn("SIGSEGV", str(e))
        self.assertIn("thread main panicked", str(e))

    def test_hung_binary_is_killed_at_the_timeout(self):
        # exec: the hung process is the one started (as slosh is), so the kill reaches it.
        binary = self.binary("echo 'working' >&2; exec sleep 60")
        start = time.monotonic()
        e = self.evaluate(binary, timeout=0.5)
        self.assertLess(time.monotonic() - start, 30)
        self.assertTrue(e.timed_out)
        self.assertIsNone(e.returncode)
        self.assertIn("0.5 s", str(e))
        self.assertIn("working", e.stderr)

    def test_binary_that_cannot_start_raises_slosh_error(self):
        missing = self.dir / "no-such-slosh"
        e = self.evaluate(missing)
        self.assertIsNone(e.returncode)
        self.assertIn(str(missing), str(e))

    def test_unexpected_output_raises_slosh_error(self):
        e = self.evaluate(self.binary("echo 'not a table'"))
        self.assertEqual(e.returncode, 0)
        self.assertIn("unexpected output header", str(e))

    def test_threads_and_timeout_are_checked_before_the_binary_runs(self):
        binary = self.binary("exit 0")
        for threads in (0, -1, 1.5, True, "4"):
            with self.assertRaisesRegex(ValueError, "threads: expected a whole number >= 1"):
                slosh.evaluate(X, "study.toml", COLUMNS, binary=binary, threads=threads)
        for timeout in (0, -1.0, float("nan"), "10"):
            with self.assertRaisesRegex(ValueError, "timeout: expected seconds"):
                slosh.evaluate(X, "study.toml", COLUMNS, binary=binary, timeout=timeout)
        self.assertFalse(self.ran.exists())

    def test_threads_reach_the_binary(self):
        # The stand-in echoes its arguments as the binary's message.
        e = self.evaluate(self.binary('echo "$@" >&2; exit 2'), threads=np.int64(3))
        self.assertIn("--threads 3", e.stderr)
        self.assertTrue(self.ran.exists())


if __name__ == "__main__":
    unittest.main()
