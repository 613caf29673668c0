"""Memory: a record too long for the machine raises MemoryError (or InputError), never aborts the
interpreter; a long run that keeps a few series every k-th sample stays small (issue 11)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

resource = pytest.importorskip("resource")  # POSIX only

# 6 GB of address space: enough for Python, numpy, scipy and the package (and for the 0.8 GB
# input array below), far too little for the 7.2 GB of outputs that simulate() would keep of
# 100 million samples, or the ~20 GB of buffers of a 500 s ensemble realisation.
LIMITED = """
import resource
resource.setrlimit(resource.RLIMIT_AS, (6_000_000_000, resource.RLIM_INFINITY))
import numpy as np
import wheelrail as wr
for name, call in (
    ("simulate", lambda: wr.simulate(np.zeros(100_000_000), 2e-6)),
    ("ensemble", lambda: wr.ensemble(1, seed=0, duration=500.0, progress=False)),
):
    try:
        call()
    except (MemoryError, wr.InputError) as exc:
        print(name, type(exc).__name__, exc)
    else:
        print(name, "ran")
print("still alive")
"""


def run(code):
    # Both tests need an interpreter of their own: one caps its address space (in this process
    # the cap would hold for every later test), the other reads its own peak resident memory
    # (this process's holds every test before it).
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow
def test_allocations_beyond_the_memory_raise_and_the_interpreter_goes_on():
    p = run(LIMITED)
    # Before issue 11 both calls ended the process with SIGABRT ("memory allocation of ... bytes
    # failed"): returncode -6 and nothing printed after the first call.
    assert p.returncode == 0, (p.returncode, p.stdout, p.stderr)
    lines = p.stdout.splitlines()
    assert lines[-1] == "still alive", p.stdout
    assert lines[0].startswith(("simulate MemoryError", "simulate InputError")), p.stdout
    assert lines[1].startswith(("ensemble MemoryError", "ensemble InputError")), p.stdout
    assert "bytes" in lines[0] and "bytes" in lines[1], p.stdout


# The budget of the 20 s run below (the process's peak resident memory, VmHWM):
#   ~80 MB  the interpreter with numpy, scipy and wheelrail imported (measured);
#    80 MB  the roughness, 10,000,001 float64 samples, made by generate() (its fade-in touches
#           only the first samples, so no record-length temporaries) and read by the kernel in
#           place (no copy);
#   ~4 MB  what is kept: f_v and f_l at 200,001 samples (3.2 MB), time and roughness at those
#           samples, in_contact;
#   <1 MB  the kernel's state and the statistics.
# About 165 MB in all (measured 169 MB); keeping every sample of all ten outputs would add
# 730 MB.
LONG_RUN = """
import wheelrail as wr
def peak():
    # VmHWM, the peak resident set of this process's own memory, kB. Not
    # getrusage().ru_maxrss: Linux carries that high-water mark across fork and exec, so in a
    # child of a large pytest process it reports the parent's size.
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmHWM:"))
imported = peak()
dt = 2e-6
r = wr.generate(wr.CORRUGATED_140, dt, 20.0, seed=1, fade_in=0.005)
generated = peak()
res = wr.simulate(r, dt, outputs=("vertical_force", "lateral_force"), every=50)
assert res.vertical_force.shape == (200_001,), res.vertical_force.shape
assert res.statistics["samples"] == 10_000_001 - 5_000
print(imported, generated, peak())
"""


@pytest.mark.slow
@pytest.mark.skipif(sys.platform != "linux", reason="reads /proc/self/status")
def test_a_20_s_paper_run_keeping_two_forces_every_50th_sample_needs_under_200_mb():
    p = run(LONG_RUN)
    assert p.returncode == 0, p.stderr
    imported, generated, peak = (int(v) / 1e3 for v in p.stdout.split())
    # The peak after each stage, so that a failure says which one grew.
    assert peak < 200.0, (imported, generated, peak)
