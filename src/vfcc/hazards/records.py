"""Ground-motion records: the :class:`GroundMotion` value, the PEER AT2 reader, spectra and scaling.

Records are read from files the user names; none are shipped with vfcc. Accelerations are converted
from g (the AT2 unit) to m/s² on entry.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from vfcc import G
from vfcc._validation import FloatArray, as_float_array, positive_float
from vfcc.errors import InvalidInputError, RecordFormatError
from vfcc.hazards.spectra import SpectralResponse, response_spectrum, spectral_response

__all__ = [
    "GroundMotion",
    "MotionSource",
    "SpectralResponse",
    "read_at2",
    "response_spectrum",
    "spectral_response",
]

MotionSource = Literal["record", "substitute", "synthetic"]
_SOURCES = ("record", "substitute", "synthetic")


@dataclass(frozen=True, eq=False)
class GroundMotion:
    """One horizontal ground-acceleration history.

    Parameters
    ----------
    acceleration:
        Ground acceleration a_g [m/s²] at t = 0, dt, 2 dt, … (stored read-only).
    dt:
        Time step [s].
    name:
        Label, e.g. ``"EQ5 Chi-Chi CHY093-N"``.
    source:
        ``"record"`` (the paper's own record), ``"substitute"`` (a real record from another station
        standing in for it) or ``"synthetic"`` (generated, spectrum-compatible).
    scale_factor:
        Factor already applied to ``acceleration`` relative to the file or generator [-].
    path:
        File it was read from, or None.
    """

    acceleration: FloatArray
    dt: float
    name: str = ""
    source: MotionSource = "record"
    scale_factor: float = 1.0
    path: str | None = None
    description: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        acc = as_float_array("acceleration", self.acceleration, ndim=1)
        if acc.size < 2:
            raise InvalidInputError("acceleration", f"{acc.size} samples", "at least 2 samples")
        acc = acc.copy()
        acc.setflags(write=False)
        object.__setattr__(self, "acceleration", acc)
        object.__setattr__(self, "dt", positive_float("dt", self.dt, unit="s"))
        object.__setattr__(self, "scale_factor", positive_float("scale_factor", self.scale_factor))
        if self.source not in _SOURCES:
            raise InvalidInputError("source", self.source, " | ".join(_SOURCES))

    @property
    def npts(self) -> int:
        """Number of samples."""
        return int(self.acceleration.size)

    @property
    def time(self) -> FloatArray:
        """Sample times [s]."""
        return self.dt * np.arange(self.acceleration.size, dtype=np.float64)

    @property
    def duration(self) -> float:
        """Record length (npts − 1) dt [s]."""
        return self.dt * (self.acceleration.size - 1)

    @property
    def pga(self) -> float:
        """Peak ground acceleration [m/s²]."""
        return float(np.max(np.abs(self.acceleration)))

    @property
    def pga_g(self) -> float:
        """Peak ground acceleration [g]."""
        return self.pga / G

    def scaled(self, factor: float) -> GroundMotion:
        """A copy with the acceleration multiplied by ``factor`` [-] (> 0); ``scale_factor`` accumulates."""
        f = positive_float("factor", factor)
        return GroundMotion(
            acceleration=self.acceleration * f,
            dt=self.dt,
            name=self.name,
            source=self.source,
            scale_factor=self.scale_factor * f,
            path=self.path,
            description=self.description,
        )

    def spectrum(self, periods: ArrayLike, damping: float = 0.05) -> FloatArray:
        """Pseudo-spectral acceleration [m/s²] at ``periods`` [s] (see :func:`response_spectrum`)."""
        return response_spectrum(self.acceleration, self.dt, periods, damping)


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_END = r"(?![\w.])"  # a header number ends at a delimiter: "1_0" or "0.01x" are not read as 1 or 0.01
_NGA_HEADER = re.compile(rf"NPTS\s*=\s*(\d+){_END}\s*,?\s*DT\s*=\s*({_NUMBER}){_END}", re.IGNORECASE)
_NGA_HEADER_REVERSED = re.compile(
    rf"DT\s*=\s*({_NUMBER}){_END}\s*(?:SEC)?\s*,?\s*NPTS\s*=\s*(\d+){_END}", re.IGNORECASE
)
_LEGACY_HEADER = re.compile(rf"^\s*(\d+){_END}\s+({_NUMBER}){_END}\s+NPTS\s*,?\s*DT", re.IGNORECASE)
_TOKEN = re.compile(_NUMBER)
#: The characters of PEER's number forms: over them Python's ``float`` reads exactly :data:`_NUMBER`
#: (sign, digits with at most one point, an exponent after E/e, D/d read as E/e).
_NUMBER_CHARS = str.maketrans("", "", "0123456789+-.EeDd")
_UNITS = {
    "G": G,
    "CM/S/S": 0.01,
    "CM/S2": 0.01,
    "CM/SEC/SEC": 0.01,
    "CM/S^2": 0.01,
    "M/S/S": 1.0,
    "M/S2": 1.0,
    "M/SEC/SEC": 1.0,
    "M/S^2": 1.0,
}


_TOKEN_FULL = re.compile(_NUMBER)
#: Sanity range of an accelerogram's DT [s] (PEER records: 0.001–0.05 s) and its longest duration [s].
DT_RANGE = (1e-5, 1.0)
MAX_RECORD_DURATION = 3600.0
_SERIES = re.compile(r"\b(ACCELERATION|VELOCITY|DISPLACEMENT)\b", re.IGNORECASE)
_UNITS_IN_PARENS = re.compile(r"\(\s*([A-Z0-9/^*]+)\s*\)", re.IGNORECASE)


def _parse_float(text: str) -> float:
    """A number in one of the forms PEER files use (``-.1234E-03``, ``1.5``, ``2D-3``); ValueError else.

    Python's ``float`` is not used alone: it accepts ``1_234``, ``nan``, ``inf`` and ``0x…``-like
    spellings that no AT2 file contains and that would be read silently as other numbers.
    """
    if _TOKEN_FULL.fullmatch(text) is None:
        raise ValueError(text)
    return float(text.replace("D", "E").replace("d", "e"))


def _units_factor(label: str, header3: str) -> float:
    """Factor to m/s² from the 3rd header line: the series must be an acceleration with named units."""
    kind = _SERIES.search(header3)
    if kind is None:
        raise RecordFormatError(
            label,
            f"the 3rd header line does not say which series this is (ACCELERATION expected): {header3.strip()!r}",
            line=3,
        )
    if kind.group(1).upper() != "ACCELERATION":
        raise RecordFormatError(
            label,
            f"this is a {kind.group(1).lower()} series, not an acceleration record; vfcc reads PEER "
            "acceleration files (.AT2, in g)",
            line=3,
        )
    units_match = re.search(r"UNITS\s+OF\s+(\S+)", header3, re.IGNORECASE) or _UNITS_IN_PARENS.search(header3)
    if units_match is None:
        raise RecordFormatError(
            label, f"the 3rd header line names no units ('IN UNITS OF G' expected): {header3.strip()!r}", line=3
        )
    unit = units_match.group(1).upper().rstrip(".,;")
    if unit not in _UNITS:
        raise RecordFormatError(
            label, f"unknown acceleration units {unit!r} (known: {', '.join(_UNITS)})", line=3
        )
    return _UNITS[unit]


def _split_numbers(token: str) -> list[float] | None:
    """Split a token (fixed-width numbers glued together) into floats; None if garbled.

    Fixed-width fields glue only where a sign fills the blank before a number (``-.1234E-01-.5678E-01``),
    so every number after the first must start with a sign: ``1.2.3`` is garbled, not 1.2 and 0.3.
    """
    pieces = _TOKEN.findall(token)
    if not pieces or "".join(pieces) != token or any(p[0] not in "+-" for p in pieces[1:]):
        return None
    return [_parse_float(p) for p in pieces]


def read_at2(path: str | Path, *, name: str | None = None, source: MotionSource = "record") -> GroundMotion:
    """Read a PEER ``.AT2`` acceleration file (values in g) into a :class:`GroundMotion` [m/s²].

    Both header styles are understood: NGA-West2 (4th line ``NPTS=  5435, DT=   .0100 SEC``) and the
    legacy PEER strong-motion database form (``4096    0.0100    NPTS, DT``). The third line must say
    that the series is an ACCELERATION and name its units (``... IN UNITS OF G``; cm/s² and m/s² are
    also accepted); velocity and displacement series are refused. DT must lie in :data:`DT_RANGE` and
    (NPTS − 1) DT be at most :data:`MAX_RECORD_DURATION`. Values are read only in the numeric forms of
    PEER files (no ``1_234``, ``nan`` or ``inf``), and their count is checked against NPTS.

    Raises
    ------
    RecordFormatError
        For a missing file, a header without NPTS/DT, a series that is not an acceleration or has no
        units, an implausible DT or NPTS x DT, a non-numeric value (the line is named), a truncated file
        (fewer values than NPTS) or extra values.
    """
    p = Path(path)
    label = str(p)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise RecordFormatError(label, f"cannot read the file ({exc.strerror or exc})") from exc
    lines = text.splitlines()
    if len(lines) < 4:
        raise RecordFormatError(
            label, f"an AT2 file has 4 header lines; found {len(lines)} lines", line=len(lines) or None
        )
    header4 = lines[3]
    match = (
        _NGA_HEADER.search(header4) or _LEGACY_HEADER.search(header4) or _NGA_HEADER_REVERSED.search(header4)
    )
    if match is not None and match.re is _NGA_HEADER_REVERSED:
        npts_text, dt_text = match.group(2), match.group(1)
    elif match is not None:
        npts_text, dt_text = match.group(1), match.group(2)
    if match is None:
        raise RecordFormatError(
            label,
            f"no 'NPTS= n, DT= dt' (or legacy 'n dt NPTS, DT') on the 4th header line: {header4.strip()!r}",
            line=4,
        )
    npts = int(npts_text)
    dt = _parse_float(dt_text)
    if npts < 2:
        raise RecordFormatError(label, f"NPTS = {npts}; at least 2 samples are needed", line=4)
    if not (math.isfinite(dt) and DT_RANGE[0] <= dt <= DT_RANGE[1]):
        raise RecordFormatError(
            label, f"DT = {dt_text} s is outside the range of accelerograms [{DT_RANGE[0]:g}, {DT_RANGE[1]:g}] s",
            line=4,
        )  # fmt: skip
    if (npts - 1) * dt > MAX_RECORD_DURATION:
        raise RecordFormatError(
            label, f"NPTS x DT = {npts} x {dt:g} s = {(npts - 1) * dt:g} s is longer than any accelerogram "
            f"(<= {MAX_RECORD_DURATION:g} s)",
            line=4,
        )  # fmt: skip
    factor = _units_factor(label, lines[2])
    values = _well_formed_values(lines[4:], npts)
    acc = np.asarray(values if values is not None else _checked_values(label, lines, npts), dtype=np.float64)
    if not np.all(np.isfinite(acc)):
        bad = int(np.flatnonzero(~np.isfinite(acc))[0])
        raise RecordFormatError(label, f"value {bad + 1} is not finite ({acc[bad]})")
    title = name if name is not None else p.stem
    return GroundMotion(
        acceleration=acc * factor,
        dt=dt,
        name=title,
        source=source,
        path=label,
        description=" / ".join(s.strip() for s in lines[:2]),
    )


def _well_formed_values(data_lines: list[str], npts: int) -> list[float] | None:
    """The values of the data lines when every token is one number in PEER's forms and there are ``npts``
    of them: the block holds only blanks and :data:`_NUMBER_CHARS`, over which ``float`` accepts exactly
    the :data:`_NUMBER` forms (no ``nan``, ``inf``, ``1_0``, other digits). None otherwise (glued or bad
    tokens, a wrong count): then :func:`_checked_values` reads the lines one by one and names the faulty one.
    """
    block = "\n".join(data_lines)
    rest = block.translate(_NUMBER_CHARS)
    if rest and not rest.isspace():
        return None
    tokens = block.replace("D", "E").replace("d", "e").split()
    if len(tokens) != npts:
        return None
    try:
        return [float(t) for t in tokens]
    except ValueError:
        return None


def _checked_values(label: str, lines: list[str], npts: int) -> list[float]:
    """The values of an AT2 file's data lines (after the 4 header lines), token by token, glued fixed-width
    numbers split (:func:`_split_numbers`); :class:`RecordFormatError` naming the line of a non-number,
    of the value past NPTS, or of the last value of a truncated file."""
    values: list[float] = []
    last_line = 4
    for number, line in enumerate(lines[4:], start=5):
        stripped = line.strip()
        if not stripped:
            continue
        for token in stripped.split():
            try:
                values.append(_parse_float(token))
            except ValueError:
                parts = _split_numbers(token)
                if parts is None:
                    raise RecordFormatError(label, f"not a number: {token!r}", line=number) from None
                values.extend(parts)
        if len(values) > npts:
            raise RecordFormatError(label, f"more values than NPTS = {npts} in the header", line=number)
        last_line = number
    if len(values) < npts:
        raise RecordFormatError(
            label, f"truncated: {len(values)} values read, the header says NPTS = {npts}", line=last_line
        )
    return values
