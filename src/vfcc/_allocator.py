"""glibc malloc settings of vfcc's command-line processes: large arrays reuse freed memory.

A study allocates and frees thousands of multi-megabyte arrays (one 12 000-step history of 120 states is
11.5 MB). glibc's default ``malloc`` serves such blocks with fresh ``mmap`` pages, or returns the freed top
of its heap to the kernel, so every new array faults its pages in again and the kernel zeroes them:
``vfcc reproduce`` spent ≈ 7.5 s of system time on ≈ 1.3 million page faults (about 13 % of its CPU).
The settings below keep freed memory in the process for the next array (``mallopt(3)``):

- :data:`MMAP_THRESHOLD` — blocks below it come from the heap, not from ``mmap``;
- :data:`TRIM_THRESHOLD` — free memory at the heap's top is returned to the kernel only beyond it;
- :data:`TOP_PAD` — the heap grows by this much more than asked, in one system call.

:func:`tune_allocator` applies them to the calling process and, through the ``MALLOC_*_`` environment
variables that glibc reads at start-up, to the processes it starts (figure helpers, the history writer,
workers). Only :func:`vfcc.cli.main` calls it: importing vfcc as a library changes nothing. It does nothing
outside glibc, when ``VFCC_MALLOC_TUNING=0``, or when the user has set any glibc malloc variable
(``MALLOC_*_`` or ``glibc.malloc`` in ``GLIBC_TUNABLES``): the user's own settings win. The values are ASSUMED
(chosen from ``vfcc reproduce``'s page faults and peak memory, ``benchmarks/README.md``: with trim / top-pad
values of 1 GiB / 256 MiB, 256 / 64 MiB and 128 / 32 MiB it had the same 142–154 k page faults and 1.6 s of
system time, and a process-tree peak of 873, 864 and 850 MB, against 1.3 M faults, 7.5 s and ≈ 810 MB untuned;
the smallest pair is kept).

A study run from the library (``run_study`` without the command line) keeps the older, leaner setting
:func:`release_large_arrays` (:data:`POOL_MMAP_THRESHOLD`) while its thread pool runs; after
:func:`tune_allocator` that call does nothing.
"""

from __future__ import annotations

import ctypes
import os

#: mallopt(3) parameter numbers (glibc ``malloc.h``).
_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3

#: Blocks smaller than this [bytes] come from the heap (ASSUMED: glibc's largest allowed value on 64-bit).
MMAP_THRESHOLD = 32 * 2**20
#: Free memory at the top of a heap is returned to the kernel beyond this [bytes] (ASSUMED).
TRIM_THRESHOLD = 128 * 2**20
#: Extra memory [bytes] a heap grows by in one system call (ASSUMED; untouched pages cost no RAM).
TOP_PAD = 32 * 2**20

#: glibc's mmap threshold [bytes] a study's thread pool sets when the allocator was not tuned (ASSUMED 1 MiB):
#: arrays above it are mapped and returned to the system when freed. glibc's default threshold grows up to
#: 32 MiB after large frees, after which the tasks' large temporaries stay in the per-thread heaps
#: (measured: ≈ 70 MB more resident after one 600-s wind run, ≈ 60 MB more peak); process-wide, it stays.
POOL_MMAP_THRESHOLD = 1 << 20

#: The switch: ``VFCC_MALLOC_TUNING=0`` leaves glibc's defaults.
SWITCH_ENV = "VFCC_MALLOC_TUNING"

#: (mallopt parameter, environment variable glibc reads at start-up, value).
_SETTINGS = (
    (_M_MMAP_THRESHOLD, "MALLOC_MMAP_THRESHOLD_", MMAP_THRESHOLD),
    (_M_TRIM_THRESHOLD, "MALLOC_TRIM_THRESHOLD_", TRIM_THRESHOLD),
    (_M_TOP_PAD, "MALLOC_TOP_PAD_", TOP_PAD),
)


def _user_settings_present(environ: os._Environ[str] | dict[str, str]) -> bool:
    """True if the user set a glibc malloc variable or tunable, or switched the tuning off."""
    if environ.get(SWITCH_ENV, "").strip() == "0":
        return True
    if "glibc.malloc." in environ.get("GLIBC_TUNABLES", ""):
        return True
    return any(name.startswith("MALLOC_") and name.endswith("_") for name in environ)


def _glibc_mallopt() -> ctypes._CFuncPtr | None:  # type: ignore[name-defined]
    """glibc's ``mallopt`` in this process, or None outside glibc (macOS, musl, Windows)."""
    try:
        libc = ctypes.CDLL(None)
        libc.gnu_get_libc_version  # noqa: B018 — present in glibc only
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return None
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return mallopt


def tune_allocator() -> bool:
    """Apply :data:`MMAP_THRESHOLD`, :data:`TRIM_THRESHOLD` and :data:`TOP_PAD` to this process and its children.

    Returns
    -------
    bool
        True if the settings were applied; False outside glibc, with ``VFCC_MALLOC_TUNING=0``, when the
        user's own malloc settings are present (then nothing is changed) or when glibc refused a value.
    """
    if _user_settings_present(os.environ):
        return False
    mallopt = _glibc_mallopt()
    if mallopt is None:
        return False
    if not all([mallopt(parameter, value) == 1 for parameter, _, value in _SETTINGS]):
        return False  # glibc refused a value (mallopt returns 1 on success)
    for _, name, value in _SETTINGS:  # for the children; they also mark this process as tuned
        os.environ[name] = str(value)
    return True


def release_large_arrays() -> bool:
    """:data:`POOL_MMAP_THRESHOLD` as glibc's mmap threshold, unless :func:`tune_allocator` ran or the user set
    glibc malloc variables (a study's thread pool calls it: lower peak memory for library use).

    Returns
    -------
    bool
        True if the threshold was set.
    """
    if _user_settings_present(os.environ):  # also after tune_allocator, whose variables are then set
        return False
    mallopt = _glibc_mallopt()
    return mallopt is not None and mallopt(_M_MMAP_THRESHOLD, POOL_MMAP_THRESHOLD) == 1
