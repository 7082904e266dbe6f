"""glibc malloc tuning of the command line (:mod:`vfcc._allocator`).

The effect is checked against the kernel's own count of page faults (``getrusage``) of the same
allocation pattern in two fresh interpreters, with and without the tuning: no timing is asserted.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vfcc import _allocator

SRC = Path(__file__).resolve().parents[1] / "src"

#: Replaces one of 4 live arrays of 1–29 MB, 300 times (a study's arrays come and go like this), and
#: prints whether the tuning was applied, the minor page faults of the loop and the malloc variables.
_PROBE = """
import json, os, resource, sys
import numpy as np
from vfcc._allocator import tune_allocator
applied = tune_allocator() if sys.argv[1] == "tuned" else False
rng = np.random.default_rng(0)
live = [None] * 4
for i in range(20):
    live[i % 4] = np.ones(int(rng.integers(1, 30)) * 2**17)
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for i in range(300):
    live[int(rng.integers(4))] = np.ones(int(rng.integers(1, 30)) * 2**17)
faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0
child = {k: v for k, v in os.environ.items() if k.startswith("MALLOC_")}
print(json.dumps([applied, faults, child]))
"""

glibc_only = pytest.mark.skipif(_allocator._glibc_mallopt() is None, reason="glibc's mallopt is absent")


def _probe(mode: str, **env: str) -> tuple[bool, int, dict[str, str]]:
    clean = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != _allocator.SWITCH_ENV}
    full = dict(clean, PYTHONPATH=str(SRC), NUMPY_MADVISE_HUGEPAGE="0", **env)
    out = subprocess.run([sys.executable, "-c", _PROBE, mode], env=full, capture_output=True, text=True,
                         timeout=120, check=True)  # fmt: skip
    applied, faults, child = json.loads(out.stdout)
    return applied, faults, child


@glibc_only
def test_tuned_process_faults_far_fewer_pages_and_its_children_inherit_the_settings() -> None:
    _, default_faults, _ = _probe("default")
    applied, tuned_faults, child = _probe("tuned")
    assert applied
    assert tuned_faults < 0.3 * default_faults, (tuned_faults, default_faults)
    assert child == {
        "MALLOC_MMAP_THRESHOLD_": str(_allocator.MMAP_THRESHOLD),
        "MALLOC_TRIM_THRESHOLD_": str(_allocator.TRIM_THRESHOLD),
        "MALLOC_TOP_PAD_": str(_allocator.TOP_PAD),
    }


@glibc_only
@pytest.mark.parametrize(
    "env",
    [{"VFCC_MALLOC_TUNING": "0"}, {"MALLOC_ARENA_MAX_": "2"}, {"GLIBC_TUNABLES": "glibc.malloc.trim_threshold=0"}],
)
def test_user_settings_or_the_switch_leave_glibc_alone(env: dict[str, str]) -> None:
    applied, _, child = _probe("tuned", **env)
    assert not applied
    assert child == {k: v for k, v in env.items() if k.startswith("MALLOC_")}


def test_glibc_limit_respected() -> None:
    # glibc refuses an mmap threshold above HEAP_MAX_SIZE / 2 = 32 MiB on 64-bit (mallopt(3))
    assert 0 < _allocator.MMAP_THRESHOLD <= 32 * 2**20
    assert _allocator.TRIM_THRESHOLD >= _allocator.MMAP_THRESHOLD


@glibc_only
def test_study_pool_setting_only_where_the_command_line_did_not_tune() -> None:
    code = ("import json, sys\nfrom vfcc import _allocator as a\n"
            "first = a.tune_allocator() if sys.argv[1] == 'tuned' else None\n"
            "print(json.dumps([first, a.release_large_arrays()]))")  # fmt: skip
    clean = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != _allocator.SWITCH_ENV}
    env = dict(clean, PYTHONPATH=str(SRC))
    runs = {mode: json.loads(subprocess.run([sys.executable, "-c", code, mode], env=env, capture_output=True,
                                            text=True, timeout=60, check=True).stdout) for mode in ("tuned", "library")}
    assert runs == {"tuned": [True, False], "library": [None, True]}
