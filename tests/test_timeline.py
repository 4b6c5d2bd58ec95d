"""Timelines ([[segment]]): validation, one segment = today's solve, and random timelines against a tight
segment-by-segment DOP853 integration of the full equations (rigidspin.timeline.numerical_timeline).

Tolerances: every part within its accumulated error figure (omega rad/s, attitude rad, velocity m/s) plus
the reference's own error (DOP853 at rtol 1e-13: 1e-12 of the part's scale per revolution, measured against
the exact segments); timelines of exact segments within 1e-12 rad + 1e-13 rad per revolution of attitude.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import rigidspin
from rigidspin.case import Case, CaseError, Segment, load_case
from rigidspin.rotations import rotation_angle_between
from rigidspin.timeline import numerical_timeline

solve_mod = importlib.import_module("rigidspin.solve")

GALILEO = dict(inertia=[2985.0, 2729.0, 4183.0], mass=2000.0, omega0=[0.0, 0.0, 0.33])
SPINUP = Segment(duration=222.0, torque_body=[-1.253, -1.494, 13.5], name="spin-up")
COAST = Segment(duration=100.0, name="coast")


def _toml(tmp_path, body: str):
    p = tmp_path / "c.toml"
    p.write_text(body)
    return p


BASE = """[body]
inertia = [2985.0, 2729.0, 4183.0]
mass = 2000.0
[initial]
omega = [0.0, 0.0, 0.33]
[time]
stop = 100.0
num = 11
"""


@pytest.mark.parametrize("segments, message", [
    ("[[segment]]\nduration = 0.0\n", "segment[1].duration: must be > 0 (s) (got 0.0)"),
    ("[[segment]]\nduration = 50.0\n[[segment]]\nduration = -5.0\n", "segment[2].duration: must be > 0 (s)"),
    ("[[segment]]\nduration = 100.0\nmethod = 'fast'\n", "segment[1].method: must be one of auto, exact"),
    ("[[segment]]\nduration = 100.0\nmass = 0.0\n", "segment[1].mass: must be > 0 (kg)"),
    ("[[segment]]\nduration = 100.0\nthrust = 1.0\n", "segment[1].thrust: unknown key"),
    ("[[segment]]\nduration = 40.0\n", "time: the last output time 100 s is past the timeline's end (40 s"),
    ("segment = []\n", "segment: an empty segment list"),
    ("[[segment]]\n", "segment[1].duration: is required"),
    ("[torque]\nbody = [0.0, 0.0, 1.0]\n[[segment]]\nduration = 100.0\n", "torque: a timeline gives its loads per "
                                                                        "segment"),
    ("[[segment]]\nduration = 100.0\n[segment.torque]\nbody = [1.0, 2.0]\n", "segment[1].torque.body: must have "
                                                                            "shape 3"),
])
def test_bad_timelines_are_refused_naming_the_segment(tmp_path, segments, message):
    text = segments + BASE if segments.startswith("segment =") else BASE + segments  # a bare key goes first
    with pytest.raises(CaseError) as exc:
        load_case(_toml(tmp_path, text))
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_a_force_needs_a_mass_somewhere(tmp_path):
    body = BASE.replace("mass = 2000.0\n", "") + "[[segment]]\nduration = 100.0\n[segment.force]\nbody = [0, 0, 1.0]\n"
    with pytest.raises(CaseError, match=r"segment\[1\]\.mass: a segment with a \[segment.force\] needs a mass"):
        load_case(_toml(tmp_path, body))
    # a mass stated by an earlier segment carries on
    ok = load_case(_toml(tmp_path, BASE.replace("mass = 2000.0\n", "") + "[[segment]]\nduration = 50.0\nmass = 900.0\n"
                         "[[segment]]\nduration = 50.0\n[segment.force]\nbody = [0, 0, 1.0]\n"))
    assert ok.segment_mass(1) == 900.0


def test_cli_refuses_in_one_line(tmp_path, capsys):
    from rigidspin.cli import main

    assert main(["solve", str(_toml(tmp_path, BASE + "[[segment]]\nduration = -1.0\n"))]) == 2
    err = capsys.readouterr().err
    assert err.startswith("rigidspin: error: segment[1].duration: must be > 0") and err.count("\n") == 1


@pytest.mark.parametrize("name, method", [("galileo-spinup", "zero-order"), ("romano-theorem2", "exact"),
                                          ("tumbling-asteroid", "exact"), ("romano-sphere", "auto")])
def test_one_segment_is_todays_solve_bit_for_bit(name, method):
    case = rigidspin.example(name)
    seg = Segment(duration=float(case.t[-1]), torque_body=case.torque_body, torque_rotating=case.torque_rotating,
                  force_body=case.force_body)
    tl = case.replace(torque_body=None, torque_rotating=None, force_body=None, segments=[seg])
    a, b = rigidspin.solve(case, method), rigidspin.solve(tl, method)
    for key in ("omega", "R_NB", "velocity", "euler312"):
        x, y = getattr(a, key), getattr(b, key)
        assert (x is None and y is None) or x.tobytes() == y.tobytes(), key
    assert a.solution == b.solution and b.extra["segments"][0]["solution"] == a.solution


def test_boundaries_as_output_times_and_the_segment_record(tmp_path):
    body = BASE.replace("stop = 100.0\nnum = 11\n", "stop = 100.0\nnum = 3\nsegment_boundaries = true\n")
    case = load_case(_toml(tmp_path, body + "[[segment]]\nduration = 37.5\n[segment.torque]\nbody = [0, 0, 2.0]\n"
                                            "[[segment]]\nduration = 62.5\nname = 'coast'\n"))
    assert case.t.tolist() == [0.0, 37.5, 50.0, 100.0]
    tr = rigidspin.solve(case)
    assert [s["name"] for s in tr.extra["segments"]] == ["", "coast"]
    assert [s["start"] for s in tr.extra["segments"]] == [0.0, 37.5]
    # the written case file of a timeline reads back as the same timeline
    again = Case.from_dict(case.to_dict())
    assert [s.duration for s in again.segments] == [37.5, 62.5] and again.segments[1].name == "coast"


def _check_against_reference(case, tr, ref_rtol=1e-13):
    ref = numerical_timeline(case, ref_rtol)
    d = tr.difference(ref)
    wmax = float(np.max(np.linalg.norm(ref.omega, axis=1)))
    revs = wmax * float(case.t[-1]) / (2 * np.pi)
    # the reference's own error: 1e-12 of each part's scale per revolution (DOP853 at 1e-13, measured)
    slack = {"omega": 1e-12 * wmax * (1 + revs), "attitude": 1e-12 * (1 + revs)}
    if d.velocity is not None:
        slack["velocity"] = 1e-12 * (1 + revs) * float(np.max(np.linalg.norm(ref.velocity, axis=1)) + 1.0)
    for part, slk in slack.items():
        err = getattr(d, part)
        fig = tr.error_bound[part]
        assert np.all(np.isfinite(fig)), part
        bad = err > fig + slk
        assert not np.any(bad), (part, float(err[bad].max()), float(fig[bad].max()), slk)
    return d, revs


def _random_timeline(rng, family: str, n_seg: int) -> Case:
    """A random timeline of one body family, 2-6 segments of every kind (coast, spin-up, spin-down, transverse
    torque, burn), up to about 100 revolutions (6 segments of up to 120 s at up to about 1 rad/s)."""
    if family == "sphere":
        I = np.full(3, rng.uniform(50.0, 500.0))
    elif family == "axisymmetric":
        It = rng.uniform(100.0, 300.0)
        I = np.array([It, It, It * rng.uniform(0.5, 1.8)])
    else:
        I12 = rng.uniform(2000.0, 3000.0, 2)
        I = np.r_[I12, min(I12.max() * rng.uniform(1.05, 1.5), 0.98 * I12.sum())]  # spin about the major axis
    w0 = np.r_[rng.normal(0.0, 0.01, 2), rng.uniform(0.2, 1.0)]
    segs = []
    for _ in range(n_seg):
        kind = rng.choice(["coast", "axial", "transverse", "burn"])
        d = rng.uniform(5.0, 120.0)  # up to about 100 revolutions over a timeline
        if kind == "coast":
            segs.append(Segment(duration=d, name="coast"))
        elif kind == "axial":
            Mz = rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 2.0) * I[2] * 1e-3
            M = np.r_[rng.normal(0.0, 1e-3 * I[2], 2) if family == "asymmetric" else (0.0, 0.0), Mz]
            segs.append(Segment(duration=d, torque_body=M, name="axial"))
        elif kind == "transverse":
            segs.append(Segment(duration=d, torque_body=np.r_[rng.normal(0.0, 2e-4 * I[2], 2), 0.0],
                                name="transverse"))
        else:
            segs.append(Segment(duration=d, torque_body=np.r_[rng.normal(0.0, 1e-4 * I[2], 2), 0.0],
                                force_body=np.r_[rng.normal(0.0, 5.0, 2), rng.uniform(50.0, 200.0)], name="burn"))
    T = sum(s.duration for s in segs)
    return Case(inertia=I, omega0=w0, t=np.linspace(0.0, T, 97), segments=segs, mass=rng.uniform(500.0, 2000.0),
                rtol=1e-6, name=f"random-{family}")


@pytest.mark.parametrize("family, seed", [("sphere", 1), ("axisymmetric", 2), ("asymmetric", 3)])
def test_random_timelines_within_their_accumulated_error(family, seed):
    """A fast representative of the sweep: three timelines, one per family, 4 segments each."""
    rng = np.random.default_rng(seed)
    case = _random_timeline(rng, family, 4)
    tr = rigidspin.solve(case)
    _check_against_reference(case, tr)


@pytest.mark.slow
def test_sweep_random_timelines():
    """500 random timelines (2-6 segments, every family and kind): each within its accumulated error figure, or
    refused with a message."""
    rng = np.random.default_rng(20261223)
    refused, revs = 0, []
    for i in range(500):
        family = ("sphere", "axisymmetric", "asymmetric")[i % 3]
        case = _random_timeline(rng, family, int(rng.integers(2, 7)))
        try:
            tr = rigidspin.solve(case)
        except CaseError:
            refused += 1
            continue
        revs.append(_check_against_reference(case, tr)[1])
    assert refused <= 25 and max(revs) > 80  # the sweep reaches about 100 revolutions


def test_exact_timeline_stays_at_round_off():
    """Coasts and Romano phases of an axisymmetric body (every segment exact): within 1e-12 rad plus 1e-13 rad
    per revolution of the tight integration, whose own error that is."""
    I = [120.0, 120.0, 200.0]
    segs = [Segment(duration=25.0, torque_body=[0.05, -0.03, 0.0]),  # Theorem 4 (omega_3 = 0 exactly)
            Segment(duration=20.0),  # torque-free (Theorem 5)
            Segment(duration=30.0, torque_body=[0.0, 0.0, 4.0]),  # Theorem 2: spin-up
            Segment(duration=40.0),  # coast
            Segment(duration=30.0, torque_body=[0.0, 0.0, -3.0])]  # Theorem 2: despin
    case = Case(inertia=I, omega0=[0.02, -0.01, 0.0], t=np.linspace(0.0, 145.0, 301), segments=segs)
    tr = rigidspin.solve(case)
    assert tr.exact and [s["solution"] for s in tr.extra["segments"]] == [
        "romano2008.theorem4", "romano2008.theorem5", "romano2008.theorem2", "romano2008.theorem5",
        "romano2008.theorem2"]
    d, revs = _check_against_reference(case, tr)
    assert d.attitude.max() <= 1e-12 + 1e-13 * revs
    assert tr.error_bound["attitude"].max() <= 1e-12 * (1 + revs)


def test_verify_of_a_timeline():
    case = Case(**GALILEO, t=np.linspace(0.0, 322.0, 50), segments=[SPINUP, COAST], rtol=1e-3)
    tr = rigidspin.solve(case, verify=True)
    v = tr.extra["verify"]
    assert v["attitude"] <= tr.error_bound["attitude"].max() and "segment by segment" in v["reference"]


def test_disperse_timelines_per_segment_fields(tmp_path):
    """solve_batch / disperse over a timeline: segment fields by name (segment<k>.torque|force|duration|mass), each
    sample solved segment by segment, equal to rigidspin.solve of that sample's timeline; the dispersion file's
    [vary.segment<k>] tables; a dispersed duration moves the output times with their segment."""
    from rigidspin.batch import solve_batch, solve_dispersion
    from rigidspin.cli import main

    case = rigidspin.example("split-burn-plan").replace(t=[0.0, 30.0, 60.001])
    rng = np.random.default_rng(4)
    K = 4
    torque = np.asarray(case.segments[0].torque_body) + 0.1 * rng.normal(size=(K, 3))
    dur = 30.0 + rng.uniform(-1.0, 1.0, K)
    b = solve_batch(case, segments={"segment1.torque": torque, "segment3.duration": dur})
    assert b.ok.all() and b.method == "timeline" and b.velocity.shape == (K, 3, 3)
    for k in range(K):
        segs = list(case.segments)
        segs[0] = Segment(duration=30.0, torque_body=torque[k], force_body=segs[0].force_body, name="burn 1")
        segs[2] = Segment(duration=float(dur[k]), torque_body=segs[2].torque_body, force_body=segs[2].force_body,
                          name="burn 2")
        t_k = np.interp(case.t, case.boundaries, np.concatenate([[0.0], np.cumsum([s.duration for s in segs])]))
        tr = rigidspin.solve(case.replace(segments=segs, t=t_k))  # the times moved with their segments
        assert np.array_equal(tr.velocity, b.velocity[k]) and np.array_equal(tr.R_NB, b.R_NB[k])
    cols = b.columns()
    assert np.all(np.abs(cols["delta_v"] - 400.0 * (30.0 + dur) / 2000.0) < 1e-3)
    # bad field names say what is allowed
    with pytest.raises(CaseError, match=r"solve_batch.segment9.torque: the timeline has segments 1 to 3"):
        solve_batch(case, segments={"segment9.torque": torque})
    with pytest.raises(CaseError, match=r"segment<k>.torque\|force\|duration\|mass"):
        solve_batch(case, segments={"segment1.spin": torque})
    # the dispersion file's nested tables, through the CLI
    spec = tmp_path / "d.toml"
    spec.write_text("samples = 6\nseed = 2\n[vary.segment1]\ntorque = { sigma = [0.1, 0.1, 0.0] }\n"
                    "[vary.segment3]\nduration = { half_width = 1.0 }\n")
    cf = tmp_path / "c.toml"
    cf.write_text(case.to_toml())
    out = tmp_path / "mc.csv"
    assert main(["disperse", str(cf), "--dispersion", str(spec), "-o", str(out), "--quiet"]) == 0
    text = out.read_text()
    assert "segment1.torque_1" in text and "segment3.duration" in text
    d = solve_dispersion(case, {"segment1": {"torque": {"sigma": [0.1, 0.1, 0.0]}},
                                "segment3": {"duration": {"half_width": 1.0}}}, 6, 2)
    assert d.ok.all() and np.all(np.abs(d.params["segment3.duration"] - 30.0) <= 1.0)


def test_timeline_final_states_chain_the_vectorised_kernels(monkeypatch):
    """disperse --final of a timeline runs each segment's vectorised kernel over the samples and composes
    (R_{j+1} = R_j Phi_j, v_{j+1} = v_j + R_j dv_j): the same final states as the sample-by-sample path, to
    round-off, for exact segments and for Beck & Longuski's burns with a coast between."""
    from rigidspin import batch as B
    from rigidspin.batch import solve_dispersion

    segs = [Segment(duration=60.0, torque_body=[0.05, -0.03, 0.0]), Segment(duration=200.0),
            Segment(duration=150.0, torque_body=[0.0, 0.0, 2.0]), Segment(duration=350.0)]
    exact = Case(inertia=[120.0, 120.0, 200.0], omega0=[0.02, -0.01, 0.0], t=[760.0], segments=segs)
    burns = rigidspin.example("split-burn-plan").replace(t=[60.001])
    spin = {"omega0": {"sigma": [1e-3, 1e-3, 0.0]}, "segment3": {"torque": {"sigma": [0, 0, 0.1]}}}
    for case, spec in ((exact, spin),
                       (burns, {"segment1.torque": {"sigma": [0.1, 0.1, 0.0]}, "inertia": {"sigma": [5.0, 5.0, 5.0]}})):
        used = []
        real = B._timeline_chained
        monkeypatch.setattr(B, "_timeline_chained", lambda *a: used.append(1) or real(*a))
        a = solve_dispersion(case, spec, 12, 3)
        monkeypatch.setattr(B, "_timeline_chained", lambda *a: None)
        b = solve_dispersion(case, spec, 12, 3)
        assert used and a.ok.all() and b.ok.all()
        assert rotation_angle_between(a.R_NB[:, 0], b.R_NB[:, 0]).max() <= 1e-13
        assert np.abs(a.omega - b.omega).max() <= 1e-14 * np.abs(b.omega).max()
        if b.velocity is not None:
            assert np.abs(a.velocity - b.velocity).max() <= 1e-13 * np.abs(b.velocity).max()
