"""CLI subcommands ``reference list | show ID | export ID -o FILE`` and ``score RESULT``.

``register(subparsers)`` adds them to the ``rigidspin`` parser; each sets
``func`` to a function returning the exit status. Bad input raises
:class:`~rigidspin.case.CaseError` (printed as one line by ``cli.main``, exit 2).
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
from pathlib import Path

from .case import CaseError

__all__ = ["register"]


def _cmd_list(a: argparse.Namespace) -> int:
    from . import reference

    print(f"rigidspin reference suite {reference.SUITE_VERSION}: {len(reference.ids())} problems "
          "(accuracy: attitude rad / omega relative, measured against DOP853)")
    for p in reference.problems():
        desc = textwrap.shorten(p.description, 72, placeholder=" ...")
        print(f"{p.id:32s} {p.accuracy_attitude:7.0e} {p.accuracy_omega:7.0e}  {desc}")
    return 0


def _cmd_show(a: argparse.Namespace) -> int:
    from . import reference

    p = reference.problem(a.id)
    print(json.dumps(p.metadata(), indent=2))
    return 0


def _cmd_export(a: argparse.Namespace) -> int:
    from . import reference
    from .formats import format_of, write_trajectory

    p = reference.problem(a.id)
    fmt = format_of(a.output, a.format)
    if Path(a.output).parent and not Path(a.output).parent.exists():
        raise CaseError(f"-o {a.output}: folder {Path(a.output).parent} does not exist")
    traj = p.exact()
    write_trajectory(a.output, traj, fmt=fmt, meta=p.metadata())
    print(f"wrote {a.output} ({fmt}, {len(traj)} times, t = 0 .. {traj.t[-1]:g} s)", file=sys.stderr)
    return 0


def _cmd_score(a: argparse.Namespace) -> int:
    from . import validate

    if a.reference is not None and a.case is not None:
        raise CaseError("score: give one of --reference ID and --case CASE.toml, not both")
    # neither: the problem named in the file's header (a file exported from the suite)
    from .cli import _load  # CASE: a file or an example name, as for every subcommand

    ref = a.reference if a.reference is not None else _load(a.case) if a.case is not None else None
    tol = validate.SCORE_QUATERNION_TOL if a.quaternion_tol is None else a.quaternion_tol
    s = validate.score_file(a.result, ref, t0=a.epoch, quaternion_tol=tol)
    if a.format == "json":
        print(json.dumps(s.summary(), indent=2, allow_nan=False))
    else:
        print(s.table())
    if a.plot:
        print(f"wrote {s.plot(a.plot)}", file=sys.stderr)
    return 0


#: What ``score`` reads, for ``rigidspin score --help`` (the readers' own messages name any missing piece).
SCORE_FORMATS = """\
what RESULT must hold (times in s from the initial state at t = 0; times may repeat only with the same state):
  .csv   a header row of column names with units in brackets, then one row per time: t [s]; the attitude
         as a quaternion qx qy qz qw (or CCSDS q1 q2 q3 qc; any order, the names say which is the scalar)
         or as the matrix r11 ... r33 (R_NB, body to inertial; a comment line "# attitude: inertial_to_body"
         says R_BN); optionally omega1 omega2 omega3 (or wx wy wz) [rad/s | deg/s | rpm], body components.
         Other lines starting with # are comments. rigidspin solve -o x.csv writes one.
  .npz   arrays t, quaternion (N, 4, scalar last) or R_NB (N, 3, 3), optionally omega (N, 3), and meta:
         a JSON string with units = {"t": "s", "omega": "rad/s"} (deg/s, rpm accepted).
  .aem   CCSDS ADM Attitude Ephemeris Message 504.0-B-2, KVN, ATTITUDE_TYPE QUATERNION or QUATERNION/ANGVEL,
         one of REF_FRAME_A / REF_FRAME_B a spacecraft body frame, ATTITUDE_DIR A2B or B2A; epochs as ISO
         times from --epoch.
  .json  the output of rigidspin solve -o x.json.
A quaternion's norm drift is part of an integrator's error: it is reported ("quaternion |q| - 1") and the
attitude scored on the normalised quaternion, up to --quaternion-tol (default 0.5); a smaller one refuses.
"""


def register(subparsers) -> None:
    """Add ``reference`` (``list``, ``show``, ``export``) and ``score`` to ``subparsers``."""
    r = subparsers.add_parser("reference", help="the reference suite: list, show or export exact trajectories")
    rs = r.add_subparsers(dest="reference_command", required=True)
    rl = rs.add_parser("list", help="list the suite's problems with their stated accuracy")
    rl.set_defaults(func=_cmd_list)
    sh = rs.add_parser("show", help="print a problem's metadata and case as JSON")
    sh.add_argument("id", help="a problem id (rigidspin reference list shows them)")
    sh.set_defaults(func=_cmd_show)
    ex = rs.add_parser("export", help="write a problem's exact trajectory (CCSDS AEM, CSV, NPZ or JSON)")
    ex.add_argument("id", help="a problem id (rigidspin reference list shows them)")
    ex.add_argument("-o", "--output", required=True, metavar="FILE", help="FILE.aem, .csv, .npz or .json")
    ex.add_argument("--format", choices=("aem", "csv", "npz", "json"), default=None,
                    help="output format (default: from the extension)")
    ex.set_defaults(func=_cmd_export)

    s = subparsers.add_parser(
        "score", help="score a trajectory file against an exact reference",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=SCORE_FORMATS)
    s.add_argument("result", help="RESULT.csv, .npz, .aem, rigidspin .json, a CCSDS .acm or a rigidspin SPICE .bc")
    s.add_argument("--reference", metavar="ID", help="suite id (rigidspin reference list)")
    s.add_argument("--case", metavar="CASE", help="a case an exact solution applies to (a TOML file or an example "
                   "name)")
    s.add_argument("--plot", metavar="FILE.png", help="draw the errors against time on log axes")
    s.add_argument("--format", choices=("table", "json"), default="table")
    s.add_argument("--epoch", metavar="ISO", default=None,
                   help="AEM: calendar time of t = 0 (default: the file's rigidspin_epoch, else 2000-01-01T12:00:00)")
    s.add_argument("--quaternion-tol", type=float, default=None,
                   help="refuse a file whose quaternion norm is off 1 by more than this (default 0.5: a drift "
                        "below it is reported as a figure and the attitude scored on the normalised quaternion)")
    s.set_defaults(func=_cmd_score)
