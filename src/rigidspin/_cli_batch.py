"""CLI subcommands ``disperse CASE --dispersion D.toml -o OUT`` and ``summarize OUT``.

``register(subparsers)`` adds both to the ``rigidspin`` parser; each sets
``func`` to a function returning the exit status (``disperse``: 1 when every
sample failed). Bad input raises :class:`~rigidspin.case.CaseError` with one
line naming the field (printed by ``cli.main``, exit 2).

Output of ``disperse -o``: ``.npz`` (every array, the full time grids, and the
table), ``.csv`` (the table of :meth:`rigidspin.batch.Batch.columns`, header
``name [unit]``) or ``.parquet`` (the same table, needs pyarrow).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

from .case import METHODS, CaseError

__all__ = ["register", "read_table", "summary_text", "PERCENTILES"]

#: Percentiles printed by ``summarize`` (99.73: the 3-sigma level of a Gaussian).
PERCENTILES = (1.0, 50.0, 99.0, 99.73)

_OUT = (".npz", ".csv", ".parquet", ".acm")


def _read_spec(path: str) -> dict:
    import tomllib

    from .examples import dispersion_names, example_text

    try:
        if not Path(path).exists() and path in dispersion_names():  # a shipped dispersion file, by name
            spec = tomllib.loads(example_text(path))
        else:
            spec = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise CaseError(f"--dispersion {path}: cannot read ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: not valid TOML ({exc})") from None
    unknown = set(spec) - {"samples", "seed", "vary"}
    if unknown:
        raise CaseError(f"dispersion: unknown key {sorted(unknown)[0]}; allowed: samples, seed, vary")
    if "vary" not in spec:
        raise CaseError("dispersion.vary: is required (a table of fields to disperse)")
    return spec


#: Samples of a dispersion file that does not say (CASES.md, "Dispersion file").
DEFAULT_SAMPLES = 1000


def _cmd_disperse(a: argparse.Namespace) -> int:
    from . import batch as B
    from .cli import _load  # CASE: a file or an example name, as for every subcommand
    from .executor import Progress, dask_executor, local_executor

    case = _load(a.case)
    spec = _read_spec(a.dispersion)
    out = Path(a.output)
    if out.suffix.lower() not in _OUT:
        raise CaseError(f"-o {out}: unknown extension {out.suffix or '(none)'!r}; use one of {', '.join(_OUT)}")
    if out.parent and not out.parent.exists():
        raise CaseError(f"-o {out}: folder {out.parent} does not exist")
    if out.suffix.lower() == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise CaseError(f"-o {out}: .parquet needs pyarrow (pip install 'rigidspin[tables]')") from None
    if out.suffix.lower() == ".acm" and a.final:
        raise CaseError(f"--final: -o {out.name} holds the attitude history and its covariance at every output time "
                        "(drop --final, or write .npz / .csv / .parquet)")
    if a.workers is not None and a.scheduler is not None:
        raise CaseError("--workers: give --workers or --scheduler, not both")
    samples = spec.get("samples", DEFAULT_SAMPLES)
    if "samples" not in spec:
        print(f"rigidspin: note: the dispersion file gives no samples: {DEFAULT_SAMPLES} (the default; "
              "samples = N before [vary] sets it)", file=sys.stderr)
    seed = spec.get("seed")
    B._check_counts(samples, seed)
    B._rules(case, spec["vary"])  # refuse bad fields before any executor starts
    if seed is None:  # draw one, and say and store it, so that the run can be repeated
        seed = int(np.random.SeedSequence().entropy % 2**63)
    n_blocks = -(-int(samples) // int(a.block))
    workers = a.workers if a.workers is not None else None
    if workers is not None and workers > n_blocks:
        # the draws depend on the block size (each block draws its own samples), so it is not changed here
        print(f"rigidspin: note: {samples} samples make {n_blocks} block(s) of at most {a.block}: only "
              f"{n_blocks} of the {workers} workers get work; a smaller --block spreads it (and changes the draws)",
              file=sys.stderr)
    if workers is not None and workers > 1 and n_blocks > 1:
        from .analytic._common import resolve_engine

        if resolve_engine("auto") == "numba":
            print(f"rigidspin: note: the compiled engine already runs a serial disperse on every core (its "
                  f"kernels are threaded); --workers {workers} gives each process one thread and its own copy of the "
                  "kernels to load, so on one machine it gains nothing on the vectorised final states (measured: "
                  "100,000 Galileo samples in 5.7 s serial, 5.5 s with --workers 2 on 2 cores); it pays for the "
                  "per-sample paths (output grids, --method numerical) and across machines (--scheduler)",
                  file=sys.stderr)
    client = executor = None
    if a.scheduler is not None:
        client, executor = dask_executor(a.scheduler)
    elif a.workers is not None and a.workers != 1:
        executor = local_executor(a.workers)
    final = a.final
    if not final and out.suffix.lower() in (".csv", ".parquet") and case.t.size > 1:
        # a table holds one row per sample, at the final output time: the grid before it would be solved for
        # nothing (70x the cost on the Galileo case), so the final states are what is solved
        final = True
        print(f"rigidspin: note: -o {out.suffix.lower()} is a table of final states (t = {case.t[-1]:g} s): solving "
              "the final state of each sample only, as --final does (-o .npz keeps every output time)",
              file=sys.stderr)
    progress = Progress(samples, quiet=a.quiet)
    try:
        res = B.solve_dispersion(case, spec["vary"], samples, seed, a.method, t=case.t[-1:] if final else None,
                                 executor=executor, block=a.block, out_dir=a.blocks_dir, progress=progress,
                                 estimate=True if a.estimate else None)
    finally:
        progress.close()
        if executor is not None:
            executor.shutdown(cancel_futures=True) if client is None else None
        if client is not None:
            client.close()
    suffix = out.suffix.lower()
    if suffix == ".acm":  # the nominal attitude history and the dispersion's covariance per output time
        from .formats.adm import write_acm
        from .solve import solve

        write_acm(out, solve(case, a.method), case, dispersion=res)
    elif suffix == ".npz":
        res.to_npz(str(out))
    elif suffix == ".parquet":
        res.to_parquet(str(out))
    else:
        res.to_csv(str(out))
    bad = int((~res.ok).sum())
    print(f"{len(res.errors)} samples with {res.method} ({res.solution}), {bad} failed, seed {seed}; wrote {out}")
    if bad:
        k = int(np.flatnonzero(~res.ok)[0])
        msg = re.sub(r"^sample \d+: ", "", res.errors[k])
        where = {".npz": " (every message is in the .npz array 'errors')",
                 ".acm": " (left out of the covariance; -o .npz keeps every message)"}.get(
            suffix, " (every message is in the 'error' column)")
        print(f"rigidspin: {bad} samples failed{where}; the first, sample {k}: {msg}", file=sys.stderr)
    if bad == len(res.errors):
        hint = ""
        if (a.method or case.method) == "auto":
            hint = (f" (auto chose {res.method} on the nominal case for every sample; "
                    "--method numerical integrates each one)")
        print(f"rigidspin: error: every sample failed{hint}", file=sys.stderr)
        return 1
    return 0


# --------------------------------------------------------------------------
# summarize
# --------------------------------------------------------------------------

def _check_disperse_table(p: Path, names) -> None:
    """Refuse a file that is not a ``disperse`` table (a ``solve`` result has no sample / ok columns)."""
    if "sample" in names and "ok" in names:
        return
    hint = (" (it looks like a trajectory from rigidspin solve: summarize reads the output of rigidspin disperse)"
            if names and (names[0].startswith("#") or names[0] == "t") else "")
    raise CaseError(f"OUT {p}: not a table written by rigidspin disperse: it has no 'sample' and 'ok' columns"
                    + hint)


def read_table(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """The per-sample table written by ``disperse -o`` (.csv, .parquet or .npz): columns and their units."""
    p = Path(path)
    suffix = p.suffix.lower()
    if not p.exists():
        raise CaseError(f"OUT: no such file: {p}")
    if suffix == ".csv":
        import csv

        with open(p, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
        if not rows:
            raise CaseError(f"OUT {p}: empty file")
        names, units = [], {}
        for h in rows[0]:
            m = re.fullmatch(r"(.*?) \[(.*)\]", h)
            n, u = (m.group(1), m.group(2)) if m else (h, "-")
            names.append(n)
            units[n] = u
        _check_disperse_table(p, names)
        if any(len(r) != len(names) for r in rows[1:]):
            k = next(i for i, r in enumerate(rows[1:], 2) if len(r) != len(names))
            raise CaseError(f"OUT {p}: line {k} has {len(rows[k - 1])} values, the header {len(names)}")
        body = list(zip(*rows[1:], strict=True)) if len(rows) > 1 else [() for _ in names]
        cols = {}
        for n, vals in zip(names, body, strict=True):
            if n == "error":
                cols[n] = np.array(vals, dtype=str)
            else:
                try:
                    cols[n] = np.array([float(v) for v in vals])
                except ValueError:
                    raise CaseError(f"OUT {p}: column {n!r} is not numeric") from None
        return cols, units
    if suffix == ".parquet":
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise CaseError(f"OUT {p}: .parquet needs pyarrow (pip install 'rigidspin[tables]')") from None
        tab = pq.read_table(p)
        _check_disperse_table(p, tab.column_names)
        cols = {n: tab.column(n).to_numpy(zero_copy_only=False) for n in tab.column_names}
        units = {f.name: (f.metadata or {}).get(b"unit", b"-").decode() for f in tab.schema}
        return cols, units
    if suffix == ".npz":
        from .batch import _INPUT_UNITS, UNITS

        with np.load(p, allow_pickle=False) as z:
            cols = {k[4:]: z[k] for k in z.files if k.startswith("col_")}
        if not cols:
            raise CaseError(f"OUT {p}: no table in this .npz (not written by rigidspin disperse)")
        units = {n: _INPUT_UNITS.get(re.sub(r"_[123]$", "", n), UNITS.get(n, "-")) for n in cols}
        return cols, units
    raise CaseError(f"OUT {p}: unknown extension {suffix or '(none)'!r}; use one of {', '.join(_OUT[:3])}")


def _inputs(cols: dict) -> list[str]:
    """Input columns that actually vary (the dispersed ones)."""
    from .batch import DISPERSABLE

    out = []
    for n in cols:
        if re.sub(r"_[123]$", "", n) in DISPERSABLE and cols[n].dtype.kind == "f":
            if np.nanstd(cols[n]) > 0:
                out.append(n)
    return out


def _default_by(cols: dict) -> str:
    for n in ("pointing_error", "nutation", "spin_rate"):
        if n in cols:
            return n
    raise CaseError("--by: the table has no derived quantity to rank by")


def _ok(cols: dict) -> np.ndarray:
    return np.asarray(cols["ok"]).astype(bool) if "ok" in cols else np.ones(len(next(iter(cols.values()))), bool)


def most_influential(cols: dict, by: str) -> tuple[str | None, float]:
    """The dispersed input with the largest |Spearman rank correlation| with ``by`` over good samples."""
    ok = _ok(cols) & np.isfinite(cols[by])
    best, r_best = None, 0.0
    y = _ranks(cols[by][ok])
    for n in _inputs(cols):
        x = _ranks(cols[n][ok])
        if x.size < 3 or np.std(x) == 0 or np.std(y) == 0:
            continue
        r = float(np.corrcoef(x, y)[0, 1])
        if best is None or abs(r) > abs(r_best):
            best, r_best = n, r
    return best, r_best


def _ranks(a: np.ndarray) -> np.ndarray:
    from scipy.stats import rankdata

    return rankdata(a)


def summary_text(cols: dict, units: dict, *, by: str | None = None, worst: int = 5) -> str:
    """Mean, std and :data:`PERCENTILES` of each dispersed input and derived quantity, and the worst samples."""
    ok = _ok(cols)
    by = _default_by(cols) if by is None else by
    if by not in cols:
        raise CaseError(f"--by: no column {by!r}; columns: {', '.join(cols)}")
    K = ok.size
    lines = [f"{K} samples, {int(ok.sum())} ok, {K - int(ok.sum())} failed"]
    names = _inputs(cols) + [n for n in cols if n in ("spin_rate", "nutation", "delta_v", "pointing_error")
                             or n.startswith("err_")]
    head = f"{'quantity':22s} {'unit':>9s} {'mean':>12s} {'std':>12s}" + "".join(
        f" {'p' + format(p, 'g'):>12s}" for p in PERCENTILES)
    lines += ["", head]
    drawn = set(_inputs(cols))
    for n in names:
        v = np.asarray(cols[n], dtype=float)
        v = v if n in drawn else v[ok]  # a failed sample's inputs were drawn all the same
        v = v[np.isfinite(v)]
        if not v.size:
            lines.append(f"{n:22s} {units.get(n, '-'):>9s} (not computed, or unknown for every sample)")
            continue
        pct = np.percentile(v, PERCENTILES)
        # scaled by the largest magnitude first, so that neither the sum nor the squares overflow
        scale = float(np.max(np.abs(v)))
        scale = scale if scale > 0 else 1.0
        u = v / scale
        mean, std = scale * u.mean(), scale * (u.std(ddof=1) if v.size > 1 else 0.0)
        ms = "".join(f" {x:12.5g}" for x in (mean, std))
        note = ""
        if n.startswith("err_") and units.get(n) == "relative" and np.any(v > 1):
            note = f"  ({int(np.sum(v > 1))} samples with a bound above 1: uninformative there)"
        lines.append(f"{n:22s} {units.get(n, '-'):>9s}{ms}" + "".join(f" {x:12.5g}" for x in pct) + note)
    y = np.where(ok, np.asarray(cols[by], dtype=float), -np.inf)
    order = [int(k) for k in np.argsort(-y, kind="stable")[:worst] if np.isfinite(y[k])]
    inputs = _inputs(cols)
    lines += ["", f"worst {len(order)} samples by {by} [{units.get(by, '-')}], with their inputs:"]
    for k in order:
        ins = ", ".join(f"{n} = {cols[n][k]:.9g}" for n in inputs)
        lines.append(f"  sample {int(cols['sample'][k]) if 'sample' in cols else k}: {by} = {y[k]:.6g}; {ins}")
    if (~ok).any() and "error" in cols:
        k = int(np.flatnonzero(~ok)[0])
        lines += ["", f"first failed sample, {k}: {cols['error'][k]}"]
    return "\n".join(lines)


def plot_summary(cols: dict, units: dict, path: str, *, by: str | None = None) -> str:
    """Histograms of the derived quantities and a scatter of ``by`` against the most influential input."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator
    except ImportError:
        raise CaseError("--plot: needs matplotlib (pip install 'rigidspin[plot]')") from None
    ok = _ok(cols)
    by = _default_by(cols) if by is None else by
    derived = [n for n in ("spin_rate", "nutation", "delta_v", "pointing_error") if n in cols]
    x_name, r = most_influential(cols, by)
    n = len(derived) + 1
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.4), layout="constrained")
    for ax, name in zip(axes, derived, strict=False):
        v = np.asarray(cols[name], dtype=float)[ok]
        ax.hist(v[np.isfinite(v)], bins=40)
        ax.xaxis.set_major_locator(MaxNLocator(4))  # long tick labels ran together with the default count
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4), useOffset=False)
        ax.set_xlabel(f"{name} [{units.get(name, '-')}]")
        ax.set_ylabel("samples")
    ax = axes[-1]
    if x_name is not None:
        ax.plot(np.asarray(cols[x_name])[ok], np.asarray(cols[by])[ok], ".", ms=2)
        ax.set_xlabel(f"{x_name} [{units.get(x_name, '-')}]")
        ax.set_title(f"Spearman r = {r:.2f}", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no dispersed input varies", ha="center", transform=ax.transAxes)
    ax.set_ylabel(f"{by} [{units.get(by, '-')}]")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _cmd_summarize(a: argparse.Namespace) -> int:
    cols, units = read_table(a.out)
    print(summary_text(cols, units, by=a.by, worst=a.worst))
    if a.plot:
        if Path(a.plot).parent and not Path(a.plot).parent.exists():
            raise CaseError(f"--plot {a.plot}: folder {Path(a.plot).parent} does not exist")
        print(f"wrote {plot_summary(cols, units, a.plot, by=a.by)}", file=sys.stderr)
    return 0


def _positive_int(name: str):
    def conv(s: str) -> int:
        try:
            v = int(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: must be an integer >= 1 (got {s!r})") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"{name}: must be an integer >= 1 (got {v})")
        return v

    return conv


def register(subparsers) -> None:
    """Add ``disperse`` and ``summarize`` to ``subparsers``."""
    from .batch import DEFAULT_BLOCK

    case_help = "TOML case file or example name (rigidspin examples lists them)"
    m = subparsers.add_parser("disperse", help="Monte Carlo: solve many dispersed variants of a case")
    m.add_argument("case", help=case_help)
    m.add_argument("--dispersion", required=True, metavar="DISP.toml",
                   help="samples, seed and a [vary] table: field = {sigma = [...]} or {half_width = [...]}")
    m.add_argument("--method", choices=METHODS, default=None,
                   help=f"method: {', '.join(METHODS)} (default: the case file's [solve] method); auto is decided "
                        "on the nominal case and each sample is checked against rtol")
    m.add_argument("--final", action="store_true", help="only the final state of each sample (what a .csv or "
                   ".parquet table holds: there it is the default)")
    m.add_argument("--estimate", action="store_true",
                   help="with a named --method, also compute each sample's error figures (err_* columns; auto "
                        "always computes them, it needs them to accept a sample)")
    m.add_argument("-o", "--output", required=True, metavar="OUT.npz|OUT.csv|OUT.parquet",
                   help=".npz: every array; .csv / .parquet: one row per sample (inputs, final state, derived "
                        "quantities, error figures, message)")
    m.add_argument("--workers", type=_positive_int("--workers"), default=None, metavar="N",
                   help="solve the blocks in N local processes")
    m.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="solve the blocks on a running Dask scheduler (tcp://host:8786); needs rigidspin[dask]")
    m.add_argument("--block", type=_positive_int("--block"), default=DEFAULT_BLOCK, metavar="B",
                   help=f"samples per block (default {DEFAULT_BLOCK}); the draws depend on seed, samples and B")
    m.add_argument("--blocks-dir", default=None, metavar="DIR",
                   help="write each finished block to DIR; rerunning the same command skips the blocks there")
    m.add_argument("--quiet", action="store_true", help="no progress output")
    m.set_defaults(func=_cmd_disperse)

    s = subparsers.add_parser("summarize", help="statistics and worst samples of a disperse output")
    s.add_argument("out", metavar="OUT", help="a file written by disperse -o (.csv, .parquet or .npz)")
    s.add_argument("--by", default=None, help="rank the worst samples by this column (default: pointing_error, "
                                               "else nutation)")
    s.add_argument("--worst", type=_positive_int("--worst"), default=5, help="how many worst samples (default 5)")
    s.add_argument("--plot", default=None, metavar="FILE.png",
                   help="histograms of the derived quantities and the ranked quantity against the most "
                        "influential dispersed input")
    s.set_defaults(func=_cmd_summarize)
