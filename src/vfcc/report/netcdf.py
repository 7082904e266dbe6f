"""The one netCDF format of vfcc time histories (CF-1.8; ``simulate --out``, the study, ``vfcc run``).

:func:`write_history` writes a Dataset from :func:`vfcc.simulate.simulate` so that
``compliance-checker --test cf:1.8`` finds no errors:

- ``Conventions = "CF-1.8"``, ``title``, ``history``, ``references``, ``source`` and the provenance of the
  run (:class:`~vfcc.report.provenance.Provenance`: vfcc version, command, hazard, record file and its
  SHA-256, scale factor); every numeric global attribute ``x`` has a companion ``x_units``;
- integer coordinates as int32 without ``_FillValue``; ``long_name`` on every variable and coordinate;
- ``time`` is a CF time coordinate: ``seconds since 1970-01-01 00:00:00`` where the epoch is nominal
  (the start of the excitation; a simulation has no calendar date). :func:`read_history` opens a file
  with the times as plain seconds, like :func:`~vfcc.simulate.simulate` returns them
  (``xarray.open_dataset(path, decode_times=False)`` does the same);
- data in float32 (7 significant digits; ``precision="double"`` keeps float64), compressed by HDF5's
  shuffle and deflate filters (the time coordinate too; the chunks are deflated by libdeflate,
  :data:`DEFLATE_LEVEL`, and stored through h5py), optionally decimated to a coarser sampling step.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import queue
import subprocess
import sys
import threading
import traceback
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, TYPE_CHECKING, Any, Literal

import numpy as np

from vfcc._validation import positive_float
from vfcc._version import __version__
from vfcc.errors import HelperProcessError, InvalidInputError

from ._pipes import close, pack, receive, send, stopped, write
from .provenance import Provenance

if TYPE_CHECKING:
    import xarray as xr

#: CF units of the time coordinate; the epoch stands for the start of the excitation (nominal).
TIME_UNITS = "seconds since 1970-01-01 00:00:00"

#: Units of the numeric global attributes vfcc writes (``x`` gets ``x_units``).
ATTRIBUTE_UNITS: dict[str, str] = {
    "dt": "s",
    "history_dt": "s",
    "n_stories": "1",
    "friction_nodes": "1",
    "bumper_nodes": "1",
    "decimation_step": "1",
    "scale_factor": "1",
}

#: long_name of the coordinates simulate() writes (used when a coordinate has none).
COORDINATE_NAMES: dict[str, str] = {
    "record": "excitation (record or load history) name",
    "source": "kind of excitation: record, substitute, synthetic, wind or blast",
    "time": "time since the start of the excitation",
    "floor": "floor number (1 = first elevated floor)",
    "story": "story number (story i lies between floors i-1 and i)",
    "node": "cladding connection node number",
    "node_floor": "floor a cladding node is tied to (0 = ground)",
    "node_panel": "cladding panel a node belongs to",
    "node_elevation": "elevation of a cladding node above the ground",
}

Precision = Literal["single", "double"]

#: zlib level of the data and the time coordinate (ASSUMED; with shuffle). Measured on the 46 histories of
#: ``vfcc reproduce`` (98 MB of float32 rounded to 19 significant bits): level 1 compresses them in ≈ 35 %
#: less CPU than level 4 for 1.6 % more bytes (54.8 against 53.9 MB); the time coordinate, compressed too,
#: takes 1.1 MB off again (53.7 MB in all).
ZLIB_LEVEL = 1

#: Level of libdeflate (the ``deflate`` package, levels 1–12; ASSUMED) that compresses the chunks: its zlib
#: streams are what HDF5's deflate filter reads (any zlib inflates them; the files' filter parameters say
#: :data:`ZLIB_LEVEL`). Measured on the 46 histories of ``vfcc reproduce`` (98 MB of shuffled float32 at
#: 19 significant bits, one thread, load ≈ 11): zlib level 1 3.7–4.7 s of CPU for 51.3 MB; libdeflate level 1
#: 1.3–1.7 s for 51.1 MB, level 2 2.1–2.5 s for 49.4 MB; ISA-L (``isal``) level 2 0.6 s but 53.5 MB.
DEFLATE_LEVEL = 1

#: Largest chunk of a compressed variable [bytes] (ASSUMED): every sample of a study history fits in one
#: chunk (≤ 1.2 MB); longer histories are cut along ``time`` into chunks of at most this size.
CHUNK_BYTES = 4 * 2**20


#: Held around every netCDF file this module writes or reads: the HDF5 library beneath netCDF4 is not
#: thread-safe, and two threads writing files at once crash the process (seen with ``vfcc reproduce`` on
#: threads); xarray's own locks do not cover a whole file.
NETCDF_LOCK = threading.Lock()

#: One variable of a Dataset as plain data (numpy and built-in types only: what the helper receives):
#: name, dimensions, values, attributes, and whether it is a coordinate.
PlainVariable = tuple[str, tuple[str, ...], np.ndarray, dict[str, Any], bool]


def decimate_history(ds: xr.Dataset, sampling: float) -> xr.Dataset:
    """Every k-th time step, k = round(sampling / dt) (at least 1); ``sampling`` [s]."""
    k, attrs = _decimation(ds.attrs, np.asarray(ds["time"].values), sampling)
    out = ds.isel(time=slice(None, None, k))
    out.attrs.update(ds.attrs)
    out.attrs.update(attrs)
    return out


def _decimation(attrs: Mapping[str, Any], time: np.ndarray, sampling: float) -> tuple[int, dict[str, Any]]:
    """The step k of :func:`decimate_history` and the attributes it sets (``decimation_step``,
    ``history_dt`` [s]), from the Dataset's attributes (``dt`` [s]) or its ``time`` [s]."""
    step_out = positive_float("decimate", sampling, unit="s")
    dt = float(attrs.get("dt", _time_step(time)))
    k = max(1, round(step_out / dt))
    return k, {"decimation_step": int(k), "history_dt": float(k * dt)}


def _time_step(time: np.ndarray) -> float:
    t = np.asarray(time, dtype=float)
    return float(t[1] - t[0]) if t.size > 1 else 1.0


def write_history(
    ds: xr.Dataset,
    path: str | Path,
    *,
    provenance: Provenance | None = None,
    decimate: float | None = None,
    precision: Precision = "single",
    title: str | None = None,
    attrs: Mapping[str, object] | None = None,
) -> Path:
    """Write a time-history Dataset as CF-1.8 netCDF; returns the path.

    Parameters
    ----------
    ds:
        Output of :func:`vfcc.simulate.simulate` (dims ``record``, ``time``, ``floor``, ``story``,
        ``node``); not modified.
    path:
        File to write (its folder must exist).
    provenance:
        Command, timestamp, version, records with SHA-256 and extra facts (hazard, scale factor) written
        as global attributes; default: the running command, now.
    decimate:
        Keep one sample every ``decimate`` seconds [s] (rounded to a multiple of the integration step);
        None keeps every step.
    precision:
        ``"single"`` (float32 data, the default) or ``"double"`` (float64). The time coordinate is always
        float64.
    title:
        CF ``title``; default from the building and the excitation.
    attrs:
        Further global attributes (numbers get ``<name>_units`` from :data:`ATTRIBUTE_UNITS`).

    Notes
    -----
    The file is written with netCDF4 directly (no xarray encoding pass), as ``xarray.Dataset.to_netcdf``
    wrote it before with this module's encoding: the same variables, dtypes, attributes (``_FillValue``
    NaN on float data, ``coordinates`` naming the non-dimension coordinates) and filters (shuffle, deflate);
    the compressed chunks are deflated here by libdeflate (:data:`DEFLATE_LEVEL`; one chunk per variable up
    to :data:`CHUNK_BYTES`) and stored through h5py, and read back by any netCDF4/HDF5 reader.
    """
    return _write_plain(_plain(ds), path, provenance=provenance, decimate=decimate, precision=precision,
                        title=title, attrs=attrs)  # fmt: skip


def _plain(ds: xr.Dataset, *, copy: bool = False) -> tuple[dict[str, Any], list[PlainVariable]]:
    """The attributes and variables of ``ds`` as plain data (the values copied when ``copy``)."""
    coords = set(ds.coords)
    variables = [(str(name), tuple(str(d) for d in var.dims), np.array(var.values, copy=copy),
                  dict(var.attrs), name in coords) for name, var in ds.variables.items()]  # fmt: skip
    return dict(ds.attrs), variables


def _write_plain(
    plain: tuple[Mapping[str, Any], Sequence[PlainVariable]],
    path: str | Path,
    *,
    provenance: Provenance | None = None,
    decimate: float | None = None,
    precision: Precision = "single",
    title: str | None = None,
    attrs: Mapping[str, object] | None = None,
) -> Path:
    """:func:`write_history` of a Dataset given as :func:`_plain` data (numpy and netCDF4 only)."""
    if precision not in ("single", "double"):
        raise InvalidInputError("precision", precision, "'single' or 'double'")
    ds_attrs, variables = dict(plain[0]), list(plain[1])
    if decimate is not None:
        time = next((v[2] for v in variables if v[0] == "time"), np.zeros(0))
        k, extra = _decimation(ds_attrs, time, decimate)
        variables = [_every(v, k) for v in variables]
        ds_attrs.update(extra)
    variables = _cf_variables(variables, np.float32 if precision == "single" else np.float64)
    record = next((v[2] for v in variables if v[0] == "record"), None)
    global_attrs = _global_attrs(ds_attrs, record, provenance or Provenance.current(), title, attrs or {})
    target = Path(path)
    with NETCDF_LOCK:
        _write_netcdf(target, variables, global_attrs)
    return target


def _every(var: PlainVariable, k: int) -> PlainVariable:
    """Every k-th sample of ``var`` along ``time`` (unchanged without that dimension)."""
    name, dims, data, attrs, coord = var
    if "time" not in dims:
        return var
    index = [slice(None)] * data.ndim
    index[dims.index("time")] = slice(None, None, k)
    return name, dims, data[tuple(index)], attrs, coord


def read_history(path: str | Path) -> xr.Dataset:
    """Open a vfcc history file with ``time`` in plain seconds [s] (loaded into memory, file closed)."""
    import xarray as xr

    with NETCDF_LOCK, xr.open_dataset(Path(path), decode_times=False) as handle:
        ds = handle.load()
    if "time" in ds.coords and "since" in str(ds["time"].attrs.get("units", "")):
        ds["time"].attrs["units"] = "s"
    return ds


def _cf_variables(variables: Sequence[PlainVariable], dtype: type[np.floating]) -> list[PlainVariable]:
    """int32 integers, ``dtype`` float data (coordinates and time keep theirs), int8 flags, long_name
    everywhere, the CF attributes of the time coordinate."""
    out = []
    for name, dims, data, attrs, coord in variables:
        attrs = dict(attrs)
        if data.dtype.kind == "b":
            data = data.astype(np.int8)
            attrs.setdefault("flag_values", np.array([0, 1], dtype=np.int8))
            attrs.setdefault("flag_meanings", "false true")
        elif data.dtype.kind in "iu":
            data = data.astype(np.int32, copy=False)
        elif data.dtype.kind == "f" and not coord:
            data = data.astype(dtype, copy=False)
        attrs.setdefault("long_name", COORDINATE_NAMES.get(name, name.replace("_", " ")))
        if name == "time" and coord:
            long_name = COORDINATE_NAMES["time"] + " (the epoch of the units is nominal)"
            attrs.update(units=TIME_UNITS, standard_name="time", calendar="standard", axis="T", long_name=long_name)
        out.append((name, dims, data, attrs, coord))
    return out


def _global_attrs(
    ds_attrs: Mapping[str, object], record: np.ndarray | None, provenance: Provenance, title: str | None,
    extra: Mapping[str, object],
) -> dict[str, object]:  # fmt: skip
    attrs: dict[str, object] = {}
    merged: dict[str, object] = {**ds_attrs, **extra}
    for key, value in merged.items():
        attrs[key] = _attr_value(value)
        if isinstance(value, int | float | np.number) and not isinstance(value, bool):
            attrs[f"{key}_units"] = ATTRIBUTE_UNITS.get(key, "1")
    building = merged.get("building", "building")
    records = ", ".join(str(r) for r in np.atleast_1d(record)) if record is not None else ""
    attrs.update(provenance.netcdf_attrs())
    attrs.update(
        Conventions="CF-1.8",
        title=title or f"vfcc time histories: {building} under {records or 'an excitation'}",
        source=f"vfcc {__version__} nonlinear time-history simulation",
        institution="vfcc (open-source software)",
    )
    return attrs


def _attr_value(value: object) -> object:
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, int | float | str | np.floating):
        return value
    return str(value)


def _storage(name: str, data: np.ndarray, attrs: dict[str, Any], coord: bool) -> dict[str, Any]:
    """``createVariable`` arguments of one variable: data and the time coordinate zlib-compressed
    (:data:`ZLIB_LEVEL`, shuffle), NaN the fill value of float data (an ``_FillValue`` attribute wins,
    popped from ``attrs``); other coordinates, integers and strings stored plain without ``_FillValue``."""
    plain: dict[str, Any] = {"zlib": False, "complevel": 4, "shuffle": True, "fill_value": None}
    zlib = {**plain, "zlib": True, "complevel": ZLIB_LEVEL}
    if name == "time" and coord and data.dtype.kind == "f":
        return zlib
    if coord or data.dtype.kind in "iuUO":
        return plain
    default = data.dtype.type(np.nan) if data.dtype.kind == "f" else None
    return {**zlib, "fill_value": attrs.pop("_FillValue", default)}


def _coordinates(variables: Sequence[PlainVariable]) -> tuple[dict[str, str], str]:
    """The CF ``coordinates`` attribute of each data variable (the non-dimension coordinates whose dims
    it has, sorted) and the global one (those no data variable has; empty when none), as xarray sets them."""
    coords = {name: set(dims) for name, dims, _, _, coord in variables if coord and (name,) != dims}
    per_var: dict[str, str] = {}
    used: set[str] = set()
    for name, dims, _, attrs, _coord in variables:
        if name in coords or name in dims:
            continue
        if "coordinates" in attrs:
            used.update(str(attrs["coordinates"]).split())
            continue
        mine = sorted(c for c, c_dims in coords.items() if c_dims <= set(dims))
        if mine:
            per_var[name] = " ".join(mine)
            used.update(mine)
    return per_var, " ".join(sorted(set(coords) - used))


def _set_attrs(target: Any, attrs: Mapping[str, Any]) -> None:
    """netCDF attributes as xarray sets them (a list of strings as NC_STRING)."""
    for key, value in attrs.items():
        if isinstance(value, list | tuple) and value and all(isinstance(v, str) for v in value):
            target.setncattr_string(key, value)
        else:
            target.setncattr(key, value)


def _write_netcdf(path: Path, variables: Sequence[PlainVariable], attrs: Mapping[str, object]) -> None:
    """Write ``variables`` (CF-ready plain data) and the global ``attrs`` as one netCDF4 file: netCDF4
    writes the structure, attributes and the uncompressed variables, then the compressed ones get their
    chunks shuffled and deflated here (:func:`_deflated_chunks`) and stored as they are through h5py."""
    import netCDF4

    per_var, global_coords = _coordinates(variables)
    direct: list[tuple[str, np.ndarray, int, int]] = []  # name, data, axis and rows of its chunks
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        for _, dims, data, _, _ in variables:
            for dim, size in zip(dims, data.shape, strict=True):
                if dim not in nc.dimensions:
                    nc.createDimension(dim, size)
        _set_attrs(nc, {**attrs, **({"coordinates": global_coords} if global_coords else {})})
        for name, dims, data, var_attrs, coord in variables:
            var_attrs = dict(var_attrs)
            storage = _storage(name, data, var_attrs, coord)
            text = data.dtype.kind in "UO"
            deflated_here = bool(storage["zlib"] and data.ndim and data.size)
            if deflated_here:
                data = data.astype(data.dtype.newbyteorder("="), copy=False)
                axis = dims.index("time") if "time" in dims else 0
                rows = _chunk_rows(data, axis)
                storage["chunksizes"] = [rows if i == axis else n for i, n in enumerate(data.shape)]
                direct.append((name, data, axis, rows))
            var = nc.createVariable(name, str if text else data.dtype, dims, **storage)
            var.set_auto_maskandscale(False)
            if name in per_var:
                var_attrs["coordinates"] = per_var[name]
            _set_attrs(var, var_attrs)
            if not deflated_here:
                var[...] = data.astype(object) if text else data
    if direct:
        import h5py

        with h5py.File(path, "r+") as h5:
            for name, data, axis, rows in direct:
                chunk_writer = h5[name].id
                for offset, blob in _deflated_chunks(data, axis, rows):
                    chunk_writer.write_direct_chunk(offset, blob)


def _chunk_rows(data: np.ndarray, axis: int) -> int:
    """Samples along ``axis`` of one chunk: all of them, or as many as fit in :data:`CHUNK_BYTES`."""
    per_row = data.nbytes // max(1, data.shape[axis])
    return int(max(1, min(data.shape[axis], CHUNK_BYTES // max(1, per_row))))


def _deflated_chunks(data: np.ndarray, axis: int, rows: int) -> Iterator[tuple[tuple[int, ...], bytearray]]:
    """The chunks of ``data`` (``rows`` samples along ``axis``; the last one padded with zeros to a whole
    chunk, as HDF5 stores edge chunks) as HDF5's shuffle and deflate filters store them: the bytes of the
    elements regrouped by byte position, then a zlib stream (libdeflate, :data:`DEFLATE_LEVEL`); with their
    offsets in ``data``."""
    from deflate import zlib_compress

    size = data.shape[axis]
    for start in range(0, size, rows):
        index = [slice(None)] * data.ndim
        index[axis] = slice(start, start + rows)
        block = data[tuple(index)]
        if block.shape[axis] < rows:
            pad = [(0, 0)] * data.ndim
            pad[axis] = (0, rows - block.shape[axis])
            block = np.pad(block, pad)
        raw = np.ascontiguousarray(block).view(np.uint8).reshape(-1, data.itemsize)
        offset = tuple(start if i == axis else 0 for i in range(data.ndim))
        shuffled = np.ascontiguousarray(raw.T) if data.itemsize > 1 else raw
        yield offset, zlib_compress(shuffled.data, DEFLATE_LEVEL)


#: Suffix of a history file while a :class:`HistoryWriter` helper writes it (renamed when complete).
PARTIAL_SUFFIX = ".partial"
#: Folder holding the ``vfcc`` package: first on the helper's ``PYTHONPATH`` (it runs this same code).
_PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])
#: Thread pools of the numerical libraries in the helper (it compresses; a BLAS pool only costs memory).
_HELPER_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


class HistoryWriter:
    """:func:`write_history` in a helper process, so that neither the GIL nor :data:`NETCDF_LOCK` of the
    caller is held while a file is encoded and compressed (``vfcc reproduce`` on threads).

    Use as a context manager: :meth:`submit` returns at once with the file's path; leaving the context
    normally waits until every file is written, and raises the first error (the helper's, with its
    traceback as a note); leaving it on an error or Ctrl-C stops the helper at once. The helper writes
    each file as ``<name>.nc.partial`` and renames it when it is complete, so a ``.nc`` file is always
    whole; an interrupted run leaves at most a ``.partial`` file.

    The helper is a ``python -m vfcc.report.netcdf`` subprocess (not ``multiprocessing``: a script calling
    :func:`vfcc.study.runner.run_study` needs no ``__main__`` guard) fed through its stdin by one thread
    of this process; it imports numpy, netCDF4, h5py and deflate only (no xarray: it receives plain arrays).
    """

    def __init__(self) -> None:
        self._helper: subprocess.Popen[bytes] | None = None
        self._thread: threading.Thread | None = None
        self._queue: queue.Queue[tuple[list[bytes | memoryview], Path] | None] = queue.Queue()
        self._errors: list[BaseException] = []

    def __enter__(self) -> HistoryWriter:
        from vfcc._signals import children_ignore_sigint

        env = dict(os.environ, PYTHONPATH=os.pathsep.join([_PACKAGE_ROOT, os.environ.get("PYTHONPATH", "")]))
        env.update({k: v for k, v in _HELPER_THREADS.items() if k not in os.environ})
        with children_ignore_sigint():  # the helper inherits an ignored SIGINT: Ctrl-C is the caller's
            self._helper = subprocess.Popen([sys.executable, "-m", "vfcc.report.netcdf"], stdin=subprocess.PIPE,
                                            stdout=subprocess.PIPE, env=env)  # fmt: skip
        self._thread = threading.Thread(target=self._feed, daemon=True, name="vfcc-histories")
        self._thread.start()
        return self

    def _feed(self) -> None:
        """Thread: send the queued files to the helper one at a time and keep its errors."""
        helper = self._helper
        assert helper is not None and helper.stdin is not None and helper.stdout is not None
        while (job := self._queue.get()) is not None:
            frames, path = job
            if self._errors:
                continue  # the run fails anyway: write nothing more
            try:
                write(helper.stdin, frames)
                status, value = receive(helper.stdout)
            except (OSError, EOFError):  # it ended (killed, out of memory, crashed)
                self._errors.append(stopped(helper, f"writing {path.name}"))
                continue
            except Exception as exc:  # a reply that does not unpickle: the run fails, the thread goes on
                self._errors.append(exc)
                continue
            if status != "ok":
                self._errors.append(value)

    def submit(self, ds: xr.Dataset, path: str | Path, **options: Any) -> Path:
        """Queue ``write_history(ds, path, **options)`` (see :func:`write_history`); returns the path.

        The variables' values are copied here (``ds`` may change afterwards) and sent to the helper as
        raw buffers (:func:`vfcc.report._pipes.pack`), with the attributes and options pickled.

        Raises
        ------
        HelperProcessError
            The helper stopped before it wrote an earlier file (killed, out of memory, crashed).
        RuntimeError
            An earlier file failed (the helper's error is the cause), or the writer is not started.
        """
        self._raise_errors()
        if self._helper is None:
            raise RuntimeError("HistoryWriter.submit outside its 'with' block")
        target = Path(path)
        self._queue.put((pack((_plain(ds, copy=True), target, options)), target))
        return target

    def _raise_errors(self) -> None:
        if self._errors:
            first = self._errors[0]
            if isinstance(first, HelperProcessError):
                raise first
            raise RuntimeError(f"a history file could not be written: {first}") from first

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        helper, thread = self._helper, self._thread
        if helper is None or thread is None:
            return
        if kind is not None:  # stop now: what is not written stays unwritten (or .partial)
            helper.kill()
        self._queue.put(None)
        thread.join()
        close(helper)
        self._helper = self._thread = None
        if kind is None:
            self._raise_errors()


def serve(requests: IO[bytes], replies: IO[bytes]) -> None:
    """Helper side of :class:`HistoryWriter`: write each ``(plain dataset, path, options)`` request.

    The file is written as ``path`` + :data:`PARTIAL_SUFFIX` and renamed to ``path`` when complete (a
    failed one is removed). Each reply is ``("ok", path)`` or ``("error", exception)``, the exception
    carrying the helper's traceback as a note; returns when ``requests`` ends.
    """
    import netCDF4  # noqa: F401  (imported before the first request, as the caller's study starts)

    while True:
        try:
            plain, path, options = receive(requests)
        except EOFError:
            return
        partial = path.with_name(path.name + PARTIAL_SUFFIX)
        try:
            _write_plain(plain, partial, **options)
            os.replace(partial, path)
            reply: tuple[str, object] = ("ok", str(path))
        except Exception as exc:
            with contextlib.suppress(OSError):
                partial.unlink()
            exc.add_note(f"in the history-writing helper process:\n{traceback.format_exc()}")
            try:
                pickle.loads(pickle.dumps(exc))  # the caller must be able to rebuild it
            except Exception:
                exc = RuntimeError(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
            reply = ("error", exc)
        send(replies, reply)


def simulation_provenance(hazard: str, scale: float, *, command: str | None = None) -> Provenance:
    """Provenance of one ``vfcc simulate`` run: the hazard spec, its scale factor and, for
    ``record:FILE``, the record's name and SHA-256."""
    from .provenance import RecordFile

    kind, _, rest = hazard.partition(":")
    records = [RecordFile.of(rest)] if kind.strip().lower() == "record" and rest and Path(rest).is_file() else []
    shown = f"record:{records[0].name}" if records else hazard
    return Provenance.current(
        command=command, records=records, extra={"hazard": shown, "hazard scale factor [-]": f"{float(scale):g}"}
    )


if __name__ == "__main__":  # the helper: requests on stdin, replies on the original stdout (prints go to stderr)
    _replies = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    serve(sys.stdin.buffer, _replies)
