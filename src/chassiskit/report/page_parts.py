"""Small pieces a page of verdicts is built from: the verdicts under one id prefix as blocks,
a verdict's short form for a table cell, a drawn figure by its key."""

from __future__ import annotations

import re

from .html import Details, Figure, Verdict


#: A verdict longer than this [characters] is folded under its first words: about four lines of
#: the page's text on a 1400 px wide window.
FOLD_CHARS = 480


def headline(text: str, limit: int = 110) -> str:
    """The first clause of ``text`` (up to its first colon or full stop), at most ``limit`` characters."""
    cut = min((i for i in (text.find(": "), text.find(". ")) if i > 0), default=len(text))
    head = text[:cut]
    return head if len(head) <= limit else head[:limit].rsplit(" ", 1)[0] + " ..."


def verdict_block(v: dict):
    """One verdict as a :class:`Verdict` block, folded (:class:`Details`) when longer than :data:`FOLD_CHARS`."""
    if len(v["text"]) <= FOLD_CHARS:
        return Verdict(v["status"], v["text"])
    return Details(f"{v['status']}: {headline(v['text'])}", [Verdict(v["status"], v["text"])], open=False)


def verdict_blocks(verdicts: list, prefix: str) -> list:
    """The verdicts whose id starts with ``prefix``, as blocks (:func:`verdict_block`), in order."""
    return [verdict_block(v) for v in verdicts if v["id"].startswith(prefix)]


def short(v: dict) -> str:
    """'agrees (+2 %)' / 'differs (-67 %)' from a relative verdict's text."""
    m = re.search(r"(within [0-9.]+ %|by [+-][0-9.]+ %)", v["text"])
    return f"{v['status']} ({m.group(1)})" if m else v["status"]


def figure(figs: dict, key: str) -> Figure:
    """The figure ``key`` of ``figs`` (name -> (path to a PNG, caption))."""
    path, caption = figs[key]
    return Figure(path, caption)
