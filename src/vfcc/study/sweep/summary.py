"""The final summary of a sweep, built only from the shards on disk: a CSV and a few figures.

``summary.csv`` has one row per case (the shard columns) plus the performance indices of eqs. 39–40
against the UN case of the same hazard realisation: J1 = (Δ_un − Δ)/Δ_un, J2 = (a_un − a)/a_un
(empty when the sweep has no UN case). ``by_design.csv`` aggregates them per control case, hazard
kind and design point: number of cases and of failed ones, mean and max of the peaks and mean, min of
J1 and J2 over the hazard realisations. Figures (matplotlib object API, PNG in ``figures/``):

- ``j1_vs_F_cp.png`` / ``j2_vs_F_cp.png``: J1 (J2) against the friction capacity F_cp, one panel per
  hazard kind, one colour per control case, the mean over realisations as a line;
- ``drift_by_case.png``: peak interstory drift of every case, per hazard kind and control case.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .shards import atomic_write, read_shards

_CASE_ORDER = ("un", "on", "off", "lqr")


def with_indices(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with the columns ``drift_un``, ``accel_un``, ``J1``, ``J2`` (eqs. 39–40) added."""
    out = table.copy()
    un = out[out["case"] == "un"].set_index("hazard_id")
    if un.empty:
        for col in ("drift_un", "accel_un", "J1", "J2"):
            out[col] = np.nan
        return out
    out["drift_un"] = out["hazard_id"].map(un["drift_max"])
    out["accel_un"] = out["hazard_id"].map(un["accel_max"])
    out["J1"] = (out["drift_un"] - out["drift_max"]) / out["drift_un"]  # eq. 39
    out["J2"] = (out["accel_un"] - out["accel_max"]) / out["accel_un"]  # eq. 40
    return out


def by_design(table: pd.DataFrame) -> pd.DataFrame:
    """Per (case, hazard kind, design point): counts, mean/max peaks, mean/min J1 and J2."""
    keys = ["case", "hazard_kind", "design_key"]
    design_cols = [c for c in ("f", "xi_c", "F_cp", "l_cr", "rx_scale", "rf_scale") if c in table]
    grouped = table.groupby(keys, sort=False, dropna=False)
    out = grouped[design_cols].first()
    out["cases"] = grouped.size()
    out["failed"] = grouped["error"].apply(lambda e: int((e.fillna("") != "").sum())) if "error" in table else 0
    for col in ("drift_max", "accel_max", "cladding_max"):
        out[f"{col}_mean"] = grouped[col].mean()
        out[f"{col}_max"] = grouped[col].max()
    for col in ("J1", "J2"):
        out[f"{col}_mean"] = grouped[col].mean()
        out[f"{col}_min"] = grouped[col].min()
    return out.reset_index()


def _index_figure(table: pd.DataFrame, index: str, path: Path) -> Path | None:
    from matplotlib.figure import Figure

    data = table[(table["case"] != "un") & table[index].notna() & table["F_cp"].notna()]
    if data.empty:
        return None
    kinds = sorted(data["hazard_kind"].unique())
    fig = Figure(figsize=(4.0 * len(kinds), 3.4), layout="constrained")
    axes = fig.subplots(1, len(kinds), squeeze=False)[0]
    for ax, kind in zip(axes, kinds, strict=True):
        part = data[data["hazard_kind"] == kind]
        for case in [c for c in _CASE_ORDER if c in set(part["case"])]:
            rows = part[part["case"] == case]
            (line,) = ax.plot(rows["F_cp"] / 1e3, rows[index], "o", alpha=0.35, ms=4)
            mean = rows.groupby("F_cp")[index].mean()
            ax.plot(mean.index / 1e3, mean.values, "-", color=line.get_color(), label=case.upper())
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(kind)
        ax.set_xlabel("F_cp [kN]")
        ax.set_ylabel(f"{index} [-]")
        ax.legend(fontsize="small", loc="best")  # explicit: no slow-placement warning under load (same pixels)
    fig.suptitle(f"{index} against the friction capacity (per hazard)")
    atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    return path


def _drift_figure(table: pd.DataFrame, path: Path) -> Path | None:
    from matplotlib.figure import Figure

    if table.empty:
        return None
    kinds = sorted(table["hazard_kind"].unique())
    fig = Figure(figsize=(4.0 * len(kinds), 3.4), layout="constrained")
    axes = fig.subplots(1, len(kinds), squeeze=False)[0]
    for ax, kind in zip(axes, kinds, strict=True):
        part = table[table["hazard_kind"] == kind]
        cases = [c for c in _CASE_ORDER if c in set(part["case"])]
        values = [100.0 * part.loc[part["case"] == c, "drift_max"].to_numpy() for c in cases]
        ax.boxplot(values, tick_labels=[c.upper() for c in cases])
        ax.set_title(kind)
        ax.set_ylabel("peak interstory drift [%]")
    fig.suptitle("Peak interstory drift per control case")
    atomic_write(path, lambda p: fig.savefig(p, dpi=110, format="png"))
    return path


def build_summary(out_dir: str | Path) -> tuple[Path | None, list[Path]]:
    """Write ``summary.csv``, ``by_design.csv`` and the figures from the shards in ``out_dir``.

    Returns the path of ``summary.csv`` and those of the figures.
    """
    out = Path(out_dir)
    table = read_shards(out)
    if table.empty:
        return None, []
    table = with_indices(table)
    csv = out / "summary.csv"
    atomic_write(csv, lambda p: table.to_csv(p, index=False))
    per_design = by_design(table)
    atomic_write(out / "by_design.csv", lambda p: per_design.to_csv(p, index=False))
    figures_dir = out / "figures"
    figures: list[Path] = []
    for index in ("J1", "J2"):
        fig = _index_figure(table, index, figures_dir / f"{index.lower()}_vs_F_cp.png")
        if fig is not None:
            figures.append(fig)
    drift = _drift_figure(table, figures_dir / "drift_by_case.png")
    if drift is not None:
        figures.append(drift)
    return csv, figures
