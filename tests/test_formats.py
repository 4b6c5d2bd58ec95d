"""Trajectory files (rigidspin.formats): AEM, CSV, NPZ and JSON written and read back, and bad input refused.

Round trips are checked on a suite problem's exact trajectory: times bit-exact, attitude to 1e-15 rad
(rotation angle; the quaternion <-> matrix conversion costs a few 1e-16), omega to 1e-15 relative
(AEM stores deg/s). Refusals must name the column (or keyword) and the row (or line).
"""

from __future__ import annotations

import json
from decimal import Decimal

import numpy as np
import pytest

from rigidspin import reference
from rigidspin.case import CaseError
from rigidspin.formats import (
    aem_text,
    read_trajectory,
    write_trajectory,
)
from rigidspin.formats.aem import iso_from_seconds, iso_seconds
from rigidspin.rotations import dcm_from_quaternion, rotation_angle_between

ATT_TOL = 1e-15  # rad
OMEGA_TOL = 1e-15  # relative to max |omega|

P = reference.problem("RS-THM3-PROLATE")


@pytest.fixture(scope="module")
def exact():
    return P.exact()


@pytest.mark.parametrize("fmt", ["aem", "csv", "npz", "json"])
def test_round_trip(tmp_path, exact, fmt):
    path = write_trajectory(tmp_path / f"ref.{fmt}", exact, meta=P.metadata())
    d = read_trajectory(path)
    assert np.array_equal(d.t, exact.t)
    assert rotation_angle_between(d.R_NB, exact.R_NB).max() <= ATT_TOL
    scale = np.linalg.norm(exact.omega, axis=1).max()
    assert np.abs(d.omega - exact.omega).max() / scale <= OMEGA_TOL
    if fmt != "json":
        assert d.meta["reference"] == P.id and d.meta["suite_version"] == reference.SUITE_VERSION
        acc = d.meta["accuracy"]
        assert acc["attitude_rad"] == P.accuracy_attitude


def test_long_horizon_epochs_round_trip(tmp_path):
    p = reference.problem("RS-THM5-OBLATE-LONG")
    t = np.array([0.0, 1e-9, 0.1, 1.0 / 3.0, 12345.678901234567, 7.8e6 - 1e-7, 7.8e6])
    tr = p.exact(t)
    d = read_trajectory(write_trajectory(tmp_path / "x.aem", tr))
    assert np.array_equal(d.t, t)


def test_iso_epochs():
    assert iso_seconds("2000-01-01T00:00:00") == 0
    assert iso_seconds("2000-001T12:00:00.5") == Decimal("43200.5")
    assert iso_seconds("2001-01-01T00:00:00") == 366 * 86400  # 2000 is a leap year
    s = Decimal("43200") + Decimal(repr(0.1))
    assert iso_from_seconds(s) == "2000-01-01T12:00:00.1"
    assert iso_from_seconds(Decimal(86400 * 365 + 3723)) == "2000-12-31T01:02:03"
    with pytest.raises(ValueError, match="ISO"):
        iso_seconds("2000/01/01 00:00")


def test_aem_layout(exact):
    text = aem_text(exact.t, exact.R_NB, exact.omega, P.metadata(), object_name=P.id)
    keys = dict(line.split(" = ", 1) for line in text.splitlines() if " = " in line and not line.startswith("COMMENT"))
    assert keys["CCSDS_AEM_VERS"] == "2.0"
    assert keys["ATTITUDE_TYPE"] == "QUATERNION/ANGVEL"
    assert keys["REF_FRAME_A"] == "EME2000" and keys["REF_FRAME_B"] == "SC_BODY_1"
    assert "ATTITUDE_DIR" not in keys and keys["ANGVEL_FRAME"] == "SC_BODY_1"  # ADM v2: always A to B
    data = text.split("DATA_START\n")[1].split("DATA_STOP")[0].splitlines()
    first = data[1].split()
    assert first[0] == "2000-01-01T12:00:00.2"
    # 17 significant digits; Q1 Q2 Q3 QC is the Hamilton quaternion of R_NB; rates in deg/s
    assert all(len(x.lstrip("-").split("e")[0].replace(".", "")) == 17 for x in first[1:])
    q = np.array([float(x) for x in first[1:5]])
    assert rotation_angle_between(dcm_from_quaternion(q), exact.R_NB[1]) <= ATT_TOL
    w = np.array([float(x) for x in first[5:]])
    assert np.allclose(w, np.degrees(exact.omega[1]), rtol=1e-15, atol=0)


def _aem_variant(exact, tmp_path, **changes):
    """A hand-made AEM with the attitude as body -> inertial (B2A) or frames swapped, rate in deg/s."""
    q = exact.quaternion  # Hamilton of R_NB
    lines = ["CCSDS_AEM_VERS = 1.0", "CREATION_DATE = 2024-01-01T00:00:00", "ORIGINATOR = test", "META_START",
             "OBJECT_NAME = X", "OBJECT_ID = X", f"REF_FRAME_A = {changes.get('a', 'EME2000')}",
             f"REF_FRAME_B = {changes.get('b', 'SC_BODY_1')}", f"ATTITUDE_DIR = {changes.get('dir', 'A2B')}",
             "TIME_SYSTEM = TAI", "START_TIME = 2000-01-01T12:00:00", "STOP_TIME = 2000-01-01T12:05:00",
             "ATTITUDE_TYPE = QUATERNION/RATE", f"QUATERNION_TYPE = {changes.get('qtype', 'LAST')}",
             f"RATE_FRAME = {changes.get('rate_frame', 'REF_FRAME_B')}", "META_STOP", "DATA_START"]
    for k in range(len(exact)):
        qk = q[k] if not changes.get("conj") else q[k] * [-1, -1, -1, 1]
        if changes.get("qtype") == "FIRST":
            qk = qk[[3, 0, 1, 2]]
        frames = {"REF_FRAME_A": changes.get("a", "EME2000"), "REF_FRAME_B": changes.get("b", "SC_BODY_1")}
        in_body = frames[changes.get("rate_frame", "REF_FRAME_B")].startswith("SC_BODY")
        w = exact.omega[k] if in_body else exact.R_NB[k] @ exact.omega[k]
        sec = float(exact.t[k] % 60)
        lines.append(" ".join([f"2000-01-01T12:{int(exact.t[k] // 60):02d}:{sec:018.15f}",
                               *(repr(float(x)) for x in qk), *(repr(float(x)) for x in np.degrees(w))]))
    lines.append("DATA_STOP")
    path = tmp_path / "v.aem"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("variant", [
    {},
    {"qtype": "FIRST"},
    {"dir": "B2A", "conj": True},  # body -> inertial quaternion, said so
    {"a": "SC_BODY_1", "b": "EME2000", "dir": "B2A", "rate_frame": "REF_FRAME_A"},  # frames swapped
    {"rate_frame": "REF_FRAME_A"},  # rate in inertial components
])
def test_aem_reader_conventions(tmp_path, variant):
    ex = P.exact(np.linspace(0.0, 299.0, 40))
    d = read_trajectory(_aem_variant(ex, tmp_path, **variant))
    assert np.allclose(d.t, ex.t, rtol=0, atol=1e-12)
    assert rotation_angle_between(d.R_NB, ex.R_NB).max() <= 1e-15
    assert np.abs(d.omega - ex.omega).max() <= 1e-15


def _csv(tmp_path, header, rows, comments=()):
    p = tmp_path / "r.csv"
    p.write_text("\n".join([*comments, header, *rows]) + "\n")
    return p


GOOD_HEADER = "t [s],qx,qy,qz,qw,omega1 [rad/s],omega2 [rad/s],omega3 [rad/s]"


def _rows(n=5):
    return [f"{k},0,0,0,1,0.1,0.2,0.3" for k in range(n)]


def test_csv_units_and_orders(tmp_path):
    d = read_trajectory(_csv(tmp_path, "t [s],qw,qx,qy,qz,wx [deg/s],wy [deg/s],wz [deg/s]",
                             [f"{k},0.8,0.6,0,0,180,0,-90" for k in range(3)]))
    assert np.allclose(d.quaternion[0], [0.6, 0, 0, 0.8])
    assert np.allclose(d.omega[0], [np.pi, 0, -np.pi / 2], rtol=1e-15)
    # a DCM given inertial -> body is transposed
    R = dcm_from_quaternion([0.6, 0, 0, 0.8])
    row = ",".join(repr(float(x)) for x in R.T.ravel())
    d = read_trajectory(_csv(tmp_path, "t [s]," + ",".join(f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)),
                             [f"0,{row}", f"1,{row}"], comments=["# attitude: inertial_to_body"]))
    assert rotation_angle_between(d.R_NB[0], R) <= 1e-15
    assert d.omega is None


@pytest.mark.parametrize("header, rows, match", [
    ("t,qx,qy,qz,qw,omega1 [rad/s],omega2 [rad/s],omega3 [rad/s]", _rows(), r"column 't': no unit given"),
    ("t [s],qx,qy,qz,qw,omega1,omega2,omega3", _rows(), r"column 'omega1': no unit given"),
    ("t [s],qx,qy,qz,omega1 [rad/s],omega2 [rad/s],omega3 [rad/s]", [r[:-2] for r in _rows()],
     r"quaternion column 'qw' is missing"),
    ("time [s],qx,qy,qz,qw", _rows(), r"column 't' is missing"),
    ("t [min],qx,qy,qz,qw", _rows(), r"column 't': unit 'min'"),
    ("t [s],qx,qy,qz,qw,omega1 [rad/s],omega2 [rad/s]", _rows(), r"omega column 'omega3' is missing"),
    (GOOD_HEADER, [*_rows(3), "2,0,0,0,1,0.1,0.2,0.3"], None),  # a repeated time repeating its state: valid
    (GOOD_HEADER, [*_rows(3), "2,0,0,0,1,0.1,0.25,0.3"], r"row 4 \(line 5\), column 't'.*repeats.*different state"),
    (GOOD_HEADER, [*_rows(3), "1.5,0,0,0,1,0.1,0.2,0.3"], r"row 4 \(line 5\), column 't'.*backwards"),
    (GOOD_HEADER, [*_rows(3), "3,0,0,0,1,0.1,nan,0.3"], r"row 4 \(line 5\), column 'omega2'.*not a finite"),
    (GOOD_HEADER, [*_rows(2), "2,0,0,0,1.001,0.1,0.2,0.3"], r"row 3 \(line 4\), quaternion.*off unit length by 0.001"),
    (GOOD_HEADER, [*_rows(2), "2,0,0,0,1,0.1,x,0.3"], r"row 3 \(line 4\), column 'omega2 \[rad/s\]': not a table"),
    (GOOD_HEADER, [*_rows(2), "3,0,0,0,1,0.1,0.3"], r"not a table of numbers|rows have"),
])
def test_csv_refusals(tmp_path, header, rows, match):
    if match is None:
        assert read_trajectory(_csv(tmp_path, header, rows)).t.size == len(rows)
        return
    with pytest.raises(CaseError, match=match):
        read_trajectory(_csv(tmp_path, header, rows))


def test_npz_refusals(tmp_path, exact):
    p = tmp_path / "r.npz"
    np.savez(p, t=exact.t, quaternion=exact.quaternion, omega=exact.omega)
    with pytest.raises(CaseError, match="'meta' is missing.*no units"):
        read_trajectory(p)
    np.savez(p, t=exact.t, quaternion=exact.quaternion, omega=exact.omega, meta=json.dumps({"units": {"t": "s"}}))
    with pytest.raises(CaseError, match="meta.units.omega: no unit"):
        read_trajectory(p)
    q = exact.quaternion.copy()
    q[7] *= 1.01
    np.savez(p, t=exact.t, quaternion=q, meta=json.dumps({"units": {"t": "s"}}))
    with pytest.raises(CaseError, match=r"row 8, quaternion \(quaternion\[:, 0\].*off unit length by 0.01"):
        read_trajectory(p)
    np.savez(p, t=exact.t, R_NB=exact.R_NB, meta=json.dumps({"units": {"t": "s"}}))
    assert read_trajectory(p).omega is None


def test_aem_refusals(tmp_path, exact):
    text = aem_text(exact.t[:5], exact.R_NB[:5], exact.omega[:5])
    p = tmp_path / "x.aem"
    p.write_text(text.replace("ANGVEL_FRAME = SC_BODY_1\n", ""))
    with pytest.raises(CaseError, match="ANGVEL_FRAME is missing"):
        read_trajectory(p)
    p.write_text(text.replace("REF_FRAME_B = SC_BODY_1", "REF_FRAME_B = ICRF"))
    with pytest.raises(CaseError, match="exactly one must be a spacecraft body frame"):
        read_trajectory(p)
    lines = text.splitlines()
    k = lines.index("DATA_START") + 3
    lines[k] = lines[k - 1].split()[0] + " " + " ".join(lines[k].split()[1:])  # the epoch before, another state
    p.write_text("\n".join(lines))
    with pytest.raises(CaseError, match=rf"row 3 \(line {k + 1}\), column 'epoch'.*repeats.*different state"):
        read_trajectory(p)
    p.write_text(text.replace("ATTITUDE_TYPE = QUATERNION/ANGVEL", "ATTITUDE_TYPE = EULER_ANGLE"))
    with pytest.raises(CaseError, match="ATTITUDE_TYPE = EULER_ANGLE"):
        read_trajectory(p)
    p.write_text(text.replace("DATA_STOP\n", ""))
    with pytest.raises(CaseError, match="DATA_STOP is missing"):
        read_trajectory(p)


def test_unknown_extension_and_missing_file(tmp_path):
    with pytest.raises(CaseError, match="unknown extension '.txt'"):
        read_trajectory(tmp_path / "r.txt")
    with pytest.raises(CaseError, match="no such file"):
        read_trajectory(tmp_path / "r.csv")
