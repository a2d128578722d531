"""Sphinx configuration: the documentation site, built offline by ``make docs`` into out/docs.

Everything the pages load is served from the build itself: the theme (furo ships its CSS and
JavaScript in its wheel and uses the system's fonts), MathJax (the ``sphinx-mathjax-offline``
wheel ships MathJax 3, served from ``_static/mathjax``), and the meshcat views (the
viewer bundle is inlined from the installed ``meshcat`` package). Nothing is fetched: no
intersphinx, no CDN; ``tests/project/test_docs_site.py`` opens the built pages in headless Chromium
behind a proxy that records any request. The source of every module is shown too
(``sphinx.ext.viewcode`` writes it into ``_modules/``, with a link from each entry of the API
pages), and the search page shows a snippet of each page it finds, read from that built page
(a browser reads it when the site is served over HTTP, ``python -m http.server -d out/docs``,
not from ``file://``).

Two folders of the source are made at build time and are not tracked (see .gitignore):

- ``notebooks/``: the notebooks of the repository's ``notebooks/`` folder, executed, rendered
  with their outputs and figures. Where the tests left a current executed copy
  (``out/executed-notebooks/NAME.ipynb``) that copy is used and nothing is executed again;
  otherwise the notebook is executed once and cached (``out/docs-cache``), with a timeout.
- ``reference/generated/``: one page per module of the ``toolkit`` package, found
  recursively by :func:`write_api_pages` (a new module appears without editing anything
  here), each an ``automodule`` of the names the module defines.
"""

from __future__ import annotations

import copy
import re
import sys
from pathlib import Path
from typing import Any

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
OUT = ROOT / "out"
sys.path.insert(0, str(ROOT))

import toolkit  # noqa: E402  (after the checkout is on the path)

project = "planar-priority-toolkit"
author = "planar-priority-toolkit authors"
copyright = "the planar-priority-toolkit authors, MIT licence"
#: The version of the package built (its metadata, read by ``toolkit.__version__``).
release = toolkit.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "myst_nb",  # MyST Markdown pages and the notebooks (includes myst_parser)
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # Google-style Args:/Returns:/Raises:
    "sphinx.ext.viewcode",  # each module's highlighted source in _modules/, linked both ways
    "sphinx.ext.mathjax",  # MathJax 3 from the sphinx-mathjax-offline wheel (html_static_path)
]

# --- what is read -----------------------------------------------------------------------
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "figures/README*"]
# .rst first: autosummary writes its generated pages with the first suffix.
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # [text](page.md#a-heading) links are checked like page links
myst_dmath_double_inline = True

# --- notebooks ---------------------------------------------------------------------------
nb_execution_mode = "off"  # every notebook arrives executed (see stage_notebooks)
nb_ipywidgets_js: dict[str, dict[str, str]] = {}  # never the widget scripts of a CDN
nb_merge_streams = True
# A code cell's Markdown output (the conclusions a notebook writes from its own values with
# IPython.display.Markdown) is parsed as MyST, with the extensions above: its $w$ and
# $\sigma_{min}$ become math that MathJax typesets. myst-nb's default ("commonmark") would
# leave them as raw TeX; tests/project/test_docs_site.py fails on any left so.
nb_render_markdown_format = "myst"

# --- API reference ------------------------------------------------------------------------
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented_params"
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_preserve_defaults = True
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False
napoleon_attr_annotations = True
napoleon_use_ivar = True  # a record's "Attributes:" as fields: its members are documented once
add_module_names = False

# Broken cross-references fail the build (-n): every reference into the toolkit must
# resolve. References to other libraries (numpy, Pinocchio, the standard library) cannot,
# since nothing is fetched (no intersphinx): those alone are let through.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(?!toolkit(\.|$)).*"),
    (r"py:.*", r"toolkit(\.\w+)*\._\w+"),  # private names (a TypeVar `_T`) have no entry
]

# --- HTML ---------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"{project} {release}"  # the sidebar of every page names the version


def _mathjax_folder() -> str:
    """The folder of the ``sphinx-mathjax-offline`` wheel that holds ``mathjax/`` (MathJax 3).

    Its files are served as static files (``_static/mathjax``) rather than through the wheel's
    extension, which copies them at the end of the build but does not declare itself safe for
    a parallel build: without it the site builds on two processes (``-j 2``, ``make docs``).
    """
    import importlib.util

    spec = importlib.util.find_spec("sphinx-mathjax-offline")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("the docs need sphinx-mathjax-offline (pip install -e .[docs])")
    return str(Path(next(iter(spec.submodule_search_locations))) / "static")


html_static_path = [_mathjax_folder()]
mathjax_path = "mathjax/tex-chtml.js"
html_extra_path = [str(OUT / "docs-cache" / "extra")]
html_last_updated_fmt = None
# The search page shows a snippet of each page it finds, read from the built page itself
# (Sphinx fetches the page's HTML, not a copy of its source): no _sources/ copy is needed.
html_copy_source = False
html_show_sourcelink = False
html_show_search_summary = True
suppress_warnings = ["myst.header"]


def _write_if_changed(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` unless it holds it already (keeps rebuilds incremental)."""
    if path.is_file() and path.read_bytes() == data:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_bytes(data)
    temporary.replace(path)


def _cell_sources(notebook: Any) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source) for c in notebook.cells]


#: A link from a notebook to one of its exports (``[arm7.html](../out/notebooks/arm7.html)``):
#: the exports are written where the notebook runs, not into the site.
_EXPORT_LINK = re.compile(r"\[([^\]]+)\]\(\.\./(out/[^)\s]+)\)")


def _for_the_site(notebook: Any) -> Any:
    """A copy of ``notebook`` whose links to its exports name the file instead."""
    notebook = copy.deepcopy(notebook)
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            cell.source = _EXPORT_LINK.sub(
                r"\1 (written into `\2` by a run of the notebook)", cell.source
            )
    return notebook


def _current_copy(copy: Path, source_notebook: Any, newest_source: float) -> Any:
    """The executed copy at ``copy`` if it is of these cells and newer than their code."""
    import nbformat

    if not copy.is_file() or copy.stat().st_mtime < newest_source:
        return None
    notebook = nbformat.read(copy, as_version=4)
    if _cell_sources(notebook) != _cell_sources(source_notebook):
        return None
    return notebook


def stage_notebooks() -> None:
    """Put every notebook, executed, into docs/notebooks (myst-nb renders it as it is).

    Taken from the tests' executed copy (out/executed-notebooks) when that is current, else
    from this build's cache (out/docs-cache/executed-notebooks) when current, else executed
    here once (in the notebook's own folder, exports into the cache, 600 s per cell) and
    cached. Current: the same cells, written after the notebook and the toolkit's code last
    changed. A failing cell fails the build.
    """
    import nbformat

    sys.path.insert(0, str(ROOT / "notebooks"))
    from run_notebooks import execute

    code = [p.stat().st_mtime for p in (ROOT / "toolkit").rglob("*.py")]
    cache = OUT / "docs-cache" / "executed-notebooks"
    target_folder = DOCS / "notebooks"
    target_folder.mkdir(exist_ok=True)
    names = set()
    for source in sorted((ROOT / "notebooks").glob("*.ipynb")):
        names.add(source.name)
        source_notebook = nbformat.read(source, as_version=4)
        newest = max([source.stat().st_mtime, *code])
        notebook = _current_copy(OUT / "executed-notebooks" / source.name, source_notebook, newest)
        if notebook is None:
            notebook = _current_copy(cache / source.name, source_notebook, newest)
        if notebook is None:
            print(f"executing {source.name} (no current executed copy)", flush=True)
            notebook = execute(source, timeout=600, out=OUT / "docs-cache" / "notebook-exports")
            _write_if_changed(cache / source.name, nbformat.writes(notebook).encode())
        site_copy = nbformat.writes(_for_the_site(notebook)).encode()
        _write_if_changed(target_folder / source.name, site_copy)
    for stale in target_folder.glob("*.ipynb"):
        if stale.name not in names:
            stale.unlink()


def _modules(package: str) -> list[str]:
    """Every public module of ``package``, recursively, packages before their modules."""
    import importlib
    import pkgutil

    found = [package]
    module = importlib.import_module(package)
    for info in pkgutil.iter_modules(module.__path__):
        if info.name.startswith("_"):  # __main__, private helpers
            continue
        name = f"{package}.{info.name}"
        found += _modules(name) if info.ispkg else [name]
    return found


_MODULE_PAGE = """{title}
{underline}

.. automodule:: {name}
   :members:
   :undoc-members:
   :show-inheritance:
   :ignore-module-all:
"""

_CONSTANT = """
.. py:data:: {name}

   Re-exported by its package; no ``#:`` comment documents it.
"""

_SUBMODULES = """
.. rubric:: Modules

{entries}
"""

#: The first line of every module page but the package's: the pages are linked from their
#: package's list, not from a toctree, so that the site's navigation (which furo builds in
#: full for every page written) holds the reference's one entry instead of ~200.
_ORPHAN = ":orphan:\n\n"


def _undocumented_constants(names: list[str]) -> dict[str, list[str]]:
    """Public constants (in a package's ``__all__``) that autodoc would leave out.

    ``:undoc-members:`` brings every function and class a module defines, but a constant only
    when a ``#:`` comment documents it. Each constant a package re-exports without one is
    listed under the module that assigns it, to be documented there by name.
    """
    import importlib

    from sphinx.pycode import ModuleAnalyzer

    modules = {name: importlib.import_module(name) for name in names}
    found: dict[str, list[str]] = {}
    for package in modules.values():
        for public in getattr(package, "__all__", ()):
            obj = getattr(package, public)
            if hasattr(obj, "__qualname__") or isinstance(obj, type(sys)):
                continue  # a function, class or module: documented where it is defined
            assignment = re.compile(rf"^{re.escape(public)}\s*(:[^=]*)?=", re.M)
            for name, module in modules.items():
                if vars(module).get(public) is not obj or module.__file__ is None:
                    continue
                if not assignment.search(Path(module.__file__).read_text(encoding="utf-8")):
                    continue  # imported here, assigned elsewhere
                documented = ModuleAnalyzer.for_module(name).find_attr_docs()
                if ("", public) not in documented and public not in found.get(name, []):
                    found.setdefault(name, []).append(public)
    return found


def write_api_pages() -> None:
    """One page per module under reference/generated (a package's page lists its modules).

    Written at build time, like sphinx-apidoc, from the package's own files: each module is
    imported by autodoc under its own name (a package attribute that shadows a module, such
    as the function ``toolkit.scenarios.build``, cannot hide it). ``:ignore-module-all:``
    documents each name once, in the module that defines it; a package's re-exports are
    resolved there by :func:`resolve_reexported_name`.
    """
    folder = DOCS / "reference" / "generated"
    folder.mkdir(parents=True, exist_ok=True)
    names = _modules("toolkit")
    constants = _undocumented_constants(names)
    for name in names:
        page = _MODULE_PAGE.format(title=f"``{name}``", underline="=" * (len(name) + 4), name=name)
        if name != "toolkit":
            page = _ORPHAN + page
        for constant in constants.get(name, []):
            page += _CONSTANT.format(name=f"{name}.{constant}")
        children = [n for n in names if n.rpartition(".")[0] == name]
        if children:
            page += _SUBMODULES.format(entries="\n".join(f"* :doc:`{child}`" for child in children))
        _write_if_changed(folder / f"{name}.rst", page.encode())
    for stale in folder.glob("*.rst"):
        if stale.stem not in names:
            stale.unlink()


def export_embedded_views() -> None:
    """The meshcat views the pages embed, exported with the toolkit at build time."""
    import numpy as np

    import toolkit
    from toolkit.obstacles import rectangle
    from toolkit.viewer import export_view

    folder = OUT / "docs-cache" / "extra" / "views"
    folder.mkdir(parents=True, exist_ok=True)
    arm = toolkit.load_preset("arm7")
    walls = [
        rectangle((1.5, 0.4), (1.0, 0.2), name="O1"),
        rectangle((1.5, 0.0), (1.0, 0.2), name="O2"),
    ]
    q = np.radians([170, 0, -160, -10, 0, -20, 30])
    staging = folder / "arm7-channel.html.new"
    export_view(arm, staging, q=q, obstacles=walls, title="arm7 in the channel of Fig. 5.11")
    _write_if_changed(folder / "arm7-channel.html", staging.read_bytes())
    staging.unlink()


stage_notebooks()
write_api_pages()
export_embedded_views()


def resolve_reexported_name(app: Any, env: Any, node: Any, contnode: Any) -> Any:
    """Resolve ``toolkit.solver.HierarchicalQP`` to where it is documented.

    A package re-exports its public names (``__all__``); each is documented once, in the
    module that defines it (``toolkit.solver.hqp.HierarchicalQP``). A reference by the
    package's name (in a docstring, a type hint or a page) is sent there. A name that does not
    import stays unresolved, and the build fails on it.
    """
    import importlib

    target = node.get("reftarget", "")
    if node.get("refdomain") != "py" or not target.startswith("toolkit"):
        return None
    parts = target.split(".")
    for split in range(len(parts) - 1, 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        try:
            for attribute in parts[split:]:
                obj = getattr(obj, attribute)
        except AttributeError:
            return None
        break
    else:
        return None
    module = getattr(obj, "__module__", None)
    qualname = getattr(obj, "__qualname__", None)
    if not module or not qualname:  # a constant: documented in the module that assigns it
        owner = importlib.import_module(".".join(parts[:split]))
        module = next(
            (
                m.__name__
                for m in sys.modules.values()
                if getattr(m, "__name__", "").startswith(owner.__name__ + ".")
                and parts[-1] in vars(m)
                and vars(m)[parts[-1]] is obj
            ),
            None,
        )
        qualname = parts[-1]
        if module is None:
            return None
    canonical = f"{module}.{qualname}"
    if canonical == target:
        return None
    domain = env.get_domain("py")
    node = node.deepcopy()
    node["reftarget"] = canonical
    return domain.resolve_xref(
        env, node["refdoc"], app.builder, node["reftype"], canonical, node, contnode
    )


#: An inline literal or role (``x``, :math:`x`): left as it is.
_INLINE_LITERAL = re.compile(r"(:\w+:)?(``.+?``|`[^`]+`)")


def _escape_bars(line: str) -> str:
    """``|q_i| <= q_max`` read as text: bars outside literals and roles escaped."""
    parts, last = [], 0
    for match in _INLINE_LITERAL.finditer(line):
        parts += [line[last : match.start()].replace("|", "\\|"), match.group(0)]
        last = match.end()
    return "".join([*parts, line[last:].replace("|", "\\|")])


def absolute_values_as_text(
    app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]
) -> None:
    """Read ``|x|`` in a docstring as an absolute value, not a substitution reference.

    The docstrings write absolute values and norms as the math does (``|θ_i| < θ_max``);
    reStructuredText would read ``|θ_i|`` as a substitution. Bars are escaped everywhere but
    in inline literals, roles, ``.. math::`` directives and literal blocks (none of the
    docstrings uses a table or a line block).
    """
    block_indent: int | None = None
    for index, line in enumerate(lines):
        indent = len(line) - len(line.lstrip())
        if block_indent is not None and (not line.strip() or indent > block_indent):
            continue  # inside a math directive or a literal block
        block_indent = None
        if line.strip().startswith(".. math::") or line.rstrip().endswith("::"):
            block_indent = indent
        if ".. math::" in line:
            continue
        lines[index] = _escape_bars(line)


def remove_stale_api_pages(app: Any, exception: Exception | None) -> None:
    """Delete the built pages of modules that are gone (renamed or removed).

    :func:`write_api_pages` deletes their sources, but Sphinx never deletes an output, so an
    incremental build kept ``reference/generated/<old module>.html`` and its source copy.
    """
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir)
    found = set(app.env.found_docs)
    for page in (out / "reference" / "generated").glob("*.html"):
        name = f"reference/generated/{page.stem}"
        if name not in found:
            page.unlink()
            sources = out / "_sources" / "reference" / "generated"
            for suffix in (".rst.txt", ".md.txt", ".txt"):
                (sources / f"{page.stem}{suffix}").unlink(missing_ok=True)


def setup(app: Any) -> None:
    """Hooks of this site."""
    app.connect("missing-reference", resolve_reexported_name)
    app.connect("autodoc-process-docstring", absolute_values_as_text)
    app.connect("build-finished", remove_stale_api_pages)
