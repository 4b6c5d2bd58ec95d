"""Closed forms against numerical integration, at matched accuracy. Run: ``make bench``.

Each analytic method is timed, its error against the full equations (the package's DOP853
reference at rtol 1e-13) is measured in the same run, and each integrator (a plain
``scipy.integrate.solve_ivp(method="DOP853")`` of the full equations as a user writes it,
``_plain_ivp.py``, and Basilisk's RK4 when ``bsk`` is installed: ``pip install -e ".[bench]"``)
is tuned to the loosest setting that reaches the same accuracy; then both are
timed. Ratios are reported, since the machine is noisy. Results are printed
and written to ``benchmarks/results.md``.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

# engine "auto" as a process that has done enough work (the compiled kernels; a one-off solve takes the numpy
# path, timed separately in docs/speed.md): the timings are of the kernels, not of the engine rule's detour
os.environ.setdefault("RIGIDSPIN_ENGINE", "numba")

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _basilisk  # noqa: E402
import _floor  # noqa: E402
import _plain_ivp  # noqa: E402
from _timing import best_time, interleaved  # noqa: E402

import rigidspin  # noqa: E402
from rigidspin.analytic import torque_free  # noqa: E402
from rigidspin.batch import solve_batch  # noqa: E402
from rigidspin.rotations import rotation_angle_between  # noqa: E402
from rigidspin.solve import numerical_reference  # noqa: E402

LINES: list[str] = []


def say(s: str = "") -> None:
    print(s, flush=True)
    LINES.append(s)


def peak_mib(fn) -> float:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


# VmHWM (this process's own resident high-water mark) rather than getrusage's
# ru_maxrss, which on Linux keeps the parent's peak across fork and exec.
_RSS_CHILD = r"""
import sys


def hwm_kib():
    with open("/proc/self/status") as f:
        return next(int(x.split()[1]) for x in f if x.startswith("VmHWM:"))


sys.path.insert(0, {here!r})
import numpy as np
import _basilisk
import _plain_ivp
import rigidspin
from rigidspin.solve import numerical_reference
if _basilisk.available():
    import Basilisk.simulation.spacecraft, Basilisk.simulation.extForceTorque  # noqa: F401
case = rigidspin.example({name!r}).replace(t=np.array({times!r}))
rigidspin.solve(case.replace(t=case.t[:2]), {method!r})  # lazy imports and small caches, not the work
base = hwm_kib()
{work}
print((hwm_kib() - base) / 1024)
"""


def rss_mib(case, method: str, work: str) -> float | None:
    """Rise of the peak resident set (MiB) while a fresh process runs ``work`` on ``case`` (an example).

    Counts what tracemalloc does not see (Basilisk's C++ state, scipy's
    work arrays); the baseline is the same process after its imports and a
    two-point warm-up solve. Coarse (pages the process already holds are
    reused, so small work can show 0); None where /proc is missing.
    """
    code = _RSS_CHILD.format(here=str(HERE), name=case.name, times=case.t.tolist(), method=method, work=work)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    try:
        return float(res.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        return None


def errors(tr, ref) -> dict[str, float]:
    return tr.difference(ref).max()


def meets(err: dict[str, float], target: dict[str, float]) -> bool:
    return all(err[k] <= target[k] for k in target)


def tune_dop853(case, target, ref):
    """Loosest rtol of the plain solve_ivp DOP853 (``_plain_ivp``) whose errors against ``ref`` meet ``target``."""
    for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        err = _plain_ivp.errors(_plain_ivp.dop853(case, rtol), ref)
        if meets(err, target):
            return rtol, err, True
    return 1e-13, err, False


def tune_basilisk(case, target, ref_at):
    """Largest Basilisk RK4 step meeting ``target`` at its sample times; returns (dt, err, seconds)."""
    for dt in (2.0, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001):
        t0 = time.perf_counter()
        t, w, R, v = _basilisk.run(case, dt, sample_every=max(dt, case.t[-1] / 200))
        el = time.perf_counter() - t0
        ref = ref_at(t)
        err = {"omega": float(np.max(np.linalg.norm(w - ref.omega, axis=1))),
               "attitude": float(np.max(rotation_angle_between(R, ref.R_NB)))}
        if ref.velocity is not None:
            err["velocity"] = float(np.max(np.linalg.norm(v - ref.velocity, axis=1)))
        if meets(err, target):
            return dt, err, el
        if el > 30:
            break
    return None, err, el


def basilisk_run(case, dt):
    """The timed Basilisk run: RK4 at ``dt``, recording at the case's own output spacing (the tuning runs record
    every max(dt, T/200) s, fewer samples: 10-20 % cheaper, so their time is not the one reported)."""
    return lambda: _basilisk.run(case, dt, sample_every=case.t[-1] / len(case.t))


def fmt_err(e: dict[str, float]) -> str:
    s = f"omega {e['omega']:.1e} rad/s, attitude {e['attitude']:.1e} rad"
    if "velocity" in e:
        s += f", velocity {e['velocity']:.1e} m/s"
    return s


def matched(name: str, case, method: str, floor: dict[str, float]) -> dict[str, float]:
    """Time ``method`` and the integrators tuned to its accuracy; returns the seconds of each.

    The accuracy target is the analytic method's own error against DOP853 at
    rtol 1e-13 (raised to ``floor``). For an exact method the integrators'
    errors are then measured against the exact solution itself.
    """
    say(f"\n### {name}\n")
    ref = numerical_reference(case, rtol=1e-13)
    tr = rigidspin.solve(case, method)
    err = errors(tr, ref)
    if tr.exact:
        ref = tr
    target = {k: max(v, floor.get(k, 0.0)) for k, v in err.items()}
    rtol, e_d, ok = tune_dop853(case, target, ref)
    fns = {"analytic": lambda: rigidspin.solve(case, method), "DOP853": lambda: _plain_ivp.dop853(case, rtol)}
    dt = None
    if _basilisk.available():
        def ref_at(t):
            c = case.replace(t=t)
            return rigidspin.solve(c, method) if tr.exact else numerical_reference(c, rtol=1e-13)

        dt, e_b, t_b = tune_basilisk(case, target, ref_at)
        if dt is not None:
            fns["Basilisk RK4"] = basilisk_run(case, dt)
    # the peers tuned: every row timed in the same rounds (interleaved), 5 rounds of each one's 0.2 s window
    times = interleaved(fns)
    t_an, t_d = times["analytic"], times["DOP853"]
    say(f"analytic `{method}` ({tr.solution}): {t_an * 1e3:.3f} ms for {len(case.t)} output times; "
        f"error vs full equations: {fmt_err(err)}")
    how = "loosest meeting that accuracy" if ok else "tightest tried; does not quite meet it"
    say(f"plain scipy solve_ivp DOP853 (benchmarks/_plain_ivp.py) at rtol {rtol:g} ({how}): {t_d * 1e3:.2f} ms; "
        f"error {fmt_err(e_d)}")
    rows = [("analytic", t_an, 1.0), ("DOP853", t_d, t_d / t_an)]
    if not _basilisk.available():
        say("Basilisk: not installed (pip install -e '.[bench]')")
    elif dt is None:
        say(f"Basilisk RK4: no step met the accuracy; the last tried took {t_b:.1f} s with error "
            f"{fmt_err(e_b)} (so its ratio is > {t_b / t_an:.0f}x)")
    else:
        t_b = times["Basilisk RK4"]
        say(f"Basilisk RK4 at dt = {dt:g} s (largest meeting that accuracy): {t_b * 1e3:.2f} ms; "
            f"error {fmt_err(e_b)}")
        rows.append(("Basilisk RK4", t_b, t_b / t_an))
    mem = {"analytic": peak_mib(lambda: rigidspin.solve(case, method)),
           "DOP853": peak_mib(lambda: _plain_ivp.dop853(case, rtol))}
    works = {"analytic": f"rigidspin.solve(case, {method!r})",
             "DOP853": f"_plain_ivp.dop853(case, {rtol!r})"}
    if len(rows) > 2:
        works["Basilisk RK4"] = f"_basilisk.run(case, {dt!r}, sample_every=case.t[-1] / {len(case.t)})"
    rss = {k: rss_mib(case, method, w) for k, w in works.items()}
    say("\n| method | time | ratio to analytic | peak Python memory (tracemalloc) | peak RSS rise |\n"
        "|---|---|---|---|---|")
    for k, t, r in rows:
        py = f"{mem[k]:.2f} MiB" if k in mem else "(C++, not seen)"
        rs = f"{rss[k]:.1f} MiB" if rss.get(k) is not None else "n/a"
        say(f"| {k} | {t * 1e3:.3f} ms | {r:.1f}x | {py} | {rs} |")
    return {label: seconds for label, seconds, _ in rows}


def floor(galileo: dict[str, float], n_times: int) -> None:
    """Issue 7's Galileo goals as a budget per output time, against a compiled floor (``_floor.py``)."""
    say("\n### Galileo goals against a compiled floor (lower bound, see benchmarks/_floor.py)\n")
    fr = _floor.fresnel_ns()
    j0 = _floor.j0_ns()
    parts = f"{_floor.N_FRESNEL} x scipy `fresnel` {fr:.0f} ns"
    total = _floor.N_FRESNEL * fr
    if j0 is None:
        parts += "; J_0 not timed (numba not installed: pip install -e '.[bench]')"
    else:
        parts += (f" + {_floor.N_J0} x compiled 16-point J_0 {j0[0]:.0f} ns "
                  f"(relative difference from j0_array {j0[1]:.0e})")
        total += _floor.N_J0 * j0[0]
    say(f"floor per output time: {parts} = {total:.0f} ns (Eq. 84's integrals, N, the estimate left out)")
    say("\n| goal | budget per output time | floor / budget |\n|---|---|---|")
    goals = [("DOP853", 100.0, galileo.get("DOP853")), ("Basilisk RK4", 20.0, galileo.get("Basilisk RK4"))]
    for name, factor, t in goals:
        if t is not None:
            budget = t / factor / n_times * 1e9
            say(f"| >= {factor:.0f}x {name} ({t * 1e3:.1f} ms) | {budget:.0f} ns | {total / budget:.1f} |")
    # a batch case evaluates at tau0 and at the final tau: two points
    say(f"| <= 2 us per batch case (2 points each) | 1000 ns | {2 * total / 1000:.1f} |")


def horizon() -> None:
    """One evaluation at t = 1e2 .. 1e8 s: closed forms stay flat (or say where they are refused); integration
    grows with t."""
    say("\n### Cost against horizon (one evaluation at t)\n")
    cases = [("Romano Theorem 3 (constant spin)", "romano-theorem3", "exact"),
             ("Romano Theorem 2 (spin-up)", "romano-theorem2", "exact"),
             ("Romano sphere", "romano-sphere", "exact"),
             ("Galileo zero-order", "galileo-spinup", "zero-order"),
             ("Euler-Poinsot (tumbling asteroid-like)", "tumbling-asteroid", "exact")]
    times = (1e1, 1e2, 1e3, 1e4, 1e6, 1e8)  # issue 23's range is 1e2..1e8; 1e1 shows the zero order's series range
    say("| case | " + " | ".join(f"t = {T:.0e} s" for T in times) + " | max/min |\n|---|"
        + "---|" * len(times) + "---|")
    for label, name, method in cases:
        base = rigidspin.example(name)
        fns, cells = {}, {}
        for T in times:
            c = base.replace(t=[T])
            try:
                rigidspin.solve(c, method)
            except Exception as exc:  # a refusal is reported as such, with its reason
                cells[T] = f"refused ({str(exc).splitlines()[0][:60]})"
                continue
            fns[T] = lambda c=c: rigidspin.solve(c, method)
        got = interleaved(fns, rounds=3)  # the horizons of one case in the same rounds
        ts = list(got.values())
        cells.update({T: f"{v * 1e6:.0f} us" for T, v in got.items()})
        cells = [cells[T] for T in times]
        say(f"| {label} | " + " | ".join(cells) + f" | {max(ts) / min(ts):.2f} |")
    base = rigidspin.example("romano-theorem3")
    row = []
    for T in (1e1, 1e2, 1e3, 1e4):
        c = base.replace(t=[T])
        row.append(best_time(lambda c=c: _plain_ivp.dop853(c, 1e-10), repeat=1, min_time=0.0))
    say(f"| plain DOP853 rtol 1e-10, Theorem 3 case | {row[0] * 1e3:.1f} ms | {row[1] * 1e3:.1f} ms | "
        f"{row[2] * 1e3:.0f} ms | {row[3] * 1e3:.0f} ms | not run | not run | |")


def per_time() -> None:
    """Cost per output time at N = 1e5 (issue 23: <= 3 us for the Galileo zero order with its error estimates,
    <= 2 us for the sphere and Theorems 3 and 4): one solve of 1e5 times over each shipped example's horizon,
    less the solve at one time (its fixed cost), over the times."""
    say("\n### Cost per output time, N = 1e5 (each shipped example's horizon)\n")
    say("| case | solve of 1e5 times | of 1 time | per output time |\n|---|---|---|---|")
    rows = (("romano-sphere", "exact"), ("romano-theorem2", "exact"), ("romano-theorem3", "exact"),
            ("romano-theorem4", "exact"), ("romano-theorem5", "exact"), ("tumbling-asteroid", "exact"),
            ("galileo-spinup", "zero-order"))
    big = {name: rigidspin.example(name).replace(t=np.linspace(0.0, rigidspin.example(name).t[-1], 100_000))
           for name, _m in rows}
    one = {name: rigidspin.example(name).replace(t=rigidspin.example(name).t[-1:]) for name, _m in rows}
    # every case's one-time solve (the fixed cost) in the same rounds: a burst of load then costs each case one of
    # its five windows, not all of them
    t_one = interleaved({name: (lambda c=one[name], m=method: rigidspin.solve(c, m)) for name, method in rows})
    for name, method in rows:
        t_big = best_time(lambda c=big[name], m=method: rigidspin.solve(c, m), repeat=3)
        say(f"| {name} ({method}) | {t_big * 1e3:.1f} ms | {t_one[name] * 1e3:.2f} ms | "
            f"{(t_big - t_one[name]) / 1e5 * 1e6:.2f} us |")


def _revolutions(tr) -> float:
    """Turns of the body over a result: the integral of |omega| (trapezoid over its output times) / 2 pi."""
    w = np.linalg.norm(tr.omega, axis=1)
    return float(np.sum((w[1:] + w[:-1]) / 2 * np.diff(tr.t))) / (2 * np.pi)


def _hundred_revolutions(case, n: int = 1000):
    """The case over 100 revolutions (within 1 %), ``n`` output times: the horizon by bisection (the turns grow
    with it, faster than linearly under a spin-up torque)."""
    w0 = float(np.linalg.norm(case.omega0)) or 1.0
    lo, hi = 0.0, 100 * 2 * np.pi / w0
    while _revolutions(rigidspin.solve(case.replace(t=np.linspace(0.0, hi, n)), "exact")) < 100:
        lo, hi = hi, 2 * hi
    for _ in range(40):
        mid = (lo + hi) / 2
        r = _revolutions(rigidspin.solve(case.replace(t=np.linspace(0.0, mid, n)), "exact"))
        if abs(r - 100) < 1:
            return case.replace(t=np.linspace(0.0, mid, n))
        lo, hi = (mid, hi) if r < 100 else (lo, mid)
    return case.replace(t=np.linspace(0.0, (lo + hi) / 2, n))


def exact_table() -> None:
    """Issue 23's goals for every exact solution: 1,000 times over 100 revolutions against the plain DOP853 at
    rtol 1e-13 (>= 300x), and each shipped example as it ships against the plain DOP853 at the loosest rtol that
    meets 1e-10 rad and 1e-12 relative in omega (>= 30x)."""
    say("\n### Every exact solution: 100 revolutions, and each shipped example as it ships\n")
    say("| case | solution | output times | revolutions | rigidspin | plain DOP853 (rtol) | its error vs exact | "
        "ratio |\n|---|---|---|---|---|---|---|---|")
    rows = [(f"{n} over 100 revolutions", _hundred_revolutions(rigidspin.example(n)), "fixed")
            for n in ("romano-sphere", "romano-theorem3", "romano-theorem4", "romano-theorem5")]
    rows += [(f"{n} as shipped", rigidspin.example(n), "tuned")
             for n in ("romano-sphere", "romano-theorem2", "romano-theorem3", "romano-theorem4", "romano-theorem5",
                       "tumbling-asteroid", "dzhanibekov-flip")]
    for label, case, how in rows:
        tr = rigidspin.solve(case, "exact")
        w = float(np.max(np.linalg.norm(tr.omega, axis=1)))
        revs = _revolutions(tr)
        if how == "fixed":
            rtol, met = 1e-13, True
            err = _plain_ivp.errors(_plain_ivp.dop853(case, rtol), tr)
        else:
            rtol, err, met = tune_dop853(case, {"attitude": 1e-10, "omega": 1e-12 * w}, tr)
        times = interleaved({"dop853": lambda: _plain_ivp.dop853(case, rtol),
                             "analytic": lambda: rigidspin.solve(case, "exact")}, rounds=3)
        t_d, t_a = times["dop853"], times["analytic"]
        say(f"| {label} | {tr.solution} | {case.t.size} | {revs:.0f} | {t_a * 1e3:.2f} ms | {t_d * 1e3:.1f} ms "
            f"({rtol:g}{'' if met else ', tightest tried'}) | {err['attitude']:.1e} rad, "
            f"{err['omega'] / w:.1e} rel | {t_d / t_a:.0f}x |")


def timeline() -> None:
    """A 4-segment timeline of exact phases (Romano Theorems 4, 5, 2, 5), 1,000 output times over about 100
    revolutions, against a plain DOP853 of the same timeline, segment by segment (issue 24: >= 100x)."""
    from rigidspin.case import Segment
    from rigidspin.timeline import _times_of

    say("\n### Timeline: four exact segments (Theorems 4, 5, 2, 5), 1,000 output times over about 100 revolutions\n")
    segs = [Segment(duration=60.0, torque_body=[0.05, -0.03, 0.0]), Segment(duration=200.0),
            Segment(duration=150.0, torque_body=[0.0, 0.0, 2.0]), Segment(duration=350.0)]
    case = rigidspin.Case(inertia=[120.0, 120.0, 200.0], omega0=[0.02, -0.01, 0.0], t=np.linspace(0.0, 760.0, 1000),
                          segments=segs, name="timeline-benchmark")
    tr = rigidspin.solve(case)
    revs = float(np.trapezoid(np.linalg.norm(tr.omega, axis=1), tr.t)) / (2 * np.pi)

    def plain(rtol):
        b, idx = case.boundaries, _times_of(case)
        wk, Rk = case.omega0, case.R0
        W, R = np.empty((case.t.size, 3)), np.empty((case.t.size, 3, 3))
        for k, sg in enumerate(segs):
            tl = case.t[idx[k]] - b[k]
            d = b[k + 1] - b[k]
            tl = tl if tl.size and tl[-1] >= d else np.append(tl, d)
            ww, RR, _ = _plain_ivp.dop853(rigidspin.Case(inertia=case.inertia, omega0=wk, R0=Rk, t=tl,
                                                         torque_body=sg.torque_body), rtol)
            m = idx[k].size
            W[idx[k]], R[idx[k]] = ww[:m], RR[:m]
            wk, Rk = ww[-1], RR[-1]
        return W, R

    W, R = plain(1e-13)
    e_d = float(np.max(rotation_angle_between(R, tr.R_NB)))
    times = interleaved({"analytic": lambda: rigidspin.solve(case), "dop853": lambda: plain(1e-13)}, rounds=4)
    t_an, t_d = times["analytic"], times["dop853"]
    say(f"rigidspin ({tr.solution}, {revs:.0f} revolutions, accumulated attitude figure "
        f"{tr.error_bound['attitude'].max():.1e} rad): {t_an * 1e3:.2f} ms; plain solve_ivp DOP853 at rtol 1e-13, "
        f"segment by segment: {t_d * 1e3:.0f} ms (its attitude {e_d:.1e} rad from the closed forms): "
        f"{t_d / t_an:.0f}x")
    # dispersed: final states of K timelines (the segments' kernels chained) against K single-phase final states
    from rigidspin.batch import solve_dispersion

    K = 100_000
    spec = {"omega0": {"sigma": [1e-3, 1e-3, 0.0]}, "segment3": {"torque": {"sigma": [0.0, 0.0, 0.1]}}}
    fin = case.replace(t=[760.0])
    single = rigidspin.Case(inertia=case.inertia, omega0=[0.02, -0.01, 0.3], t=[150.0], torque_body=[0.0, 0.0, 2.0])
    spec1 = {"omega0": {"sigma": [1e-3, 1e-3, 0.0]}, "torque": {"sigma": [0.0, 0.0, 0.1]}}
    solve_dispersion(fin, spec, 200, 1)
    solve_dispersion(single, spec1, 200, 1)  # warm-ups
    t0 = time.perf_counter()
    b = solve_dispersion(fin, spec, K, 1)
    t_tl = time.perf_counter() - t0
    t0 = time.perf_counter()
    b1 = solve_dispersion(single, spec1, K, 1)
    t_1 = time.perf_counter() - t0
    say(f"- disperse, final states, K = {K:,}: the 4-segment timeline {t_tl / K * 1e6:.1f} us per sample "
        f"({int(b.ok.sum())} ok), single-phase Theorem 2 {t_1 / K * 1e6:.1f} us per sample ({int(b1.ok.sum())} ok): "
        f"{t_tl / t_1:.1f}x")


def euler_poinsot_batch() -> None:
    """Final states of 1e5 dispersed torque-free asymmetric bodies (issue 13: <= 10 us per case)."""
    say("\n### Batch: dispersed torque-free asymmetric bodies (Euler-Poinsot), final omega and attitude\n")
    case = rigidspin.example("tumbling-asteroid")
    rng = np.random.default_rng(1)
    solve_batch(case, "exact", inertia=np.tile(case.inertia, (4, 1)), t=case.t[-1:])  # warm-up
    K = 100_000
    inertia = case.inertia * (1 + 0.01 * rng.normal(size=(K, 3)))
    omega0 = case.omega0 * (1 + 0.01 * rng.normal(size=(K, 3)))
    t = best_time(lambda: solve_batch(case, "exact", inertia=inertia, omega0=omega0, t=case.t[-1:]), repeat=3)
    b = solve_batch(case, "exact", inertia=inertia, omega0=omega0, t=case.t[-1:])
    say(f"- K = {K:,}: {t:.2f} s, {t / K * 1e6:.2f} us per case, {int(b.ok.sum())} ok ({b.solution})")


def batch() -> None:
    say("\n### Batch: dispersed Galileo-like cases, final omega, attitude and velocity\n")
    case = rigidspin.example("galileo-spinup")
    rng = np.random.default_rng(0)
    # warm-up: the compiled kernel's one-off cache load (about 0.3 s, with the `fast` extra) is not a per-case cost
    solve_batch(case, "zero-order", inertia=np.tile(case.inertia, (4, 1)), t=case.t[-1:])
    for K in (1_000, 100_000, 1_000_000):
        inertia = case.inertia * (1 + 0.01 * rng.normal(size=(K, 3)))
        torque = case.torque_body * (1 + 0.05 * rng.normal(size=(K, 3)))
        omega0 = case.omega0 + 1e-3 * rng.normal(size=(K, 3))
        # best of 5 calls at K = 1e3 (one call, ~5 ms, is as noisy as this VM: 1.2-1.7x the per-case cost at 1e5
        # in single timings), of 3 at 1e5, one at 1e6 (4-5 s)
        el = np.inf
        for _ in range(5 if K <= 1_000 else 3 if K <= 100_000 else 1):
            t0 = time.perf_counter()
            b = solve_batch(case, "zero-order", inertia=inertia, torque=torque, omega0=omega0, t=case.t[-1:])
            el = min(el, time.perf_counter() - t0)
        mem = peak_mib(lambda: solve_batch(case, "zero-order", inertia=inertia, torque=torque, omega0=omega0,
                                           t=case.t[-1:]))
        say(f"- K = {K:>9,}: {el:.3f} s (best of {5 if K <= 1_000 else 3 if K <= 100_000 else 1}), "
            f"{el / K * 1e6:.2f} us per case, {int(b.ok.sum())} ok ({b.solution}); "
            f"peak Python memory {mem:.0f} MiB ({mem * 2**20 / K:.0f} bytes per case)")
        if el > 60:
            break


def main() -> None:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    say(f"# Benchmarks ({time.strftime('%Y-%m-%d %H:%M')}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, load average {load:.2f} at the start, Python {platform.python_version()}, "
        f"numpy {np.__version__}, RIGIDSPIN_ENGINE={os.environ['RIGIDSPIN_ENGINE']})")
    g = rigidspin.example("galileo-spinup")
    g = g.replace(t=np.linspace(0, g.t[-1], 1000))
    gal = matched("Galileo spin-up, 1,000 output times (Beck & Longuski zero-order)", g, "zero-order", {})
    g30 = g.replace(t=np.linspace(0.0, 30.0, 1000))
    matched("Galileo spin-up, its first 30 s, 1,000 output times (within the step series' horizon)",
            g30, "zero-order", {})
    r2 = rigidspin.example("romano-theorem2")
    r2 = r2.replace(t=np.linspace(0, r2.t[-1], 1000))
    matched("Romano Theorem 2, 1,000 output times over 100 revolutions", r2, "exact",
            {"attitude": 1e-10, "omega": 1e-12 * float(np.max(np.abs(rigidspin.solve(r2).omega)))})
    ep = rigidspin.Case(inertia=[2.0, 3.1, 4.0], omega0=[0.4, 0.9, 0.2], t=np.linspace(0.0, 650.0, 1000),
                        name="euler-poinsot-benchmark")
    ept = matched("Euler-Poinsot (asymmetric, torque-free), 1,000 output times over about 100 revolutions", ep,
                  "exact", {"attitude": 1e-10, "omega": 1e-12})
    t_np = best_time(lambda: torque_free.euler_poinsot(ep.t, ep.inertia, ep.omega0, engine="numpy"))
    t_nb = best_time(lambda: torque_free.euler_poinsot(ep.t, ep.inertia, ep.omega0, engine="auto"))
    say(f"\nEngines of `torque_free.euler_poinsot` alone (the rest of `solve` is its checks and the 3-1-2 angles): "
        f"numpy (the tested reference) {t_np * 1e3:.2f} ms, {torque_free._engine('auto')} {t_nb * 1e3:.2f} ms; "
        f"DOP853 / numpy-engine solve {ept['DOP853'] / (ept['analytic'] - t_nb + t_np):.0f}x")
    floor(gal, len(g.t))
    exact_table()
    per_time()
    horizon()
    timeline()
    batch()
    euler_poinsot_batch()
    (HERE / "results.md").write_text("\n".join(LINES) + "\n")


if __name__ == "__main__":
    main()
