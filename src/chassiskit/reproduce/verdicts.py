"""The verdict rules both reproductions share: a verdict record, the relative-deviation rule and how
a fraction is printed. Each paper's verdicts are in :mod:`.wu2014.verdicts` and :mod:`.guo2011.verdicts`;
every one is decided by a rule on the numbers (never written by hand), with the likely reasons when
ours differ.
"""

from __future__ import annotations

import math

#: Relative deviation [%] within which one of our numbers "matches" the paper's.
MATCH_TOL_PCT = 10.0


def verdict(vid: str, section: str, status: str, text: str) -> dict:
    """One verdict: ``id`` (dotted, the paper first: ``a.`` or ``b.``), the page ``section``, ``status``
    (``agrees``, ``differs`` or ``note``) and its ``text``."""
    return {"id": vid, "section": section, "status": status, "text": text}


def relative_verdict(vid: str, section: str, what: str, ours: float, paper: float, reasons=(),
                     tol_pct: float = MATCH_TOL_PCT) -> dict:
    """``agrees`` when ``|ours / paper - 1| <= tol_pct`` %, else ``differs`` with ``reasons``."""
    dev = 100.0 * (ours / paper - 1.0)
    if math.isfinite(dev) and abs(dev) <= tol_pct:
        return verdict(vid, section, "agrees", f"{what}: ours {ours:.4g}, paper {paper:.4g}: matches within "
                                                f"{abs(dev):.1f} % (tolerance {tol_pct:g} %).")
    why = f" Likely reasons: {'; '.join(reasons)}." if reasons else ""
    return verdict(vid, section, "differs", f"{what}: ours {ours:.4g}, paper {paper:.4g}: differs by {dev:+.1f} %.{why}")


def pct(x: float) -> str:
    """A fraction as a percentage text: 0.123 -> '12.3 %'."""
    return f"{100.0 * x:.1f} %"
