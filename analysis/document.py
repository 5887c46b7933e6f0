"""A small document model (headings, paragraphs, tables, images) written as Markdown or HTML.

``stats.md`` and the report are built once as a list of blocks and rendered to
both formats, so the two can never say different things.
"""

from __future__ import annotations

import html
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence, Union

import pandas as pd


@dataclass(frozen=True)
class Heading:
    """A section title; ``level`` 1 is the page title."""

    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    """Plain text (no markup), one paragraph."""

    text: str


@dataclass(frozen=True)
class BulletList:
    """A list of plain-text items."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """A DataFrame shown without its index; cells are shown as their ``str``."""

    frame: pd.DataFrame
    caption: str = ""


@dataclass(frozen=True)
class Image:
    """A picture at ``path`` relative to the page, with a caption."""

    path: str
    caption: str


@dataclass(frozen=True)
class Code:
    """Preformatted text."""

    text: str


Block = Union[Heading, Paragraph, BulletList, Table, Image, Code]


def _cells(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.astype(object).where(frame.notna(), "-").astype(str)


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _md_text(text: str) -> str:
    """Plain text made safe inside Markdown emphasis and link text (stars, brackets)."""
    return text.replace("\\", "\\\\").replace("*", "\\*").replace("[", "\\[").replace("]", "\\]")


def to_markdown(blocks: Sequence[Block]) -> str:
    """The blocks as one GitHub-flavoured Markdown page (a str ending in a newline)."""
    out: list[str] = []
    for block in blocks:
        if isinstance(block, Heading):
            out.append(f"{'#' * block.level} {block.text}")
        elif isinstance(block, Paragraph):
            out.append(block.text)
        elif isinstance(block, BulletList):
            out.append("\n".join(f"- {item}" for item in block.items))
        elif isinstance(block, Table):
            cells = _cells(block.frame)
            cells = cells.map(_md_cell)
            cells.columns = [_md_cell(str(c)) for c in cells.columns]
            table = cells.to_markdown(index=False, disable_numparse=True)
            out.append(f"{table}\n\n*{_md_text(block.caption)}*" if block.caption else table)
        elif isinstance(block, Image):
            caption = _md_text(block.caption)
            out.append(f"![{caption}]({block.path})\n\n*{caption}*")
        elif isinstance(block, Code):
            out.append(f"```\n{block.text}\n```")
        else:
            raise TypeError(f"to_markdown: unknown block {block!r}")
    return "\n\n".join(out) + "\n"


_STYLE = (
    "body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.4}"
    "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #bbb;padding:.2em .5em;text-align:left}"
    "th{background:#eee}img{max-width:100%}figcaption,caption{font-style:italic;color:#444}"
    "pre{background:#f6f6f6;padding:.5em;overflow:auto}"
)


def to_html(blocks: Sequence[Block], title: str) -> str:
    """The blocks as one self-contained HTML page (a str); every text is escaped."""
    body: list[str] = []
    for block in blocks:
        if isinstance(block, Heading):
            body.append(f"<h{block.level}>{html.escape(block.text)}</h{block.level}>")
        elif isinstance(block, Paragraph):
            body.append(f"<p>{html.escape(block.text)}</p>")
        elif isinstance(block, BulletList):
            items = "".join(f"<li>{html.escape(item)}</li>" for item in block.items)
            body.append(f"<ul>{items}</ul>")
        elif isinstance(block, Table):
            table = _cells(block.frame).to_html(index=False, escape=True, border=0)
            caption = f"<figcaption>{html.escape(block.caption)}</figcaption>" if block.caption else ""
            body.append(f"<figure>{table}{caption}</figure>")
        elif isinstance(block, Image):
            body.append(
                f'<figure><img src="{html.escape(block.path, quote=True)}" alt="{html.escape(block.caption, quote=True)}">'
                f"<figcaption>{html.escape(block.caption)}</figcaption></figure>"
            )
        elif isinstance(block, Code):
            body.append(f"<pre>{html.escape(block.text)}</pre>")
        else:
            raise TypeError(f"to_html: unknown block {block!r}")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>\n<body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )


def write_table_and_summary(out: Path, stem: str, rows: pd.DataFrame, title: str, text: str,
                            summary: pd.DataFrame, caption: str) -> None:
    """Write ``out/<stem>.csv`` (``rows``, one per trial) and ``out/<stem>.md`` (``title``, ``text``
    and the ``summary`` table under ``caption``), making ``out`` if need be."""
    out.mkdir(parents=True, exist_ok=True)
    rows.to_csv(out / f"{stem}.csv", index=False)
    (out / f"{stem}.md").write_text(to_markdown([Heading(title, 1), Paragraph(text), Table(summary, caption)]))
