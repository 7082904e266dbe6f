"""The netCDF history format: CF-1.8 (compliance-checker), int32 coordinates, zlib, provenance."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from vfcc.report.netcdf import read_history, simulation_provenance, write_history
from vfcc.report.provenance import Provenance, RecordFile, command_line
from vfcc.study.single import SingleRun, simulate_single


@pytest.fixture(scope="module")
def blast_history() -> xr.Dataset:
    ds, _ = simulate_single(SingleRun(building="sac9", hazard="blast:paper", case="on", duration=0.2))
    return ds


@pytest.mark.slow
def test_history_passes_cf_1_8_and_a_plain_dump_does_not(
    blast_history: xr.Dataset, tmp_path: Path, cf_errors: Callable[[Path, Path], list[str]]
) -> None:
    plain = tmp_path / "plain.nc"
    blast_history.to_netcdf(plain)  # what vfcc wrote before: int64 coordinates, _FillValue on time, no title
    assert cf_errors(plain, tmp_path), "the checker must find errors in a plain dump (else the test is void)"
    ours = write_history(blast_history, tmp_path / "ours.nc")
    assert cf_errors(ours, tmp_path) == []


def test_format_coordinates_compression_and_attributes(blast_history: xr.Dataset, tmp_path: Path) -> None:
    path = write_history(blast_history, tmp_path / "h.nc", provenance=Provenance.current(command="vfcc test"))
    with netCDF4.Dataset(path) as nc:
        for name in ("floor", "story", "node", "node_floor", "node_panel"):
            assert nc[name].dtype == np.int32, name
            assert "_FillValue" not in nc[name].ncattrs(), name
        assert "_FillValue" not in nc["time"].ncattrs() and nc["time"].dtype == np.float64
        assert nc["drift_ratio"].filters()["zlib"] and nc["drift_ratio"].dtype == np.float32
        for name in nc.variables:
            assert nc[name].getncattr("long_name"), name
        attrs = {a: nc.getncattr(a) for a in nc.ncattrs()}
    assert attrs["Conventions"] == "CF-1.8" and attrs["title"] and "vfcc test" in attrs["history"]
    assert attrs["vfcc_version"] and "Numerical verification of variable friction" in attrs["references"]
    assert attrs["dt_units"] == "s" and attrs["n_stories_units"] == "1"
    for key, value in attrs.items():  # every numeric attribute says its unit
        if isinstance(value, int | float | np.number) and not key.endswith("_units"):
            assert f"{key}_units" in attrs, key


def test_round_trip_and_decimation(blast_history: xr.Dataset, tmp_path: Path) -> None:
    full = read_history(write_history(blast_history, tmp_path / "full.nc", precision="double"))
    np.testing.assert_array_equal(full["time"].values, blast_history["time"].values)
    np.testing.assert_array_equal(full["drift_ratio"].values, blast_history["drift_ratio"].values)
    assert full["time"].attrs["units"] == "s"
    single = read_history(write_history(blast_history, tmp_path / "single.nc"))
    np.testing.assert_allclose(single["device_force"].values, blast_history["device_force"].values,
                               rtol=1e-6, atol=1e-6 * float(np.abs(blast_history["device_force"]).max()))  # fmt: skip
    dt = float(blast_history.attrs["dt"])  # 0.5 ms; keep one sample every 10 ms = every 20th step
    small = read_history(write_history(blast_history, tmp_path / "small.nc", decimate=0.01))
    np.testing.assert_allclose(small["time"].values, blast_history["time"].values[::20])
    assert small.attrs["decimation_step"] == 20 and small.attrs["history_dt"] == pytest.approx(20 * dt)
    assert (tmp_path / "small.nc").stat().st_size < (tmp_path / "single.nc").stat().st_size


def test_provenance_of_a_record_run(tmp_path: Path) -> None:
    record = tmp_path / "data" / "EQ.AT2"
    record.parent.mkdir()
    record.write_bytes(b"PEER header\n1 2 3\n")
    prov = simulation_provenance(f"record:{record}", 1.67, command="vfcc simulate sac9 --scale 1.67")
    attrs = prov.netcdf_attrs()
    assert attrs["record_sha256"] == hashlib.sha256(record.read_bytes()).hexdigest()
    assert attrs["record_files"] == "EQ.AT2" and attrs["hazard"] == "record:EQ.AT2"
    assert attrs["hazard_scale_factor"] == "1.67" and attrs["hazard_scale_factor_units"] == "1"
    assert RecordFile.of(record, root=tmp_path).name == "data/EQ.AT2"
    shown = command_line(["vfcc", "simulate", "--hazard", f"record:{record}", f"--out={tmp_path}/x/y.nc"])
    assert str(tmp_path) not in shown and "EQ.AT2" in shown and "y.nc" in shown


def test_history_writer_helper_writes_the_same_files(blast_history: xr.Dataset, tmp_path: Path) -> None:
    """The helper process's files equal write_history's here (data, attributes, compression)."""
    from vfcc.report.netcdf import PARTIAL_SUFFIX, HistoryWriter

    prov = Provenance.current(command="vfcc test")
    here = write_history(blast_history, tmp_path / "here.nc", provenance=prov, attrs={"case": "ON"})
    with HistoryWriter() as writer:
        there = writer.submit(blast_history, tmp_path / "there.nc", provenance=prov, attrs={"case": "ON"})
        assert there == tmp_path / "there.nc"
    assert not list(tmp_path.glob(f"*{PARTIAL_SUFFIX}"))
    xr.testing.assert_identical(read_history(here), read_history(there))
    with netCDF4.Dataset(here) as a, netCDF4.Dataset(there) as b:
        assert {n: a[n].filters() for n in a.variables} == {n: b[n].filters() for n in b.variables}


def test_history_writer_errors_surface_and_leave_no_file(blast_history: xr.Dataset, tmp_path: Path) -> None:
    from vfcc.report.netcdf import HistoryWriter

    with pytest.raises(RuntimeError, match="could not be written") as info:
        with HistoryWriter() as writer:
            writer.submit(blast_history, tmp_path / "bad.nc", decimate=-1.0)  # refused in the helper
    why = str(info.value.__cause__) + "".join(getattr(info.value.__cause__, "__notes__", []))
    assert "InvalidInputError" in why and "decimate" in why and "helper" in why  # type, field, where
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RuntimeError, match="outside its 'with' block"):
        HistoryWriter().submit(blast_history, tmp_path / "x.nc")


def test_a_killed_history_writer_is_a_typed_error_naming_the_file(blast_history: xr.Dataset, tmp_path: Path) -> None:
    from vfcc.errors import HelperProcessError
    from vfcc.report.netcdf import PARTIAL_SUFFIX, HistoryWriter

    with pytest.raises(HelperProcessError) as info:
        with HistoryWriter() as writer:
            assert writer._helper is not None
            writer._helper.kill()  # e.g. by the system, short of memory
            writer.submit(blast_history, tmp_path / "gone.nc")
    assert (info.value.task, info.value.returncode) == ("writing gone.nc", -9)
    assert "the helper process writing gone.nc stopped" in str(info.value) and "signal 9" in str(info.value)
    assert not list(tmp_path.glob("*.nc")) and not list(tmp_path.glob(f"*{PARTIAL_SUFFIX}"))


def test_an_interrupted_history_writer_leaves_only_whole_files(blast_history: xr.Dataset, tmp_path: Path) -> None:
    """Ctrl-C while files are queued: the helper stops at once; every .nc left is a whole history."""
    from vfcc.report.netcdf import HistoryWriter

    with pytest.raises(KeyboardInterrupt), HistoryWriter() as writer:
        for i in range(6):
            writer.submit(blast_history, tmp_path / f"h{i}.nc")
        raise KeyboardInterrupt
    drift = blast_history["drift_ratio"].values
    for path in tmp_path.glob("*.nc"):
        np.testing.assert_allclose(read_history(path)["drift_ratio"].values, drift, rtol=1e-6,
                                   atol=1e-6 * float(np.abs(drift).max()))  # fmt: skip


@pytest.mark.parametrize("precision", ["double", "single"])
def test_read_back_by_xarray_equals_the_dataset_in_memory(
    blast_history: xr.Dataset, tmp_path: Path, precision: str
) -> None:
    """Every variable, coordinate and attribute comes back through xarray's own reader: values
    bit-identical (float data as the stored precision), dims, coordinates (the ``coordinates`` attribute)."""
    path = write_history(blast_history, tmp_path / "h.nc", precision=precision)  # type: ignore[arg-type]
    with xr.open_dataset(path, decode_times=False) as back:
        back = back.load()
    assert set(back.variables) == set(blast_history.variables)
    assert set(back.coords) == set(blast_history.coords) and set(back.data_vars) == set(blast_history.data_vars)
    single = precision == "single"
    for name, var in blast_history.variables.items():
        read = back[name].variable
        assert read.dims == var.dims, name
        expected = var.values
        if single and name in blast_history.data_vars and var.dtype.kind == "f":
            expected = expected.astype(np.float32)
        if var.dtype.kind in "iu":
            assert read.dtype == np.int32, name
        np.testing.assert_array_equal(read.values, expected, strict=var.dtype.kind in "f" and name != "time")
        for key, value in var.attrs.items():
            if (name, key) != ("time", "units"):  # CF time units on disk (read_history gives back "s")
                assert read.attrs[key] == value, (name, key)
        assert read.attrs["long_name"], name
    for key, value in blast_history.attrs.items():
        assert back.attrs[key] == value, key
    assert back["time"].attrs["units"] == "seconds since 1970-01-01 00:00:00"
    assert back["drift_ratio"].encoding["zlib"] and back["drift_ratio"].encoding["shuffle"]


def test_flags_strings_and_a_coordinate_of_no_variable_read_back(tmp_path: Path) -> None:
    """A boolean variable (int8 flags), strings per record, a coordinate no data variable has (the global
    ``coordinates`` attribute) and decimation, read back by xarray."""
    t = np.arange(11) * 0.1
    ds = xr.Dataset(
        {"drift_ratio": (("record", "time"), np.arange(22.0).reshape(2, 11), {"units": "1"}),
         "exceeded": (("record", "time"), np.arange(22).reshape(2, 11) % 3 == 0),
         "peak": (("record",), np.array([1.5, 2.25]))},
        coords={"record": ["a", "bb"], "time": t, "status": ("record", np.array(["ok", "capped"], dtype=object)),
                "band": ("band", [1, 2, 3]), "band_edge": ("band", [0.5, 1.5, 2.5])},
        attrs={"dt": 0.1, "flagged": True},
    )  # fmt: skip
    path = write_history(ds, tmp_path / "x.nc", decimate=0.2)
    with xr.open_dataset(path, decode_times=False) as back:
        back = back.load()
    np.testing.assert_array_equal(back["drift_ratio"].values, ds["drift_ratio"].values[:, ::2])
    np.testing.assert_array_equal(back["exceeded"].values, ds["exceeded"].values[:, ::2].astype(np.int8))
    assert back["exceeded"].attrs["flag_meanings"] == "false true"
    np.testing.assert_array_equal(back["peak"].values, np.array([1.5, 2.25], dtype=np.float32), strict=True)
    assert list(back["record"].values) == ["a", "bb"] and list(back["status"].values) == ["ok", "capped"]
    assert {"status", "band_edge"} <= set(back.coords)
    np.testing.assert_array_equal(back["band_edge"].values, [0.5, 1.5, 2.5])
    assert back.attrs["flagged"] == "true" and back.attrs["decimation_step"] == 2
    with netCDF4.Dataset(path) as nc:
        assert nc.getncattr("coordinates") == "band_edge"
        assert nc["drift_ratio"].getncattr("coordinates") == "status"


def test_chunks_deflated_here_read_back_also_when_cut_along_time(
    blast_history: xr.Dataset, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The compressed chunks written by this module (shuffle + libdeflate, stored through h5py) are read
    by netCDF4/HDF5's own filters: one chunk per variable, or chunks of CHUNK_BYTES along time with a
    padded edge chunk; the values equal the dataset's in both."""
    import vfcc.report.netcdf as netcdf

    one = write_history(blast_history, tmp_path / "one.nc", precision="double")
    monkeypatch.setattr(netcdf, "CHUNK_BYTES", 7 * 18 * 8)  # 7 of the 401 samples of a (node) variable
    cut = write_history(blast_history, tmp_path / "cut.nc", precision="double")
    with netCDF4.Dataset(one) as a, netCDF4.Dataset(cut) as b:
        assert a["device_force"].chunking() == [1, 401, 18] and b["device_force"].chunking() == [1, 7, 18]
        assert b["time"].chunking() == [126] and a["time"].chunking() == [401]
        assert b["device_force"].filters()["zlib"] and b["device_force"].filters()["shuffle"]
    for path in (one, cut):
        with xr.open_dataset(path, decode_times=False) as back:
            for name in ("device_force", "drift_ratio", "ground_acceleration", "time"):
                np.testing.assert_array_equal(back[name].values, blast_history[name].values, strict=True)
