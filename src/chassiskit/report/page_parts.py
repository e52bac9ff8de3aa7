"""Small pieces a page of verdicts is built from: the verdicts under one id prefix as blocks,
a verdict's short form for a table cell, a drawn figure by its key."""

from __future__ import annotations

import re

from .html import Figure, Verdict


def verdict_blocks(verdicts: list, prefix: str) -> list:
    """The verdicts whose id starts with ``prefix``, as :class:`Verdict` blocks, in order."""
    return [Verdict(v["status"], v["text"]) for v in verdicts if v["id"].startswith(prefix)]


def short(v: dict) -> str:
    """'agrees (+2 %)' / 'differs (-67 %)' from a relative verdict's text."""
    m = re.search(r"(within [0-9.]+ %|by [+-][0-9.]+ %)", v["text"])
    return f"{v['status']} ({m.group(1)})" if m else v["status"]


def figure(figs: dict, key: str) -> Figure:
    """The figure ``key`` of ``figs`` (name -> (path to a PNG, caption))."""
    path, caption = figs[key]
    return Figure(path, caption)
