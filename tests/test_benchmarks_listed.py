"""``benchmarks/run_all.py`` runs every benchmark: each ``bench_*.py`` is in its list, and nothing else is."""

from __future__ import annotations

import ast
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _listed() -> set[str]:
    """The keys of ``run_all.BENCHMARKS``, read from the source (the script is not a module of the package)."""
    tree = ast.parse((BENCHMARKS / "run_all.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", None) == "BENCHMARKS":
            assert isinstance(node.value, ast.Dict)
            return {ast.literal_eval(k) for k in node.value.keys if k is not None}
    raise AssertionError("run_all.py has no BENCHMARKS table")


def test_run_all_lists_every_benchmark() -> None:
    on_disk = {p.stem for p in BENCHMARKS.glob("bench_*.py")}
    listed = _listed()
    assert on_disk - listed == set(), f"benchmarks run_all.py does not run: {sorted(on_disk - listed)}"
    assert listed - on_disk == set(), f"run_all.py lists benchmarks that do not exist: {sorted(listed - on_disk)}"
