"""``--law-option NAME=VALUE`` and ``--list-options``: a control law's options on the command line. No physics."""

from __future__ import annotations

from ..errors import InputError

#: Help of the ``--law-option`` flag.
LAW_OPTION_HELP = ("A control-law option NAME=VALUE, repeatable; the names and types are the law's "
                   "(--list-options lists them).")


def parse_law_options(controller: str, items: list[str] | None, flagged: dict | None = None) -> dict:
    """The law options of ``controller`` from ``--law-option`` items (``NAME=VALUE``) and the options
    given by their own flags (``flagged``, e.g. ``--strategy``), checked against the law's options
    dataclass: an unknown name (with the closest one), a value of the wrong type or range, or an
    option given twice raises :class:`~chassiskit.errors.InputError` naming ``--law-option NAME``."""
    from ..ride.control.registry import law_options, options_class
    from ..study.case import check_controller

    out = dict(flagged or {})
    if not items:
        return out
    check_controller(controller)
    cls = options_class(controller)
    for item in items:
        name, eq, text = item.partition("=")
        name = name.strip()
        if not eq or not name:
            raise InputError(f"must be NAME=VALUE, got {item!r}", where="--law-option")
        where = f"--law-option {name}"
        if name in out:
            raise InputError("given twice (by --law-option or by its own flag)", where=where)
        if name not in cls.names():
            try:
                law_options(controller, {name: None})  # refuses the name, with the closest one
            except InputError as exc:
                raise InputError(exc.detail, where=where) from None
        try:
            out[name] = cls.parse(name, text)
            law_options(controller, {name: out[name]})
        except InputError as exc:
            raise InputError(exc.detail, where=where) from None
    return out


def format_law_options(controller: str) -> str:
    """The options of ``controller`` as a text table: name, type, default, unit, description."""
    from ..ride.control.registry import options_class
    from ..study.case import check_controller

    check_controller(controller)
    rows = options_class(controller).describe()
    if not rows:
        return f"{controller}: no options"
    head = ("name", "type", "default", "unit", "description")
    widths = [max(len(r[i]) for r in (head, *rows)) for i in range(4)]
    lines = [f"{controller} options (--law-option NAME=VALUE):"]
    for r in (head, *rows):
        lines.append("  ".join(c.ljust(w) for c, w in zip(r[:4], widths)) + "  " + r[4])
    return "\n".join(lines)
