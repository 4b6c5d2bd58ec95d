"""Command-line interface: ``rigidspin solve | compare | plot | disperse | summarize | examples | demo``
and ``reference | score``.

A thin layer over the library. ``CASE`` is a TOML file path or the name of a
shipped example (``rigidspin examples`` lists them). Bad input prints one line
``rigidspin: error: <field>: <rule>`` to stderr and exits with status 2;
``disperse`` exits with 1 when every sample failed, Ctrl-C with 130.
"""

from __future__ import annotations

import argparse
import logging
import sys
import textwrap
from collections.abc import Sequence
from pathlib import Path

from .case import METHODS, Case, CaseError, load_case
from .examples import example, example_names, example_text
from .formats.aem import EPOCH
from .solve import MethodError, solve
from .trajectory import Trajectory

__all__ = ["main"]

DEMO_CASE = "galileo-spinup"


def _load(spec: str) -> Case:
    p = Path(spec)
    if p.suffix == ".toml" or p.exists():
        return load_case(p)
    if spec in example_names():
        return example(spec)
    raise CaseError(f"CASE: no such file, and not an example name: {spec!r} (examples: {', '.join(example_names())})")


def _write(text: str, out: str | None) -> None:
    if out is None:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    else:
        try:
            Path(out).write_text(text, encoding="utf-8")
        except OSError as exc:
            raise CaseError(f"-o {out}: cannot write ({exc.strerror or exc})") from None
        print(f"wrote {out}", file=sys.stderr)


def _inputs(case: Case) -> dict:
    """The case's inputs for a file header, its output times summarised (they are the rows)."""
    d = case.to_dict()
    t = case.t
    if t.size > 8:
        d["time"] = {"times": f"{t.size} values from {t[0]:.17g} to {t[-1]:.17g} s (the rows below)"}
    return d


def _format(traj: Trajectory, fmt: str, case: Case | None = None, *, every_row: bool = False) -> str:
    """The result as text; the table is sampled on a terminal and whole in a file (``every_row``)."""
    if fmt == "json":
        return traj.to_json()
    if fmt == "csv":
        return traj.to_csv(meta={"inputs": _inputs(case)} if case is not None else None)
    return traj.summary() + "\n" + traj.to_table(rows=None if every_row else 12)


def _verify_line(traj: Trajectory) -> str:
    v = traj.extra.get("verify")
    if not v:
        return ""
    if "skipped" in v:
        return f"not verified against numerical: {v['skipped']}"
    ref = v.get("reference_error", {})
    s = (f"verify against DOP853 at rtol {v.get('reference_rtol', float('nan')):g}, {len(v['times'])} times: "
         f"|d omega| {v['omega']:.2e} rad/s, attitude {v['attitude']:.2e} rad")
    if "velocity" in v:
        s += f", |d v| {v['velocity']:.2e} m/s"
    if ref:
        s += (f" (the reference's own error, from a 10x looser run: <= {ref['omega']:.1e} rad/s, "
              f"{ref['attitude']:.1e} rad" + (f", {ref['velocity']:.1e} m/s" if "velocity" in ref else "") + ")")
        if any(v[k] <= 3 * ref[k] for k in ref):
            s += "; differences at that level are the reference's, not the result's"
    return s


#: ``solve -o`` extensions and the format each writes.
OUTPUT_FORMATS = {".json": "json", ".csv": "csv", ".aem": "aem", ".npz": "npz", ".txt": "table", ".bc": "ck",
                  ".apm": "apm", ".acm": "acm"}
#: Formats written from the case itself (a file, never stdout).
_FILE_ONLY = ("npz", "ck", "apm", "acm")


def _output_format(fmt: str | None, out: str | None) -> str:
    """``--format`` if given, else from the ``-o`` file's extension (refused when unknown), else the table."""
    if fmt is not None:
        return fmt
    if not out:
        return "table"
    suffix = Path(out).suffix.lower()
    if suffix not in OUTPUT_FORMATS:
        raise CaseError(f"-o {out}: unknown extension {suffix or '(none)'!r}; use one of "
                        f"{', '.join(OUTPUT_FORMATS)} or say --format")
    return OUTPUT_FORMATS[suffix]


def _cmd_solve(a: argparse.Namespace) -> int:
    case = _load(a.case)
    if a.time_budget is not None:
        case = case.replace(time_budget=a.time_budget)
    fmt = _output_format(a.format, a.output)
    if fmt in _FILE_ONLY and not a.output:
        raise CaseError(f"--format {fmt}: needs -o FILE (it is written to a file)")
    for opt, val in (("--ck-tol", a.ck_tol), ("--ck-spacecraft", a.ck_spacecraft), ("--ck-frame", a.ck_frame)):
        if val is not None and fmt != "ck":
            raise CaseError(f"{opt}: applies to -o FILE.bc (a SPICE CK) only")
    traj = solve(case, a.method, verify=a.verify)
    if fmt == "ck":
        from .ephemeris import Ephemeris
        from .formats.ck import write_ck

        files = write_ck(a.output, Ephemeris(case, a.method, trajectory=traj),
                         tol=1e-8 if a.ck_tol is None else a.ck_tol,
                         epoch=a.epoch or EPOCH, spacecraft=-999 if a.ck_spacecraft is None else a.ck_spacecraft,
                         frame=a.ck_frame or "RIGIDSPIN_BODY")
        e = files.interpolation_error
        print(f"wrote {files.ck} ({files.records} records; between them within {e['attitude']:.1e} rad, "
              f"{e['omega']:.1e} rad/s of the solution), {files.sclk.name} (SCLK {files.spacecraft}), "
              f"{files.fk.name} (frame {files.frame})", file=sys.stderr)
    elif fmt in ("apm", "acm"):
        from .formats.adm import write_acm, write_apm

        (write_apm if fmt == "apm" else write_acm)(a.output, traj, case, epoch=a.epoch or EPOCH)
        print(f"wrote {a.output}", file=sys.stderr)
    elif fmt in ("aem", "npz"):
        from .formats import write_trajectory

        if a.output:
            write_trajectory(a.output, traj, fmt=fmt, meta={"inputs": _inputs(case)}, epoch=a.epoch or EPOCH)
            print(f"wrote {a.output}", file=sys.stderr)
        else:
            _write(_aem(traj, case, a.epoch or EPOCH), None)
    else:
        _write(_format(traj, fmt, case, every_row=bool(a.output)), a.output)
    if a.verify:
        print(_verify_line(traj), file=sys.stderr)
    return 0


def _cmd_plan(a: argparse.Namespace) -> int:
    from .burn import plan

    case = _load(a.case)
    r = plan(case, objective=a.objective, vary=a.vary, segment=a.segment,
             bounds=None if a.bounds is None else tuple(a.bounds))
    text = (f"# planned by rigidspin plan: {a.objective} of the maneuver ending at segment {r.segment}, {r.variable} "
            f"{r.value_before:.17g} -> {r.value_after:.17g} s\n# objective {r.before:.6g} -> {r.after:.6g} rad (closed "
            f"forms), {r.after_integrated:.6g} rad integrated (DOP853 rtol 1e-12)\n") + r.case.to_toml()
    print(r.summary(), file=sys.stderr)
    _write(text, a.output)
    return 0


def _aem(traj: Trajectory, case: Case, epoch: str = EPOCH) -> str:
    from .formats import trajectory_text

    return trajectory_text(traj, "aem", {"case": traj.case_name, "solution": traj.solution,
                                         "inputs": _inputs(case)}, epoch=epoch)


def _compare_table(a: Trajectory, b: Trajectory) -> str:
    d = a.difference(b).max()
    lines = [
        f"{a.case_name}: {a.method} ({a.solution}) against {b.method} ({b.solution}), "
        f"{len(a)} output times, t up to {a.t[-1]:g} s",
        f"  max |d omega|        {d['omega']:.3e} rad/s",
        f"  max attitude angle   {d['attitude']:.3e} rad",
    ]
    if "velocity" in d:
        lines.append(f"  max |d velocity|     {d['velocity']:.3e} m/s")
    return "\n".join(lines)


def _cmd_compare(a: argparse.Namespace) -> int:
    case = _load(a.case)
    ta = solve(case, a.method)
    try:
        tb = solve(case, a.against)
    except MethodError as exc:  # the other side is named by --against, not by the case file
        raise CaseError(str(exc).replace("solve.method:", "--against:", 1)) from None
    print(_compare_table(ta, tb))
    if ta.solution == tb.solution:
        print(f"rigidspin: note: both sides are {ta.solution}, so the differences are zero by construction "
              "(--method and --against pick the two sides)", file=sys.stderr)
    if a.plot:
        from .plots import plot_difference

        print(f"wrote {plot_difference(ta, tb, a.plot)}")
    return 0


def _cmd_plot(a: argparse.Namespace) -> int:
    from .plots import plot_case

    # layout, re-sampling and envelopes are decided in plots.plot_case; its notes go to stderr
    res = plot_case(_load(a.case), a.output, method=a.method, against=a.against, max_evaluations=a.max_evaluations)
    for note in res.notes:
        print(f"rigidspin: note: {note}", file=sys.stderr)
    print(f"wrote {res.path}")
    return 0


def _cmd_examples(a: argparse.Namespace) -> int:
    from .examples import dispersion_names

    if a.name:
        if a.name not in example_names() + dispersion_names():
            raise CaseError(f"examples: unknown example {a.name!r}; available: "
                            f"{', '.join(example_names() + dispersion_names())}")
        sys.stdout.write(example_text(a.name))
        return 0
    for n in example_names():
        c = example(n)
        print(f"{n:22s} {textwrap.shorten(c.description, 100, placeholder=' ...') if c.description else ''}")
    print("\ndispersion files (rigidspin examples NAME > d.toml; "
          "rigidspin disperse CASE --dispersion d.toml -o out.csv):")
    for n in dispersion_names():
        print(f"{n:34s} for the case {n[:-len('.dispersion')]}")
    return 0


def _cmd_demo(a: argparse.Namespace) -> int:
    case = example(DEMO_CASE)
    traj = solve(case, verify=True)
    print(f"rigidspin demo: {case.description}\n")
    print(traj.summary())
    print(_verify_line(traj))
    print()
    print(traj.to_table(rows=10))
    try:
        from .plots import plot_trajectory

        ref = solve(case, "numerical")
        out = plot_trajectory([traj, ref], Path(a.output).resolve(),
                              title=f"{case.name}: {traj.solution} (solid) vs numerical (dashed)")
    except RuntimeError as exc:  # matplotlib missing
        print(f"\n(no figure: {exc})")
        return 0
    print(f"\nfigure written to {out}")
    return 0


def _cmd_compile(a: argparse.Namespace) -> int:
    from .analytic import _common, warmup

    if not _common._numba_importable():
        raise CaseError("compile: numba is not installed (pip install numba); the numpy path needs no compiling")
    for fam in a.family:
        if fam not in _common.FAMILIES:
            raise CaseError(f"compile: unknown kernel family {fam!r}; must be one of {', '.join(_common.FAMILIES)}")
    for fam in a.family or list(_common.FAMILIES):
        doing = "in the cache, checking" if _common._cache_warm(fam) else \
            f"compiling (about {_common.COMPILE_SECONDS:.0f} s)"
        print(f"{fam}: {doing} ...", end="", flush=True)
        took = warmup.compile_family(fam, wait=True)
        print(" another process compiled it" if took == 0.0 else f" {took:.1f} s", flush=True)
    print("the compiled kernels are in numba's cache: later processes load them instead of compiling")
    return 0


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(prog="rigidspin", description="Closed-form rigid-body rotation under constant torques.")
    p.add_argument("--version", action="version", version=f"rigidspin {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    case_help = "TOML case file or example name (rigidspin examples lists them)"
    method_help = f"method: {', '.join(METHODS)} (default: the case file's [solve] method)"

    s = sub.add_parser("solve", help="solve a case file and print or write the result")
    s.add_argument("case", help=case_help)
    s.add_argument("--method", choices=METHODS, default=None, help=method_help)
    s.add_argument("--format", choices=("json", "csv", "aem", "npz", "table", "ck", "apm", "acm"), default=None,
                   help="output format (default: from the -o file's extension: .json, .csv, .aem (CCSDS attitude "
                        "ephemeris), .npz, .txt (table), .bc (SPICE CK type 3, with its .tsc SCLK and .tf frame "
                        "kernel beside it), .apm / .acm (CCSDS attitude parameter / comprehensive message); "
                        "without -o, the table)")
    s.add_argument("--ck-tol", type=float, default=None, metavar="RAD",
                   help="-o .bc: largest attitude error of SPICE's interpolation between the CK's records "
                        "(default 1e-8 rad); the records are placed so that it holds")
    s.add_argument("--ck-spacecraft", type=int, default=None, metavar="ID",
                   help="-o .bc: NAIF id of the spacecraft (negative, default -999; the CK instrument is 1000 x ID)")
    s.add_argument("--ck-frame", default=None, metavar="NAME",
                   help="-o .bc: name of the body frame in the frame kernel (default RIGIDSPIN_BODY)")
    s.add_argument("--epoch", default=None, metavar="ISO",
                   help=f"-o .aem/.bc/.apm/.acm: the TAI calendar instant of t = 0 (default {EPOCH})")
    s.add_argument("-o", "--output", help="write to this file instead of stdout")
    s.add_argument("--verify", action="store_true", help="re-check against numerical integration at a few times")
    s.add_argument("--time-budget", type=float, default=None, metavar="SECONDS",
                   help="the most seconds a numerical integration may take (solve.time_budget): refused up front "
                        "where its estimate passes it; its tolerance is tightened only within it")
    s.set_defaults(func=_cmd_solve)

    c = sub.add_parser("compare", help="max differences between two methods on one case")
    c.add_argument("case", help=case_help)
    c.add_argument("--method", choices=METHODS, default=None, help=method_help)
    c.add_argument("--against", choices=METHODS, default="numerical", help="the other side (default: numerical)")
    c.add_argument("--plot", metavar="FILE.png", help="also plot the differences against time")
    c.set_defaults(func=_cmd_compare)

    pl = sub.add_parser("plot", help="plot omega, attitude and velocity against time (a tumbling torque-free "
                                      "body: omega, body axes to the momentum, polhode)")
    pl.add_argument("case", help=case_help)
    pl.add_argument("-o", "--output", required=True, metavar="FILE.png")
    pl.add_argument("--method", choices=METHODS, default=None, help=method_help)
    pl.add_argument("--against", choices=METHODS, default=None, help="overlay a second method")
    pl.add_argument("--max-evaluations", type=int, default=None, metavar="N",
                    help="cap on the times evaluated for the envelope of a long case (default: 2e7 for exact, "
                         "1e6 for approximations, 2e5 for numerical); past it the figure says it is under-sampled")
    pl.set_defaults(func=_cmd_plot)

    e = sub.add_parser("examples", help="list the shipped example cases, or print one")
    e.add_argument("name", nargs="?", help="an example's name: print its TOML (without: list them)")
    e.set_defaults(func=_cmd_examples)

    pn = sub.add_parser("plan", help="choose a burn's timing in a timeline to minimise its Delta-V pointing error "
                                     "or the angular-momentum bias at its end; write the planned timeline")
    pn.add_argument("case", help=case_help + "; a timeline ([[segment]]) with a burn ([segment.force])")
    pn.add_argument("-o", "--output", required=True, metavar="PLANNED.toml", help="the planned timeline, a case file")
    pn.add_argument("--objective", choices=("pointing", "bias"), default="pointing",
                    help="pointing: the angle of the maneuver's Delta-V from the spin axis at ignition; bias: the "
                         "angle of the angular momentum from it at the burn's end (default: pointing)")
    pn.add_argument("--vary", choices=("duration", "start"), default="duration",
                    help="the burn's duration, or its start (the duration of the segment before it) (default: "
                         "duration)")
    pn.add_argument("--segment", type=int, default=None, metavar="K",
                    help="the burn, a segment number from 1 (default: the first segment with a force)")
    pn.add_argument("--bounds", type=float, nargs=2, default=None, metavar=("LOW", "HIGH"),
                    help="the range of the varied duration, s (default: 0.5x to 1.5x its value)")
    pn.set_defaults(func=_cmd_plan)

    d = sub.add_parser("demo", help="solve the Galileo spin-up, print a table and write a figure")
    d.add_argument("-o", "--output", default="rigidspin-demo.png", help="figure file (default: rigidspin-demo.png)")
    d.set_defaults(func=_cmd_demo)

    cm = sub.add_parser("compile", help="compile the compiled engine's kernels ahead of time (numba's on-disk "
                                        "cache; about 20 s per family, once per installation)")
    cm.add_argument("family", nargs="*",
                    help="kernel families (default: all): spherical (Romano), torque_free (Euler-Poinsot), "
                         "thrusting (Tsiotras & Longuski, Beck & Longuski)")
    cm.set_defaults(func=_cmd_compile)

    from ._cli_batch import register as _register_batch
    from ._cli_reference import register as _register_reference

    _register_batch(sub)  # disperse, summarize
    _register_reference(sub)  # reference list | show | export, score
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (0 ok, 1 every dispersed sample failed, 2 bad input, 130 interrupted)."""
    parser = _parser()
    args = parser.parse_args(argv)
    handler = _NoteHandler()
    log = logging.getLogger("rigidspin")
    level = log.level
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    try:
        return int(args.func(args))
    except (CaseError, ValueError) as exc:
        print(f"rigidspin: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `rigidspin ... | head`: the reader left; nothing to report
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        print(f"rigidspin: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rigidspin: interrupted", file=sys.stderr)
        return 130
    finally:
        log.removeHandler(handler)
        log.setLevel(level)


class _NoteHandler(logging.Handler):
    """The library's notes (logger ``rigidspin``: a long integration's estimate and progress) on stderr."""

    def emit(self, record: logging.LogRecord) -> None:
        print(f"rigidspin: note: {record.getMessage()}", file=sys.stderr, flush=True)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
