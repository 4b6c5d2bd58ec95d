"""Attitude representations and conversions.

Conventions (``shared/CASES.md``):

- ``R_NB`` maps body components to inertial components, ``v_N = R_NB @ v_B``.
- Quaternions are scalar-last ``[x, y, z, w]`` (as scipy's ``Rotation``) unless
  ``scalar_first=True``; they describe the same rotation as ``R_NB``.
- ``euler312 = [phi_x, phi_y, phi_z]`` is Beck & Longuski's 3-1-2 sequence,
  ``R_NB = Rz(phi_z) @ Rx(phi_x) @ Ry(phi_y)`` (their Eq. 47).
- Stereographic rotation variables ``w_k`` (Romano 2008, Eq. 12): row ``k`` of
  ``R_NB`` is the inertial axis ``n_k`` in body components, and
  ``w_k = (r_k2 - i r_k1) / (1 + r_k3)``.

Every function is vectorised over leading axes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # scipy.spatial is imported where it is used: it is 0.36 s of `import rigidspin` otherwise
    from scipy.spatial.transform import Rotation

__all__ = [
    "skew",
    "unskew",
    "rot_x",
    "rot_y",
    "rot_z",
    "dcm_from_quaternion",
    "quaternion_from_dcm",
    "dcm_from_euler312",
    "euler312_from_dcm",
    "dcm_from_stereographic",
    "stereographic_from_dcm",
    "to_rotation",
    "from_rotation",
    "rotation_angle_between",
    "orthonormality_error",
    "axis_angle_dcm",
]


def skew(v: ArrayLike) -> NDArray[np.float64]:
    """Skew-symmetric matrix with ``skew(a) @ b == cross(a, b)``.

    This is Romano's Omega(omega) of Eq. 5: for ``omega = [p, q, r]``
    ``[[0, -r, q], [r, 0, -p], [-q, p, 0]]``. Shape ``(..., 3) -> (..., 3, 3)``.
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def unskew(S: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`skew` (uses the antisymmetric part of ``S``)."""
    S = np.asarray(S, dtype=float)
    return 0.5 * np.stack(
        [S[..., 2, 1] - S[..., 1, 2], S[..., 0, 2] - S[..., 2, 0], S[..., 1, 0] - S[..., 0, 1]],
        axis=-1,
    )


def _elementary(angle: ArrayLike, axis: int) -> NDArray[np.float64]:
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def rot_x(angle: ArrayLike) -> NDArray[np.float64]:
    """Active rotation by ``angle`` (rad) about x: ``[[1,0,0],[0,c,-s],[0,s,c]]``."""
    return _elementary(angle, 0)


def rot_y(angle: ArrayLike) -> NDArray[np.float64]:
    """Active rotation by ``angle`` (rad) about y: ``[[c,0,s],[0,1,0],[-s,0,c]]``."""
    return _elementary(angle, 1)


def rot_z(angle: ArrayLike) -> NDArray[np.float64]:
    """Active rotation by ``angle`` (rad) about z: ``[[c,-s,0],[s,c,0],[0,0,1]]``."""
    return _elementary(angle, 2)


def axis_angle_dcm(axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of an active rotation by ``angle`` about unit ``axis``.

    Rodrigues: ``R = I + sin(a) K + (1 - cos(a)) K^2`` with ``K = skew(axis)``.
    ``axis`` (..., 3) unit, ``angle`` (...) rad, broadcast together.
    """
    axis = np.asarray(axis, dtype=float)
    angle = np.asarray(angle, dtype=float)
    K = skew(axis)
    s = np.sin(angle)[..., None, None]
    c1 = (2.0 * np.sin(0.5 * angle) ** 2)[..., None, None]  # 1 - cos, no cancellation
    return np.eye(3) + s * K + c1 * (K @ K)


def dcm_from_quaternion(q: ArrayLike, *, scalar_first: bool = False) -> NDArray[np.float64]:
    """``R_NB`` from a quaternion (normalised first). ``(..., 4) -> (..., 3, 3)``."""
    q = np.asarray(q, dtype=float)
    if scalar_first:
        q = np.concatenate([q[..., 1:], q[..., :1]], axis=-1)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def quaternion_from_dcm(R: ArrayLike, *, scalar_first: bool = False) -> NDArray[np.float64]:
    """Unit quaternion of ``R_NB`` (scalar-last unless ``scalar_first``), with w >= 0.

    Uses scipy's robust (Shepperd-type) conversion. ``(..., 3, 3) -> (..., 4)``.
    """
    R = np.asarray(R, dtype=float)
    shape = R.shape[:-2]
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat()
    q = np.where(q[:, 3:4] < 0, -q, q)
    q = q.reshape(shape + (4,))
    if scalar_first:
        q = np.concatenate([q[..., 3:], q[..., :3]], axis=-1)
    return q


def dcm_from_euler312(angles: ArrayLike) -> NDArray[np.float64]:
    """``R_NB = Rz(phi_z) Rx(phi_x) Ry(phi_y)`` (Beck & Longuski Eq. 47).

    ``angles = [phi_x, phi_y, phi_z]`` in rad, shape ``(..., 3)``.
    """
    a = np.asarray(angles, dtype=float)
    cx, sx = np.cos(a[..., 0]), np.sin(a[..., 0])
    cy, sy = np.cos(a[..., 1]), np.sin(a[..., 1])
    cz, sz = np.cos(a[..., 2]), np.sin(a[..., 2])
    # the product Rz(phi_z) Rx(phi_x) Ry(phi_y) written out (one pass, no stacked 3x3 products):
    # Rx Ry = [[cy, 0, sy], [sx sy, cx, -sx cy], [-cx sy, sx, cx cy]]
    R = np.empty(a.shape[:-1] + (3, 3))
    sxsy, sxcy = sx * sy, sx * cy
    R[..., 0, 0] = cz * cy - sz * sxsy
    R[..., 0, 1] = -sz * cx
    R[..., 0, 2] = cz * sy + sz * sxcy
    R[..., 1, 0] = sz * cy + cz * sxsy
    R[..., 1, 1] = cz * cx
    R[..., 1, 2] = sz * sy - cz * sxcy
    R[..., 2, 0] = -cx * sy
    R[..., 2, 1] = sx
    R[..., 2, 2] = cx * cy
    return R


def row_norm(a: NDArray) -> NDArray[np.float64]:
    """``np.linalg.norm(a, axis=-1)`` of rows of 3: the same squares summed in the same order (the same bits,
    tested), without its generic path (a third of its time on 1,000 rows)."""
    return np.sqrt(a[..., 0] * a[..., 0] + a[..., 1] * a[..., 1] + a[..., 2] * a[..., 2])


def euler312_from_dcm(R: ArrayLike) -> NDArray[np.float64]:
    """3-1-2 angles ``[phi_x, phi_y, phi_z]`` of ``R_NB`` (inverse of Eq. 47).

    From Eq. 47: ``R[2,1] = sin(phi_x)``, ``R[2,0] = -cos(phi_x) sin(phi_y)``,
    ``R[2,2] = cos(phi_x) cos(phi_y)``, ``R[0,1] = -sin(phi_z) cos(phi_x)``,
    ``R[1,1] = cos(phi_z) cos(phi_x)``. ``phi_x`` in [-pi/2, pi/2].
    """
    R = np.asarray(R, dtype=float)
    phi_x = np.arctan2(R[..., 2, 1], np.hypot(R[..., 2, 0], R[..., 2, 2]))
    phi_y = np.arctan2(-R[..., 2, 0], R[..., 2, 2])
    phi_z = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    return np.stack([phi_x, phi_y, phi_z], axis=-1)


def stereographic_from_dcm(R: ArrayLike) -> NDArray[np.complex128]:
    """Romano's stereographic variables ``w_k`` (Eq. 12 inverted), ``(..., 3, 3) -> (..., 3)``.

    ``w_k = (r_k2 - i r_k1) / (1 + r_k3)``; infinite (``inf + 0j`` style) at the
    pole ``r_k3 = -1`` (inertial axis k along -sigma_3; papers' erratum 3).
    """
    R = np.asarray(R, dtype=float)
    num = R[..., :, 1] - 1j * R[..., :, 0]
    den = 1.0 + R[..., :, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        w = num / den
    return np.where(den == 0.0, complex(np.inf, 0.0), w)


def dcm_from_stereographic(w: ArrayLike) -> NDArray[np.float64]:
    """``R_NB = [r_kj]`` from ``w_k`` (Romano Eq. 12), ``(..., 3) -> (..., 3, 3)``.

    ``r_k1 = i (w - conj w)/(1+|w|^2)``, ``r_k2 = (w + conj w)/(1+|w|^2)``,
    ``r_k3 = (1-|w|^2)/(1+|w|^2)``. An infinite ``w_k`` maps to ``[0, 0, -1]``.
    """
    w = np.asarray(w, dtype=complex)
    a2 = np.abs(w) ** 2
    den = 1.0 + a2
    finite = np.isfinite(a2)
    wf = np.where(finite, w, 0.0)
    denf = np.where(finite, den, 1.0)
    r1 = np.where(finite, -2.0 * wf.imag / denf, 0.0)
    r2 = np.where(finite, 2.0 * wf.real / denf, 0.0)
    r3 = np.where(finite, (1.0 - np.where(finite, a2, 0.0)) / denf, -1.0)
    return np.stack([r1, r2, r3], axis=-1)


def to_rotation(R: ArrayLike) -> Rotation:
    """scipy ``Rotation`` of ``R_NB`` (maps body vectors to inertial)."""
    from scipy.spatial.transform import Rotation

    R = np.asarray(R, dtype=float)
    return Rotation.from_matrix(R)


def from_rotation(rot: Rotation) -> NDArray[np.float64]:
    """``R_NB`` matrices from a scipy ``Rotation``."""
    return rot.as_matrix()


def rotation_angle_between(R1: ArrayLike, R2: ArrayLike) -> NDArray[np.float64]:
    """Angle (rad, in [0, pi]) of the rotation ``R1^T R2``: the attitude error.

    Computed from the rotation vector of the relative rotation (accurate for
    tiny angles, unlike ``arccos((tr - 1)/2)``). Broadcasts over leading axes.
    """
    R1 = np.asarray(R1, dtype=float)
    R2 = np.asarray(R2, dtype=float)
    D = np.swapaxes(R1, -1, -2) @ R2
    # sin(angle) * axis from the antisymmetric part, cos(angle) from the trace
    s = np.linalg.norm(unskew(D), axis=-1)
    c = 0.5 * (np.trace(D, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)


def orthonormality_error(R: ArrayLike) -> NDArray[np.float64]:
    """``max |R^T R - I|`` per matrix, and ``|det R - 1|`` folded in (max of both).

    One finite 3x3 matrix (the solutions' R0 check on every solve) is done on Python floats: a tenth of the
    cost of numpy's passes on so small an array, the same quantity rounded in another order."""
    R = np.asarray(R, dtype=float)
    if R.shape == (3, 3) and np.isfinite(R).all():
        (a, b, c), (d, e, f), (g, h, i) = R.tolist()
        cols = ((a, d, g), (b, e, h), (c, f, i))
        err = 0.0
        for j in range(3):
            for k in range(j, 3):
                x, y = cols[j], cols[k]
                err = max(err, abs(x[0] * y[0] + x[1] * y[1] + x[2] * y[2] - (1.0 if j == k else 0.0)))
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        return np.float64(max(err, abs(det - 1.0)))
    E = np.swapaxes(R, -1, -2) @ R - np.eye(3)
    return np.maximum(np.abs(E).max(axis=(-1, -2)), np.abs(np.linalg.det(R) - 1.0))


def continuous_quaternions(R_NB: ArrayLike) -> NDArray[np.float64]:
    """Scalar-last quaternions of ``R_NB`` (N, 3, 3), signs chosen so that consecutive ones do not jump (q ~ -q)."""
    q = quaternion_from_dcm(R_NB)
    if q.ndim == 2 and q.shape[0] > 1:
        flip = np.cumsum(np.sum(q[1:] * q[:-1], axis=1) < 0) % 2 == 1
        q[1:][flip] *= -1.0
    return q


def euler312_unwrapped(R_NB: ArrayLike, max_turn_per_step: float) -> tuple[NDArray[np.float64], bool]:
    """3-1-2 angles of ``R_NB`` (N, 3, 3), each unwrapped along the time axis when the body turns by less than
    pi between consecutive samples (``max_turn_per_step``, rad); else wrapped. Returns (angles, unwrapped)."""
    e = euler312_from_dcm(R_NB)
    if e.shape[0] > 1 and max_turn_per_step < np.pi:
        return unwrap_time(e), True
    return e, e.shape[0] <= 1


def unwrap_time(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.unwrap(p, axis=0)`` of float angles, the same values bit for bit (tested): numpy's own steps, its
    ``mod`` (half of its cost) taken only at the steps of pi or more, the only ones it keeps."""
    high = 2 * np.pi / 2  # np.unwrap's interval_high and discont for its default period
    dd = np.diff(p, axis=0)
    jump = ~(np.abs(dd) < high)
    corr = np.zeros_like(dd)
    if jump.any():
        d = dd[jump]
        m = np.mod(d - -high, 2 * np.pi) + -high
        m[(m == -high) & (d > 0)] = high
        corr[jump] = m - d
    up = np.array(p, dtype=float)
    up[1:] = p[1:] + corr.cumsum(axis=0)
    return up
