"""Torque-free asymmetric rigid body: the Euler-Poinsot motion in Jacobi elliptic functions.

Angular velocity (Landau & Lifshitz, Mechanics, Sec. 37, Eqs. 37.7-37.10)
-------------------------------------------------------------------------
The moments are taken in any order and relabelled internally ``(a, b, c)``:
``b`` the intermediate axis, ``c`` the extreme axis the angular momentum
circulates around (the major axis when ``H^2 > 2 T I_b``, the minor one when
``H^2 < 2 T I_b``) and ``a`` the other extreme. With ``A, B, C = I_a, I_b,
I_c`` (so either ``A < B < C`` or ``A > B > C``; L&L treat the first and
obtain the second by exchanging I1 and I3, which every formula below does
by itself because it only contains ratios of differences of equal sign) and
the invariants written as sums of products that do not cancel,

    Q = 2 T C - H^2 = A (C - A) w_a^2 + B (C - B) w_b^2
    P = H^2 - 2 T A = B (B - A) w_b^2 + C (C - A) w_c^2
    S = H^2 - 2 T B = C (C - B) w_c^2 - A (B - A) w_a^2

(``S`` is the one genuine difference: it is formed in double-double from
error-free products, so that it, and the parameter below, are as exact as the
double inputs allow right down to the separatrix ``S = 0``),

    w_a = s_1 alpha_a cn(u | m),  w_b = alpha_b sn(u | m),  w_c = s_3 alpha_c dn(u | m)
    alpha_a^2 = Q / (A (C - A)),  alpha_b^2 = Q / (B (C - B)),  alpha_c^2 = P / (C (C - A))
    lambda^2 = (C - B) P / (A B C),   u = u_0 + lambda' t                    (L&L 37.10)
    m  = (B - A) Q / ((C - B) P)                                             (L&L 37.9)
    mc = 1 - m = (C - A) S / ((C - B) P)      (derived here; never formed as 1 - m)

``s_3 = sign(w_c)`` and ``s_1 = +1`` (``cn`` changes sign), except on the
separatrix (``S = 0``, ``sn = tanh``, ``cn = dn = sech``) where ``w_a`` keeps
its sign, ``s_1 = sign(w_a)``. Substituting into Euler's first equation
``A w_a' = (B - C) w_b w_c`` with ``cn' = -sn dn`` gives the signed rate
``lambda' = s_1 s_3 sign(C - B) lambda`` (the formula as usually
quoted has the positive root; the sign is what makes it hold for either sense of rotation and
for the reversed ordering). The axes ``(a, b, c)`` form a right-handed frame
B' of the user's body frame B: ``w_B' = Qp w_B`` with a signed permutation
matrix ``Qp`` (the sign of axis ``c`` flipped for an odd permutation).
The initial phase follows from Carlson's form of the incomplete integral of
the first kind, ``u_0 = F(am u_0 | m) = sn_0 R_F(cn_0^2, dn_0^2, 1)`` (DLMF
19.25.5) with ``F(pi - phi) = 2K - F(phi)`` for ``cn_0 < 0``.

Attitude (L&L Sec. 37, Eqs. 37.12-37.18, re-derived)
----------------------------------------------------
``h_N = R_NB h_B`` is constant. In B' take 3-1-3 Euler angles from an
invariable frame I whose third axis is ``h_N``: ``R_IB' = Rz(phi) Rx(theta)
Rz(psi)`` (body to invariable; the kinematics ``dR/dt = R [w]x`` give L&L's
Eq. 35.1, checked in the tests by finite differences). Then ``h_B / H =
(sin theta sin psi, sin theta cos psi, cos theta)`` gives ``theta`` and
``psi`` from omega (L&L 37.12-37.13), ``psi`` from the phase ``u`` directly
(``(sin psi, cos psi) ~ (s_1 sqrt(A/|C-A|) cn, sqrt(B/|C-B|) sn)``, free of
the amplitude, so pure spin about ``c`` is no special case), and

    phi' = H (A w_a^2 + B w_b^2) / (A^2 w_a^2 + B^2 w_b^2)                 (L&L 37.14)
         = H / C + H (C - A) / (A C) / (1 - n sn^2 u),   n = -C (B - A) / (A (C - B))

(the second line derived here: ``Q`` cancels, so the rate stays finite at
pure spin about ``c``; ``n <= 0``). Integrated,

    phi(t) = H t / C + H (C - A) / (A C lambda') [Pi(n; am u | m) - Pi(n; am u_0 | m)].

Two forms of phi (derived here; the choice is what keeps it accurate for rod-like bodies). With
``g = 1 / (1 - n sn^2 u)`` in ``(0, 1]`` and ``G(t) = int_0^t g = (Pi(n; am u) - Pi(n; am u0)) / lambda'``,
``phi' = (H / C)(1 - g) + (H / A) g`` is a convex combination of ``H / C`` and ``H / A``, and

    phi = H t / C + (H / A - H / C) G          (used where C > A: both terms of one sign)
        = H t / A + (H / C - H / A) (t - G)    (used where C < A: both terms of one sign).

Either is exact; each is a sum of two same-signed terms in its own regime, while the other cancels to
``min(A, C) / max(A, C)`` of its terms (found by a seeded fuzz: a rod with ``A / C = 2e-9`` spinning
near its major axis was 1e-2 rad off at 2.5e5 s when the second form was used everywhere). The
second form needs ``J = Pi - F`` (DLMF 19.25.14, ``(n/3) sn^3 R_J``, accurate for any ``n``); the
first needs ``Pi`` itself, which for ``n < -1`` is taken from the ``n <-> m/n`` relation
(DLMF 19.7.9 in Carlson's form, :func:`_pi_big_n`) because ``F + J`` cancels there to
``1 / sqrt(-n)`` of ``F``. Rod-like bodies are checked against the closed form in mpmath at 40 digits
(tests/analytic/test_torque_free.py, ``A / B`` down to 1e-8).

The difference of the two integrals. Written as it stands, ``coef (Pi(n; am u) - Pi(n; am u0))`` is a
difference of two elliptic integrals at nearby arguments when ``t`` is short beside the elliptic period,
and ``coef ~ 1 / lambda'`` is large when that period is long (two nearly equal moments): the attitude
then carried about ``eps |coef| |Pi(n|m)|`` rad at every time (measured up to 3e-11 rad for moments
equal to 1e-11 relative in a fast transverse spin). It is formed instead by the addition theorem
(:func:`_addition_term`, derived from DLMF 19.26.9): with ``Delta = lambda' t = 2K j + d`` reduced on its
own, ``Pi(n; am u) - Pi(n; am u0) = 2 j Pi(n|m) + Pi(n; am d) - T(u0, d)``, ``T = -n S R_C(X, G)``,
``S = sn u0 sn d sn(u0 + d)``, each term small where ``Delta`` is. What is left is the rounding of the
angle turned itself (a few eps times it), as for every other solution here.

This integral and the signed rate are derived here from the kinematics and
checked against integration of the full equations. Compared with Celledoni,
Fasso, Safstrom & Zanna (Sec. 2.2-2.3) through P. Leroy's corrections to that
paper (Principia, ``documentation/Celledoni.tex``, 2020), where they differ the
published forms are noted at the point of use below (rate sign, separatrix signs,
characteristic of Pi); the printed text of L&L Sec. 37 (Eqs. 37.15-37.18, the
theta-function form of phi) was not available to this check, so no erratum of
those is claimed; L&L Eq. 37.9 was compared as quoted in secondary sources.
``Pi`` is quasi-periodic: with ``u = 2 K j + u_r`` (``|u_r| <= K``),
``Pi(n; am u) = 2 j Pi(n | m) + u_r + (n/3) sn^3 R_J(cn^2, dn^2, 1, 1 - n sn^2)``
(DLMF 19.25.14 with ``F(am u_r) = u_r``). ``u`` is formed in double-double and
reduced modulo ``2K``; ``phi`` (linear term plus ``j`` complete increments plus
the bounded part) is summed in double-double and reduced modulo ``2 pi``
(:func:`rigidspin.special.eft.reduce_2pi`), so cost and absolute accuracy do not
depend on the horizon. On the separatrix the integral is elementary,
``int du / (1 + nu tanh^2 u) = (u + sqrt(nu) atan(sqrt(nu) tanh u)) / (1 + nu)``
with ``nu = -n``, and the secular rate becomes ``H / B``.

Finally ``R_NB(t) = R0 Qp^T M(0)^T M(t) Qp`` with ``M = R_IB'``, so that
``R_NB(0) = R0`` to round-off. A state whose ``omega`` is an eigenvector of the
inertia (pure spin about any principal axis, the intermediate one included;
any spin of a sphere; a transverse spin of a symmetric body) is a stationary
rotation, ``R_NB = R0 exp([omega]x t)``. Equal moments are no special case
otherwise (``I_a = I_b`` gives ``m = 0``, ``n = 0``: regular precession).

Special functions
-----------------
From :mod:`rigidspin.special.elliptic`: ``K`` and the reduction ``u = 2 K j + u_r``
in double-double (:func:`~rigidspin.special.elliptic.ellipj_reduced`, the kernel
working on ``[0, K/2]`` so that ``cn`` and ``dn`` keep their relative accuracy
near ``u = K`` as ``mc -> 0``), ``Pi(n | m)`` (:func:`~rigidspin.special.elliptic.ellippi_complete`)
and Carlson's ``R_J`` of that module for the bounded part of ``Pi(n; am u)``; ``R_F``
from :func:`scipy.special.elliprf`. ``scipy.special.elliprj`` is not used: with
two tiny arguments (``cn^2`` and ``dn^2 >= mc`` next to ``u = K``) it loses up to 3
digits below ~1e-100 and ~1e-14 relative for arguments 1e-16..1e-8, here always
with ``p = 1 - n sn^2 >= 1``. Measured near the separatrix over 100
revolutions (mc 1e-3..1e-9, both sides) against mpmath: omega 2.3e-14..5.1e-14
relative with the former private Bulirsch/AGM helpers (K in double, the error of
``2K`` times the count of half periods), 1.7e-15..3.4e-15 with these.

References
----------
L. D. Landau and E. M. Lifshitz, Mechanics, 3rd ed., Sec. 37 (Eqs. 37.7-37.18).
E. Celledoni, F. Fasso, N. Safstrom and A. Zanna, "The exact computation of the
free rigid body motion and its use in splitting methods", SIAM J. Sci. Comput.
30, 2084-2112 (2008).
R. Bulirsch, "Numerical calculation of elliptic integrals and elliptic
functions", Numer. Math. 7, 78-90 (1965).
NIST DLMF, Chapters 19 and 22.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import elliprf

from ..rotations import axis_angle_dcm, orthonormality_error
from ..special.eft import MAX_PHASE, dd_add, dd_div, dd_mul, dd_sqrt, phase_error, reduce_2pi, two_prod, two_sum
from ..special.elliptic import _elliprj, _k_dd, _rc_ratio, ellipj_reduced
from ._common import as_times, numpy_work, resolve_engine

__all__ = ["euler_poinsot", "final_state_batch", "applies", "invariants", "SOLUTION"]

#: Solution name for the registry / result metadata.
SOLUTION = "euler_poinsot.jacobi"

# ---------------------------------------------------------------------------
# invariants of one or many cases (vectorised over cases)
# ---------------------------------------------------------------------------


def _dd(x):
    return x, np.zeros_like(x)


def _neg(a):
    return -a[0], -a[1]


def _take(x, idx):
    return np.take_along_axis(x, idx[:, None], axis=1)[:, 0]


def _setup(I, w):
    """Per-case constants (arrays of shape (K,)) for inertia ``I`` and initial rate ``w`` (K, 3)."""
    K_ = I.shape[0]
    order = np.argsort(I, axis=1, kind="stable")
    lo, mid, hi = order[:, 0], order[:, 1], order[:, 2]
    Ilo, Imid, Ihi = _take(I, lo), _take(I, mid), _take(I, hi)
    wlo, whi = _take(w, lo), _take(w, hi)
    # S = H^2 - 2 T I_mid = I_hi (I_hi - I_mid) w_hi^2 - I_lo (I_mid - I_lo) w_lo^2 (double-double)
    S0 = dd_add(
        dd_mul(dd_mul(_dd(Ihi), two_sum(Ihi, -Imid)), two_prod(whi, whi)),
        _neg(dd_mul(dd_mul(_dd(Ilo), two_sum(Imid, -Ilo)), two_prod(wlo, wlo))),
    )
    circ_hi = S0[0] >= 0.0  # S = 0: separatrix, written with c = major axis
    ia = np.where(circ_hi, lo, hi)
    ib = mid
    ic = np.where(circ_hi, hi, lo)
    even = ((ib - ia) % 3 == 1) & ((ic - ib) % 3 == 1)
    par = np.where(even, 1.0, -1.0)  # B' = (e_a, e_b, par e_c) is right-handed
    A, B, C = _take(I, ia), _take(I, ib), _take(I, ic)
    wa, wb, wc = _take(w, ia), _take(w, ib), par * _take(w, ic)
    Qp = np.zeros((K_, 3, 3))
    rows = np.arange(K_)
    Qp[rows, 0, ia] = 1.0
    Qp[rows, 1, ib] = 1.0
    Qp[rows, 2, ic] = par

    # stationary rotation: omega an eigenvector of the inertia, (I_j - I_k) w_j w_k = 0 for all pairs
    stat = np.ones(K_, dtype=bool)
    for j, k in ((0, 1), (1, 2), (0, 2)):
        stat &= (I[:, j] == I[:, k]) | (w[:, j] == 0.0) | (w[:, k] == 0.0)

    dca, dcb, dba = two_sum(C, -A), two_sum(C, -B), two_sum(B, -A)
    wa2, wb2, wc2 = two_prod(wa, wa), two_prod(wb, wb), two_prod(wc, wc)
    Qd = dd_add(dd_mul(dd_mul(_dd(A), dca), wa2), dd_mul(dd_mul(_dd(B), dcb), wb2))  # 2TC - H^2
    Pd = dd_add(dd_mul(dd_mul(_dd(B), dba), wb2), dd_mul(dd_mul(_dd(C), dca), wc2))  # H^2 - 2TA
    Sd = dd_add(dd_mul(dd_mul(_dd(C), dcb), wc2), _neg(dd_mul(dd_mul(_dd(A), dba), wa2)))  # H^2 - 2TB
    sep = (Sd[0] == 0.0) & ~stat
    gen = ~stat & ~sep
    # neutral values where a formula does not apply (masked out below)
    one = np.ones(K_)
    cbP = dd_mul(dcb, Pd)
    cbP_safe = (np.where(stat, 1.0, cbP[0]), np.where(stat, 0.0, cbP[1]))
    # mc = (C - A) S / ((C - B) P)  (derived from L&L 37.9: the complement of m without 1 - m; the
    # same as Leroy's m_c = Delta_2 I_31 / (Delta_1 I_32) for Celledoni et al.'s case (ii), which
    # print only the modulus k)
    mcd = dd_div(dd_mul(dca, Sd), cbP_safe)
    mc = np.where(gen, np.clip(mcd[0], 0.0, 1.0), np.where(sep, 0.0, 1.0))
    # its low part: the K of the reduction modulo 2K is that of mc + mc_lo (elliptic.ellipj_reduced), so
    # the count of half periods does not carry the rounding of mc (eps K per half period otherwise)
    mc_lo = np.where(gen & (mcd[0] > 0.0) & (mcd[0] < 1.0), mcd[1], 0.0)
    # m = (B - A) Q / ((C - B) P)  (L&L Eq. 37.9: L&L's k^2 is the parameter m = k^2 used here, not the
    # modulus; Celledoni et al. write the modulus k of the same m, and k^-1 for their case (ii))
    m = np.where(gen | sep, np.clip(dd_div(dd_mul(dba, Qd), cbP_safe)[0], 0.0, 1.0), 0.0)
    # lambda^2 = (C - B) P / (A B C)  (L&L Eq. 37.10, tau = lambda t)
    ABC = dd_mul(dd_mul(_dd(A), _dd(B)), _dd(C))
    lam = dd_sqrt(dd_div(cbP_safe, ABC))
    # H^2 = sum (I w)^2, in double-double from error-free products
    Aw, Bw, Cw = two_prod(A, wa), two_prod(B, wb), two_prod(C, wc)
    H2 = dd_add(dd_add(dd_mul(Aw, Aw), dd_mul(Bw, Bw)), dd_mul(Cw, Cw))
    Hd = dd_sqrt(H2)
    H = Hd[0]
    # amplitudes (L&L Eq. 37.10, any ordering: ratios of same-sign factors)
    sA = np.where(stat, one, dca[0] * A)
    sB = np.where(stat, one, dcb[0] * B)
    sC = np.where(stat, one, dca[0] * C)
    al_a = np.sqrt(np.maximum(Qd[0] / sA, 0.0))
    al_b = np.sqrt(np.maximum(Qd[0] / sB, 0.0))
    al_c = np.sqrt(np.maximum(Pd[0] / sC, 0.0))
    # amplitude-free phase: (cn0, sn0) ~ (w_a sqrt(A |C-A|), w_b sqrt(B |C-B|))
    x0 = wa * np.sqrt(np.abs(sA))
    y0 = wb * np.sqrt(np.abs(sB))
    r0 = np.hypot(x0, y0)
    pure_c = r0 == 0.0  # pure spin about c (Q = 0)
    r0s = np.where(pure_c, 1.0, r0)
    # Celledoni et al. Sec. 2.2 case (iii) (separatrix) as printed has one sign for m_1 and m_3 (both
    # sech terms share it); derived here: independent signs s1 = sign(w_a), s3 = sign(w_c), as in Leroy's
    # correction (Principia Celledoni.tex, sigma', sigma'') (checked against integration with random
    # signs of w_a, w_b, w_c in test_exactly_on_the_separatrix). Leroy's separatrix angle has the same
    # secular rate G / I_2 as the H / B here.
    s1 = np.where(sep, np.where(wa < 0.0, -1.0, 1.0), 1.0)
    s3 = np.where(wc < 0.0, -1.0, 1.0)
    cn0 = np.where(pure_c, 1.0, s1 * x0 / r0s)
    sn0 = np.where(pure_c, 0.0, y0 / r0s)
    sgn_cb = np.where(dcb[0] < 0.0, -1.0, 1.0)
    sl = s1 * s3 * sgn_cb
    # L&L Eq. 37.10 as quoted has tau = lambda t with the positive root (I1 < I2 < I3, the body turning one
    # way); derived here: lambda' = s1 s3 sign(C - B) lambda from A w_a' = (B - C) w_b w_c with cn' = -sn dn.
    # Celledoni et al. case (i) as printed has the opposite sign of lambda (Leroy: lambda = -sigma lambda_3,
    # "it does not yield the proper precession direction"); the sign here follows from the substitution,
    # not from either text (checked against integration in test_near_minor_and_major_axis, every order)
    lamp = (sl * lam[0], sl * lam[1])  # signed rate lambda' (derived: Euler's first equation)
    # characteristic n = -C (B - A) / (A (C - B)) <= 0 of phi (derived here from L&L Eq. 37.14). Celledoni
    # et al. as printed have another n for their angle about m (Leroy: their psi needs n = G^2 / B_23^2 in
    # case (i), not the printed one); for the angle about h measured from the principal axis c, Leroy's
    # corrected case (ii) has the same n = I_3 I_21 / (I_1 I_23), coefficient G I_31 / (lambda I_1 I_3) and
    # secular rate G / I_3 as here (plus an atan(sc) term from his other body-side frame) (checked against
    # integration in test_near_minor_and_major_axis and test_against_dop853)
    n = np.where(gen | sep, -C * dba[0] / np.where(stat, 1.0, A * dcb[0]), 0.0)  # characteristic, <= 0

    # complete integrals (periodic regime)
    mcg = np.where(gen, mc, 1.0)
    # K(m) from mc: the hi part of the double-double AGM (elliptic._k_dd), the K whose 2K the times are
    # reduced by (ellipj_reduced), so u0 = 2K - F below sits on the same period
    Kc = _k_dd(mcg, mc_lo)[0]
    # Pi(n | m) - K = (n/3) R_J(0, mc, 1, 1 - n) (DLMF 19.25.2), Carlson's R_J of special.elliptic;
    # initial phase u0 (DLMF 19.25.5); both R_J in one call (its cost per call is mostly fixed)
    dn0 = np.sqrt(mcg + np.where(gen, m, 0.0) * cn0 * cn0)  # dn^2 = mc + m cn^2
    c2, d2 = cn0 * cn0, dn0 * dn0
    Fr = sn0 * elliprf(c2, d2, 1.0)
    # the major-axis regime (C > A) sums phi as H t / C + coef (Pi(n; am u) - Pi(n; am u0)) (module docstring,
    # "two forms of phi"); where n < -1 its Pi comes from the n <-> m/n relation (_pi_big_n), om = m / n
    maj = gen & (C > A)
    bign = maj & (n < -1.0)
    om = np.where(bign, m / np.where(bign, n, -1.0), 0.0)
    z0 = np.zeros_like(mcg)
    rj = _elliprj(z0, np.stack([mcg, mcg]), 1.0, np.stack([1.0 - n, 1.0 - om]))
    Jc = n / 3.0 * rj[0]
    back = cn0 < 0.0
    sgs = np.copysign(1.0, sn0)
    u0 = np.where(back, sgs * 2.0 * Kc - Fr, Fr)
    # Pi(n | m) itself (major regime): K + Jc where n >= -1; else the n <-> m/n relation (_pi_big_n)
    Pc = np.where(bign, 0.5 * np.pi / np.sqrt((1.0 - n) * (1.0 - om)) - om / 3.0 * rj[1], Kc + Jc)
    # separatrix: sn = tanh, cn = dn = sech, u0 = asinh(sinh u0) with sinh = tanh/sech
    u0 = np.where(sep, np.arcsinh(sn0 / np.where(sep, np.abs(cn0), 1.0)), u0)
    u0 = np.where(stat, 0.0, u0)
    # phi rate constants: H / C (periodic), H / B (separatrix) in double-double
    HA = dd_div(Hd, _dd(A))
    HB = dd_div(Hd, _dd(B))
    HC = dd_div(Hd, _dd(C))
    lamp_safe = np.where(stat, 1.0, lamp[0])
    coef = H * dca[0] / (A * C * lamp_safe)  # H (C - A) / (A C lambda')
    nu = -n
    # separatrix: coef sqrt(nu) / (1 + nu) = H (C - B) sqrt(nu) / (B C lambda')
    coef_sep = H * dcb[0] * np.sqrt(np.maximum(nu, 0.0)) / (B * C * lamp_safe)
    # stationary: |omega| in double-double and its axis (user frame)
    wn2 = dd_add(dd_add(two_prod(w[:, 0], w[:, 0]), two_prod(w[:, 1], w[:, 1])), two_prod(w[:, 2], w[:, 2]))
    wn = dd_sqrt(wn2)
    axis = w / np.where(wn[0] > 0.0, wn[0], 1.0)[:, None]
    # amplitude-free factors of psi (L&L Eq. 37.13)
    ga = np.sqrt(np.abs(A / np.where(stat, 1.0, dca[0])))
    gb = np.sqrt(np.abs(B / np.where(stat, 1.0, dcb[0])))
    return dict(
        stat=stat, sep=sep, gen=gen, Qp=Qp, A=A, B=B, C=C, mc=mc, mc_lo=mc_lo, m=m, K=Kc, Jc=Jc, n=n, nu=nu,
        lamp=lamp, u0=u0, sn0=sn0, cn0=cn0, s1=s1, s3=s3, al_a=al_a, al_b=al_b, al_c=al_c,
        H=H, HA=HA, HB=HB, HC=HC, coef=coef, maj=maj, bign=bign, om=om, Pc=Pc,
        coef_sep=coef_sep, wn=wn, axis=axis, ga=ga, gb=gb, w0p=(wa, wb, wc),
    )


def _rc(x, y):
    """Carlson's R_C(x, y) for 0 <= x <= y, y > 0: R_C(x/y, 1) / sqrt(y) (DLMF 19.2.17 homogeneity, 19.2.18)."""
    return _rc_ratio(np.sqrt(x / y)) / np.sqrt(y)


def _pi_big_n(sn, c2, d2, n, om, rj):
    """Pi(n; phi | m) for n < -1 without cancellation, sn = sin phi, c2 = cos^2 phi, d2 = 1 - m sin^2 phi.

    DLMF 19.7.9 (the n <-> m/n relation) in Carlson's form, with c = csc^2 phi, (c - 1)(c - m) =
    c2 d2 / sn^4 and (c - n)(c - m/n) = p p' / sn^4, p = 1 - n sn^2, p' = 1 - om sn^2, om = m / n:
    Pi(n; phi) = sn R_C(c2 d2, p p') + F(phi) - Pi(om; phi) = sn R_C(c2 d2, p p') - (om/3) sn^3 R_J(c2, d2, 1, p')
    (DLMF 19.25.14 for Pi(om; phi); ``rj`` is that R_J). Both terms are >= 0 for sn >= 0 (om <= 0, p p' >= c2
    d2): no cancellation, where the usual F + (n/3) sn^3 R_J(c2, d2, 1, p) cancels to ~1/sqrt(-n) of F.
    Checked against mpmath's ellippi at 40 digits (tests/analytic/test_torque_free.py).
    """
    p = (1.0 - n * sn * sn) * (1.0 - om * sn * sn)
    return sn * _rc(c2 * d2, p) - om / 3.0 * sn**3 * rj


def _addition_term(s1, s2, d2, s3, c3, n, m):
    """T = Pi(n; am u) + Pi(n; am v) - Pi(n; am (u + v)) for n <= 0, from s1 = sn u, s2 = sn v, d2 = dn v,
    s3 = sn(u + v), c3 = cn(u + v): ``T = -n S R_C(X, G)`` with S = s1 s2 s3, G = prod (1 - n s_i^2).

    Derived here from DLMF 19.26.9 (the addition theorem of R_J; with F additive, DLMF 19.11.1) in Legendre's
    form: with c_i = csc^2 of the three amplitudes, Pi - F = (n/3) R_J(c - 1, c - m, c, c - n) (DLMF 19.25.7),
    gamma = prod (c_i - n), delta = (1 - n)(m - n)(-n), so T = -n R_C(gamma - delta, gamma), and by
    homogeneity (R_C of degree -1/2) ``X = G + n (1 - n)(m - n) S^2``. Checked against quadrature in mpmath
    for any u, v (tests/analytic/test_torque_free.py). X is summed as positive terms (a = -n >= 0):
    ``X = 1 + a (s1^2 (1 - m s2^2 s3^2) + s2^2 + s3^2) + a^2 (s1^2 s2^2 c3^2 + s1^2 s3^2 d2^2 + s2^2 s3^2)``,
    so it has a small relative error however large a is (the direct form cancels to 1 / a^3 of G there).
    """
    a = -n
    q1, q2, q3 = s1 * s1, s2 * s2, s3 * s3
    X = 1.0 + a * (q1 * (1.0 - m * q2 * q3) + q2 + q3) + a * a * (q1 * q2 * c3 * c3 + q1 * q3 * d2 * d2 + q2 * q3)
    G = (1.0 + a * q1) * (1.0 + a * q2) * (1.0 + a * q3)
    return -n * (s1 * s2 * s3) * _rc(np.minimum(X, G), G)


def _euler313(phi, cth, sth, cps, sps):
    """``Rz(phi) Rx(theta) Rz(psi)`` (body B' to invariable frame), arrays (...,) -> (..., 3, 3)."""
    cph, sph = np.cos(phi), np.sin(phi)
    # Rx(theta) Rz(psi) = [[cps, -sps, 0], [cth sps, cth cps, -sth], [sth sps, sth cps, cth]]
    r1 = (cps, -sps, np.zeros_like(cps))
    r2 = (cth * sps, cth * cps, -sth)
    r3 = (sth * sps, sth * cps, cth)
    M = np.empty(np.shape(phi) + (3, 3))
    for k in range(3):
        M[..., 0, k] = cph * r1[k] - sph * r2[k]
        M[..., 1, k] = sph * r1[k] + cph * r2[k]
        M[..., 2, k] = r3[k]
    return M


def _angles(P, wa, wb, wc, cn, sn):
    """``theta`` and ``psi`` of L&L Eqs. 37.12-37.13 from omega (B') and the phase."""
    hx, hy, hz = P["A"] * wa, P["B"] * wb, P["C"] * wc
    ht = np.hypot(hx, hy)
    r = np.hypot(ht, hz)
    r = np.where(r > 0.0, r, 1.0)
    cth, sth = hz / r, ht / r  # cos theta = h_c / H (L&L 37.12)
    # (sin psi, cos psi) ~ (A w_a, B w_b) ~ (s1 sqrt(A/|C-A|) cn, sqrt(B/|C-B|) sn) (L&L 37.13)
    x = P["s1"] * P["ga"] * cn
    y = P["gb"] * sn
    q = np.hypot(x, y)
    q = np.where(q > 0.0, q, 1.0)
    return cth, sth, x / q, y / q


def _evaluate(P, t):
    """omega (user frame) and R_IB'-relative pieces at times ``t`` broadcast against the case arrays.

    Returns ``omega_user (..., 3)``, ``M (..., 3, 3)`` and the largest phase magnitude (for refusals).
    """
    t = np.asarray(t, dtype=float)
    shape = np.broadcast(t, P["A"]).shape
    tz = np.broadcast_to(t, shape)
    gen, sep = P["gen"], P["sep"]
    # Delta = lambda' t and u = u0 + Delta in double-double (L&L 37.10)
    d = dd_mul(P["lamp"], _dd(tz + 0.0))
    u = dd_add(_dd(P["u0"] + np.zeros(shape)), d)
    # periodic: sn, cn, dn at u, K and the reduction modulo 2K in double-double
    # (rigidspin.special.elliptic.ellipj_reduced)
    mcz = np.broadcast_to(P["mc"], shape)
    mcl = np.where(gen, np.broadcast_to(P["mc_lo"], shape), 0.0)
    mcg = np.where(gen, mcz, 1.0)
    uok = gen & (np.abs(u[0]) < MAX_PHASE)
    sn_f, cn_f, dn_f, _, _ = ellipj_reduced(np.where(uok, u[0], 0.0), np.where(uok, u[1], 0.0), mcg, mcl)
    # separatrix (mc = 0): sn = tanh u, cn = dn = sech u
    us = u[0] + u[1]
    th = np.tanh(np.where(sep, us, 0.0))
    sech = 1.0 / np.cosh(np.where(sep, np.minimum(np.abs(us), 710.0), 0.0))
    sn = np.where(sep, th, sn_f)
    cn = np.where(sep, sech, cn_f)
    dn = np.where(sep, sech, dn_f)
    # omega in B' (L&L 37.10 with signs)
    wa = P["s1"] * P["al_a"] * cn
    wb = P["al_b"] * sn
    wc = P["s3"] * P["al_c"] * dn
    cth, sth, sps, cps = _angles(P, wa, wb, wc, cn, sn)
    # phi: periodic, H t / C + coef (Pi(n; am u) - Pi(n; am u0)) (derived, see module doc). The difference of
    # the two Pi is taken by the addition theorem (module docstring, "the difference of the two integrals"):
    # with Delta = lambda' t = 2K j_d + d_r, |d_r| <= K, reduced on its own (double-double),
    #     Pi(n; am u) - Pi(n; am u0) = 2 j_d Pi(n|m) + Pi(n; am d_r) - T(u0, d_r),
    # T = -n S R_C(X, G), S = sn u0 sn d_r sn(u0 + d_r): every term is small where Delta is, so nothing
    # cancels (the plain difference of two Pi of nearly equal arguments did, times a large coef)
    dok = gen & (np.abs(d[0]) < MAX_PHASE)
    sd_f, cd_f, dd_f, jdh, dr = ellipj_reduced(np.where(dok, d[0], 0.0), np.where(dok, d[1], 0.0), mcg, mcl)
    jd = jdh.astype(float)
    flipd = np.where(np.fmod(jd, 2.0) == 0.0, 1.0, -1.0)  # sn, cn change sign over each half period 2K
    sd, cd, ddn = flipd * sd_f, flipd * cd_f, dd_f  # sn, cn, dn of d_r
    T = _addition_term(P["sn0"], sd, ddn, flipd * sn_f, cn_f, P["n"], P["m"])
    n = P["n"]
    Jd = n / 3.0 * sd**3 * _elliprj(cd * cd, ddn * ddn, 1.0, 1.0 - n * sd * sd)  # J(d_r), DLMF 19.25.14
    # minor regime (C < A): H t / A + coef (2 j_d (Pi(n|m) - K) + J(d_r) - T), J = Pi - F (F is additive)
    per_lin = dd_add(dd_mul(P["HA"], _dd(tz + 0.0)), two_prod(jd, P["coef"] * 2.0 * P["Jc"]))
    per_lin = dd_add(per_lin, _dd(P["coef"] * (Jd - T)))
    # major regime: H t / C + coef (2 j_d Pi(n|m) + Pi(n; am d_r) - T), Pi(n; am d_r) = d_r + J(d_r)
    # (F(am d_r) = d_r), or by _pi_big_n where n < -1 (module docstring, "two forms of phi")
    om = P["om"]
    Rp = _elliprj(cd * cd, ddn * ddn, 1.0, 1.0 - om * sd * sd)
    Pd = np.where(P["bign"], _pi_big_n(sd, cd * cd, ddn * ddn, n, om, Rp), dr + Jd)
    maj_lin = dd_add(dd_mul(P["HC"], _dd(tz + 0.0)), two_prod(jd, P["coef"] * 2.0 * P["Pc"]))
    maj_lin = dd_add(maj_lin, _dd(P["coef"] * (Pd - T)))
    maj = np.broadcast_to(P["maj"], shape)
    per_lin = (np.where(maj, maj_lin[0], per_lin[0]), np.where(maj, maj_lin[1], per_lin[1]))
    # separatrix: H t / B + coef sqrt(nu)/(1+nu) (atan(sqrt(nu) tanh u) - atan(sqrt(nu) tanh u0))
    rnu = np.sqrt(np.maximum(P["nu"], 0.0))
    th0 = np.tanh(P["u0"])
    sep_lin = dd_add(dd_mul(P["HB"], _dd(tz + 0.0)),
                     _dd(P["coef_sep"] * (np.arctan(rnu * th) - np.arctan(rnu * th0))))
    # stationary: rotation angle |omega| t
    st_lin = dd_mul(P["wn"], _dd(tz + 0.0))
    ph_hi = np.where(gen, per_lin[0], np.where(sep, sep_lin[0], st_lin[0]))
    ph_lo = np.where(gen, per_lin[1], np.where(sep, sep_lin[1], st_lin[1]))
    big = np.maximum(np.abs(ph_hi), np.where(P["stat"], 0.0, np.abs(u[0])))
    ok = big < MAX_PHASE
    phi = reduce_2pi(np.where(ok, ph_hi, 0.0), np.where(ok, ph_lo, 0.0))
    # omega in the user's frame: w_B = Qp^T w_B'
    wp = np.stack([wa, wb, wc], axis=-1)
    omega = np.einsum("...ji,...j->...i", P["Qp"], wp)
    st = P["stat"]
    omega = np.where(st[..., None], np.broadcast_to(P["w0"], omega.shape), omega)
    M = _euler313(phi, cth, sth, cps, sps)
    return omega, M, phi, big, ok


def _prepare(I, w):
    P = _setup(I, w)
    P["w0"] = w
    # M(0) from the initial state (phi = 0)
    wa, wb, wc = P["w0p"]
    cth, sth, sps, cps = _angles(P, wa, wb, wc, P["cn0"], P["sn0"])
    P["M0"] = _euler313(np.zeros_like(cth), cth, sth, cps, sps)
    return P


def _attitude(P, M, phi, R0):
    """``R_NB = R0 Qp^T M(0)^T M(t) Qp`` (generic), ``R0 exp([omega]x t)`` (stationary)."""
    Qp, M0 = P["Qp"], P["M0"]
    L = R0 @ np.swapaxes(Qp, -1, -2) @ np.swapaxes(M0, -1, -2)
    R = L @ M @ Qp
    st = P["stat"]
    if np.any(st):
        Rs = R0 @ axis_angle_dcm(np.broadcast_to(P["axis"], M.shape[:-1]), phi)
        R = np.where(st[..., None, None], Rs, R)
    return R


# ---------------------------------------------------------------------------
# public functions
# ---------------------------------------------------------------------------


def _engine(engine, work=0.0):
    """Resolve ``engine`` ("auto", "numpy", "numba") for ``work`` seconds of numpy path:
    :func:`._common.resolve_engine` of the "torque_free" family."""
    return resolve_engine(engine, "torque_free", work)


def _check_inputs(inertia, omega0, R0):
    I = np.asarray(inertia, dtype=float)
    if I.shape != (3,) or not np.all(np.isfinite(I)) or np.any(I <= 0):
        raise ValueError(f"inertia must be 3 finite positive moments (kg m^2), got {inertia!r}")
    w = np.asarray(omega0, dtype=float)
    if w.shape != (3,) or not np.all(np.isfinite(w)):
        raise ValueError(f"omega0 must be 3 finite numbers (rad/s), got {omega0!r}")
    if R0 is None:
        R = np.eye(3)
    else:
        R = np.asarray(R0, dtype=float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise ValueError(f"R0 must be a finite 3x3 rotation matrix, got shape {R.shape}")
        err = float(orthonormality_error(R))
        if err > 1e-9:
            raise ValueError(f"R0 is not a proper rotation matrix (orthonormality error {err:.3g})")
    return I, w, R


def euler_poinsot(
    t: ArrayLike,
    inertia: ArrayLike,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    engine: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact torque-free motion of a rigid body with any principal moments (Euler-Poinsot).

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s (initial state at ``t = 0``; any real value).
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3`` in the user's body axes, kg m^2, any order.
    omega0 : array_like, shape (3,)
        Initial angular velocity of B relative to N, body components, rad/s.
    R0 : array_like, shape (3, 3), optional
        ``R_NB(0)`` (maps body components to inertial); identity by default.
    engine : {"auto", "numpy", "numba"}, optional
        "numba": the compiled kernel of :mod:`rigidspin.analytic._torque_free_nb` (the same
        evaluation, equal to the numpy path to round-off, tests/analytic/test_torque_free_nb.py;
        about ten times faster for one body at many times); "numpy": the vectorised reference;
        "auto" (default): :func:`._common.resolve_engine` (numpy for a one-off call, compiled once the
        process's work pays for loading the kernels).

    Returns
    -------
    omega : ndarray, shape (N, 3) (or (3,) for scalar t)
        Body rate, body components, rad/s.
    R_NB : ndarray, shape (N, 3, 3) (or (3, 3))
        Attitude, maps body components to inertial.

    Raises
    ------
    ValueError
        Invalid input, or a phase (rotation angle about the angular momentum, or
        the elliptic argument ``lambda t``) of ``2**52`` rad or more.
    """
    tt, scalar = as_times(t)
    I, w, R = _check_inputs(inertia, omega0, R0)
    if _engine(engine, numpy_work("torque_free", times=tt.size)) == "numba":
        from ._torque_free_nb import evaluate

        omega, Rt, big, ok = evaluate(tt, I, w, R)
        if not np.all(ok):
            raise ValueError(phase_error(float(np.max(big))))
    else:
        P = _prepare(I[None, :], w[None, :])
        omega, M, phi, big, ok = _evaluate(P, tt)
        if not np.all(ok):
            raise ValueError(phase_error(float(np.max(big))))
        Rt = _attitude(P, M, phi, R)
    if scalar:
        return omega[0], Rt[0]
    return omega, Rt


def final_state_batch(
    t: ArrayLike,
    inertia: ArrayLike,
    omega0: ArrayLike,
    R0: ArrayLike | None = None,
    *,
    chunk: int = 32768,
    engine: str = "auto",
) -> dict:
    """States at one time per case for K torque-free cases at once (vectorised, no loop over cases).

    Parameters
    ----------
    t : float or array_like, shape (K,)
        Time of each case (a scalar is shared), s.
    inertia : array_like, shape (K, 3) (or (3,), shared)
        Principal moments, kg m^2, any order.
    omega0 : array_like, shape (K, 3) (or (3,))
        Initial body rates, rad/s.
    R0 : array_like, shape (3, 3) or (K, 3, 3), optional
        ``R_NB(0)``, body to inertial; identity by default.
    chunk : int
        Cases evaluated together.
    engine : {"auto", "numpy", "numba"}, optional
        As in :func:`euler_poinsot` (the compiled kernel shares the cases among numba's threads).

    Returns
    -------
    dict
        ``omega`` (K, 3) rad/s, ``R_NB`` (K, 3, 3) (body to inertial), ``errors``
        dict[int, str]: a case that cannot be solved (non-positive or non-finite
        inertia, non-finite rate, time or R0, a phase of ``2**52`` rad or more)
        gets NaN rows and its message; nothing is raised for it.

    Notes
    -----
    Each row equals :func:`euler_poinsot` at that time to rounding (same code path on each engine).
    """
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    w = np.asarray(omega0, dtype=float).reshape(-1, 3)
    tf = np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1)
    R = np.eye(3)[None] if R0 is None else np.asarray(R0, dtype=float).reshape(-1, 3, 3)
    K = max(I.shape[0], w.shape[0], tf.shape[0], R.shape[0])
    I = np.broadcast_to(I, (K, 3))
    w = np.broadcast_to(w, (K, 3))
    tf = np.broadcast_to(tf, (K,))
    R = np.broadcast_to(R, (K, 3, 3))
    omega = np.full((K, 3), np.nan)
    RNB = np.full((K, 3, 3), np.nan)
    errors: dict[int, str] = {}
    compiled = _engine(engine, numpy_work("torque_free", cases=K)) == "numba"
    for a in range(0, K, chunk):
        sl = slice(a, min(K, a + chunk))
        Ik, wk, tk, Rk = I[sl], w[sl], tf[sl], R[sl]
        bad_I = ~np.all(np.isfinite(Ik) & (Ik > 0), axis=1)
        bad_w = ~np.all(np.isfinite(wk), axis=1)
        bad_t = ~np.isfinite(tk)
        bad_R = ~np.all(np.isfinite(Rk), axis=(1, 2))
        bad_R[~bad_R] = orthonormality_error(Rk[~bad_R]) > 1e-9
        bad = bad_I | bad_w | bad_t | bad_R
        Ik = np.where(bad[:, None], 1.0, Ik)
        wk = np.where(bad[:, None], 0.0, wk)
        tk = np.where(bad, 0.0, tk)
        Rk = np.where(bad[:, None, None], np.eye(3), Rk)
        if compiled:
            from ._torque_free_nb import final_state_batch as nb_batch

            om, Rt, big, ok = nb_batch(*(np.ascontiguousarray(a) for a in (tk, Ik, wk, Rk)))
        else:
            P = _prepare(np.ascontiguousarray(Ik), np.ascontiguousarray(wk))
            om, M, phi, big, ok = _evaluate(P, tk)
            Rt = _attitude(P, M, phi, Rk)
        fail = bad | ~ok
        om[fail] = np.nan
        Rt[fail] = np.nan
        omega[sl] = om
        RNB[sl] = Rt
        for k in np.flatnonzero(fail):
            kk = a + int(k)
            if bad_I[k]:
                msg = f"inertia must be 3 finite positive moments (kg m^2), got {I[kk].tolist()}"
            elif bad_w[k]:
                msg = f"omega0 must be 3 finite numbers (rad/s), got {w[kk].tolist()}"
            elif bad_t[k]:
                msg = f"t must be finite, got {float(tf[kk])!r}"
            elif bad_R[k]:
                msg = "R0 is not a finite proper rotation matrix"
            else:
                msg = phase_error(float(big[k]))
            errors[kk] = f"sample {kk}: {msg}"
    return {"omega": omega, "R_NB": RNB, "errors": errors}


def applies(inertia: ArrayLike, omega0: ArrayLike, torque: ArrayLike | None = None) -> str | None:
    """Why :func:`euler_poinsot` does not apply to a case, or None when it does.

    It applies to every torque-free case with positive finite moments in any
    order (asymmetric, axisymmetric or spherical) and finite ``omega0``.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments, kg m^2.
    omega0 : array_like, shape (3,)
        Initial body rate, rad/s.
    torque : array_like, shape (3,), optional
        Body torque, N m; anything nonzero makes the case not torque-free.
    """
    if torque is not None and np.any(np.asarray(torque, dtype=float) != 0.0):
        return "the Euler-Poinsot solution is for torque-free motion, and this case has a torque"
    try:
        _check_inputs(inertia, omega0, None)
    except ValueError as exc:
        return str(exc)
    return None


def invariants(inertia: ArrayLike, omega0: ArrayLike) -> dict:
    """The regime and the parameters of the Euler-Poinsot solution of one case.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments, kg m^2, any order.
    omega0 : array_like, shape (3,)
        Initial body rate, rad/s.

    Returns
    -------
    dict
        ``regime`` ("stationary", "separatrix", "major" or "minor": the axis the
        angular momentum circulates around), ``axes`` (user indices of
        ``a, b, c``), ``m``, ``mc`` (= 1 - m, formed without cancellation),
        ``lambda`` (rad/s, signed), ``K``, ``period`` (s, of omega; inf on the
        separatrix, nan when stationary), ``n`` (characteristic of Pi), ``H``
        (kg m^2/s).
    """
    I, w, _ = _check_inputs(inertia, omega0, None)
    P = _prepare(I[None, :], w[None, :])
    Qp = P["Qp"][0]
    axes = tuple(int(np.flatnonzero(Qp[k])[0]) for k in range(3))
    if P["stat"][0]:
        regime = "stationary"
    elif P["sep"][0]:
        regime = "separatrix"
    else:
        regime = "major" if P["C"][0] > P["A"][0] else "minor"
    lam = float(P["lamp"][0][0])
    if regime == "stationary":
        period = float("nan")
    elif regime == "separatrix":
        period = float("inf")
    else:
        period = 4.0 * float(P["K"][0]) / abs(lam)
    return dict(regime=regime, axes=axes, m=float(P["m"][0]), mc=float(P["mc"][0]), **{"lambda": lam},
                K=float(P["K"][0]), period=period, n=float(P["n"][0]), H=float(P["H"][0]))
