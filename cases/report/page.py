"""The page of a ``report.html`` (``cases.report.html`` builds its content): the blocks (:class:`Para`,
:class:`Table`, :class:`Figure`, :class:`Section`), the style (``@media print``: no page break inside a
figure or table) and the one small inline script that marks every figure ``data-rendered="yes"`` or
``"no"`` once the page has loaded (the image decoded with a width) and the body
``data-figures="rendered/total"``, for a headless browser's check (tests/test_report_browser.py).
Figures are inline PNGs (``data:`` URIs): the file needs no network and no other file.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    png: bytes
    caption: str


@dataclass(frozen=True)
class Section:
    title: str
    blocks: tuple[Any, ...]


STYLE = """
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 2em auto; max-width: 60em; color: #111;
       line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
.answer { font-size: 1.25em; font-weight: bold; border: 2px solid #1f4e79; padding: 0.6em; background: #eef4fa; }
.meta { color: #555; font-size: 0.85em; }
h2 { font-size: 1.15em; border-bottom: 1px solid #999; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 0.8em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #333; }
@media print {
  body { margin: 0; max-width: none; }
  figure, table, .answer { page-break-inside: avoid; break-inside: avoid; }
  h2 { page-break-after: avoid; break-after: avoid; }
}
"""

CHECK_SCRIPT = """
window.addEventListener("load", function () {
  var imgs = document.querySelectorAll("figure img"), ok = 0;
  imgs.forEach(function (im) {
    var good = im.complete && im.naturalWidth > 0;
    im.setAttribute("data-rendered", good ? "yes" : "no");
    if (good) { ok += 1; }
  });
  document.body.setAttribute("data-figures", ok + "/" + imgs.length);
});
"""


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


def _is_num(s: str) -> bool:
    try:
        float(s.replace(",", "").replace(" h", "").replace(" %", ""))
        return True
    except ValueError:
        return False


def render(title: str, sentence: str, sections: Sequence[Section], meta: str = "") -> str:
    """The HTML text of a report."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        f"<title>{_e(title)}</title>",
        f"<style>{STYLE}</style>",
        f"<script>{CHECK_SCRIPT}</script>",
        "</head>",
        "<body>",
        f"<h1>{_e(title)}</h1>",
        f'<p class="answer">{_e(sentence)}</p>',
    ]
    if meta:
        parts.append(f'<p class="meta">{_e(meta)}</p>')
    for sec in sections:
        parts.append(f"<section><h2>{_e(sec.title)}</h2>")
        for b in sec.blocks:
            parts.append(_block(b))
        parts.append("</section>")
    parts += ["</body>", "</html>", ""]
    return "\n".join(parts)


def _block(b) -> str:
    if isinstance(b, Para):
        return f"<p>{_e(b.text)}</p>"
    if isinstance(b, Figure):
        data = base64.b64encode(b.png).decode("ascii")
        return (
            f'<figure><img src="data:image/png;base64,{data}" alt="{_e(b.caption)}">'
            f"<figcaption>{_e(b.caption)}</figcaption></figure>"
        )
    if isinstance(b, Table):
        head = "".join(f"<th>{_e(h)}</th>" for h in b.header)
        rows = "".join(
            "<tr>"
            + "".join(f'<td class="num">{_e(c)}</td>' if _is_num(str(c)) else f"<td>{_e(c)}</td>" for c in r)
            + "</tr>"
            for r in b.rows
        )
        cap = f"<caption>{_e(b.caption)}</caption>" if b.caption else ""
        return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
    raise TypeError(f"not a report block: {type(b).__name__}")


def write(path: Path, title: str, sentence: str, sections: Sequence[Section], meta: str = "") -> Path:
    Path(path).write_text(render(title, sentence, sections, meta), encoding="utf-8")
    return Path(path)
