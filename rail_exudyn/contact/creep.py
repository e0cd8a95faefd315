r"""Tangential (creep) force laws of the wheel–rail contact, behind a small registry.

The :meth:`CreepLaw.forces` methods are the hot path. The Exudyn user function calls them
for every wheel at every Runge–Kutta stage, so they take and return plain Python floats
and use only :mod:`math`. Set-up (validation, constants) is done in the constructors.

Sign convention
---------------
Contact frame: :math:`t_1` forward (rolling direction), :math:`t_2` lateral in the contact
plane, :math:`n` the contact normal. The creepages are the slip velocity of the *wheel*
relative to the *rail* at the contact point, divided by the forward speed :math:`V`:

.. math:: \xi_x = \frac{(\mathbf v_w - \mathbf v_r)\cdot t_1}{V}, \quad
          \xi_y = \frac{(\mathbf v_w - \mathbf v_r)\cdot t_2}{V}, \quad
          \varphi = \frac{(\boldsymbol\omega_w - \boldsymbol\omega_r)\cdot n}{V}
          \;[1/\mathrm{m}].

Forces and moment are those acting ON THE WHEEL, in the same frame. The linear law
(Kalker 1967 [1]_, standard numbering of the coefficients) is

.. math:: F_x = -f_{11}\xi_x, \qquad F_y = -f_{22}\xi_y - f_{23}\varphi, \qquad
          M_z = f_{23}\xi_y - f_{33}\varphi .

So the force opposes the slip, and the dissipated power
:math:`-V(F_x\xi_x + F_y\xi_y + M_z\varphi) = V(f_{11}\xi_x^2 + f_{22}\xi_y^2 +
f_{33}\varphi^2)` is never negative: the :math:`f_{23}` coupling is antisymmetric and does
no work. Every law below keeps this property (the tests check it).

Interface
---------
``law.forces(xi_x, xi_y, phi, normal_load, f11, f22, f23, f33, speed) -> (Fx, Fy, Mz)``
with :math:`\xi_x, \xi_y` [-], :math:`\varphi` [1/m], normal load [N], :math:`f_{11},
f_{22}` [N], :math:`f_{23}` [N m], :math:`f_{33}` [N m²], forward speed [m/s]; returns
[N], [N], [N m]. The coefficients are arguments, not constructor options, because the
caller may rescale them with the current normal load. Every law returns zeros for
``normal_load <= 0`` (no contact).

References
----------
.. [1] J. J. Kalker, *On the rolling contact of two elastic bodies in the presence of dry
   friction*, PhD thesis, Delft, 1967; *Three-dimensional elastic bodies in rolling
   contact*, Kluwer, 1990, Appendix E (linear theory tables).
.. [2] Z. Y. Shen, J. K. Hedrick, J. A. Elkins, "A comparison of alternative creep force
   models for rail vehicle dynamic analysis", Proc. 8th IAVSD Symposium, Cambridge MA,
   1983 (Swets & Zeitlinger, Lisse, 1984).
.. [3] K. L. Johnson, P. J. Vermeulen, "Contact of nonspherical elastic bodies
   transmitting tangential forces", J. Appl. Mech. 31 (1964) 338–340.
.. [4] O. Polach, "A fast wheel–rail forces calculation computer code", Veh. Syst. Dyn.
   33 (Suppl.) (2000) 728–739.
.. [5] O. Polach, "Creep forces in simulations of traction vehicles running on adhesion
   limit", Wear 258 (2005) 992–1000.
"""

import math
from math import atan as _atan
from math import exp as _exp
from math import sqrt as _sqrt
from types import MappingProxyType

from ..errors import VehicleConfigError

__all__ = [
    "CreepLaw",
    "LinearCreep",
    "ShenHedrickElkins",
    "Polach",
    "CREEP_LAWS",
    "make_creep_law",
    "creep_law_from_params",
    "POLACH_DRY",
    "POLACH_WET",
]

_TWO_OVER_PI = 2.0 / math.pi
_PI_OVER_4 = 0.25 * math.pi


def _option(cls_name, name, value, low, high, low_open, high_open):
    """Validate one numeric constructor option; returns it as float."""
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    expected = f"a float in {lo}{low}, {high}{hi}"
    if value is None:
        raise VehicleConfigError(f"{cls_name}: option {name!r} is required; expected {expected}")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise VehicleConfigError(f"{cls_name}: {name} = {value!r}; expected {expected}") from exc
    ok_low = v > low if low_open else v >= low
    ok_high = v < high if high_open else v <= high
    if not (ok_low and ok_high and not math.isnan(v)):
        raise VehicleConfigError(f"{cls_name}: {name} = {value!r}; expected {expected}")
    return v


class CreepLaw:
    r"""Base class of the creep force laws.

    Subclasses implement :meth:`forces` on plain floats and declare their capabilities as
    class attributes. Instances are immutable; constructors take keyword options (or the
    documented positional ones) and reject unknown options with
    :class:`~rail_exudyn.errors.VehicleConfigError`.

    Attributes
    ----------
    name : str
        Registry name.
    saturates : bool
        True if the resultant tangential force is bounded by the friction limit.
    uses_spin : bool
        True if the spin creepage :math:`\varphi` enters the result.
    uses_speed : bool
        True if the forward speed enters (falling friction with slip velocity).
    options : tuple of str
        Names of the constructor options.
    """

    __slots__ = ()
    name = "base"
    saturates = False
    uses_spin = False
    uses_speed = False
    options = ()

    def forces(self, xi_x, xi_y, phi, normal_load, f11, f22, f23, f33, speed):
        r"""Creep forces on the wheel in the contact frame.

        Parameters
        ----------
        xi_x, xi_y : float
            Longitudinal and lateral creepage [-].
        phi : float
            Spin creepage [1/m].
        normal_load : float
            Normal contact force [N]; forces are zero for ``normal_load <= 0``.
        f11, f22 : float
            Kalker longitudinal and lateral coefficients [N].
        f23 : float
            Kalker lateral/spin coefficient [N m].
        f33 : float
            Kalker spin coefficient [N m²].
        speed : float
            Forward speed :math:`V` [m/s].

        Returns
        -------
        Fx, Fy, Mz : float
            Longitudinal [N] and lateral [N] force, spin moment [N m], on the wheel.
        """
        raise NotImplementedError

    @staticmethod
    def _reject(cls_name, unknown, known):
        if unknown:
            names = ", ".join(sorted(unknown))
            raise VehicleConfigError(
                f"{cls_name}: unknown option(s) {names}; expected only "
                f"{', '.join(known) if known else 'no options'}")

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is immutable; build a new one instead")

    def option_values(self):
        """Constructor options as a dict (enough to rebuild the law)."""
        return {k: getattr(self, k) for k in self.options}

    def __repr__(self):
        args = ", ".join(f"{k}={getattr(self, k)!r}" for k in self.options)
        return f"{type(self).__name__}({args})"

    def __eq__(self, other):
        return type(self) is type(other) and self.option_values() == other.option_values()

    def __hash__(self):
        return hash((type(self).__name__, tuple(self.option_values().items())))


class LinearCreep(CreepLaw):
    r"""Kalker's linear creep law (Kalker 1967 [1]_), no saturation.

    .. math:: F_x = -f_{11}\xi_x, \quad F_y = -f_{22}\xi_y - f_{23}\varphi, \quad
              M_z = f_{23}\xi_y - f_{33}\varphi

    Takes no options. Valid for small creepage only (well below the friction limit); the
    normal load is used only to switch the forces off when the wheel lifts.
    """

    __slots__ = ()
    name = "linear"
    saturates = False
    uses_spin = True
    uses_speed = False
    options = ()

    def __init__(self, **unknown):
        self._reject("LinearCreep", unknown, self.options)

    def forces(self, xi_x, xi_y, phi, normal_load, f11, f22, f23, f33, speed):
        if normal_load <= 0.0:
            return 0.0, 0.0, 0.0
        return -f11 * xi_x, -f22 * xi_y - f23 * phi, f23 * xi_y - f33 * phi


class ShenHedrickElkins(CreepLaw):
    r"""Heuristic saturation of the linear law (Johnson–Vermeulen form, Shen et al. 1983).

    With the linear forces :math:`F^{lin}` of :class:`LinearCreep` and
    :math:`u = |F^{lin}| / (\mu N)`, :math:`|F^{lin}| = \sqrt{F_x^{lin\,2} + F_y^{lin\,2}}`:

    .. math:: F = \mu N\left(u - \frac{u^2}{3} + \frac{u^3}{27}\right) \;(u < 3), \qquad
              F = \mu N \;(u \ge 3),

    and :math:`F_x, F_y, M_z` are the linear values times :math:`F/|F^{lin}|`
    (Shen, Hedrick & Elkins 1983 [2]_, after Johnson & Vermeulen 1964 [3]_). The curve is
    monotone, tangent to the linear law at :math:`u = 0`, and meets :math:`\mu N` with zero
    slope at :math:`u = 3` (C¹). The factor is evaluated as
    :math:`1 - u/3 + u^2/27` (or :math:`1/u`), so :math:`|F^{lin}| = 0` needs no special
    case: it gives the linear limit (factor 1). There :math:`F_x = F_y = 0`, and a
    non-zero :math:`M_z` of the linear law is returned unchanged (continuity).

    Parameters
    ----------
    friction : float
        Friction coefficient :math:`\mu` [-], > 0.
    """

    __slots__ = ("friction",)
    name = "shen_hedrick_elkins"
    saturates = True
    uses_spin = True
    uses_speed = False
    options = ("friction",)

    def __init__(self, friction=None, **unknown):
        self._reject("ShenHedrickElkins", unknown, self.options)
        object.__setattr__(self, "friction",
                           _option("ShenHedrickElkins", "friction", friction, 0.0, math.inf,
                                   True, True))

    def forces(self, xi_x, xi_y, phi, normal_load, f11, f22, f23, f33, speed):
        if normal_load <= 0.0:
            return 0.0, 0.0, 0.0
        fx = -f11 * xi_x
        fy = -f22 * xi_y - f23 * phi
        mz = f23 * xi_y - f33 * phi
        u = _sqrt(fx * fx + fy * fy) / (self.friction * normal_load)
        if u < 3.0:
            k = 1.0 - u * (1.0 / 3.0 - u * (1.0 / 27.0))
        else:
            k = 1.0 / u
        return fx * k, fy * k, mz * k


class Polach(CreepLaw):
    r"""Polach's creep force law with friction falling with slip velocity.

    Resultant tangential force (Polach 2000 [4]_; 2005 [5]_):

    .. math:: F = \frac{2 Q \mu}{\pi}\left[\frac{k_A\varepsilon}{1 + (k_A\varepsilon)^2}
              + \arctan(k_S\varepsilon)\right], \qquad
              \varepsilon = \frac{\pi f_{11}}{4 Q \mu}\, s, \qquad
              s = \sqrt{\xi_x^2 + \xi_y^2},

    where :math:`Q` is the normal load. Polach writes
    :math:`\varepsilon = G\pi a b c_{11} s/(4Q\mu)`; here :math:`G a b c_{11}` is passed as
    :math:`f_{11}`, so the signature is the same as for the other laws. Directions:
    :math:`F_x = -F\xi_x/s`, :math:`F_y = -F\xi_y/s`. Friction:
    :math:`\mu = \mu_0[(1-A)e^{-Bw} + A]` with slip velocity :math:`w = s|V|` [m/s]
    (Polach 2005 [5]_).

    The initial slope is :math:`dF/ds|_0 = \tfrac12(k_A + k_S) f_{11}`. It equals the
    Kalker slope only for :math:`k_A = k_S = 1`. For large :math:`\varepsilon`, :math:`F`
    tends to :math:`Q\mu(w)`.

    Spin is ignored: :math:`F_y` has no :math:`f_{23}\varphi` term and :math:`M_z = 0`
    (``uses_spin = False``). Polach's spin correction is not implemented. Use
    :class:`ShenHedrickElkins` where spin matters (large contact angles, flange).

    Parameters
    ----------
    friction : float
        Maximum friction coefficient :math:`\mu_0` [-], > 0.
    kA : float
        Reduction factor in the adhesion area [-], in (0, 1].
    kS : float
        Reduction factor in the slip area [-], in (0, 1] (Polach: :math:`k_S \le k_A`).
    A : float
        Ratio of limit friction at infinite slip velocity to :math:`\mu_0` [-], in [0, 1].
    B : float
        Exponential friction decrease rate [s/m], >= 0.
    weighted : bool, optional
        If True, replace :math:`f_{11}` in :math:`\varepsilon` by the direction-weighted
        :math:`\sqrt{(f_{11}\xi_x)^2 + (f_{22}\xi_y)^2}/s` (Polach 2005, weighted
        :math:`c_{jj}`). Then the lateral slope uses :math:`f_{22}`. Default False.

    Notes
    -----
    Parameter sets: :data:`POLACH_DRY`, :data:`POLACH_WET`, e.g. ``Polach(**POLACH_DRY)``.
    """

    __slots__ = ("friction", "kA", "kS", "A", "B", "weighted", "_mu_var", "_mu_inf")
    name = "polach"
    saturates = True
    uses_spin = False
    uses_speed = True
    options = ("friction", "kA", "kS", "A", "B", "weighted")

    def __init__(self, friction=None, kA=None, kS=None, A=None, B=None, weighted=False,
                 **unknown):
        self._reject("Polach", unknown, self.options)
        n = "Polach"
        setter = object.__setattr__
        setter(self, "friction", _option(n, "friction", friction, 0.0, math.inf, True, True))
        setter(self, "kA", _option(n, "kA", kA, 0.0, 1.0, True, False))
        setter(self, "kS", _option(n, "kS", kS, 0.0, 1.0, True, False))
        setter(self, "A", _option(n, "A", A, 0.0, 1.0, False, False))
        setter(self, "B", _option(n, "B", B, 0.0, math.inf, False, True))
        if not isinstance(weighted, bool):
            raise VehicleConfigError(f"Polach: weighted = {weighted!r}; expected True or False")
        setter(self, "weighted", weighted)
        setter(self, "_mu_var", self.friction * (1.0 - self.A))   # mu0 (1 - A)
        setter(self, "_mu_inf", self.friction * self.A)           # mu0 A

    def friction_at(self, slip_velocity):
        r"""Friction coefficient :math:`\mu(w) = \mu_0[(1-A)e^{-Bw} + A]` [-].

        Parameters
        ----------
        slip_velocity : float
            Slip velocity :math:`w` [m/s] (its magnitude is used).

        Returns
        -------
        float
            :math:`\mu(w)` [-].
        """
        return self._mu_var * math.exp(-self.B * abs(slip_velocity)) + self._mu_inf

    def forces(self, xi_x, xi_y, phi, normal_load, f11, f22, f23, f33, speed):
        if normal_load <= 0.0:
            return 0.0, 0.0, 0.0
        s = _sqrt(xi_x * xi_x + xi_y * xi_y)
        if s == 0.0:
            return 0.0, 0.0, 0.0
        q_mu = normal_load * (self._mu_var * _exp(-self.B * s * abs(speed)) + self._mu_inf)
        if self.weighted:
            cx = f11 * xi_x
            cy = f22 * xi_y
            c_s = _sqrt(cx * cx + cy * cy)      # = c_jj * s
        else:
            c_s = f11 * s
        eps = _PI_OVER_4 * c_s / q_mu
        ka = self.kA * eps
        force = _TWO_OVER_PI * q_mu * (ka / (1.0 + ka * ka) + _atan(self.kS * eps))
        k = force / s
        return -k * xi_x, -k * xi_y, 0.0


#: Registry of creep laws by TOML name.
CREEP_LAWS = MappingProxyType({
    "linear": LinearCreep,
    "shen_hedrick_elkins": ShenHedrickElkins,
    "heuristic": ShenHedrickElkins,
    "polach": Polach,
})

#: Polach parameters for dry rail (TO BE CONFIRMED against Polach 2005, Wear 258 [5]_);
#: B in s/m. Use as ``Polach(**POLACH_DRY)``.
POLACH_DRY = MappingProxyType({"friction": 0.55, "kA": 1.00, "kS": 0.40, "A": 0.40, "B": 0.60})

#: Polach parameters for wet rail (TO BE CONFIRMED against Polach 2005, Wear 258 [5]_).
POLACH_WET = MappingProxyType({"friction": 0.30, "kA": 0.30, "kS": 0.10, "A": 0.40, "B": 0.20})


def make_creep_law(name, **options):
    """Build a creep law from its registry name and options.

    Parameters
    ----------
    name : str
        One of the keys of :data:`CREEP_LAWS`.
    **options
        Constructor options of that law (e.g. ``friction=0.3``).

    Returns
    -------
    CreepLaw

    Raises
    ------
    VehicleConfigError
        For an unknown name, an unknown option or an invalid option value.

    Examples
    --------
    >>> make_creep_law("heuristic", friction=0.3)
    ShenHedrickElkins(friction=0.3)
    """
    try:
        cls = CREEP_LAWS[name]
    except (KeyError, TypeError) as exc:
        raise VehicleConfigError(
            f"make_creep_law: creep law {name!r} is unknown; expected one of "
            f"{', '.join(repr(k) for k in CREEP_LAWS)}") from exc
    return cls(**options)


def creep_law_from_params(contact):
    """The creep law a vehicle's ``[contact]`` table asks for, with its options.

    Parameters
    ----------
    contact : rail_exudyn.vehicle.ContactParams
        Duck-typed: ``creep_law``, ``friction`` and (Polach) ``polach`` are read.

    Returns
    -------
    CreepLaw
    """
    options = {}
    if contact.creep_law in ("shen_hedrick_elkins", "heuristic"):
        options = {"friction": contact.friction}
    elif contact.creep_law == "polach":
        p = contact.polach
        options = {"friction": contact.friction, "kA": p.kA, "kS": p.kS, "A": p.A, "B": p.B}
    return make_creep_law(contact.creep_law, **options)
