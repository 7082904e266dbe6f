"""The import contract: what a command or a helper process loads before it does any work (issue 12).

Every process pays its imports again (``vfcc reproduce`` starts a history writer and figure helpers),
and the command's are serial before the study. So the command line, the study's modules and the
helpers' entry modules must not load heavy packages they do not use. The rule of the code base
(docs/architecture.md, "Import cost"): a module imports a heavy package it needs in only some of its
functions *inside those functions* (``TYPE_CHECKING`` imports for annotations). The lists below are
the packages measured as the largest imports (``python -X importtime``, ``benchmarks/bench_startup.py``).

Each check runs a fresh interpreter and reads its ``sys.modules`` at exit: no timing is asserted.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import BaseModel

SRC = Path(__file__).resolve().parents[1] / "src"

#: Measured heavy imports (wall at a quiet start: matplotlib with mplot3d ≈ 0.7–1.5 s, scipy.optimize
#: ≈ 1 s with scipy.special, pandas + pyarrow ≈ 0.5–0.8 s, numba + llvmlite ≈ 0.7 s, xarray ≈ 0.3 s).
SCIENCE = ("numpy", "scipy", "pandas", "pyarrow", "xarray", "numba", "llvmlite")
PLOTTING = ("matplotlib", "mpl_toolkits", "PIL", "fontTools")
UNUSED_BY_THE_STUDY = ("scipy.optimize", "scipy.special", "scipy.integrate", "scipy.stats", "pymoo",
                       "distributed", "openseespy", "netCDF4")  # fmt: skip

#: Runs ``CODE`` (the process under test) and writes its loaded modules to $VFCC_MODULES_OUT at exit
#: (a name marked absent, None in ``sys.modules``, as "NAME (absent)").
_PROBE = (
    "import atexit, json, os, sys\n"
    "atexit.register(lambda: open(os.environ['VFCC_MODULES_OUT'], 'w').write("
    "json.dumps(sorted(k if v is not None else k + ' (absent)' for k, v in sys.modules.items()))))\n"
)


def _loaded(code: str, tmp_path: Path, *, stdin: bytes = b"") -> set[str]:
    """The modules a fresh interpreter running ``code`` has loaded when it exits."""
    out = tmp_path / "modules.json"
    env = dict(os.environ, PYTHONPATH=str(SRC), VFCC_MODULES_OUT=str(out))
    proc = subprocess.run([sys.executable, "-c", _PROBE + code], input=stdin, env=env, capture_output=True,
                          timeout=300, check=False)  # fmt: skip
    assert out.exists(), proc.stderr.decode(errors="replace")[-2000:]
    return set(json.loads(out.read_text()))


def _run_module(module: str, *args: str) -> str:
    """Code that runs ``python -m module args`` (exiting as that would)."""
    argv = [module, *args]
    return f"import runpy; sys.argv = {argv!r}; runpy.run_module({module!r}, run_name='__main__', alter_sys=True)"


def _heavy(loaded: set[str], names: tuple[str, ...]) -> list[str]:
    return sorted(n for n in names if n in loaded)


def test_cli_import_loads_no_science_and_no_library_module(tmp_path: Path) -> None:
    loaded = _loaded("import vfcc.cli", tmp_path)
    assert _heavy(loaded, (*SCIENCE, "pydantic", *PLOTTING, *UNUSED_BY_THE_STUDY)) == []
    library = sorted(m for m in loaded if m.startswith("vfcc.") and not m.startswith("vfcc.cli"))
    assert library == ["vfcc._version", "vfcc.errors"], "a command module imports the library at import"


@pytest.mark.parametrize("args", [("--help",), ("reproduce", "--help"), ("--version",)])
def test_help_and_version_load_no_science(tmp_path: Path, args: tuple[str, ...]) -> None:
    # (typer itself imports pydantic to convert a command's parameters, so a command's --help loads it)
    loaded = _loaded(_run_module("vfcc", *args), tmp_path)
    assert _heavy(loaded, SCIENCE + PLOTTING + UNUSED_BY_THE_STUDY) == []


def test_the_study_loads_no_plotting_and_nothing_it_does_not_use(tmp_path: Path) -> None:
    # what `vfcc reproduce` imports before its study starts (the report's modules come after it)
    loaded = _loaded("import vfcc.study.runner, vfcc.study.executor, vfcc.outputs", tmp_path)
    assert _heavy(loaded, PLOTTING + UNUSED_BY_THE_STUDY) == []


def test_figure_helper_loads_matplotlib_only(tmp_path: Path) -> None:
    # the helper as FigureRenderer starts it (warm-up figure at 72 dpi), then its stdin ends
    loaded = _loaded(_run_module("vfcc.report.render", "72"), tmp_path)
    assert "matplotlib.backends.backend_agg" in loaded
    assert _heavy(loaded, (*SCIENCE[1:], "pydantic", *UNUSED_BY_THE_STUDY)) == []
    assert sorted(m for m in loaded if m.startswith("vfcc.")) == [
        "vfcc._version", "vfcc.errors", "vfcc.report", "vfcc.report._pipes", "vfcc.report.drawing"]  # fmt: skip


def test_the_figure_helpers_parent_side_loads_no_plotting_and_no_science(tmp_path: Path) -> None:
    # what a command reads to start its figure helpers before it imports matplotlib and the study
    code = ("from vfcc.report.render import FIGURE_DPI, FIGURE_PROCESSES, STUDY_FIGURE_PROCESSES, FigureRenderer, "
            "check_formats, check_processes\n"
            "assert check_formats(['svg']) == ('png', 'svg') and FIGURE_DPI == 300\n")  # fmt: skip
    loaded = _loaded(code, tmp_path)
    assert _heavy(loaded, (*SCIENCE, "pydantic", *PLOTTING, *UNUSED_BY_THE_STUDY)) == []
    assert sorted(m for m in loaded if m.startswith("vfcc.")) == [
        "vfcc._version", "vfcc.errors", "vfcc.report", "vfcc.report._pipes", "vfcc.report.render"]  # fmt: skip


def test_reproduce_starts_its_figure_helper_before_it_imports_the_study(tmp_path: Path) -> None:
    # the helper's imports (matplotlib) overlap the command's (the study's modules, matplotlib): when the
    # helper starts, the command has loaded neither; an unknown --executor then ends the command (exit 2)
    code = ("import vfcc.report.render as render\n"
            "enter = render.FigureRenderer.__enter__\n"
            "def record(self):\n"
            "    open(os.environ['VFCC_MODULES_OUT'] + '.enter', 'w').write(json.dumps(sorted(sys.modules)))\n"
            "    return enter(self)\n"
            "render.FigureRenderer.__enter__ = record\n"
            + _run_module("vfcc", "reproduce", "--executor", "none", "--out", str(tmp_path / "out")))  # fmt: skip
    _loaded(code, tmp_path)
    at_start = set(json.loads((tmp_path / "modules.json.enter").read_text()))
    assert _heavy(at_start, (*SCIENCE, *PLOTTING)) == []
    assert not [m for m in at_start if m.startswith(("vfcc.study", "vfcc.simulate", "vfcc.outputs"))]
    assert not (tmp_path / "out").exists()  # (bad input: nothing written)


def test_history_writer_loads_no_plotting_and_no_simulation(tmp_path: Path) -> None:
    loaded = _loaded(_run_module("vfcc.report.netcdf"), tmp_path)
    assert "netCDF4" in loaded  # it writes with netCDF4 directly: no xarray (nor pandas, dask) there
    assert _heavy(loaded, (*SCIENCE[1:], "dask", "pydantic", *PLOTTING, *UNUSED_BY_THE_STUDY[:-1])) == []
    assert not [m for m in loaded if m.startswith(("vfcc.simulate", "vfcc.study", "vfcc.project", "vfcc.structure"))]


def test_attribute_docstrings_equal_pydantics_own() -> None:
    """``project_reference.attribute_docstrings`` (read on demand) gives what pydantic's
    ``use_attribute_docstrings`` gave at import: pydantic's own extraction of the declaring class's
    docstrings, unless the field has an explicit ``Field(description=...)``."""
    from pydantic._internal._docs_extraction import extract_docstrings_from_cls

    from vfcc import config, project
    from vfcc.project_reference import attribute_docstrings

    models = [m for mod in (config, project) for m in vars(mod).values()
              if isinstance(m, type) and issubclass(m, BaseModel) and m.__module__ == mod.__name__]  # fmt: skip
    assert len(models) > 15
    for model in models:
        expected = {}
        for name, info in model.model_fields.items():
            owner = next(c for c in model.__mro__ if name in vars(c).get("__annotations__", {}))
            docs = extract_docstrings_from_cls(owner, use_inspect=True)
            expected[name] = info.description if info.description is not None else docs.get(name, "")
        assert attribute_docstrings(model) == expected, model.__name__


@pytest.mark.parametrize(("args", "absent"), [(("reproduce", "--help"), True), (("--memory-budget", "8G", "reproduce",
                                              "--help"), True), (("sweep", "--help"), False), (("--help",), False)])
def test_reproduce_marks_dask_absent(tmp_path: Path, args: tuple[str, ...], absent: bool) -> None:
    # xarray imports dask.array (≈ 1.4 s CPU) on a process's first Variable when dask is installed;
    # `vfcc reproduce` never has a dask array, so its process marks dask absent (cli.NO_DASK_COMMANDS)
    loaded = _loaded(_run_module("vfcc", *args), tmp_path)
    assert ("dask (absent)" in loaded) is absent
    assert "dask" not in loaded


def test_dask_absent_histories_and_datasets_still_work(tmp_path: Path) -> None:
    """With dask marked absent, xarray builds, computes on and round-trips a Dataset through netCDF."""
    code = (
        "import numpy as np\n"
        "from vfcc.cli._common import without_dask\n"
        "without_dask()\n"
        "import xarray as xr\n"
        "ds = xr.Dataset({'a': (('time', 'story'), np.arange(12.0).reshape(4, 3))}, coords={'time': np.arange(4.0)})\n"
        "assert float(abs(ds['a']).max('time').sum()) == 9.0 + 10.0 + 11.0\n"
        f"ds.to_netcdf({str(tmp_path / 'x.nc')!r}, format='NETCDF4', encoding={{'a': {{'zlib': True}}}})\n"
        f"back = xr.open_dataset({str(tmp_path / 'x.nc')!r}).load()\n"
        "assert back['a'].values.tolist() == ds['a'].values.tolist()\n"
    )
    loaded = _loaded(code, tmp_path)
    assert "xarray" in loaded and "dask (absent)" in loaded and "dask.array" not in loaded
