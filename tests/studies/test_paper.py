"""The paper's Table 2 is held twice, in the kernel (src/paper.rs, for cargo tests and benches) and
in wheelrail.paper: the two must be the same numbers, exactly."""

from __future__ import annotations

from wheelrail import _core, paper


def test_rust_and_python_table2_agree_exactly():
    rust = _core._table2()
    assert set(rust) == set(paper.TABLE2)
    for name, (b, a) in rust.items():
        # Both are parsed from the same printed decimals: equal floats, not close ones.
        assert tuple(b) == paper.TABLE2[name]["b"], name
        assert tuple(a) == paper.TABLE2[name]["a"], name
    assert [len(rust[k][1]) for k in ("vertical", "lateral", "cross", "torsional")] == [
        4,
        8,
        10,
        14,
    ]
