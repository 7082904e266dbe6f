"""Result shards on disk: one Parquet file of metric rows per batch (and optionally one netCDF file of
time histories), each written atomically.

Layout of a sweep folder::

    OUT/sweep.json               the configuration and the plan fingerprint (written by the client)
    OUT/shards/batch-00042.parquet   metric rows of batch 42 (its existence marks the batch done)
    OUT/histories/batch-00042.nc     time histories of batch 42 (when ``histories = true``)
    OUT/summary.csv, OUT/figures/    built from the shards by :mod:`.summary`

A file is written under a temporary name in the same folder and renamed with :func:`os.replace` (atomic
on POSIX), so a killed writer leaves at most a ``.tmp`` file — never a truncated shard. The history
file is renamed before the Parquet shard: a shard on disk means the whole batch is done.
"""

from __future__ import annotations

import json
import os
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import pandas as pd
import xarray as xr

from vfcc.errors import ConfigError

from .plan import Batch, SweepPlan

SHARD_DIR = "shards"
HISTORY_DIR = "histories"
MANIFEST = "sweep.json"
_TMP_MARK = ".tmp-"


def shard_path(out_dir: str | Path, batch: Batch | int) -> Path:
    """Parquet shard of ``batch``."""
    index = batch.index if isinstance(batch, Batch) else int(batch)
    return Path(out_dir) / SHARD_DIR / f"batch-{index:05d}.parquet"


def history_path(out_dir: str | Path, batch: Batch | int) -> Path:
    """netCDF histories of ``batch``."""
    index = batch.index if isinstance(batch, Batch) else int(batch)
    return Path(out_dir) / HISTORY_DIR / f"batch-{index:05d}.nc"


def atomic_write(path: Path, write: Callable[[Path], object]) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, flush it to disk, rename it to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{_TMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}")
    try:
        write(tmp)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_shard(out_dir: str | Path, batch: Batch, table: pd.DataFrame, histories: xr.Dataset | None) -> Path:
    """Write the histories (if any) and then the metric shard of ``batch``; returns the shard path."""
    if histories is not None:
        atomic_write(history_path(out_dir, batch), lambda p: histories.to_netcdf(p, engine="netcdf4"))
    path = shard_path(out_dir, batch)
    atomic_write(path, lambda p: table.to_parquet(p, engine="pyarrow", index=False))
    return path


def finished(out_dir: str | Path, batches: Iterable[Batch]) -> set[int]:
    """Indices of the batches whose shard is on disk."""
    return {b.index for b in batches if shard_path(out_dir, b).is_file()}


def read_shards(out_dir: str | Path) -> pd.DataFrame:
    """All metric rows on disk, sorted by case index (an empty frame when there are none)."""
    files = sorted((Path(out_dir) / SHARD_DIR).glob("batch-*.parquet"))
    if not files:
        return pd.DataFrame()
    table = pd.concat([pd.read_parquet(f, engine="pyarrow") for f in files], ignore_index=True)
    return table.sort_values("case_index", kind="stable").reset_index(drop=True)


def remove_stale_temporaries(out_dir: str | Path) -> int:
    """Delete ``.tmp`` files left by killed writers (call only when no task of this sweep runs)."""
    count = 0
    for sub in (SHARD_DIR, HISTORY_DIR):
        for p in (Path(out_dir) / sub).glob(f".*{_TMP_MARK}*"):
            p.unlink(missing_ok=True)
            count += 1
    return count


def prepare_out_dir(out_dir: str | Path, plan: SweepPlan) -> Path:
    """Create the folder and its manifest; a folder of another sweep (other fingerprint) is an error."""
    out = Path(out_dir)
    manifest = out / MANIFEST
    if manifest.is_file():
        try:
            old: dict[str, Any] = json.loads(manifest.read_text(encoding="utf-8"))
        except json.JSONDecodeError:
            old = {}
        if old.get("fingerprint") != plan.fingerprint:
            raise ConfigError(
                str(out),
                "this folder holds the results of a different sweep (another configuration); "
                "use a new --out folder or delete it",
            )
        return out
    out.mkdir(parents=True, exist_ok=True)
    payload = {
        "fingerprint": plan.fingerprint,
        "n_cases": plan.n_cases,
        "n_batches": len(plan.batches),
        "config": plan.config.model_dump(mode="json"),
    }
    atomic_write(manifest, lambda p: p.write_text(json.dumps(payload, indent=2), encoding="utf-8"))
    return out
