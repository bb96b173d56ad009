"""One-sided spatial PSDs of track irregularities (FRA classes 1-6, ORE B176 low/high).

Every PSD here is one-sided in the spatial angular frequency ``Omega`` [rad/m]:
``integral_0^inf S(Omega) dOmega`` is the variance of the irregularity, so ``S`` is in
m^2/(rad/m) (rad^2/(rad/m) for :meth:`TrackSpectrum.cross_level_angle`).

Channels and sign conventions (z up, y to the left, x forward; see ARCHITECTURE.md):

``vertical``
    vertical profile (longitudinal level) of the track centre line, m, positive up.
``alignment``
    lateral alignment of the track centre line, m, positive to the left.
``cross_level``
    height difference between the rails, **left minus right**, m (positive: left rail
    higher). Left rail height = vertical + cross_level / 2, right = vertical - cross_level / 2.
``gauge``
    gauge deviation from nominal, m, positive = wider. Left rail lateral position =
    alignment + gauge / 2, right = alignment - gauge / 2.

Sources
-------
FRA (US Federal Railroad Administration) classes, ``Omega_c = 0.8245 rad/m``, ``k = 0.25``,
``A`` tabulated in cm^2 rad/m (1 cm^2 = 1e-4 m^2)::

    vertical     S = k Av Oc^2 / (O^2 (O^2 + Oc^2))
    alignment    S = k Aa Oc^2 / (O^2 (O^2 + Oc^2))
    cross level  S = 4 k Av Oc^2 / ((O^2 + Oc^2)(O^2 + Os^2))

The vertical form and the Av values are checked by the tests against the synthesised profile's variance and PSD. The
alignment and cross-level forms and the Aa / Os values are the ones of the classic FRA
tabulation (Hamid et al., "Analytical descriptions of track geometry variations", FRA
report, https://www.fra.dot.gov/eLib/details/L16793, as reproduced in the railway-vehicle
dynamics textbooks, e.g. Garg & Dukkipati 1984); the public corpora searched for this
module did not hold a page with these two formulas, so they are taken from the project
brief and tested for self-consistency (variance and Welch PSD of the synthesised profile).
The FRA cross level is tabulated in length units (cm^2/(rad/m)), so it is taken as the
height difference between the rails directly; no rail-spacing conversion is applied.
FRA has no gauge PSD in this form: :meth:`TrackSpectrum.gauge` returns zeros for FRA.

ORE B176 / ERRI B176 (the "German" spectra), ``Oc = 0.8246``, ``Or = 0.0206``,
``Os = 0.4380`` rad/m, ``b = 0.75`` m (half the distance between the rails' contact points)::

    vertical     S = Av Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2))
    alignment    S = Aa Oc^2 / ((O^2 + Or^2)(O^2 + Oc^2))
    cross level  S_phi = (Av / b^2) Oc^2 O^2 / ((O^2 + Or^2)(O^2 + Oc^2)(O^2 + Os^2))
    gauge        S = Ag Oc^2 O^2 / ((O^2 + Or^2)(O^2 + Oc^2)(O^2 + Os^2))

``S_phi`` is the PSD of the cross-level *angle* phi [rad]; with the height difference
``dh = 2 b phi`` the height-difference PSD is ``4 b^2 S_phi``. Check: the GENSYS TRC_IPSD
manual (http://www.gensys.se/doc_html/trc_ipsd.html) lists the ORE B176 high level in
m^2/(1/m) against 1/m; at 0.1 1/m it gives 1.0863e-5 (vertical) and 6.1608e-6 (lateral),
which equal 2 pi S(2 pi 0.1) of the formulas above with Av = 1.080e-6 and Aa = 6.125e-7.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike

from railride.errors import InputError

CM2_TO_M2 = 1.0e-4
"""1 cm^2 in m^2."""

RAIL_SEMI_SPACING_M = 0.75
"""Half the lateral distance between the rails' contact points, b [m] (standard gauge)."""

CHANNELS: tuple[str, ...] = ("vertical", "alignment", "cross_level", "gauge")
"""Irregularity channels, in the order used throughout :mod:`railride.track`."""

# --- FRA classes 1..6 (values in cm^2 rad/m and rad/m) ----------------------------------
_FRA_K = 0.25
_FRA_OMEGA_C = 0.8245
_FRA_AV_CM2 = (1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339)
_FRA_AA_CM2 = (3.3634, 1.2107, 0.4128, 0.3027, 0.0762, 0.0339)
_FRA_OMEGA_S = (0.6046, 0.9308, 0.8520, 1.1312, 0.8209, 0.4380)

# --- ORE B176 low / high (values in m^2 rad/m and rad/m) --------------------------------
_ORE_OMEGA_C = 0.8246
_ORE_OMEGA_R = 0.0206
_ORE_OMEGA_S = 0.4380
_ORE = {
    "low": {"av": 4.032e-7, "aa": 2.119e-7, "ag": 5.32e-8},
    "high": {"av": 1.080e-6, "aa": 6.125e-7, "ag": 1.032e-7},
}


@dataclass(frozen=True)
class TrackSpectrum:
    """Analytical one-sided spatial PSDs of the four irregularity channels.

    Parameters
    ----------
    name : str
        Lower-case name, one of :data:`SPECTRUM_NAMES`.
    family : {"fra", "ore"}
        Formula family (see the module docstring).
    a_vertical, a_alignment, a_gauge : float
        Roughness coefficients Av, Aa, Ag [m^2 rad/m] (already converted from cm^2 for FRA;
        ``a_gauge`` is 0 for FRA).
    omega_c, omega_r, omega_s : float
        Cut-off frequencies Oc, Or, Os [rad/m] (``omega_r`` is unused, 0, for FRA).
    k : float
        FRA safety factor (0.25); 1 for ORE.
    semi_spacing_m : float
        b [m], used by :meth:`cross_level_angle` (and by the ORE cross-level conversion).
    """

    name: str
    family: str
    a_vertical: float
    a_alignment: float
    a_gauge: float
    omega_c: float
    omega_r: float
    omega_s: float
    k: float = 1.0
    semi_spacing_m: float = RAIL_SEMI_SPACING_M

    def vertical(self, omega: ArrayLike) -> np.ndarray:
        """Vertical profile PSD [m^2/(rad/m)] at ``omega`` [rad/m] (inf at 0 for FRA)."""
        return self._level(omega, self.a_vertical)

    def alignment(self, omega: ArrayLike) -> np.ndarray:
        """Alignment PSD [m^2/(rad/m)] at ``omega`` [rad/m] (inf at 0 for FRA)."""
        return self._level(omega, self.a_alignment)

    def cross_level(self, omega: ArrayLike) -> np.ndarray:
        """Cross-level PSD [m^2/(rad/m)]: height difference left minus right rail."""
        o2 = _omega_squared(omega)
        oc2, os2 = self.omega_c**2, self.omega_s**2
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.family == "fra":
                return 4.0 * self.k * self.a_vertical * oc2 / ((o2 + oc2) * (o2 + os2))
            angle = (self.a_vertical / self.semi_spacing_m**2) * oc2 * o2 / (
                (o2 + self.omega_r**2) * (o2 + oc2) * (o2 + os2)
            )
        return (2.0 * self.semi_spacing_m) ** 2 * angle

    def cross_level_angle(self, omega: ArrayLike) -> np.ndarray:
        """Cross-level angle PSD [rad^2/(rad/m)]: ``cross_level / (2 b)^2``."""
        return self.cross_level(omega) / (2.0 * self.semi_spacing_m) ** 2

    def gauge(self, omega: ArrayLike) -> np.ndarray:
        """Gauge deviation PSD [m^2/(rad/m)]; identically 0 for FRA (no FRA gauge PSD)."""
        o2 = _omega_squared(omega)
        if self.family == "fra":
            return np.zeros_like(o2)
        oc2, or2, os2 = self.omega_c**2, self.omega_r**2, self.omega_s**2
        return self.a_gauge * oc2 * o2 / ((o2 + or2) * (o2 + oc2) * (o2 + os2))

    def channel(self, channel: str) -> Callable[[ArrayLike], np.ndarray]:
        """Return the PSD function of a channel named in :data:`CHANNELS`."""
        if channel not in CHANNELS:
            raise InputError(
                f"unknown irregularity channel {channel!r}; expected one of {', '.join(CHANNELS)}"
            )
        return getattr(self, channel)

    def _level(self, omega: ArrayLike, a: float) -> np.ndarray:
        o2 = _omega_squared(omega)
        oc2 = self.omega_c**2
        with np.errstate(divide="ignore"):
            if self.family == "fra":
                return self.k * a * oc2 / (o2 * (o2 + oc2))
            return a * oc2 / ((o2 + self.omega_r**2) * (o2 + oc2))


def _omega_squared(omega: ArrayLike) -> np.ndarray:
    return np.square(np.asarray(omega, dtype=float))


def _build_spectra() -> dict[str, TrackSpectrum]:
    spectra: dict[str, TrackSpectrum] = {}
    for i, (av, aa, om_s) in enumerate(zip(_FRA_AV_CM2, _FRA_AA_CM2, _FRA_OMEGA_S), start=1):
        spectra[f"fra{i}"] = TrackSpectrum(
            name=f"fra{i}",
            family="fra",
            a_vertical=av * CM2_TO_M2,
            a_alignment=aa * CM2_TO_M2,
            a_gauge=0.0,
            omega_c=_FRA_OMEGA_C,
            omega_r=0.0,
            omega_s=om_s,
            k=_FRA_K,
        )
    for level, a in _ORE.items():
        spectra[f"ore-{level}"] = TrackSpectrum(
            name=f"ore-{level}",
            family="ore",
            a_vertical=a["av"],
            a_alignment=a["aa"],
            a_gauge=a["ag"],
            omega_c=_ORE_OMEGA_C,
            omega_r=_ORE_OMEGA_R,
            omega_s=_ORE_OMEGA_S,
        )
    return spectra


_SPECTRA = _build_spectra()

SPECTRUM_NAMES: tuple[str, ...] = tuple(_SPECTRA)
"""Valid names for :func:`get_spectrum`: fra1 .. fra6 (FRA classes), ore-low, ore-high."""


def get_spectrum(name: str) -> TrackSpectrum:
    """Return the named track spectrum.

    Parameters
    ----------
    name : str
        ``fra1`` .. ``fra6`` or ``ore-low`` / ``ore-high``; case and surrounding blanks
        are ignored.

    Returns
    -------
    TrackSpectrum

    Raises
    ------
    InputError
        If the name is unknown; the message lists the valid names.
    """
    key = str(name).strip().lower()
    try:
        return _SPECTRA[key]
    except KeyError:
        raise InputError(
            f"unknown track spectrum {name!r}; expected one of {', '.join(SPECTRUM_NAMES)}"
        ) from None
