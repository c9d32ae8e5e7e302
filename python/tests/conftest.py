"""Shared fixtures: the `reach` binary (REACH_BIN, set by tests/python.rs to
the one cargo built), short configurations, and a script interrupted by
Ctrl-C."""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest


@pytest.fixture(scope="session")
def reach():
    """Runs `reach` with the given arguments and returns its stdout."""
    binary = os.environ.get("REACH_BIN")
    if not binary:
        pytest.fail("REACH_BIN is not set: run these tests through `cargo test --test python`")

    def call(*args):
        out = subprocess.run([binary, *args], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return out.stdout

    return call


@pytest.fixture(scope="session")
def interrupted():
    """Runs a Python `script` that prints "go" before its long part, sends
    it SIGINT `after` seconds later, and returns its stdout, its stderr and
    the seconds from the signal to its end (at most `timeout`)."""

    def call(script, after=0.5, timeout=30):
        env = dict(os.environ, REACH_MEMORY_LIMIT="unlimited")
        p = subprocess.Popen(
            [sys.executable, "-c", script],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        assert p.stdout.readline().strip() == "go"
        try:
            threading.Event().wait(after)
            sent = time.monotonic()
            p.send_signal(signal.SIGINT)
            out, err = p.communicate(timeout=timeout)
            return out, err, time.monotonic() - sent
        finally:
            p.kill()

    return call
