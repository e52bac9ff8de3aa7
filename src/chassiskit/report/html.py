"""One self-contained HTML page from a list of sections: text, tables, verdicts and figures
(PNG embedded as base64), with inline CSS and no external resource, so it reads offline.

The page carries a small inline script that, once loaded, sets on ``<body>``
``data-images-ok`` (``"true"`` when every ``<img>`` has loaded with a non-zero natural width),
``data-images`` (their count) and ``data-errors`` (script errors seen by ``window.onerror``);
tests read these from the DOM of a headless browser.
"""

from __future__ import annotations

import base64
import html as _html
import math
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Details", "Figure", "Link", "Para", "Section", "Table", "Verdict", "render"]


@dataclass
class Para:
    """A paragraph of plain text (escaped)."""

    text: str


@dataclass
class Verdict:
    """A generated verdict: ``status`` is ``"agrees"``, ``"differs"`` or ``"note"``."""

    status: str
    text: str


@dataclass
class Link:
    """A table cell or text linking to ``href`` (a page anchor ``#id`` or a URL)."""

    text: str
    href: str


@dataclass
class Table:
    """A table. Cells are strings (escaped), numbers (formatted with ``digits`` significant
    digits; non-finite as an em dash) or :class:`Link`. ``row_status`` optionally marks rows
    agrees/differs/note; ``row_data`` gives each row ``data-*`` attributes (name -> text), for
    readers and tests; ``anchor`` is the table's id; ``wrap`` lets long cells wrap (a prose table)."""

    columns: list
    rows: list
    caption: str | None = None
    digits: int = 4
    row_status: list | None = None
    row_data: list | None = None
    anchor: str | None = None
    wrap: bool = False


@dataclass
class Figure:
    """A PNG file embedded in the page, with its caption."""

    path: Path
    caption: str


@dataclass
class Details:
    """Blocks folded under a one-line summary (open by default)."""

    summary: str
    blocks: list = field(default_factory=list)
    open: bool = True


@dataclass
class Section:
    """A titled section; ``blocks`` are Para, Verdict, Table, Figure or nested Section."""

    title: str
    blocks: list = field(default_factory=list)
    anchor: str | None = None


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1180px;margin:0 auto;
padding:1.2em 1.6em 4em;color:#1d2733;line-height:1.45;background:#fff}
h1{font-size:1.7em;margin:.2em 0 .1em}h2{border-bottom:2px solid #c9d3de;padding-bottom:.2em;margin-top:2em}
h3{margin-top:1.6em}.sub{color:#55606d;margin:0;font-size:.92em}
table{border-collapse:collapse;margin:.6em 0 1em;font-size:.88em}
th,td{border:1px solid #d5dde6;padding:.25em .55em;text-align:right;vertical-align:top}td{white-space:nowrap}
th{background:#eef2f6}td:first-child,th:first-child{text-align:left}
caption{caption-side:top;text-align:left;font-weight:600;padding:.3em 0}
tr.agrees td:first-child{border-left:4px solid #2e8540}tr.differs td:first-child{border-left:4px solid #c0392b}
tr.note td:first-child{border-left:4px solid #7a8794}
table.wrap{font-size:.8em;line-height:1.25;width:100%;margin-top:.2em}
table.wrap td,table.wrap th{white-space:normal;text-align:left;padding:.18em .45em}
section:first-of-type>h2{margin:.5em 0 .2em}table.wrap caption{font-size:1em}
table.wrap td:nth-child(5){white-space:nowrap}
table.wrap td.st-agrees{color:#1f6b32;font-weight:600}table.wrap td.st-differs{color:#a93226;font-weight:600}
.verdict{padding:.45em .8em;margin:.5em 0;border-radius:4px;border-left:5px solid}
.verdict.agrees{background:#edf7ef;border-color:#2e8540}.verdict.differs{background:#fbeeee;border-color:#c0392b}
.verdict.note{background:#f1f4f8;border-color:#7a8794}
.tag{font-weight:700;text-transform:uppercase;font-size:.78em;margin-right:.5em}
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #e1e6ec}
figcaption{font-size:.86em;color:#44505c}
nav ul{columns:2;font-size:.92em}details{margin:.6em 0}summary{cursor:pointer;font-weight:600}code{background:#f1f4f8;padding:0 .2em}
"""

_HEAD_SCRIPT = "window.__chassiskitErrors=0;window.addEventListener('error',function(){window.__chassiskitErrors++;},true);"

_TAIL_SCRIPT = """
window.addEventListener('load',function(){var imgs=document.images,ok=true;
for(var i=0;i<imgs.length;i++){if(!(imgs[i].complete&&imgs[i].naturalWidth>0)){ok=false;}}
document.body.setAttribute('data-images',String(imgs.length));
document.body.setAttribute('data-images-ok',ok?'true':'false');
document.body.setAttribute('data-errors',String(window.__chassiskitErrors));});
"""


def _esc(text) -> str:
    return _html.escape(str(text), quote=True)


def _cell(v, digits: int) -> str:
    if isinstance(v, Link):
        return f'<a href="{_esc(v.href)}">{_esc(v.text)}</a>'
    if isinstance(v, bool) or v is None:
        return "—" if v is None else ("yes" if v else "no")
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        return _esc(v)
    if not math.isfinite(x):
        return "—"
    return _esc(f"{x:.{digits}g}")


def _table(t: Table) -> str:
    attrs = (f' id="{_esc(t.anchor)}"' if t.anchor else "") + (' class="wrap"' if t.wrap else "")
    out = [f"<table{attrs}>"]
    if t.caption:
        out.append(f"<caption>{_esc(t.caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{_esc(c)}</th>" for c in t.columns) + "</tr></thead><tbody>")
    for i, row in enumerate(t.rows):
        st = t.row_status[i] if t.row_status and i < len(t.row_status) else None
        cls = f' class="{_esc(st)}"' if st else ""
        data = t.row_data[i] if t.row_data and i < len(t.row_data) else {}
        cls += "".join(f' data-{_esc(k)}="{_esc(v)}"' for k, v in data.items())
        out.append(f"<tr{cls}>" + "".join(f"<td{_status_class(v)}>{_cell(v, t.digits)}</td>" for v in row) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _status_class(v) -> str:
    """A verdict cell ("agrees", "differs (2 of 6 agree)") is coloured by its status."""
    if isinstance(v, str):
        for st in ("agrees", "differs"):
            if v == st or v.startswith(st + " "):
                return f' class="st-{st}"'
    return ""


def _figure(f: Figure) -> str:
    data = base64.b64encode(Path(f.path).read_bytes()).decode("ascii")
    name = Path(f.path).name
    return (f'<figure id="fig-{_esc(Path(name).stem)}"><img src="data:image/png;base64,{data}" alt="{_esc(f.caption)}">'
            f"<figcaption>{_esc(f.caption)} <span class=\"sub\">(figures/{_esc(name)})</span></figcaption></figure>")


def _block(b, level: int) -> str:
    if isinstance(b, Para):
        return f"<p>{_esc(b.text)}</p>"
    if isinstance(b, Verdict):
        return f'<div class="verdict {_esc(b.status)}"><span class="tag">{_esc(b.status)}</span>{_esc(b.text)}</div>'
    if isinstance(b, Table):
        return _table(b)
    if isinstance(b, Figure):
        return _figure(b)
    if isinstance(b, Section):
        return _section(b, level)
    if isinstance(b, Details):
        inner = "".join(_block(x, level) for x in b.blocks)
        return f"<details{' open' if b.open else ''}><summary>{_esc(b.summary)}</summary>{inner}</details>"
    raise TypeError(f"cannot render a {type(b).__name__} block")


def _section(s: Section, level: int) -> str:
    h = min(level, 6)
    anchor = f' id="{_esc(s.anchor)}"' if s.anchor else ""
    body = "".join(_block(b, level + 1) for b in s.blocks)
    return f"<section{anchor}><h{h}>{_esc(s.title)}</h{h}>{body}</section>"


def render(title: str, subtitle: str, sections: list) -> str:
    """The whole page as a string.

    Parameters
    ----------
    title : str
        Page title and heading.
    subtitle : str
        One line under the heading.
    sections : list of Section
        Top-level sections, in order; those with an ``anchor`` get an entry in the contents, which
        follows the first section (the page's summary stays on its first screen).

    Returns
    -------
    str
        UTF-8 HTML text with every figure embedded.
    """
    toc = "".join(f'<li><a href="#{_esc(s.anchor)}">{_esc(s.title)}</a></li>' for s in sections if s.anchor)
    parts = [_section(s, 2) for s in sections]
    body = "".join(parts[:1]) + f"<nav><ul>{toc}</ul></nav>" + "".join(parts[1:])
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_esc(title)}</title><link rel=\"icon\" href=\"data:,\"><style>{_CSS}</style>"
            f"<script>{_HEAD_SCRIPT}</script></head><body><h1>{_esc(title)}</h1>"
            f"<p class=\"sub\">{_esc(subtitle)}</p>{body}"
            f"<script>{_TAIL_SCRIPT}</script></body></html>\n")
