"""The documentation runs: README and docs/*.md code, the quick-start CLI lines, the tutorial scripts.

Needs no docs extra (MkDocs is only for building the site, ``make docs``): the Markdown files are
read as text, the ```python blocks executed, the ``rigidspin ...`` shell lines run through
``rigidspin.cli.main`` in-process, each tutorial script run with small sizes
(``RIGIDSPIN_DOCS_QUICK=1``) and its printed results checked, and the generators of the
CLI-reference and API pages run.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from contextlib import redirect_stdout
from io import StringIO
from pathlib import Path

import pytest

from rigidspin.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))
import docgen  # noqa: E402

MARKDOWN = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)


def _blocks(path: Path, lang: str) -> list[str]:
    return [m.group(2) for m in FENCE.finditer(path.read_text(encoding="utf-8")) if m.group(1) == lang]


PY_BLOCKS = [pytest.param(code, id=f"{p.relative_to(ROOT)}#{i}")
             for p in MARKDOWN for i, code in enumerate(_blocks(p, "python"))]


def test_markdown_has_code() -> None:
    # the quick start of both README.md and docs/index.md shows Python and CLI use
    for p in (ROOT / "README.md", DOCS / "index.md"):
        assert _blocks(p, "python"), p
        assert _cli_lines(p), p


@pytest.mark.parametrize("code", PY_BLOCKS)
def test_python_block_runs(code: str, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    with redirect_stdout(StringIO()):
        exec(compile(code, "<markdown>", "exec"), {"__name__": "__docs__"})


def _cli_lines(path: Path) -> list[str]:
    lines = []
    for block in _blocks(path, "sh"):
        for line in block.splitlines():
            words = line.split("#", 1)[0].split()
            if words and words[0].endswith("rigidspin"):
                lines.append(line.split("#", 1)[0].strip())
    return lines


def test_quick_start_cli_lines(tmp_path, monkeypatch) -> None:
    """Each ``rigidspin ...`` line of the README's quick start, in order, in one folder (later lines use earlier
    files), then those of docs/index.md's that the README has not run (the same command, but for the path of the
    program, is run once: 11 of its 12 lines)."""
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    readme, index = _cli_lines(ROOT / "README.md"), _cli_lines(DOCS / "index.md")
    assert any(" solve " in f" {ln} " for ln in readme) and any(" solve " in f" {ln} " for ln in index)
    seen = {tuple(shlex.split(ln)[1:]) for ln in readme}
    lines = readme + [ln for ln in index if tuple(shlex.split(ln)[1:]) not in seen]
    assert len(lines) > len(readme)  # (index.md's compare without --plot)
    for line in lines:
        argv = shlex.split(line)[1:]
        target = None
        if ">" in argv:
            i = argv.index(">")
            argv, target = argv[:i], argv[i + 1]
        buf = StringIO()
        with redirect_stdout(buf):
            rc = main(argv)
        assert rc == 0, line
        if target:
            Path(target).write_text(buf.getvalue(), encoding="utf-8")
    if (tmp_path / "result.json").exists():  # what `solve my.toml -o result.json` wrote is a result
        import json

        data = json.loads((tmp_path / "result.json").read_text())
        assert len(data["t"]) == len(data["omega"]) > 1


def _run_tutorial(name: str, tmp_path: Path) -> str:
    env = dict(os.environ, RIGIDSPIN_DOCS_QUICK="1", MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(DOCS / "examples" / f"{name}.py")], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def _num(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, pattern
    return float(m.group(1))


@pytest.mark.slow  # the tutorials run at every docs build; all of them in make sweep
def test_tutorial_spinup(tmp_path) -> None:
    out = _run_tutorial("spinup_galileo", tmp_path)
    # 3.15 rpm spun up by M3 = 13.5 N m for 222 s: 3.15 + 13.5 * 222 / 4183 * 60 / (2 pi) = 9.99 rpm
    assert abs(_num(r"final spin rate ([\d.]+) rpm", out) - 9.99) < 0.02
    # the zero order's attitude estimate tracks its true error (0.99-1.21 at 223 times, 1.00-1.02 at 45)
    lo, hi = re.search(r"true error / estimate between ([\d.]+) and ([\d.]+)", out).groups()
    assert 0.9 < float(lo) <= float(hi) < 1.3
    # Delta V: axial thrust 10 N on 2000 kg for 222 s is 1.11 m/s
    assert abs(_num(r"Delta V at the end: ([\d.]+) m/s", out) - 10 * 222 / 2000) < 0.01
    assert "auto picked: numerical" in out
    assert {p.name for p in tmp_path.glob("*.png")} == {"galileo_spin_nutation.png", "galileo_delta_v.png"}


@pytest.mark.slow  # the tutorials run at every docs build; all of them in make sweep
def test_tutorial_validate_integrator(tmp_path) -> None:
    out = _run_tutorial("validate_integrator", tmp_path)
    orders = dict(re.findall(r"RS-THM2-OBLATE-ALONG\s+(RK4|Lie splitting)\s+attitude order\s+([\d.]+)", out))
    assert abs(float(orders["RK4"]) - 4) < 0.1
    assert abs(float(orders["Lie splitting"]) - 2) < 0.1
    assert (tmp_path / "convergence.png").stat().st_size > 0


@pytest.mark.slow  # the tutorials run at every docs build; all of them in make sweep
def test_tutorial_monte_carlo(tmp_path) -> None:
    out = _run_tutorial("monte_carlo", tmp_path)
    assert "200 solved" in out
    mean_spin = _num(r"spin rate \[rpm\]\s+([\d.]+)", out)
    assert abs(mean_spin - 9.99) < 0.05  # the nominal final spin rate, dispersions about it
    assert ("identical to the local run: True" in out) or ("note: Dask part skipped" in out)
    assert (tmp_path / "monte_carlo_histograms.png").stat().st_size > 0


@pytest.mark.slow  # the tutorials run at every docs build; timelines have tests/test_timeline.py in make test
def test_tutorial_timelines(tmp_path) -> None:
    out = _run_tutorial("timelines", tmp_path)
    assert "segment 2 coast    t =   222 ..   322 s: euler_poinsot.jacobi" in out
    assert out.count("(true <= stated at every time: True)") == 3
    ratio = _num(r"\(([\d.]+)x smaller; integrated", out)
    assert ratio >= 10.0  # the planner's optimum against the naive timing (issue 24: at least 10x)
    assert (tmp_path / "galileo_timeline.png").stat().st_size > 0


@pytest.mark.slow  # the tutorials run at every docs build; the adapters have their own tests in make test
def test_tutorial_orekit_spice(tmp_path) -> None:
    out = _run_tutorial("orekit_spice", tmp_path)
    if "SPICE part skipped" not in out:
        assert _num(r"at 200 random times against the solution: ([\d.e+-]+) rad", out) <= 1e-8
    if "Orekit part skipped" not in out:
        assert _num(r"their attitude against rigidspin.solve: ([\d.e+-]+) rad", out) <= 1e-12
        assert "Orekit's ACM parser: 3 ATT blocks" in out


def test_cli_reference_generator() -> None:
    md = docgen.cli_reference()
    from rigidspin.cli import _parser

    sub = next(a for a in _parser()._actions if hasattr(a, "choices") and isinstance(a.choices, dict))
    for name in sub.choices:  # every subcommand has its section, with its options
        assert f"## `rigidspin {name}`" in md
    assert "usage: rigidspin solve" in md and "--method" in md


def test_api_pages_cover_public_modules() -> None:
    mods = docgen.api_modules()
    assert mods[0] == "rigidspin"
    for name in ("rigidspin.batch", "rigidspin.validate", "rigidspin.analytic.spinup", "rigidspin.special.fresnel"):
        assert name in mods
        assert f"::: {name}" in docgen.api_page(name)
    assert not any("._" in m for m in mods)


def test_render_script_splits_cells(tmp_path) -> None:
    script = tmp_path / "s.py"
    script.write_text('# %% [markdown]\n# # Title\n#\n# Some $x^2$.\n"""doc"""\n\n# %%\nprint(6 * 7)\n')
    md, figs = docgen.render_script(script)
    assert md.startswith("# Title\n\nSome $x^2$.")
    assert "```python\nprint(6 * 7)\n```" in md and "```text\n42\n```" in md
    assert figs == {}


def test_api_pages_render_sphinx_roles_as_links() -> None:
    """Issue 22: the API pages showed 226 raw roles (:func:`...`); the griffe extension of mkdocs.yml rewrites
    them into cross-references where the target has a page anchor, inline code elsewhere."""
    griffe = pytest.importorskip("griffe")  # the docs extra
    import importlib.util

    spec = importlib.util.spec_from_file_location("griffe_roles", DOCS / "griffe_roles.py")
    roles = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(roles)
    pkg = griffe.load("rigidspin", search_paths=[str(ROOT / "src")], extensions=griffe.load_extensions(
        roles.SphinxRoles))
    batch = pkg["batch"]
    text = batch.docstring.value
    assert ":func:" not in text and ":data:" not in text
    assert "[`rigidspin.executor.run_blocks()`][rigidspin.executor.run_blocks]" in text  # a function: a link, ()
    solve_doc = pkg["solve"].docstring.value
    assert ":class:" not in solve_doc
    # a private or undocumented target is code, not a link that strict mode would refuse
    assert roles.rewrite(":func:`_private_thing`", batch) == "`_private_thing()`"
