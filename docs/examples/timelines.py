# %% [markdown]
# # Tutorial: maneuver timelines and burn planning
#
# A spin-stabilised maneuver is a sequence of phases: a spin-up on thrusters, a coast, a Delta-V burn
# with a misaligned thrust, a despin. Each published solution covers one phase with constant loads;
# a *timeline* (`[[segment]]` tables in a case file) chains them: every segment starts from the
# previous segment's final rate, attitude and velocity and is solved by the best applicable method
# for its own phase. This page runs the three shipped timelines: the Galileo spin-up followed by a
# coast and a burn, a spin-up / coast / despin of an asymmetric body, and a planner run that times a
# split burn so that its Delta-V points along the spin axis.
#
# Run it: `python docs/examples/timelines.py` (it takes about ten seconds).
"""Tutorial: timelines (spin-up, coast, burn, despin) and the burn planner."""

# %%
import matplotlib

matplotlib.use("Agg")
import numpy as np

import rigidspin
from rigidspin.burn import burn_report, maneuver_figures
from rigidspin.plots import plot_case
from rigidspin.timeline import numerical_timeline

print(rigidspin.examples.example_text("galileo-timeline").split("[body]")[1])

# %% [markdown]
# ## The Galileo spin-up, a coast and a burn
#
# `rigidspin.solve` takes the timeline as it takes any case. With `rtol = 1e-2` (the case file's),
# `auto` accepts Tsiotras & Longuski's first-order rates with Beck & Longuski's attitude for the
# spin-up, takes the exact Euler-Poinsot motion for the coast, and integrates the burn (its torque has
# no axial part, which Beck & Longuski's solution needs). The result records which solution ran in
# each segment, and carries the error of each into the next: `error_bound` is the accumulated figure
# per part at every output time (each segment's own bound or estimate, estimates times the safety
# factor `auto` applies to them, plus the error inherited at its start, propagated through it).

# %%
case = rigidspin.example("galileo-timeline")
tr = rigidspin.solve(case)
for s in tr.extra["segments"]:
    print(f"segment {s['index']} {s['name']:8s} t = {s['start']:5.0f} .. {s['end']:5.0f} s: {s['solution']}")
ref = numerical_timeline(case, 1e-13)  # DOP853 of the full equations, segment by segment
d = tr.difference(ref)
for part in ("omega", "attitude", "velocity"):
    err, fig = getattr(d, part), tr.error_bound[part]
    print(f"{part:8s}: largest true error {err.max():.2e}, stated {fig.max():.2e} (true <= stated at every time: "
          f"{bool(np.all(err <= fig))})")
plot_case(case, "galileo_timeline.png")

# %% [markdown]
# The figure above: omega, the 3-1-2 angles and the velocity, the segment boundaries dotted, each segment's
# name and method at the top.
#
# The stated figures are conservative where an estimate enters with its safety factor: the spin-up's
# first-order omega estimate is multiplied by 200 (the factor measured for `auto`), and that rate
# error, propagated through the 100 s coast, dominates the attitude figure afterwards. They are the
# figures `auto` decides by.
#
# The burn itself: its Delta-V, how far it points from the spin axis at ignition, and how far the
# angular momentum has moved from it by the burn's end (`rigidspin.burn.burn_report`).

# %%
(burn,) = burn_report(case, tr)
print(f"Delta-V {burn['delta_v_magnitude']:.4f} m/s (error figure {burn['delta_v_error']:.1e} m/s), "
      f"pointing error {burn['pointing_error']:.2e} rad, momentum bias {burn['momentum_bias']:.2e} rad, "
      f"nutation at the burn's end {burn['nutation']:.2e} rad")

# %% [markdown]
# ## Spin-up, coast and despin of an asymmetric body
#
# Here the despin is a spin-down, outside Tsiotras & Longuski's assumptions: `auto` integrates it,
# and says why in the segment's `reason`.

# %%
case = rigidspin.example("asymmetric-spinup-coast-despin")
tr = rigidspin.solve(case)
for s in tr.extra["segments"]:
    print(f"segment {s['index']} {s['name']:8s}: {s['solution']:36s} ({s['reason'][:90]}...)")
d = tr.difference(numerical_timeline(case, 1e-13))
print(f"attitude: true {d.attitude.max():.2e} rad, stated {tr.error_bound['attitude'].max():.2e} rad")

# %% [markdown]
# ## Planning a split burn
#
# A 60 s, 400 N burn at 20 rpm whose thrust passes a few millimetres off the centre of mass: the
# transverse torque tilts the angular momentum, and the Delta-V points off the spin axis (Longuski,
# Kia & Breckenridge 1989 call this the angular-momentum bias). Burnt in two halves, the tilts of the
# two halves cancel if the coast between them is timed right. `rigidspin.plan` varies the coast (the
# start of the second burn) on the closed forms (first-order spin-up rates, Beck & Longuski's
# attitude and velocity for the burns, Euler-Poinsot for the coast), refines the best point, and
# integrates the planned timeline to check it. As shipped, the coast lasts 1 ms: one continuous
# burn, the naive timing. The same from the command line:
# `rigidspin plan split-burn-plan --vary start --segment 3 --bounds 0.001 3 -o planned.toml`.

# %%
case = rigidspin.example("split-burn-plan")
r = rigidspin.plan(case, objective="pointing", vary="start", segment=3, bounds=(0.001, 3.0))
print(r.summary())
planned = r.case
tr = rigidspin.solve(planned)
figs = maneuver_figures(planned, tr, 0, 2)
print(f"planned timeline solved again: pointing error {figs['pointing']:.3e} rad, Delta-V {figs['delta_v']:.4f} m/s")
print(planned.to_toml().split("[[segment]]")[2].strip())
