"""Tsiotras & Longuski (1996): angular velocity of a spinning asymmetric body.

Closed forms for omega(t) of a rigid body under a constant body-fixed torque
``M = (M1, M2, M3)`` about its principal axes, spinning about axis 3:

:func:`zero_order`
    T&L Eq. 6 (with the sign of Eq. 4 corrected, papers README erratum 4):
    the exact solution of the *spin-up model* (Euler's equations with the
    gyroscopic term of Eq. 1c dropped, ``omega_3' = M3/I3``, T&L Eq. 3/28);
    exact for the full equations when ``I1 = I2``. Spin-up and spin-down, any
    sign of omega_3, and ``M3 = 0`` (the limit of Eq. 6).
:func:`first_order`
    T&L Sec. 3.3, Eqs. 10-23: first-order correction of omega_3 (Eq. 10) and
    the frequency-shifted Fresnel form of Omega from the secular phase (Eq. 23).
:func:`first_order_simplified`
    T&L Sec. 3.4: the constant shift alpha_0 and Eq. 25.
:func:`zero_order_error_bound`
    T&L Lemma 4.1, Theorem 4.1, Corollary 4.1: an a-priori bound on
    ``||omega_exact(t) - omega_zero(t)||_2``.
:func:`first_order_error_estimate`
    An *estimate* (not a bound) of the first-order error.
:func:`validity_warnings`
    The paper's assumptions checked on the data, as sentences.

Conventions: ``omega`` is the body rate in body components, rad/s; time-first
arrays, ``t`` (N,) in, ``omega`` (N, 3) out; a scalar ``t`` gives shape (3,).
The initial state is at ``t = 0``.

Symbols (T&L Eqs. 5a-5c, with erratum 4 of the papers README):
``tau = omega_3^0(t) = omega_3(0) + (M3/I3) t`` (Eq. 3),
``k1 = (I3-I2)/I1``, ``k2 = (I3-I1)/I2``, ``k = sqrt(k1 k2)``,
``rho = k I3/M3``, ``Omega = omega_1 sqrt(k2) + i omega_2 sqrt(k1)``,
``F = (M1/I1)(I3/M3) sqrt(k2) + i (M2/I2)(I3/M3) sqrt(k1)``, and
``Omega' - i rho tau Omega = F`` (prime: d/dtau).
When axis 3 is the axis of *least* inertia (k1, k2 < 0) the same forms hold
with ``sqrt(|k1|), sqrt(|k2|)`` and ``rho = -k I3/M3`` (derived here, not in
the paper). ``k1 k2 < 0`` (spin about the intermediate axis) has no Fresnel
solution and raises ``ValueError``.

References
----------
P. Tsiotras, J. M. Longuski, "Analytic solution of Euler's equations of motion
for an asymmetric rigid body", ASME J. Appl. Mech. 63(1):149-155, 1996.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rigidspin.special.eft import MAX_PHASE
from rigidspin.special.expint import ei
from rigidspin.special.fresnel import exp_i_pi_half_sq, fresnel_e, fresnel_tail

from ._common import as_times

_EPS = float(np.finfo(float).eps)

__all__ = [
    "SpinupParameters",
    "spinup_parameters",
    "zero_order",
    "zero_order_batch",
    "first_order",
    "first_order_simplified",
    "zero_order_error_bound",
    "first_order_error_estimate",
    "validity_warnings",
    "validity_checks",
    "validity_mask",
    "FRESNEL_E_MAX",
]

#: An upper bound of ``sup_x |E(x)|`` over real x (the Cornu spiral's largest
#: radius is 0.949056... at x = 1.20938...; checked against mpmath in the tests).
FRESNEL_E_MAX = 0.9491


class SpinupParameters(NamedTuple):
    """Constants of the spin-up solution (T&L Eqs. 5, 9; Sec. 2).

    Attributes
    ----------
    k1, k2 : float
        ``(I3-I2)/I1`` and ``(I3-I1)/I2`` (T&L Eq. 5c), dimensionless.
    k : float
        ``sqrt(k1 k2)`` (Eq. 5c), dimensionless, > 0.
    sk : float
        ``+1`` when axis 3 has the largest inertia (k1, k2 > 0), ``-1`` when it
        has the least (k1, k2 < 0).
    rho : float
        ``sk k I3/M3`` (Eq. 5c), s^2/rad^2... i.e. 1/(rad/s)^2 (inf if M3 = 0).
    nu : float
        ``sk k M3/I3 = k^2/rho``, rad/s^2: rate of the chirp in time.
    G : complex
        ``dOmega/dt`` forcing ``sqrt(|k2|) M1/I1 + i sqrt(|k1|) M2/I2``, rad/s^2.
    F : complex
        ``G I3/M3`` (Eq. 5b), rad/s (nan if M3 = 0).
    Omega_init : complex
        ``Omega(tau_0)`` at t = 0 (Eq. 5a), rad/s.
    tau0 : float
        ``omega_3(0)``, rad/s.
    dtau_dt : float
        ``M3/I3``, rad/s^2.
    epsilon : float
        ``(I1-I2)/(2 M3 k)`` (Eq. 9), s/(kg m^2)... per (rad/s)^2 units of
        Omega^2 (nan if M3 = 0).
    e : float
        Asymmetry ``(I1-I2)/I3`` (Sec. 3.2), dimensionless.
    rho0 : float
        Angular momentum bias ``sqrt(M1^2+M2^2)/(I3 omega_3(0)^2)`` (Sec. 2), rad
        (inf if omega_3(0) = 0).
    sqrt_k1, sqrt_k2 : float
        ``sqrt(|k1|)``, ``sqrt(|k2|)``; ``omega_1 = Re(Omega)/sqrt_k2``,
        ``omega_2 = Im(Omega)/sqrt_k1``.
    """

    k1: float
    k2: float
    k: float
    sk: float
    rho: float
    nu: float
    G: complex
    F: complex
    Omega_init: complex
    tau0: float
    dtau_dt: float
    epsilon: float
    e: float
    rho0: float
    sqrt_k1: float
    sqrt_k2: float


def _as_inputs(inertia, torque, omega0):
    I = np.asarray(inertia, dtype=float).reshape(-1)
    M = np.asarray(torque, dtype=float).reshape(-1)
    w0 = np.asarray(omega0, dtype=float).reshape(-1)
    if I.size != 3 or M.size != 3 or w0.size != 3:
        raise ValueError(
            f"inertia, torque and omega0 must each have 3 components; got "
            f"{I.size}, {M.size}, {w0.size}"
        )
    if not (np.isfinite(I).all() and np.isfinite(M).all() and np.isfinite(w0).all()):
        raise ValueError("inertia, torque and omega0 must be finite")
    if (I <= 0).any():
        raise ValueError(f"principal moments of inertia must be > 0, got {I.tolist()}")
    return I, M, w0


def spinup_parameters(inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike) -> SpinupParameters:
    """The constants of T&L Eqs. 5a-5c and 9 for one case.

    Parameters
    ----------
    inertia : array_like, shape (3,)
        Principal moments ``I1, I2, I3``, kg m^2; axis 3 is the spin axis.
    torque : array_like, shape (3,)
        Constant body-fixed torque ``M1, M2, M3``, N m.
    omega0 : array_like, shape (3,)
        ``omega(0)`` in body components, rad/s.

    Returns
    -------
    SpinupParameters

    Raises
    ------
    ValueError
        If ``k1 k2 <= 0`` (axis 3 is the intermediate axis, or ``I3`` equals
        ``I1`` or ``I2``): there is no Fresnel solution; use
        ``rigidspin.numerical.propagate`` (or, for ``I1 = I2 = I3``,
        ``rigidspin.analytic.spherical``).
    """
    I, M, w0 = _as_inputs(inertia, torque, omega0)
    global _LAST_PARAMETERS
    key = (I.tobytes(), M.tobytes(), w0.tobytes())
    last = _LAST_PARAMETERS
    if last is not None and last[0] == key:  # one solve asks three times about one case
        return last[1]
    p = _spinup_parameters(I, M, w0)
    _LAST_PARAMETERS = (key, p)  # one assignment of one tuple: safe between threads
    return p


#: The last case's (inputs' bytes, SpinupParameters; an immutable NamedTuple): a solve of the zero order asks for
#: them three times (its applicability, error bound and validity checks), 15-20 us each.
_LAST_PARAMETERS: tuple | None = None


def _spinup_parameters(I, M, w0) -> SpinupParameters:
    """:func:`spinup_parameters` of checked (3,) arrays."""
    I1, I2, I3 = I
    M1, M2, M3 = M
    # T&L Eq. 5c
    k1 = (I3 - I2) / I1
    k2 = (I3 - I1) / I2
    if not k1 * k2 > 0:
        raise ValueError(
            f"the spin-up solution needs axis 3 to be the axis of largest (or least) "
            f"inertia with I3 != I1, I2; got I = ({I1:g}, {I2:g}, {I3:g}) kg m^2, "
            f"k1 = {k1:g}, k2 = {k2:g}. Use rigidspin.numerical.propagate instead"
            + (" (or rigidspin.analytic.spherical for a sphere)." if k1 == 0 and k2 == 0 else ".")
        )
    sk = 1.0 if k1 > 0 else -1.0
    a1, a2 = np.sqrt(abs(k1)), np.sqrt(abs(k2))
    k = a1 * a2
    # T&L Eq. 5a
    Om0 = complex(w0[0] * a2, w0[1] * a1)
    G = complex(a2 * M1 / I1, a1 * M2 / I2)
    dtau = M3 / I3
    nu = sk * k * dtau
    if M3 != 0:
        rho = sk * k * I3 / M3  # T&L Eq. 5c
        F = G * I3 / M3  # T&L Eq. 5b
        epsilon = (I1 - I2) / (2.0 * M3 * k)  # T&L Eq. 9
    else:
        rho, F, epsilon = np.inf, complex(np.nan, np.nan), np.nan
    e = (I1 - I2) / I3  # T&L Sec. 3.2
    rho0 = np.hypot(M1, M2) / (I3 * w0[2] ** 2) if w0[2] != 0 else np.inf  # T&L Sec. 2
    return SpinupParameters(
        float(k1), float(k2), float(k), sk, float(rho), float(nu), G, F, Om0,
        float(w0[2]), float(dtau), float(epsilon), float(e), float(rho0), float(a1), float(a2),
    )


def _fresnel_diff(x, x0):
    """``E(x) - E(x0)`` without cancellation when x and x0 share a sign (tail form)."""
    x = np.asarray(x, dtype=float)
    x0 = np.broadcast_to(np.asarray(x0, dtype=float), x.shape)
    same = (np.sign(x) == np.sign(x0)) & (x != 0)
    return np.where(same, fresnel_tail(x) - fresnel_tail(x0), fresnel_e(x) - fresnel_e(x0))


def _conj_if(z, flag):
    return np.conj(z) if flag else z


def _chirp_solution(tau0, dtau, rho, F, Om_init, phase0=0.0):
    """Solution of ``Omega' - i rho tau Omega = F`` from ``Omega(tau0) = Om_init``.

    T&L Eq. 6 (erratum 4): ``Omega = e^{i rho tau^2/2} [Omega(tau0) e^{-i rho tau0^2/2}
    + F int_{tau0}^{tau} e^{-i rho u^2/2} du]``, with
    ``int = sqrt(pi/|rho|) [E(x) - E(x0)]`` (conjugated if rho < 0), ``x = tau sqrt(|rho|/pi)``,
    ``tau = tau0 + dtau``. ``phase0`` (rad) multiplies the homogeneous part by ``e^{i phase0}``.
    For rho < 0 the conjugate equation has ``|rho|`` (conj(Omega)' - i|rho| tau conj(Omega)
    = conj(F)), which is how spin-down is "treated similarly" (T&L Sec. 3.1).

    Evaluation (derived here for accuracy, same value as Eq. 6): with
    ``theta = |rho| (tau^2 - tau0^2)/2 = |rho| dtau (2 tau0 + dtau)/2`` formed without
    cancellation, and ``A(x) = [E(x) - sgn(x)(1-i)/2] e^{i pi x^2/2}`` (smooth,
    ~ i/(pi x)), for x, x0 of one sign
    ``e^{i pi x^2/2} [E(x) - E(x0)] = A(x) - A(x0) e^{i theta}``; no large phase is
    subtracted, so small M3 (huge rho, x ~ x0) keeps full accuracy.
    """
    neg = rho < 0
    r = abs(rho)
    q = np.sqrt(r / np.pi)
    tau = tau0 + dtau
    x = tau * q
    x0 = tau0 * q
    Fh = _conj_if(F, neg)
    Oh = _conj_if(Om_init * np.exp(1j * phase0), neg)
    theta = 0.5 * r * dtau * (2.0 * tau0 + dtau)
    e_th = np.exp(1j * theta)
    # e^{+i pi x^2/2} = conj(exp(-i pi x^2/2)), exact phase reduction in the helper
    ph = np.conj(exp_i_pi_half_sq(x))
    same = (np.sign(x) == np.sign(x0)) & (x != 0) & (x0 != 0)
    A = fresnel_tail(x) * ph
    A0 = complex(fresnel_tail(x0) * np.conj(exp_i_pi_half_sq(x0))) if x0 != 0 else 0j
    forced = np.where(same, A - A0 * e_th, ph * (fresnel_e(x) - fresnel_e(x0)))
    # T&L Eq. 6
    Omh = e_th * Oh + (Fh / q) * forced
    return _conj_if(Omh, neg)



def _chirp_solution_arr(tau0, dtau, rho, F, Om_init):
    """:func:`_chirp_solution` (T&L Eq. 6, same evaluation) with array parameters.

    ``tau0, rho, F, Om_init`` of shape (K, 1) broadcast against ``dtau`` (K, N).
    """
    neg = rho < 0
    r = np.abs(rho)
    q = np.sqrt(r / np.pi)
    tau = tau0 + dtau
    x = tau * q
    x0 = tau0 * q
    Fh = np.where(neg, np.conj(F), F)
    Oh = np.where(neg, np.conj(Om_init), Om_init)
    theta = 0.5 * r * dtau * (2.0 * tau0 + dtau)
    e_th = np.exp(1j * theta)
    ph = np.conj(exp_i_pi_half_sq(x))
    same = (np.sign(x) == np.sign(x0)) & (x != 0) & (x0 != 0)
    A = fresnel_tail(x) * ph
    A0 = np.where(x0 != 0, fresnel_tail(x0) * np.conj(exp_i_pi_half_sq(x0)), 0j)
    forced = np.where(same, A - A0 * e_th, ph * (fresnel_e(x) - fresnel_e(x0)))
    # T&L Eq. 6
    Omh = e_th * Oh + (Fh / q) * forced
    return np.where(neg, np.conj(Omh), Omh)


def zero_order_batch(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> tuple[NDArray[np.float64], dict[int, str]]:
    """:func:`zero_order` for K cases at once (T&L Eqs. 3, 6), problems reported as data.

    Parameters
    ----------
    t : array_like, shape (N,) or (K, N)
        Times, s, ``>= 0``: shared by all cases, or one row per case
        (``(K, 1)`` for one final time per case).
    inertia, torque, omega0 : array_like, shape (K, 3) (or (3,), shared)
        kg m^2, N m, rad/s, as in :func:`zero_order`.

    Returns
    -------
    omega : ndarray, shape (K, N, 3)
        Body rates, rad/s; NaN rows for bad samples.
    errors : dict[int, str]
        Sample index -> message, for samples :func:`spinup_parameters` refuses,
        with ``M3 = 0`` (use :func:`zero_order`), or non-finite inputs.

    Notes
    -----
    Same formula and evaluation as :func:`zero_order`; rows agree with it to
    rounding (tests: <= 1e-13 relative).
    """
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    M = np.asarray(torque, dtype=float).reshape(-1, 3)
    w0 = np.asarray(omega0, dtype=float).reshape(-1, 3)
    K = max(I.shape[0], M.shape[0], w0.shape[0])
    I, M, w0 = (np.broadcast_to(v, (K, 3)) for v in (I, M, w0))
    tt = np.asarray(t, dtype=float)
    tt = np.broadcast_to(tt if tt.ndim == 2 else tt.reshape(1, -1), (K, tt.shape[-1] if tt.ndim else 1))
    errors: dict[int, str] = {}
    finite = np.all(np.isfinite(I) & np.isfinite(M) & np.isfinite(w0), axis=1)
    I1, I2, I3 = (np.where(finite, v, 1.0) for v in I.T)
    # T&L Eq. 5c
    with np.errstate(divide="ignore", invalid="ignore"):
        k1 = (I3 - I2) / I1
        k2 = (I3 - I1) / I2
    bad = ~finite | ~(I1 > 0) | ~(I2 > 0) | ~(I3 > 0) | ~(k1 * k2 > 0) | (M[:, 2] == 0)
    bad |= ~np.all(np.isfinite(tt), axis=1) | np.any(tt < 0, axis=1)
    for k in np.flatnonzero(bad):
        if not finite[k]:
            errors[int(k)] = "inertia, torque and omega0 must be finite"
        elif not (I[k] > 0).all():
            errors[int(k)] = f"principal moments of inertia must be > 0, got {I[k].tolist()}"
        elif not k1[k] * k2[k] > 0:
            errors[int(k)] = (f"the spin-up solution needs axis 3 to be the axis of largest (or least) inertia; "
                              f"got I = {I[k].tolist()} kg m^2, k1 = {k1[k]:g}, k2 = {k2[k]:g}")
        elif M[k, 2] == 0:
            errors[int(k)] = "M3 = 0: zero_order_batch needs M3 != 0 (use zero_order)"
        else:
            errors[int(k)] = "t must be finite and >= 0"
    k1 = np.where(bad, 0.5, k1)
    k2 = np.where(bad, 0.5, k2)
    M1, M2 = M[:, 0], M[:, 1]
    M3 = np.where(bad, 1.0, M[:, 2])
    w = np.where(bad[:, None], 0.0, w0)
    sk = np.where(k1 > 0, 1.0, -1.0)
    a1, a2 = np.sqrt(np.abs(k1)), np.sqrt(np.abs(k2))
    k = a1 * a2
    col = lambda v: np.asarray(v)[:, None]  # noqa: E731
    # T&L Eq. 5a-5c
    Om0 = col(w[:, 0] * a2 + 1j * w[:, 1] * a1)
    G = a2 * M1 / I1 + 1j * a1 * M2 / I2
    rho = sk * k * I3 / M3
    F = col(G * I3 / M3)
    dtau = col(M3 / I3) * np.where(bad[:, None], 0.0, tt)
    tau0 = col(w[:, 2])
    Om = _chirp_solution_arr(tau0, dtau, col(rho), F, Om0)
    out = np.stack([Om.real / col(a2), Om.imag / col(a1), tau0 + dtau], axis=-1)  # T&L Eq. 3
    out[bad] = np.nan
    return out, errors

def _omega_out(Om, w3, p, scalar):
    out = np.stack([Om.real / p.sqrt_k2, Om.imag / p.sqrt_k1, w3], axis=-1)
    return out[0] if scalar else out


def zero_order(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> NDArray[np.float64]:
    """Zero-order angular velocity, T&L Eqs. 3 and 6.

    Exact solution of the spin-up model (Euler's equations with
    ``d omega_3/dt = M3/I3``); exact for the full Euler equations when
    ``I1 = I2``. Valid for spin-up (``sgn M3 = sgn omega_3(0)``), spin-down
    (``rho < 0`` in the paper's terms, including omega_3 passing through zero)
    and ``M3 = 0`` (then ``Omega(t) = e^{i nu t} Omega(0) + G (e^{i nu t}-1)/(i nu)``,
    the limit of Eq. 6, with ``nu = k omega_3(0)``).

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s, ``>= 0``.
    inertia : array_like, shape (3,)
        ``I1, I2, I3``, kg m^2 (axis 3 the spin axis, largest or least inertia).
    torque : array_like, shape (3,)
        Constant body-fixed torque ``M1, M2, M3``, N m.
    omega0 : array_like, shape (3,)
        ``omega(0)``, body components, rad/s.

    Returns
    -------
    omega : ndarray, shape (N, 3) (or (3,) for scalar t)
        Body rate, body components, rad/s.

    Raises
    ------
    ValueError
        See :func:`spinup_parameters`; negative or non-finite t.
    """
    t1, scalar = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    dtau_t = p.dtau_dt * t1
    tau = p.tau0 + dtau_t  # T&L Eq. 3: omega_3^0(t) = (M3/I3) t + omega_3(0)
    if p.dtau_dt == 0.0:
        # M3 = 0: dOmega/dt = G + i nu0 Omega, nu0 = sk k omega_3(0) constant.
        nu0 = p.sk * p.k * p.tau0
        e = np.exp(1j * nu0 * t1)
        # (e^{i nu0 t} - 1)/(i nu0) = t e^{i nu0 t/2} sinc(nu0 t/(2 pi)), finite at nu0 = 0
        Om = e * p.Omega_init + p.G * t1 * np.exp(0.5j * nu0 * t1) * np.sinc(nu0 * t1 / (2 * np.pi))
    else:
        Om = _chirp_solution(p.tau0, dtau_t, p.rho, p.F, p.Omega_init)
    return _omega_out(Om, tau, p, scalar)


# ----------------------------------------------------------------------------
# First order (T&L Sec. 3.3-3.4)
# ----------------------------------------------------------------------------


class _Canon(NamedTuple):
    """Canonical form: tau > 0, rho > 0 (see :func:`_canonical`)."""

    tau: NDArray  # |tau|, rad/s
    dtau: NDArray  # tau - tau0 (canonical), rad/s
    tau0: float
    rho: float
    F: complex
    Om: complex  # Omega(tau0)
    eps: float
    s3: float  # sgn(omega_3(0))
    neg: bool  # rho < 0: conjugated


def _canonical(t1, p: SpinupParameters, name: str) -> _Canon:
    """Map the case to ``tau > 0, rho > 0`` (derived here; T&L Sec. 3.1 "similarly").

    With ``tau = s3 tau'`` (``s3 = sgn tau0``), ``d/dtau' = s3 d/dtau``, Eq. 11 becomes
    ``dOmega/dtau' = s3 F + i rho (s3 omega_3) Omega``; if ``rho < 0`` its conjugate is
    ``dconj(Omega)/dtau' = conj(s3 F) + i |rho| (s3 omega_3) conj(Omega)``. From Eq. 9,
    ``s3 omega_3 = tau' + eps sgn(rho) Im int_{tau0'}^{tau'} Omega''^2 du'``, so the
    canonical problem has ``F'' = conj^[rho<0](s3 F)``, ``rho'' = |rho|``,
    ``eps'' = sgn(rho) eps`` and ``omega_3 = s3 omega_3''``.
    """
    if p.dtau_dt == 0.0:
        raise ValueError(
            "first-order solutions (T&L Sec. 3.3-3.4) divide by M3 (rho = k I3/M3); with "
            "M3 = 0 use zero_order (the exact linear solution of the spin-up model) or "
            "rigidspin.numerical.propagate."
        )
    if p.tau0 == 0.0:
        raise ValueError(
            f"{name}: the first-order terms divide by tau0 = omega_3(0), which is 0; use "
            "zero_order or rigidspin.numerical.propagate."
        )
    tau = p.tau0 + p.dtau_dt * t1
    tmax = t1.max() if t1.size else 0.0
    tau_end = p.tau0 + p.dtau_dt * tmax
    if np.sign(tau_end) != np.sign(p.tau0):
        t_zero = -p.tau0 / p.dtau_dt
        raise ValueError(
            f"{name}: omega_3^0 = {p.tau0:g} + ({p.dtau_dt:g}) t reaches 0 at t = {t_zero:g} s "
            f"<= max(t) = {tmax:g} s; the first-order terms (1/tau, ln tau, Ei) are undefined "
            "there. Use zero_order (exact for the spin-up model through omega_3 = 0) or "
            "rigidspin.numerical.propagate."
        )
    # The first-order terms carry absolute phases rho tau^2/2 (e^{i rho tau0^2}, Ei(rho tau0^2/2), Fresnel
    # integrals at tau sqrt(rho/pi)), each rounded to ~eps of its size: past 2^52 rad (a weak M3 makes rho =
    # k I3/M3 huge) not one digit of them is left (and rho^2 overflows near M3 ~ 1e-300)
    with np.errstate(over="ignore"):
        big = 0.5 * abs(p.rho) * max(p.tau0 * p.tau0, tau_end * tau_end)
    if not big < MAX_PHASE:
        raise ValueError(
            f"{name}: the phase rho omega_3^2/2 of the first-order terms reaches {big:.3g} rad (rho = k I3/M3 = "
            f"{p.rho:.3g}: M3 is weak for this spin), beyond 2^52 rad, where double precision keeps no digit of "
            "it; use zero_order or rigidspin.numerical.propagate.")
    s3 = float(np.sign(p.tau0))
    neg = p.rho < 0
    return _Canon(
        tau=s3 * tau,
        dtau=s3 * p.dtau_dt * t1,
        tau0=abs(p.tau0),
        rho=abs(p.rho),
        F=complex(_conj_if(s3 * p.F, neg)),
        Om=complex(_conj_if(p.Omega_init, neg)),
        eps=p.epsilon * (-1.0 if neg else 1.0),
        s3=s3,
        neg=neg,
    )


class _FirstOrderTerms(NamedTuple):
    r0: complex
    r1: complex
    r2: complex
    b1: float
    b3: float
    b0: float
    b2: float
    alpha0: float
    B0: complex


def _h0(c: _Canon, tau):
    """``h_0 = int_{tau0}^{tau} exp(i rho u^2) du`` (T&L Sec. 3.3), canonical."""
    q2 = np.sqrt(2 * c.rho / np.pi)
    return np.conj(_fresnel_diff(tau * q2, c.tau0 * q2)) / q2


def _h2(c: _Canon, tau):
    """``h_2 = int_{tau0}^{tau} exp(i rho u^2/2)/u du = [Ei(rho tau0^2/2) - Ei(rho tau^2/2)]/2``."""
    return 0.5 * (ei(0.5 * c.rho * c.tau0**2) - ei(0.5 * c.rho * tau**2))


def _terms(c: _Canon) -> _FirstOrderTerms:
    rho, tau0, F, eps = c.rho, c.tau0, c.F, c.eps
    q = np.sqrt(rho / np.pi)
    q2 = np.sqrt(2 * rho / np.pi)
    x0 = tau0 * q
    x20 = tau0 * q2
    P0 = complex(exp_i_pi_half_sq(x0))  # exp(-i rho tau0^2/2)
    # Omega_0 = Omega(tau0) exp(-i rho tau0^2/2) (T&L Eq. 6);
    # C = Omega_0 - i F/(rho tau0) exp(-i rho tau0^2/2)  (bracket of r0, r2)
    C = P0 * (c.Om - 1j * F / (rho * tau0))
    r0 = C * C  # T&L Sec. 3.3, r_0
    r1 = -(F * F) / rho**2  # r_1
    r2 = 2j * F * C / rho  # r_2
    tail20 = complex(fresnel_tail(x20))
    tail0 = complex(fresnel_tail(x0))
    # T&L Eq. 20: A_0^0 = -i/(2 rho) exp(i rho tau0^2),
    # A_0^1 = sqrt(pi/2rho) [(1+i)/2 - conj E(tau0 sqrt(2rho/pi))] = -conj(tail)/q2  (tau0 > 0)
    A00 = -0.5j * np.conj(complex(exp_i_pi_half_sq(x20))) / rho
    A01 = -np.conj(tail20) / q2
    # T&L Eq. 21: A_1^0 = ln(tau0) - 1, A_1^1 = 1/tau0
    A10 = np.log(tau0) - 1.0
    A11 = 1.0 / tau0
    # T&L Sec. 3.3: A_2^0 = -sqrt(pi/rho) [(1+i)/2 - conj E(tau0 sqrt(rho/pi))] = conj(tail)/q,
    # A_2^1 = Ei(rho tau0^2/2)/2
    A20 = np.conj(tail0) / q
    A21 = 0.5 * complex(ei(0.5 * rho * tau0**2))
    # T&L Eq. 22 coefficients and Eq. 23's b_3
    b0 = eps * (r0 * A00 + r1 * A10 + r2 * A20).imag
    b1 = eps * (r0 * A01 + r1 * A11 + r2 * A21).imag
    b2 = -eps * r1.imag
    b3 = eps * (r0 * A00 - r1 + r2 * A20).imag
    # T&L Sec. 3.4: B_0 = Omega_0^0 + F sqrt(pi/rho) sgn(tau0) [(1-i)/2 - E(sigma_0)]
    B0 = P0 * c.Om - (F / q) * tail0
    # alpha_0 = eps sqrt(pi/2rho) sgn(tau0) Im{B_0^2 [(1+i)/2 - conj E(tau0 sqrt(2rho/pi))]}
    alpha0 = eps * (B0 * B0 * A01).imag
    return _FirstOrderTerms(r0, r1, r2, float(b1), float(b3), float(b0), float(b2),
                            float(alpha0), B0)


def _first_order_omega3(c: _Canon, T: _FirstOrderTerms, tau):
    """T&L Eq. 10 with the asymptotic [Omega^0]^2 = r0 e^{i rho tau^2} + r1/tau^2 + r2 e^{i rho tau^2/2}/tau."""
    h0 = _h0(c, tau)
    h1 = 1.0 / c.tau0 - 1.0 / tau  # h_1
    h2 = _h2(c, tau)
    return tau + c.eps * (T.r0 * h0 + T.r1 * h1 + T.r2 * h2).imag


def _finish(c: _Canon, Omh, w3h, p, scalar):
    Om = _conj_if(Omh, c.neg)
    return _omega_out(Om, c.s3 * w3h, p, scalar)


def first_order(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> NDArray[np.float64]:
    """First-order angular velocity, T&L Sec. 3.3 (general theory, Eqs. 10-23).

    ``omega_3`` is Eq. 10 with the asymptotic ``[Omega^0]^2`` (r_0, r_1, r_2 and
    h_0, h_1, h_2 of Sec. 3.3). ``omega_1, omega_2`` come from Eq. 12 with the
    secular phase of Eq. 23, ``int omega_3 = tau^2/2 - tau0^2/2 + b_3 + b_1 tau``:
    ``Omega = Omega(tau0) e^{i rho (tau~^2 - tau~0^2)/2} e^{i rho (b_3 + b_1 tau0)}
    + e^{i rho tau~^2/2} F sqrt(pi/rho) [E(sigma~) - E(sigma~0)]``, ``tau~ = tau + b_1``.
    The factor ``e^{i rho (b_3 + b_1 tau0)}`` is the asymptotic phase offset of
    Eq. 23 (Eq. 23 is not 0 at tau0); it makes the result at t = 0 differ
    from omega(0) by ``|Omega(tau0)| |rho (b_3 + b_1 tau0)|`` (approx.), traded
    for accuracy at large t. See :func:`first_order_simplified` for Eq. 25.

    Spin-down and negative omega_3 use the canonical map of :func:`_canonical`.

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s, ``>= 0``.
    inertia, torque, omega0 : array_like, shape (3,)
        kg m^2, N m, rad/s (see :func:`zero_order`).

    Returns
    -------
    omega : ndarray, shape (N, 3) (or (3,))
        rad/s, body components.

    Raises
    ------
    ValueError
        ``M3 = 0``, ``omega_3(0) = 0``, or ``omega_3^0`` reaching 0 within
        ``[0, max t]`` (the terms 1/tau, ln tau, Ei(rho tau^2/2) are undefined);
        and the cases of :func:`spinup_parameters`.
    """
    t1, scalar = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    c = _canonical(t1, p, "first_order")
    T = _terms(c)
    w3h = _first_order_omega3(c, T, c.tau)
    # T&L Eq. 23 in Eq. 12 -> shifted Fresnel form, tau~ = tau + b_1,
    # gamma_0 = tau0^2 + b_1^2 - 2 b_3 (the homogeneous phase e^{i rho(b_3 + b_1 tau0)})
    Omh = _chirp_solution(c.tau0 + T.b1, c.dtau, c.rho, c.F, c.Om,
                          phase0=c.rho * (T.b3 + T.b1 * c.tau0))
    return _finish(c, Omh, w3h, p, scalar)


def first_order_simplified(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> NDArray[np.float64]:
    """First-order angular velocity, T&L Sec. 3.4 (simplified, Eq. 25).

    ``Omega^0 ~ B_0 e^{i rho tau^2/2}`` (the forced part replaced by its
    asymptotic constant), ``omega_3 = tau + eps Im(B_0^2 h_0(tau))`` (Eq. 10 with
    that Omega^0; it tends to the paper's ``tau + alpha_0`` and equals
    ``omega_3(0)`` at t = 0), and Eq. 25 with ``tau~ = tau + alpha_0`` for
    ``omega_1, omega_2`` (which reproduces omega_1(0), omega_2(0) exactly).
    Intended for ``rho_0 << 1`` (T&L Sec. 3.4).

    Parameters and returns as :func:`first_order`; same ``ValueError`` cases.
    """
    t1, scalar = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    c = _canonical(t1, p, "first_order_simplified")
    T = _terms(c)
    w3h = c.tau + c.eps * (T.B0 * T.B0 * _h0(c, c.tau)).imag
    # T&L Eq. 25
    Omh = _chirp_solution(c.tau0 + T.alpha0, c.dtau, c.rho, c.F, c.Om)
    return _finish(c, Omh, w3h, p, scalar)


# ----------------------------------------------------------------------------
# Error bound (T&L Sec. 4) and first-order estimate
# ----------------------------------------------------------------------------


def zero_order_error_bound(
    t: ArrayLike,
    inertia: ArrayLike,
    torque: ArrayLike,
    omega0: ArrayLike,
    *,
    printed: bool = False,
) -> NDArray[np.float64]:
    """A-priori bound on the zero-order error, T&L Lemma 4.1, Thm. 4.1, Cor. 4.1.

    Bounds ``||omega_exact(t) - omega_zero(t)||_2`` (Euclidean norm of the
    body-rate error vector, rad/s), where omega_exact solves the full Euler
    equations (T&L Eq. 1 / 26) and omega_zero is :func:`zero_order`. For each
    ``t_i`` the theorem is applied with horizon ``T = t_i`` (valid, and tighter
    than one ``T = max t``).

    Constants (T&L Lemma 4.1-4.2), with ``x = (I1 w1, I2 w2, I3 w3)`` the
    angular momentum in body axes, ``a3 = (I1-I2)/(I1 I2)`` etc. (Eq. 27c):
    ``B = ||M|| T + ||x(0)||``; ``M_g = |a3| B^2``; ``B_1`` bounds
    ``|x_j^0|`` on [0, T] -- here from the closed form (``|Omega^0| <=
    |Omega(0)| + min(|G| T, 2 E_max |F| sqrt(pi/|rho|))`` with ``E_max >= sup|E|``),
    since the paper's ``max_t`` over samples would not be a bound;
    ``B_0 = max(B, B_1)``; ``L = 3 max(|a1|, |a2|) B_0``; ``K = max(1/I_j)``.

    Gronwall's lemma applied to Eq. 37, ``e(t) <= L int_0^t e + M_g t``, gives
    ``e(t) <= (M_g/L)(e^{L t} - 1)`` (derived here: the solution of
    ``u' = L u + M_g``, ``u(0) = 0``). The printed Eq. 38/39,
    ``(M_g/L) e^{L t}``, is also a valid bound but looser by ``K M_g/L``
    (and non-zero at t = 0); ``printed=True`` returns it.

    Parameters
    ----------
    t : float or array_like, shape (N,)
        Times, s, ``>= 0``.
    inertia, torque, omega0 : array_like, shape (3,)
        kg m^2, N m, rad/s.
    printed : bool
        Return the paper's printed ``K (M_g/L) e^{L t}`` instead.

    Returns
    -------
    bound : ndarray, shape (N,) (or float for scalar t)
        rad/s; ``inf`` where ``e^{L t}`` overflows (the bound is then useless,
        which is typical: it grows like ``exp(L t)``).
    """
    t1, scalar = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    I, M, w0 = _as_inputs(inertia, torque, omega0)
    I1, I2, I3 = I
    # T&L Eq. 27c
    a1 = (I2 - I3) / (I2 * I3)
    a2 = (I3 - I1) / (I3 * I1)
    a3 = (I1 - I2) / (I1 * I2)
    x0 = I * w0  # Eq. 27a
    # Lemma 4.1: ||x(t)|| <= ||u|| T + ||x(0)|| = B
    B = np.linalg.norm(M) * t1 + np.linalg.norm(x0)
    # Lemma 4.2: ||g(x)|| <= |a3| B^2 = M_g
    Mg = abs(a3) * B**2
    # B_1: bound of |x_j^0| on [0, T] from Eq. 6 (|int e^{-i rho u^2/2}| <= |tau - tau0|
    # and <= 2 E_max sqrt(pi/|rho|))
    forced = np.abs(p.G) * t1
    if p.dtau_dt != 0.0 and np.abs(p.G) > 0:
        forced = np.minimum(forced, 2 * FRESNEL_E_MAX * np.abs(p.F) * np.sqrt(np.pi / abs(p.rho)))
    Om_max = np.abs(p.Omega_init) + forced
    B1 = np.maximum(np.maximum(I1 * Om_max / p.sqrt_k2, I2 * Om_max / p.sqrt_k1),
                    np.maximum(abs(I3 * w0[2]), np.abs(I3 * w0[2] + M[2] * t1)))  # (max is exact: any order)
    B0 = np.maximum(B, B1)
    L = 3.0 * max(abs(a1), abs(a2)) * B0  # L = 3R
    K = 1.0 / I.min()  # Cor. 4.1
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        if printed:
            # T&L Eq. 39 as printed
            out = K * Mg / L * np.exp(L * t1)
        else:
            # Gronwall on Eq. 37: (M_g/L)(e^{Lt} - 1); limit M_g t as L -> 0
            out = np.where(L > 0, K * Mg * np.expm1(L * t1) / np.where(L > 0, L, 1.0), K * Mg * t1)
        out = np.where(np.isnan(out), np.inf, out)
    return float(out[0]) if scalar else out


def first_order_error_estimate(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike
) -> NDArray[np.float64]:
    """Estimate (NOT a bound) of ``||omega_exact(t) - first_order(t)||_2``, rad/s.

    Built from the size of what the first-order theory neglects:

    - a frequency error ``d b_1``: the second iteration of Sec. 3.3 (the
      constants recomputed about the first-order solution, tau0 -> tau0 + b_1 and
      Omega(tau0) -> Omega(tau0) e^{i rho (b_3 + b_1 tau0)}) changes b_1 by
      ``d b_1``; it drifts the transverse phase by ``rho |d b_1| |tau - tau0|``;
    - the dropped logarithm of Eq. 22, phase ``rho |b_2 ln(tau/tau0)|``;
    - the asymptotic offset of Eq. 23, phase ``rho |b_3 + b_1 tau0|``;
    - for omega_3, ``|d b_1|`` plus the misplaced oscillation of Eq. 10,
      amplitude ``|eps| |Omega|^2 / (2 rho tau)`` times ``min(2, 2 phi_0)`` with
      ``phi_0 = rho |b_1| |tau - tau0|`` the phase error of the zero-order
      Omega^0 that Eq. 10 integrates.

    The transverse error is ``|Omega| min(2, phi) / min(sqrt|k1|, sqrt|k2|)``.
    The estimate is meant to give the right order of magnitude; the tests
    record its ratio to the true error on the paper's example and random cases.

    Parameters and ``ValueError`` cases as :func:`first_order`.

    Returns
    -------
    estimate : ndarray, shape (N,) (or float)
        rad/s.
    """
    t1, scalar = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    c = _canonical(t1, p, "first_order_error_estimate")
    T = _terms(c)
    off = T.b3 + T.b1 * c.tau0
    c2 = c._replace(tau0=c.tau0 + T.b1, Om=c.Om * np.exp(1j * c.rho * off))
    if not c2.tau0 > 0:
        return np.full(t1.shape, np.inf) if not scalar else np.inf
    db1 = abs(_terms(c2).b1 - T.b1)
    dtau = np.abs(c.tau - c.tau0)
    phi = c.rho * (db1 * dtau + abs(T.b2 * np.log(c.tau / c.tau0)) + abs(off))
    # round-off of the absolute phases rho tau^2/2 the terms are built from (a few roundings of each; this term
    # dominates where M3 is weak, rho huge)
    phi = phi + 8 * _EPS * c.rho * np.maximum(c.tau, c.tau0) ** 2 / 2
    Om = np.abs(_chirp_solution(c.tau0 + T.b1, c.dtau, c.rho, c.F, c.Om,
                                phase0=c.rho * off))
    e_tr = Om * np.minimum(2.0, phi) / min(p.sqrt_k1, p.sqrt_k2)
    phi0 = c.rho * abs(T.b1) * dtau + phi
    e_3 = db1 + abs(c.eps) * Om**2 / (2 * c.rho * c.tau) * np.minimum(2.0, 2 * phi0)
    out = np.hypot(e_tr, e_3)
    return float(out[0]) if scalar else out


# ----------------------------------------------------------------------------
# Validity
# ----------------------------------------------------------------------------


def validity_warnings(
    t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike, *, informational: bool = True
) -> list[str]:
    """The assumptions of T&L Sec. 2-3 checked on one case, as sentences.

    Checks: the axis ordering ``I3 > I1 >= I2`` (Sec. 2); the spin-up
    conditions of Eq. 2 and ``sgn M3 = sgn omega_3(0)``; small ``rho_0``
    (Sec. 2); omega_3^0 not reaching zero within ``[0, max t]`` (Sec. 5); the
    asymptotic expansion (Eq. 13) used by the first-order terms,
    ``|rho| tau^2 >> 1`` over the span; the size of the neglected term of
    Eq. 7 at t = 0 for the zero order of an asymmetric body.

    Parameters
    ----------
    t : float or array_like
        Output times, s (only the span ``[0, max t]`` is used).
    inertia, torque, omega0 : array_like, shape (3,)
        kg m^2, N m, rad/s.

    informational : bool
        Also the advice that is no failed assumption: the axis-ordering note where it is
        only a labelling (``I3`` largest but ``I1 < I2``: the formulas hold for either
        labelling of the transverse axes), and the size of Eq. 7's neglected term for the
        zero order (a term that the first order and the attitude estimate both account
        for). Without it, every sentence is an assumption that fails, and ``auto`` accepts
        no error *estimate* of a case that has one (:func:`validity_mask`, vectorised).

    Returns
    -------
    list of str
        Empty when every assumption holds.

    Raises
    ------
    ValueError
        Where no formula is defined (see :func:`spinup_parameters`).
    """
    return [text for text, assumption in validity_checks(t, inertia, torque, omega0) if informational or assumption]


def validity_checks(t: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike) -> list[tuple[str, bool]]:
    """:func:`validity_warnings` as ``(sentence, failed assumption)`` pairs, from one pass: the sentences with
    ``informational=True`` are all of them, those with ``informational=False`` the pairs marked True."""
    t1, _ = as_times(t, nonnegative=True)
    p = spinup_parameters(inertia, torque, omega0)
    I, M, w0 = _as_inputs(inertia, torque, omega0)
    I1, I2, I3 = I
    M1, M2, M3 = M
    T = float(t1.max()) if t1.size else 0.0
    out: list[tuple[str, bool]] = []

    def add(text: str, assumption: bool = True) -> None:
        out.append((text, bool(assumption)))

    if not (I3 > I1 >= I2):
        add(
            f"T&L assume I3 > I1 >= I2 (spin about the axis of largest inertia); got "
            f"I = ({I1:g}, {I2:g}, {I3:g}) kg m^2"
            + (" (axis 3 is the axis of least inertia: the zero order is still the exact "
               "solution of the spin-up model; the first-order forms are extended there by "
               "this library, not by the paper)."
               if p.sk < 0 else "."),
            p.sk < 0,  # the minor axis fails an assumption; I1 < I2 with I3 largest is only a labelling
        )
    if M1**2 + M2**2 > M3**2:
        add(
            f"spin-up condition (T&L Eq. 2) violated: M1^2 + M2^2 = {M1**2 + M2**2:.4g} > "
            f"M3^2 = {M3**2:.4g} N^2 m^2 (torque more than 45 deg from axis 3)."
        )
    h12 = (I1 * w0[0]) ** 2 + (I2 * w0[1]) ** 2
    h3 = (I3 * w0[2]) ** 2
    if h12 > h3:
        add(
            f"spin-up condition (T&L Eq. 2) violated: I1^2 w1(0)^2 + I2^2 w2(0)^2 = {h12:.4g} > "
            f"I3^2 w3(0)^2 = {h3:.4g} (kg m^2/s)^2 (angular momentum more than 45 deg from axis 3)."
        )
    if M3 == 0:
        add("M3 = 0: no spin-up; the zero order is the exact M3 = 0 limit of the "
                   "spin-up model; the first-order solutions are undefined.")
    elif w0[2] == 0:
        add("omega_3(0) = 0: rho_0 is infinite and the first-order solutions are "
                   "undefined (they divide by tau0).")
    elif np.sign(M3) != np.sign(w0[2]):
        add(
            f"spin-down: sgn(M3) = {np.sign(M3):+.0f} differs from sgn(omega_3(0)) = "
            f"{np.sign(w0[2]):+.0f} (T&L treat spin-up; Sec. 5 says the solution holds for "
            "spin-down while omega_1(0), omega_2(0) are small and omega_3 keeps its sign)."
        )
    if np.isfinite(p.rho0) and p.rho0 > 0.1:
        add(
            f"rho_0 = sqrt(M1^2 + M2^2)/(I3 omega_3(0)^2) = {p.rho0:.3g} rad is not small "
            "(T&L Sec. 2 assume rho_0 << 1; threshold used here 0.1 rad)."
        )
    if M3 != 0:
        tau_end = w0[2] + M3 / I3 * T
        if w0[2] != 0 and np.sign(tau_end) != np.sign(w0[2]):
            add(
                f"omega_3^0 = {w0[2]:g} + ({M3 / I3:.4g}) t passes through zero at t = "
                f"{-w0[2] * I3 / M3:.4g} s, within [0, {T:g}] s: the first-order solutions are "
                "undefined and the zero order (exact for the spin-up model) may be far from "
                "the full dynamics there."
            )
        else:
            tau_min = min(abs(w0[2]), abs(tau_end))
            if tau_min > 0:
                small = 1.0 / (abs(p.rho) * tau_min**2)
                if small > 0.1:
                    add(
                        f"1/(|rho| tau^2) reaches {small:.3g} (> 0.1) at |omega_3^0| = "
                        f"{tau_min:.4g} rad/s: the asymptotic Fresnel expansion (T&L Eq. 13) "
                        "behind the first-order terms is inaccurate."
                    )
    if I1 != I2:
        g0 = abs((I1 - I2) / I3 * w0[0] * w0[1])
        if g0 > 0.1 * abs(M3 / I3) and g0 > 0:
            add(
                f"asymmetric body (e = (I1-I2)/I3 = {p.e:.3g}) with transverse initial rates: the "
                f"neglected term of T&L Eq. 7 is g(0) = {g0:.3g} rad/s^2 vs M3/I3 = "
                f"{abs(M3 / I3):.3g} rad/s^2; the zero order degrades quickly (use the first-order method).",
                False,  # advice: the first order and the attitude estimate account for this term
            )
    return out


def validity_mask(t_final: ArrayLike, inertia: ArrayLike, torque: ArrayLike, omega0: ArrayLike) -> NDArray[np.bool_]:
    """True for each of K cases (rows of ``(K, 3)`` arrays, ``t_final`` (K,) or scalar) where
    :func:`validity_warnings` with ``informational=False`` is not empty: an assumption of T&L fails,
    so ``auto`` does not accept an error estimate there. Vectorised, for :func:`rigidspin.solve_batch`;
    tested against :func:`validity_warnings` row by row."""
    I = np.asarray(inertia, dtype=float).reshape(-1, 3)
    K = I.shape[0]
    M = np.broadcast_to(np.asarray(torque, dtype=float).reshape(-1, 3), (K, 3))
    w0 = np.broadcast_to(np.asarray(omega0, dtype=float).reshape(-1, 3), (K, 3))
    T = np.broadcast_to(np.asarray(t_final, dtype=float).reshape(-1), (K,))
    I1, I2, I3 = I.T
    M1, M2, M3 = M.T
    w1, w2, w3 = w0.T
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        k1, k2 = (I3 - I2) / I1, (I3 - I1) / I2
        bad = ~(I3 > I1) & (k1 < 0)  # the minor axis (the labelling note alone does not count)
        bad |= M1**2 + M2**2 > M3**2
        bad |= (I1 * w1) ** 2 + (I2 * w2) ** 2 > (I3 * w3) ** 2
        bad |= (M3 == 0) | (w3 == 0) | (np.sign(M3) != np.sign(w3))
        rho0 = np.where(w3 != 0, np.hypot(M1, M2) / (I3 * w3**2), np.inf)
        bad |= np.isfinite(rho0) & (rho0 > 0.1)
        tau_end = w3 + M3 / I3 * T
        through = (M3 != 0) & (w3 != 0) & (np.sign(tau_end) != np.sign(w3))
        bad |= through
        rho = np.abs(np.sqrt(np.abs(k1 * k2)) * I3 / M3)
        tau_min = np.minimum(np.abs(w3), np.abs(tau_end))
        bad |= (M3 != 0) & ~through & (tau_min > 0) & (1.0 / (rho * tau_min**2) > 0.1)
    return bad
