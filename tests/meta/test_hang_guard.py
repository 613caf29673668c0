"""The test suite's hang guard (pyproject.toml, ``[tool.pytest.ini_options]``): a test blocked in
native code, as a deadlocked lock in the kernel would block it, ends the run with a stack dump
instead of stalling CI until its own limit."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

PYPROJECT = Path(__file__).resolve().parents[2] / "pyproject.toml"

DEADLOCK = textwrap.dedent(
    """
    import ctypes
    import ctypes.util


    def test_deadlock_in_native_code():
        libc = ctypes.CDLL(ctypes.util.find_library("c"))
        mutex = ctypes.create_string_buffer(64)  # zeroed: PTHREAD_MUTEX_INITIALIZER
        libc.pthread_mutex_lock(mutex)
        libc.pthread_mutex_lock(mutex)  # a normal mutex relocked: blocks, signals or not
    """
)


@pytest.mark.slow
@pytest.mark.skipif(
    sys.platform != "linux", reason="a zeroed pthread_mutex_t is glibc's initialiser"
)
def test_a_native_deadlock_ends_the_run(tmp_path):
    (tmp_path / "test_deadlock.py").write_text(DEADLOCK)
    start = time.monotonic()
    # The project's own configuration, with the limit cut to 2 s. The outer bound, 120 s, is what
    # a guard that never fires runs into (the default "signal" method does, on this deadlock).
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-c",
            str(PYPROJECT),
            "--rootdir",
            str(tmp_path),
            "-p",
            "no:cacheprovider",
            "-o",
            "timeout=2",
            str(tmp_path / "test_deadlock.py"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    elapsed = time.monotonic() - start
    assert run.returncode != 0
    assert "Timeout" in run.stdout + run.stderr
    assert "test_deadlock_in_native_code" in run.stdout + run.stderr  # the stack dump names it
    assert elapsed < 60, f"the guard took {elapsed:.0f} s to fire"
