r"""Equivalent conicity of a tabulated profile pair against amplitude (EN 15302 style).

Everything here is derived from the rolling-radius difference of the table,

.. math:: \Delta r(y) = r(y) - r(-y)

(left wheel at y, right wheel at −y, symmetric profiles; docs/contact-table.md §4, eq. C1),
with r the table's natural cubic spline. For a wheelset oscillating as
:math:`y = \hat y\sin\theta` three numbers are given per amplitude :math:`\hat y`:

* ``secant``: :math:`\Delta r(\hat y)/(2\hat y)` (C2), the figure usually quoted from a table;
* ``harmonic``: the harmonic linearisation (describing function) of :math:`\Delta r`, the
  coefficient of the least-squares / Fourier fundamental over one period (C3),

  .. math:: \lambda_e(\hat y) = \frac{1}{2\pi\hat y}\int_0^{2\pi}
            \Delta r(\hat y\sin\theta)\,\sin\theta\,d\theta ;

* ``wavelength``: the conicity of the cone whose Klingel wavelength
  :math:`2\pi\sqrt{r_0 e_0/\lambda}` equals the wavelength of the nonlinear kinematic
  oscillation :math:`y'' = -\Delta r(y)/(2 r_0 e_0)` of amplitude :math:`\hat y` — the
  definition of EN 15302 (C4, C5):

  .. math:: \lambda_e = \left(\frac{2\pi}{L}\right)^2, \quad
            L = 4\int_0^{\pi/2}\frac{\hat y\cos\theta\,d\theta}
                {\sqrt{2\,(U(\hat y) - U(\hat y\sin\theta))}}, \quad
            U(y) = \int_0^y \tfrac12\Delta r(u)\,du

  (with :math:`r_0 e_0 = 1`, which cancels).

For a cone all three equal λ; for :math:`r = r_0 + \lambda y + c y^3` the harmonic value is
:math:`\lambda + \tfrac34 c\hat y^2` and the wavelength value
:math:`\pi^2(\lambda + c\hat y^2)/(4K(m)^2)`, :math:`m = c\hat y^2/(2(\lambda + c\hat y^2))`
(Duffing's period; K the complete elliptic integral), eq. C6–C7.
"""

import math

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import SimulationInputError

__all__ = ["rolling_radius_difference", "secant_conicity", "harmonic_conicity",
           "wavelength_conicity", "equivalent_conicity_curve", "CONICITY_METHODS"]

#: The definitions computed by :func:`equivalent_conicity_curve`.
CONICITY_METHODS = ("secant", "harmonic", "wavelength")

#: Gauss–Legendre nodes on [0, pi/2] (the integrands are smooth between spline knots).
_N_NODES = 256


def _nodes():
    x, w = np.polynomial.legendre.leggauss(_N_NODES)
    return 0.25 * math.pi * (x + 1.0), 0.25 * math.pi * w


def rolling_radius_difference(table):
    r"""Vectorised :math:`\Delta r(y) = r(y) - r(-y)` [m] of a contact table (eq. C1).

    Parameters
    ----------
    table : rail_exudyn.contact.table.ContactTable

    Returns
    -------
    delta_r : callable
        ``delta_r(y)`` for an array of y [m] with :math:`|y|` ≤ ``table.y_limit``.
    half_potential : callable
        :math:`U(y) = \int_0^y \Delta r/2\,du` [m²] (the spline's exact antiderivative).
    """
    spline = table.rolling_radius_spline()
    # U from the spline of r - r(0) (the same spline shifted): its antiderivative is of the
    # size of U itself, so U(a) - U(a sin t) does not cancel against r(0) y
    y_knots = np.array(table.y)
    shifted = CubicSpline(y_knots, table.column("rolling_radius") - float(spline(0.0)),
                          bc_type="natural")
    anti = shifted.antiderivative()
    r_int0 = float(anti(0.0))

    def delta_r(y):
        y = np.asarray(y, dtype=float)
        return spline(y) - spline(-y)

    def half_potential(y):
        y = np.asarray(y, dtype=float)
        return 0.5 * (anti(y) + anti(-y) - 2.0 * r_int0)

    return delta_r, half_potential


def _check_amplitudes(amplitudes, limit):
    amp = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if amp.size == 0 or not np.all(np.isfinite(amp)) or np.any(amp <= 0.0) or \
            np.any(amp > limit * (1.0 + 1e-12)):
        raise SimulationInputError(f"amplitudes = {amplitudes!r}; expected values in "
                                   f"(0, {limit!r}] m (inside the contact table)")
    return np.minimum(amp, limit)


def secant_conicity(delta_r, amplitudes):
    r""":math:`\Delta r(\hat y)/(2\hat y)` [-] (eq. C2)."""
    amp = np.asarray(amplitudes, dtype=float)
    return delta_r(amp) / (2.0 * amp)


def harmonic_conicity(delta_r, amplitudes):
    r"""Harmonic linearisation of :math:`\Delta r` [-] (eq. C3).

    Since :math:`\Delta r` is odd, the integral over one period is four times the quarter
    period: :math:`\lambda_e = \frac{2}{\pi\hat y}\int_0^{\pi/2}\Delta r(\hat y\sin\theta)
    \sin\theta\,d\theta` (Gauss–Legendre).
    """
    theta, w = _nodes()
    amp = np.asarray(amplitudes, dtype=float)
    s = np.sin(theta)
    vals = delta_r(amp[:, None] * s[None, :])
    return (2.0 / (math.pi * amp)) * ((vals * s[None, :]) @ w)


def wavelength_conicity(delta_r, half_potential, amplitudes):
    r"""Conicity of the cone with the same kinematic wavelength (EN 15302 definition) [-].

    :math:`\lambda_e = (2\pi/L)^2` with the quarter-period integral (C4, C5) in
    :math:`y = \hat y\sin\theta`, which removes the end singularity (Gauss–Legendre). The
    potential difference :math:`U(\hat y) - U(\hat y\sin\theta)` is the antiderivative's
    difference, or, where :math:`1 - \sin\theta < 0.01` and that would cancel, an 8-point
    Gauss–Legendre integral of :math:`\Delta r/2` over :math:`[\hat y\sin\theta, \hat y]`.
    """
    theta, w = _nodes()
    amp = np.asarray(amplitudes, dtype=float)[:, None]
    s = np.sin(theta)[None, :]
    gap = half_potential(amp) - half_potential(amp * s)
    near = np.broadcast_to(1.0 - s < 0.01, gap.shape)
    if np.any(near):
        xg, wg = np.polynomial.legendre.leggauss(8)
        lo = (amp * s)[near]
        hi = np.broadcast_to(amp, gap.shape)[near]
        half = 0.5 * (hi - lo)
        u = 0.5 * (hi + lo)[:, None] + half[:, None] * xg[None, :]
        gap = gap.copy()
        gap[near] = 0.5 * half * (delta_r(u) @ wg)
    if np.any(gap <= 0.0):
        raise SimulationInputError("the rolling-radius difference is not restoring over the "
                                   "amplitude (U(y) not increasing); expected r(y) - r(-y) > 0 "
                                   "for y > 0")
    integrand = amp * np.cos(theta)[None, :] / np.sqrt(2.0 * gap)
    length = 4.0 * integrand @ w
    return (2.0 * math.pi / length) ** 2


def equivalent_conicity_curve(table, amplitudes=None):
    """Equivalent conicity of a contact table against amplitude, by every definition.

    Parameters
    ----------
    table : rail_exudyn.contact.table.ContactTable
    amplitudes : array_like, optional
        Lateral amplitudes ŷ [m], in (0, table.y_limit]; default 0.25 mm steps to the limit.

    Returns
    -------
    dict
        ``amplitude_m`` and one list per :data:`CONICITY_METHODS` (``secant``, ``harmonic``,
        ``wavelength``), plus ``source`` and ``y_limit_m``; JSON-serialisable.

    Raises
    ------
    SimulationInputError
        For amplitudes outside the table, or a table whose Δr is not restoring.
    """
    limit = table.y_limit
    if amplitudes is None:
        amplitudes = np.arange(1, int(limit / 2.5e-4 + 1e-9) + 1) * 2.5e-4
    amp = _check_amplitudes(amplitudes, limit)
    delta_r, half_potential = rolling_radius_difference(table)
    return {"source": table.source, "y_limit_m": limit, "amplitude_m": amp.tolist(),
            "secant": secant_conicity(delta_r, amp).tolist(),
            "harmonic": harmonic_conicity(delta_r, amp).tolist(),
            "wavelength": wavelength_conicity(delta_r, half_potential, amp).tolist()}
