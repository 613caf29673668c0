"""Progress on stderr for the commands: a tqdm bar if tqdm is installed, else one line per step.

Library functions are silent unless asked (``progress=True``); the command line asks.

Examples
--------
>>> import io
>>> out = io.StringIO()
>>> bar = Progress(2, stream=out)
>>> bar.step("first")
>>> bar.enabled
True
>>> Progress(2, enabled=False).step("nothing is printed")
"""

from __future__ import annotations

import os
import sys
import time

__all__ = ["Progress"]


class Progress:
    """Progress on stderr: a tqdm bar if tqdm is installed, otherwise one line per step.

    Parameters
    ----------
    total : int
        Number of steps.
    enabled : bool
        False prints nothing.
    stream : file, optional
        Where to write (default ``sys.stderr``).
    """

    def __init__(self, total: int, *, enabled: bool = True, stream=None):
        self.total = int(total)
        self.enabled = bool(enabled)
        self.stream = sys.stderr if stream is None else stream
        self.done = 0
        self._start = time.perf_counter()
        self._bar = None
        if self.enabled:
            try:
                from tqdm import tqdm  # optional; no dependency
            except ImportError:
                pass
            else:
                self._bar = tqdm(total=self.total, file=self.stream, unit="step", leave=True)

    def step(self, message: str) -> None:
        """Announce the step that starts now (and count the previous one as done)."""
        if not self.enabled:
            return
        if self._bar is not None:
            if self.done:
                self._bar.update(1)
            self._bar.set_description(message)
        else:
            elapsed = time.perf_counter() - self._start
            print(
                f"[{self.done + 1:>2}/{self.total}] {elapsed:5.1f} s  {message}",
                file=self.stream,
                flush=True,
            )
        self.done += 1

    def close(self) -> None:
        """Finish (counts the last step)."""
        if self.enabled and self._bar is not None:
            self._bar.update(self.total - self._bar.n)
            self._bar.close()
        elif self.enabled:
            elapsed = time.perf_counter() - self._start
            print(f"done in {elapsed:.1f} s", file=self.stream, flush=True)


def available_cores():
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


class _Progress:
    """A one-line progress bar on stderr, updated per finished chunk."""

    def __init__(self, total, enabled):
        self.total, self.enabled = total, enabled
        self.start = time.perf_counter()
        self.tty = enabled and sys.stderr.isatty()

    def update(self, done, failed):
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / self.total)
        line = (
            f"ensemble [{'#' * filled}{'.' * (width - filled)}] {done}/{self.total} "
            f"realisations, {failed} failed, {time.perf_counter() - self.start:.1f} s"
        )
        if self.tty:
            sys.stderr.write("\r" + line + ("\n" if done == self.total else ""))
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()


# ------------------------------------------------------------------------------ the result
class _Bar:
    """One line of progress on stderr per finished grid point."""

    def __init__(self, points, n, enabled):
        self.points, self.n, self.enabled = points, n, enabled
        self.start = time.perf_counter()

    def update(self, done, failed):
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / self.points)
        sys.stderr.write(
            f"sweep [{'#' * filled}{'.' * (width - filled)}] {done}/{self.points} grid points, "
            f"{done * self.n}/{self.points * self.n} realisations, {failed} failed, "
            f"{time.perf_counter() - self.start:.1f} s\n"
        )
        sys.stderr.flush()
