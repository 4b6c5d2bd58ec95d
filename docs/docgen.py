"""Build-time generators of the documentation site (used by docs/gen_pages.py and tests/test_docs.py).

Nothing here needs MkDocs: each function returns Markdown (and figure bytes), so the test suite
can run the same generators without the ``docs`` extra.

- :func:`cli_reference` renders ``rigidspin --help`` and every subcommand's ``--help`` from the
  argparse parser of :mod:`rigidspin.cli` (the CLI reference is never written by hand).
- :func:`render_script` runs a tutorial script cell by cell (``# %%`` cells, ``# %% [markdown]``
  for prose, the percent format of jupytext and VS Code) in a scratch folder and returns the page:
  prose, code, the text each cell printed and the figures it wrote.
- :func:`api_modules` lists the public modules of rigidspin, one API page each (mkdocstrings).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import pkgutil
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent

#: Tutorial scripts (docs/examples/NAME.py) and the page each becomes (tutorials/NAME.md).
TUTORIALS = ("spinup_galileo", "validate_integrator", "monte_carlo", "timelines", "orekit_spice")


# ----------------------------------------------------------------------------- CLI reference
def _subparsers(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _help(p: argparse.ArgumentParser) -> str:
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"  # argparse wraps at $COLUMNS: the same page on every machine
    try:
        return p.format_help().rstrip()
    finally:
        if old is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = old


def cli_reference() -> str:
    """Markdown of ``rigidspin --help`` and of each (nested) subcommand's ``--help``."""
    from rigidspin.cli import _parser

    root = _parser()
    out = ["# Command-line reference", "",
           "Generated at build time from the argparse parser of `rigidspin.cli` (the output of "
           "`rigidspin --help` and `rigidspin COMMAND --help`), so it always matches the installed version.",
           "", "Exit status: 0 done, 1 every dispersed sample failed, 2 bad input or a method that does not "
           "apply (one line `rigidspin: error: ...` on stderr), 130 interrupted.", "",
           "```text", _help(root), "```", ""]

    def walk(prefix: str, p: argparse.ArgumentParser, level: int) -> None:
        for name, sp in _subparsers(p).items():
            cmd = f"{prefix} {name}"
            out.extend([f"{'#' * level} `{cmd}`", "", "```text", _help(sp), "```", ""])
            walk(cmd, sp, min(level + 1, 4))

    walk("rigidspin", root, 2)
    return "\n".join(out)


# ----------------------------------------------------------------------------- tutorials
def _cells(source: str) -> list[tuple[str, str]]:
    """Split a percent-format script into ``(kind, text)`` cells, kind "markdown" or "code"."""
    cells: list[tuple[str, list[str]]] = [("code", [])]
    for line in source.splitlines():
        if line.startswith("# %%"):
            cells.append(("markdown" if "[markdown]" in line else "code", []))
        else:
            cells[-1][1].append(line)
    return [(k, "\n".join(v).strip("\n")) for k, v in cells if "\n".join(v).strip()]


def _prose(text: str) -> tuple[str, str]:
    """A markdown cell: its comment lines as Markdown, and any other lines (a docstring) as code."""
    md, code = [], []
    for line in text.splitlines():
        if line.startswith("#"):
            md.append(line[2:] if line.startswith("# ") else line[1:])
        else:
            code.append(line)
    return "\n".join(md), "\n".join(code)


def render_script(path: str | Path, figure_prefix: str = "") -> tuple[str, dict[str, bytes]]:
    """Run a tutorial script cell by cell in a scratch folder; return its page and its figures.

    Parameters
    ----------
    path : path
        A percent-format script (``# %%`` code cells, ``# %% [markdown]`` prose cells).
    figure_prefix : str
        Prefix of each figure's name in the returned mapping and in the page's image links.

    Returns
    -------
    markdown : str
        Prose, each code cell in a ``python`` block, what it printed in a ``text`` block, and the
        PNG figures it wrote (``![name](prefix + name)``).
    figures : dict of str to bytes
        ``prefix + file name`` -> PNG bytes.
    """
    path = Path(path).resolve()
    source = path.read_text(encoding="utf-8")
    ns: dict = {"__name__": "__main__", "__file__": str(path)}
    parts: list[str] = []
    figures: dict[str, bytes] = {}
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        seen: dict[str, float] = {}
        try:
            for kind, text in _cells(source):
                if kind == "markdown":
                    md, code = _prose(text)
                    if code.strip():
                        exec(compile(code, str(path), "exec"), ns)
                    parts.append(md)
                    continue
                buf = io.StringIO()
                with contextlib.redirect_stdout(buf):
                    exec(compile(text, str(path), "exec"), ns)
                parts.append(f"```python\n{text}\n```")
                if buf.getvalue().strip():
                    parts.append(f"```text\n{buf.getvalue().rstrip()}\n```")
                for png in sorted(Path(tmp).glob("*.png")):
                    mtime = png.stat().st_mtime_ns
                    if seen.get(png.name) != mtime:
                        seen[png.name] = mtime
                        figures[figure_prefix + png.name] = png.read_bytes()
                        parts.append(f"![{png.stem}]({figure_prefix}{png.name})")
                if "matplotlib.pyplot" in sys.modules:
                    sys.modules["matplotlib.pyplot"].close("all")
        finally:
            os.chdir(cwd)
    rel = path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.name
    parts.append(f"---\n\nThe source of this page is the script `{rel}` of the repository, "
                 "executed when the site is built (and, with small sizes, by `tests/test_docs.py`).")
    return "\n\n".join(parts) + "\n", figures


# ----------------------------------------------------------------------------- API
#: Modules whose docstring parser warnings are silenced on their API page (each with the reason).
#: Everything else builds with every griffe warning an error (``mkdocs build --strict``).
QUIET_DOCSTRINGS: dict[str, str] = {}


def api_page(name: str) -> str:
    """The Markdown of one module's API page (a mkdocstrings directive)."""
    page = f"# `{name}`\n\n::: {name}\n"
    if name in QUIET_DOCSTRINGS:
        page += "    options:\n      docstring_options:\n        warnings: false\n"
    return page


def api_modules() -> list[str]:
    """Public modules of rigidspin (no leading underscore), the package first."""
    import rigidspin

    names = ["rigidspin"]
    for m in pkgutil.walk_packages(rigidspin.__path__, "rigidspin."):
        if not any(part.startswith("_") for part in m.name.split(".")):
            names.append(m.name)
    return sorted(set(names), key=lambda n: (n != "rigidspin", n))
