"""Sphinx configuration: the API reference (autodoc, autosummary, numpydoc) and the Markdown pages (myst-parser).

Built by ``make docs`` into ``docs/_build/html/`` with warnings as errors.
"""

from __future__ import annotations

from importlib.metadata import version as _version

project = "chassiskit"
author = "chassiskit contributors"
release = _version("chassiskit")
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
templates_path = ["_templates"]

# One page per public name, generated at build time from each package's ``__all__`` (or, for a
# module without one, its own members), so the reference follows the code without a hand-kept list.
autosummary_generate = True
autosummary_ignore_module_all = False
autosummary_imported_members = False
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc sections carry the types, with units

numpydoc_show_class_members = False  # autosummary lists them
numpydoc_class_members_toctree = False

myst_heading_anchors = 3

html_theme = "alabaster"
html_title = "chassiskit"


def _exported_data(package: str) -> list[tuple[str, bool]]:
    """The names in ``package.__all__`` that are data (not modules, classes or functions), each with
    whether its value is short enough to show."""
    import importlib
    import inspect

    module = importlib.import_module(package)
    out = []
    for name in getattr(module, "__all__", ()):
        value = getattr(module, name)
        if not (inspect.ismodule(value) or inspect.isclass(value) or callable(value)):
            out.append((name, len(repr(value)) <= 120))
    return out


#: The packages whose reference pages are generated from ``__all__`` (docs/api/index.rst).
API_PACKAGES = ("chassiskit.ride", "chassiskit.ride.control", "chassiskit.kingpin", "chassiskit.study",
                "chassiskit.vehicle")
autosummary_context = {"exported_data": {p: _exported_data(p) for p in API_PACKAGES}}
