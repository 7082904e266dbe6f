"""A self-contained HTML report: sections of text, tables and figures (PNG embedded as base64)."""

from __future__ import annotations

import base64
import html
import io
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from .render import FIGURE_DPI

_STYLE = """
body { font-family: -apple-system, Segoe UI, Helvetica, Arial, sans-serif; max-width: 1100px;
       margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #444; } h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #f0f0f0; } td.text, th.text { text-align: left; }
.bad { background: #fde2e2; } .good { background: #e3f4e3; }
figure { margin: 1.5em 0; } figcaption { font-size: 0.9em; color: #444; }
img { max-width: 100%; border: 1px solid #ddd; }
.note { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.5em 1em; }
code { background: #f4f4f4; padding: 0 3px; }
.verdict { border: 3px solid #2e7d32; background: #eef7ee; padding: 0.6em 1.2em; margin: 0.6em 0 1.2em; }
.verdict.warn { border-color: #c77700; background: #fff6e5; }
.verdict.fail { border-color: #b71c1c; background: #fdecea; }
.verdict h2 { margin: 0.2em 0 0.4em; border: none; font-size: 1.35em; }
.verdict ul { margin: 0.3em 0; } .verdict li { margin: 0.15em 0; }
.headline { font-size: 1.15em; font-weight: 600; }
table.meta td, table.meta th { text-align: left; border: none; padding: 1px 10px 1px 0; vertical-align: top; }
table.meta th { white-space: nowrap; }
table.meta { font-size: 0.85em; margin: 0.3em 0 1em; }
details { margin: 0.5em 0; } summary { cursor: pointer; font-weight: 600; }
.sha { font-family: monospace; font-size: 0.85em; word-break: break-all; }
"""


def figure_png(fig: Figure, *, dpi: int = FIGURE_DPI) -> bytes:
    """Render a matplotlib figure to PNG bytes at ``dpi`` [1/inch]."""
    buf = io.BytesIO()
    with warnings.catch_warnings():  # matplotlib warns when placing a 'best' legend takes long (a busy machine)
        warnings.filterwarnings("ignore", message='Creating legend with loc="best"', category=UserWarning)
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


@dataclass
class HtmlReport:
    """Accumulates report blocks and renders one HTML file with everything embedded."""

    title: str
    blocks: list[str] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        """Add a section heading."""
        self.blocks.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str, *, note: bool = False) -> None:
        """Add a paragraph (plain text, escaped)."""
        cls = ' class="note"' if note else ""
        self.blocks.append(f"<p{cls}>{html.escape(text)}</p>")

    def bullets(self, items: Sequence[str]) -> None:
        """Add a bulleted list (plain text, escaped)."""
        inner = "".join(f"<li>{html.escape(i)}</li>" for i in items)
        self.blocks.append(f"<ul>{inner}</ul>")

    def table(
        self,
        df: pd.DataFrame,
        *,
        caption: str = "",
        digits: int = 4,
        highlight: str | None = None,
        percent_columns: Sequence[str] = (),
    ) -> None:
        """Add a table; ``highlight`` names a boolean column whose False rows are shaded red;
        ``percent_columns`` hold fractions shown as signed percentages (−0.436 → "−43.6 %")."""
        self.blocks.append(table_html(df, caption=caption, digits=digits, highlight=highlight,
                                      percent_columns=percent_columns))  # fmt: skip

    def raw(self, markup: str) -> None:
        """Add a block of HTML built by the caller (escape any text in it)."""
        self.blocks.append(markup)

    def details(self, summary: str, inner: str, *, open_: bool = False) -> None:
        """Add a collapsible block: ``summary`` (plain text) and ``inner`` (HTML)."""
        attr = " open" if open_ else ""
        self.blocks.append(f"<details{attr}><summary>{html.escape(summary)}</summary>{inner}</details>")

    def figure(self, png: bytes, caption: str) -> None:
        """Embed a PNG figure with a caption."""
        data = base64.b64encode(png).decode("ascii")
        self.blocks.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )

    def link(self, href: str, text: str) -> None:
        """Add a paragraph with a link to a file written beside the report (relative path)."""
        self.blocks.append(f'<p><a href="{html.escape(href)}">{html.escape(text)}</a></p>')

    def render(self) -> str:
        """The whole HTML document."""
        body = "\n".join(self.blocks)
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head>"
            f"<body><h1>{html.escape(self.title)}</h1>\n{body}\n</body></html>\n"
        )

    def write(self, path: Path) -> Path:
        """Write the report to ``path``."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.render(), encoding="utf-8")
        return path


def format_percent(value: object, *, digits: int = 1) -> str:
    """A fraction as a signed percentage: 0.123 → "+12.3 %"; NaN/None → ""."""
    if value is None or not isinstance(value, int | float) or value != value:
        return ""
    return f"{100 * float(value):+.{digits}f} %"


def table_html(
    df: pd.DataFrame,
    *,
    caption: str = "",
    digits: int = 4,
    highlight: str | None = None,
    percent_columns: Sequence[str] = (),
) -> str:
    """One HTML table of ``df`` (see :meth:`HtmlReport.table`)."""
    cols = [c for c in df.columns if c != highlight]
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    rows = []
    for _, row in df.iterrows():
        cls = ""
        if highlight is not None:
            cls = ' class="good"' if bool(row[highlight]) else ' class="bad"'
        cells = []
        for c in cols:
            v = row[c]
            if c in percent_columns:
                cells.append(f"<td>{format_percent(v)}</td>")
            elif isinstance(v, float):
                text = "" if v != v else f"{v + 0.0:.{digits}g}"  # + 0.0: no "-0"
                cells.append(f"<td>{text}</td>")
            else:
                cells.append(f'<td class="text">{html.escape("" if v is None else str(v))}</td>')
        rows.append(f"<tr{cls}>{''.join(cells)}</tr>")
    cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"

