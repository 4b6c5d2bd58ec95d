# %% [markdown]
# # Tutorial: using rigidspin from Orekit and SPICE
#
# Flight-dynamics work happens inside Orekit, SPICE and CCSDS message exchanges. rigidspin meets them
# there: an Orekit `AttitudeProvider` that evaluates the closed form at whatever date a propagator asks,
# a SPICE C-kernel (type 3, with its clock and frame kernels) whose interpolation stays within a stated
# tolerance of the solution, and the CCSDS attitude messages APM (one state) and ACM (a history, with
# inertia, maneuvers and a dispersion's covariance). Every file written here is read back, by rigidspin and
# by the outside tool.
#
# Needs the optional extras: `pip install 'rigidspin[orekit,spice]'`, a Java runtime for Orekit (Debian:
# `default-jre-headless`) and Orekit's data folder (here only its leap-second table, `tai-utc.dat`, from
# the repository's tests/data; set `OREKIT_DATA` to your own). A part whose extra is missing is skipped with a note.
#
# Run it: `python docs/examples/orekit_spice.py` (about half a minute).
"""Tutorial: rigidspin as an Orekit attitude provider, a SPICE CK, CCSDS APM / ACM messages."""

# %%
import os
import shutil
from pathlib import Path

import numpy as np

import rigidspin
from rigidspin.rotations import rotation_angle_between

QUICK = os.environ.get("RIGIDSPIN_DOCS_QUICK") == "1"
case = rigidspin.example("romano-theorem3")  # an exact spin-up of an axisymmetric body (Romano Theorem 3)
ref = rigidspin.solve(case)
print(f"{case.name}: {ref.solution}, exact parts {ref.exact_parts}, t = 0 .. {case.t[-1]:g} s")

# %% [markdown]
# ## Orekit: the closed form as an attitude law
#
# `rigidspin.orekit.attitude_provider(case, epoch, frame)` solves the case once (fixing which published
# solution applies, as `rigidspin.solve` does) and returns an object Orekit takes as its
# `AttitudeProvider`. Each `getAttitude` evaluates that solution at the asked date: rotation (the
# transform from the inertial frame to the body), spin (body components) and spin acceleration (Euler's
# equation at that state), in any frame Orekit can transform to. Dates outside `0 .. time.stop` are refused;
# nothing is extrapolated.

# %%
data = Path(os.environ.get("OREKIT_DATA", Path(__file__).resolve().parents[2] / "tests" / "data" / "orekit-data"))
try:
    import orekit_jpype

    have_orekit = shutil.which("java") is not None and data.is_dir()
except ImportError:
    have_orekit = False
if have_orekit:
    orekit_jpype.initVM()
    from java.io import File
    from org.orekit.data import DataContext, DirectoryCrawler

    DataContext.getDefault().getDataProvidersManager().addProvider(DirectoryCrawler(File(str(data))))
    from org.orekit.frames import FramesFactory
    from org.orekit.orbits import KeplerianOrbit, PositionAngleType
    from org.orekit.propagation.analytical import KeplerianPropagator
    from org.orekit.time import AbsoluteDate, TimeScalesFactory
    from org.orekit.utils import Constants

    from rigidspin.orekit import attitude_provider

    epoch = AbsoluteDate(2026, 12, 23, 6, 30, 0.0, TimeScalesFactory.getTAI())
    eme2000 = FramesFactory.getEME2000()
    provider = attitude_provider(case, epoch, "EME2000")
    print(provider)
    orbit = KeplerianOrbit(7.0e6, 0.001, 0.9, 0.1, 0.2, 0.3, PositionAngleType.MEAN, eme2000, epoch,
                           Constants.EIGEN5C_EARTH_MU)
    propagator = KeplerianPropagator(orbit, provider)
    t = np.linspace(0.0, case.t[-1], 61)
    states = [propagator.propagate(epoch.shiftedBy(float(x))) for x in t]
    R_BN = np.array([[list(r) for r in s.getAttitude().getRotation().getMatrix()] for s in states])
    sol = rigidspin.solve(case.replace(t=t))
    print(f"propagated {len(states)} SpacecraftStates; their attitude against rigidspin.solve: "
          f"{rotation_angle_between(np.swapaxes(R_BN, 1, 2), sol.R_NB).max():.1e} rad")
    # repeated dates come from the cache; a grid known in advance is evaluated in one vectorised call
    provider.core.prefetch([epoch.shiftedBy(float(x)) for x in np.linspace(0.5, case.t[-1] - 0.5, 20)])
    print(f"cache: {provider.core.hits} dates served from it, {provider.core.misses} evaluated")
else:
    print("note: Orekit part skipped (needs orekit-jpype, a Java runtime and the Orekit data folder)")

# %% [markdown]
# The provider evaluates the published solution the case's solve chose; the two agree to round-off. An
# uncached date costs one evaluation of the closed form (milliseconds through the numpy engine); Orekit asks
# the same date several times in a propagation step, and the cache answers those. Where the dates are known
# in advance (a fixed-step handler), `provider.core.prefetch(dates)` evaluates them in one vectorised call.
# What each costs through JPype is measured by `benchmarks/bench_orekit_provider.py` (`make bench`) and stated
# in the Speed page, "Inside Orekit".
#
# ## SPICE: a type 3 C-kernel with its clock and frame kernels
#
# `rigidspin solve CASE -o maneuver.bc --ck-tol 1e-8` (or `rigidspin.formats.ck.write_ck`) writes
# `maneuver.bc`, `maneuver.tsc` (the spacecraft clock: one SCLK second is one second of the case's t, its
# coefficients hold SPICE's own TAI -> TDB relation, so no leap-second kernel is needed to convert between
# SCLK and ET) and `maneuver.tf` (the body frame `RIGIDSPIN_BODY`). The records are placed where SPICE's
# interpolation (constant rate about a fixed axis between records, linear angular velocity) needs them to
# stay within the tolerance; every interval is checked against the solution itself.

# %%
try:
    import spiceypy as sp

    have_spice = True
except ImportError:
    have_spice = False
if have_spice:
    from rigidspin.formats.ck import TICKS_PER_SECOND, write_ck

    short = case.replace(t=np.linspace(0.0, 60.0 if QUICK else 120.0, 13))
    files = write_ck("maneuver.bc", short, tol=1e-8)
    print(f"wrote {files.ck.name} ({files.records} records), {files.sclk.name}, {files.fk.name}; measured "
          f"interpolation error {files.interpolation_error['attitude']:.1e} rad, "
          f"{files.interpolation_error['omega']:.1e} rad/s")
    for k in (files.sclk, files.fk, files.ck):  # what a SPICE user does: load the three files
        sp.furnsh(str(k))
    t = np.random.default_rng(1).uniform(0.0, short.t[-1], 200)
    et = [sp.sct2e(files.spacecraft, x * TICKS_PER_SECOND) for x in t]  # SCLK -> ET, no LSK loaded
    C = np.array([sp.pxform("J2000", files.frame, e) for e in et])
    exact = rigidspin.solve(short.replace(t=np.sort(t)))
    err = rotation_angle_between(np.swapaxes(C, 1, 2)[np.argsort(t)], exact.R_NB).max()
    print(f"SPICE pxform('J2000', '{files.frame}', et) at 200 random times against the solution: {err:.1e} rad "
          f"(asked <= 1e-8)")
    sp.kclear()
else:
    print("note: SPICE part skipped (needs spiceypy: pip install 'rigidspin[spice]')")

# %% [markdown]
# Time systems, the usual pitfall: the case's t counts TAI seconds from the epoch (`--epoch`, default
# 2000-01-01T12:00:00 TAI, as the AEM export). ET is TDB seconds past J2000; the SCLK kernel maps one to the
# other by SPICE's TDB - TT formula to about 1e-10 s, and the CK's comment area states the ET of the epoch.
# Converting a UTC date to ET remains the user's leap-second kernel's job (`str2et`), as always in SPICE.
#
# ## CCSDS: APM and ACM
#
# `-o state.apm` writes one state (the final one) with the inertia and one maneuver block per torqued
# phase; `-o history.acm` the attitude history (one `ATT` block per timeline segment), the inertia and the
# maneuvers; `rigidspin disperse CASE --dispersion D.toml -o history.acm` adds the dispersion's covariance
# per output time (`COV_TYPE = ANGLE_ANGVEL`, diagonal: the ACM carries no cross-correlations, and the
# file says how large the largest one left out is).

# %%
from rigidspin.formats.adm import read_acm, read_apm, write_acm, write_apm  # noqa: E402

timeline = rigidspin.example("galileo-timeline")
tl = rigidspin.solve(timeline)
write_apm("final.apm", tl, timeline)
write_acm("history.acm", tl, timeline)
apm, acm = read_apm("final.apm"), read_acm("history.acm")
print(f"APM: state at t = {apm.t:g} s, {len(apm.maneuvers)} maneuver block(s); ACM: {acm.t.size} states, "
      f"read back to {rotation_angle_between(acm.R_NB, tl.R_NB).max():.0e} rad")
if have_orekit:
    from org.orekit.data import DataSource
    from org.orekit.files.ccsds.ndm import ParserBuilder

    parsed = ParserBuilder().buildAcmParser().parseMessage(DataSource("history.acm"))
    blocks = list(parsed.getData().getAttitudeBlocks())
    print(f"Orekit's ACM parser: {len(blocks)} ATT blocks, "
          f"{sum(len(list(b.getAttitudeStates())) for b in blocks)} states, "
          f"{len(list(parsed.getData().getManeuverBlocks()))} maneuver block(s)")
