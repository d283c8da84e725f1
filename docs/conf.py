"""Sphinx configuration of the fcrm documentation site (`make docs`).

Offline by construction: no intersphinx, no remote images; the gallery scripts in
../examples run during the build and their figures are embedded.
"""

from __future__ import annotations

import os
import re
import sys
import types
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the gallery runs headless

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))  # a fresh clone documents its own sources

import fcrm  # noqa: E402

project = "fcrm"
author = "fcrm developers"
copyright = "fcrm developers"
release = fcrm.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
default_role = "literal"  # `x` in docstrings is code, as their authors meant
exclude_patterns = ["_build", "sg_execution_times.rst", "auto_examples/*.ipynb"]
templates_path: list[str] = []

# --- autodoc / numpydoc -------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc sections carry the types; signatures stay readable
autodoc_default_options = {"members": True, "show-inheritance": False}
numpydoc_show_class_members = False  # members are documented by autodoc, not in a table
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_attributes_as_param_list = False
# Every check numpydoc has (a violation fails `make docs`: Parameters, Returns and Examples on
# every documented function, class, method and property, types, capitals, section order, ...),
# except four style checks the docstrings do not follow by design: many are one summary line
# with the parameters and units in the text rather than an extended summary (ES01), they link
# related API by name in the text rather than in See Also sections (SA01), and summaries are
# noun phrases that may begin with a symbol ("m_bar = ...", "xarray Dataset ...": SS02, SS05's
# verb heuristic).
numpydoc_validation_checks = {"all", "ES01", "SA01", "SS02", "SS05"}


def _foreign_names() -> set[str]:
    """Names under fcrm that are imported from elsewhere (scipy's brentq in fcrm.fem, ...):
    autodoc reads their docstrings while choosing members; they are not fcrm's to validate."""
    import importlib
    import pkgutil

    out = set()
    for info in pkgutil.walk_packages(fcrm.__path__, "fcrm."):
        if info.name.startswith(("fcrm.cli", "fcrm.explore")):
            continue
        try:
            mod = importlib.import_module(info.name)
        except Exception:  # noqa: BLE001 - autodoc reports a documented module that fails
            continue
        for name, obj in vars(mod).items():
            owner = getattr(obj, "__module__", None)
            if callable(obj) and isinstance(owner, str) and not owner.startswith("fcrm"):
                out.add("^" + re.escape(f"{info.name}.{name}") + "$")
            # NamedTuple fields carry Python's generated "Alias for field number k"
            for field in getattr(obj, "_fields", ()) if isinstance(obj, type) else ():
                out.add("^" + re.escape(f"{info.name}.{name}.{field}") + "$")
            # a module constant (fcrm.report.GROUPS, fcrm.paper.TABLE1_HZ) is documented by
            # its `#:` comment, but numpydoc validates `obj.__doc__`: the docstring of its type
            # (tuple's, dict's), which is not fcrm's text
            if (not name.startswith("_") and owner is None and not callable(obj)
                    and not isinstance(obj, type | types.ModuleType)):
                out.add("^" + re.escape(f"{info.name}.{name}") + "$")
    return out


def _skip_member(app, what, name, obj, skip, options):
    """Leave pydantic's `model_config` (its settings dict, with pydantic's docstring) out of
    the API pages: it is how the config classes are built, not part of fcrm's API."""
    if name == "model_config" and what == "class":
        return True
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_member)


numpydoc_validation_exclude = _foreign_names()

# --- myst: the existing Markdown pages -------------------------------------------------------
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3

# --- sphinx-gallery ---------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",  # every plot_*.py runs at build time
    "ignore_pattern": r"__init__\.py|_helpers\.py",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
    "capture_repr": (),
    "show_memory": False,
    "reference_url": {},
}

# --- HTML ---------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"fcrm {release}"
html_static_path: list[str] = []
html_extra_path: list[str] = []
html_last_updated_fmt = None
html_show_sourcelink = False

# Building the docs must never reach the network.
os.environ.setdefault("MPLBACKEND", "Agg")
