"""Frequency weights of the H-infinity design (seed Section 3.2, Fig. 8, Eqs. 19-21).

All weights are stable, proper, rational and free of integrators and of zeros on the
imaginary axis (the rank conditions of the synthesis, docs/pitfalls.md). The seed's Eqs. 19 and
20 are missing from its text; they are rebuilt here from its description:

``W_acc = SF * Wk`` (accelerations)
    ISO 2631-1 Wk (:mod:`railride.comfort.weighting`) without its 100 Hz band-limiting
    low-pass (that section only acts above the model's range and adds two states per
    channel); 6th order, |W| = 0.482 at 1 Hz, 1.036 at 8 Hz.

``W_act`` (device forces, our Eq. 19)
    biproper, flat in the actuators' pass band 0.1-10 Hz and rising steeply outside it::

        W_act(s) = w0 * (s + wl) / (s + wl / rho_l) * ((1 + s / wh) / (1 + s / (rho_h wh)))^2

    with ``wl = 2 pi 0.1 Hz``, ``wh = 2 pi 10 Hz``: +20 dB/decade below 0.1 Hz up to
    ``rho_l`` (x100 at 0 Hz), +40 dB/decade above 10 Hz up to ``rho_h^2`` (x900 above
    300 Hz, below the 500 Hz Nyquist frequency of a 1 kHz controller). ``w0`` [1/N] sets
    the force level; the ratio SF / w0 sets the trade-off (docs/pitfalls.md). The seed does
    not give it; two named calibrations exist:

    * :data:`TABLE2_LEVEL` (default), 1.6e-5 /N: the full-active designs at SF 1 on the beam
      9-DOF model change the Wk RMS by the seed's Table 2 ratios (``railride study
      calibrate-weight`` on the built-in vehicle, FRA 5 seed 1, 100 s: w0 = 1.58e-5 /N;
      active secondary 0.173 / 0.110 of passive front / centre against the seed's
      0.200 / 0.082, active primary 0.530 / 0.365 against 0.593 / 0.403; peak forces 17.2
      and 27.2 kN, :mod:`railride.validation.weight_calibration`);
    * :data:`FORCE_LEVEL`, 4e-5 /N: the active-secondary peak force at SF 1 near 10 kN, of
      the order of the seed's Fig. 14 at level 6; the designs go less far than Table 2.

``W_wd``, ``W_wv`` (track, our Eq. 20)
    low-passes fitted (least squares on log PSD, 0.3-30 Hz) to the PSDs of the wheelset
    displacement [m/sqrt(Hz)] and velocity [(m/s)/sqrt(Hz)] inputs at the design speed::

        W_wd(s) = g_d / ((1 + s / w1) (1 + s / w2)),     W_wv(s) = g_v / (1 + s / w3)

    A track PSD of the FRA/ORE form seen at speed v falls as f^-2 above v / lambda_max and
    as f^-4 above v Oc / 2 pi (4.4 Hz at 120 km/h) in displacement, hence two corners; the
    velocity PSD is flat below 4.4 Hz and falls as f^-2 above, hence one. The first corner
    is bounded below by ``f_0 = v / lambda_max`` (the longest wavelength synthesised or
    measured), so no weight is an integrator. The record has no content below ``f_0``, so
    the fit band starts at ``max(0.3 Hz, 1.25 f_0)`` (:data:`CUT_MARGIN`): with the band
    fixed at 0.3 Hz, ``lambda_max <= 70 m`` at 120 km/h (``f_0 >= 0.48 Hz``) put the empty
    region into the fit and its two corners coincided (a repeated pole) with a misfit of
    0.4-2 decades. The corners are kept at least :data:`MIN_CORNER_RATIO` apart, a fit
    worse than :data:`MAX_FIT_ERROR` or a band shorter than a decade above ``f_0`` is an
    ``InputError``. ``highpass=True`` of :func:`fit_track_weights` adds a first-order
    high-pass at ``f_0`` to W_wd; it is off by default because the cut of a band-limited
    record is sharp and the first-order shape misfits it (FRA 5, 150 m: 0.075 against
    0.050 decades rms). (A one-corner W_wd missed the FRA 5 displacement PSD by
    0.53 decades rms, the two-corner one by 0.05; it cut the active-primary centre Wk RMS at
    SF_Hinf = 1 by 12 % and changed the secondary schemes by < 4 %.)

``W_n`` (measurement noise, seed Eq. 21 with its upper pole moved) [m/s^2 per unit]::

    W_n(s) = 0.01 (1 + s / (2 pi 0.2)) (1 + s / (2 pi 100)) / ((1 + s / (2 pi 0.002)) (1 + s / (2 pi f_p)))

    0.01 at 0 Hz, 1e-4 in the band 0.2-100 Hz, rising above 100 Hz. The seed has
    ``f_p = 10 kHz``; we use ``f_p = 1 kHz``. The highest frequency of interest in the
    design model is 100 Hz: the car-body and bogie modes of the 9-DOF model (also the FE
    modes to 30 Hz), the 16 Hz device lag, Wk (whose band ends near 80 Hz) and the W_n zero
    where the noise rise starts all lie below it; the fastest other pole of the generalised
    plant is W_act's at 300 Hz. A pole a decade above, at 1 kHz (the controller rate), keeps
    the +20 dB/decade rise over the whole band a 1 kHz controller acts in (up to its
    500 Hz Nyquist frequency; |W_n| 0.5 % lower than the seed's at 100 Hz, 10 % at 500 Hz)
    while the 10 kHz pole was 33 x faster than any other and set the norm of the
    balanced A (6.3e4 1/s against 6.3e3, condition number 1e7 against 1e6;
    ``tests/control/test_hinf.py``). The direct feed-through, which the synthesis needs,
    becomes 1e-3 instead of 1e-2.

    Its level is the H-infinity design's robustness knob, as the filter's noise is the LQG
    design's (:mod:`railride.validation.lqg_noise`): :meth:`NoiseWeight.scaled`.
    :data:`HINF_NOISE_FACTOR` is the factor of the validation's designs (docs/controllers.md,
    "The H-infinity noise level"); the Section-4 study on the seed's beam model keeps the
    seed's level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import control as ct
import numpy as np
from scipy.optimize import least_squares

from ..comfort.weighting import weighting
from ..errors import InputError

_TWO_PI = 2.0 * math.pi
FIT_BAND_HZ = (0.3, 30.0)
TABLE2_LEVEL = 1.6e-5
"""Force-weight level anchored to the seed's Table 2 [1/N] (module docstring)."""
FORCE_LEVEL = 4.0e-5
"""Force-weight level anchored to the seed's Fig. 14 force levels [1/N] (module docstring)."""
ACTUATOR_LEVELS = {"table2": TABLE2_LEVEL, "force": FORCE_LEVEL}
"""Named force-weight levels [1/N]."""
SEED_NOISE_POLE_HZ = 1.0e4
"""Upper pole of the seed's Eq. 21 [Hz] (``NoiseWeight(pole2_hz=SEED_NOISE_POLE_HZ)``)."""


def _series(systems: list) -> ct.StateSpace:
    out = systems[0]
    for s in systems[1:]:
        out = ct.series(out, s)
    return out


def acceleration_weight(sf: float = 1.0) -> ct.StateSpace:
    """``SF * Wk`` without the 100 Hz low-pass, as a cascade of biquads (state space)."""
    secs = [s for s in weighting("wk").sections if s.kind != "lowpass"]
    sys = _series([ct.ss(ct.tf(list(s.num), list(s.den))) for s in secs])
    return sf * sys


def acceleration_weight_gain(f_hz: np.ndarray, sf: float = 1.0) -> np.ndarray:
    """|SF Wk| (without the 100 Hz low-pass) at ``f_hz`` [-]."""
    f = np.asarray(f_hz, dtype=float)
    g = np.ones(f.shape, dtype=complex)
    for s in weighting("wk").sections:
        if s.kind != "lowpass":
            g = g * s.gain(f)
    return sf * np.abs(g)


@dataclass(frozen=True)
class ActuatorWeight:
    """Force weight W_act (module docstring, our Eq. 19).

    Attributes
    ----------
    level : in-band gain w0 [1/N] (the generalised plant applies it per kN, x 1000, as its
        forces are in kN; :mod:`railride.control.hinf_plant`)
    f_low_hz, f_high_hz : pass band edges [Hz]
    rise_low, rise_high : gain ratios rho_l (first order) and rho_h (per order of the
        second-order rise) [-]
    """

    level: float = TABLE2_LEVEL
    f_low_hz: float = 0.1
    f_high_hz: float = 10.0
    rise_low: float = 100.0
    rise_high: float = 30.0

    def __post_init__(self) -> None:
        for name in ("level", "f_low_hz", "f_high_hz", "rise_low", "rise_high"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"actuator weight {name} = {v!r}: expected a positive number")
        if not (self.f_low_hz < self.f_high_hz and self.rise_low > 1 and self.rise_high > 1):
            raise InputError("actuator weight: expected f_low_hz < f_high_hz and rises > 1")

    def tf(self) -> ct.TransferFunction:
        wl, wh = _TWO_PI * self.f_low_hz, _TWO_PI * self.f_high_hz
        low = ct.tf([1.0, wl], [1.0, wl / self.rise_low])
        high = ct.tf([1.0 / wh, 1.0], [1.0 / (self.rise_high * wh), 1.0])
        return self.level * low * high * high

    def ss(self) -> ct.StateSpace:
        wl, wh = _TWO_PI * self.f_low_hz, _TWO_PI * self.f_high_hz
        high = ct.ss(ct.tf([1.0 / wh, 1.0], [1.0 / (self.rise_high * wh), 1.0]))
        return _series([self.level * ct.ss(ct.tf([1.0, wl], [1.0, wl / self.rise_low])),
                        high, high])

    def gain(self, f_hz: np.ndarray) -> np.ndarray:
        s = 1j * _TWO_PI * np.asarray(f_hz, dtype=float)
        wl, wh = _TWO_PI * self.f_low_hz, _TWO_PI * self.f_high_hz
        h = (1 + s / wh) / (1 + s / (self.rise_high * wh))
        return np.abs(self.level * (s + wl) / (s + wl / self.rise_low) * h * h)


@dataclass(frozen=True)
class Lowpass:
    """Low-pass ``gain / (1 + s / (2 pi corner_hz))``, times ``1 / (1 + s / (2 pi
    corner2_hz))`` if ``corner2_hz`` is given (second order), times the high-pass
    ``(s / wh) / (1 + s / wh)``, ``wh = 2 pi highpass_hz``, if ``highpass_hz`` is given."""

    gain: float
    corner_hz: float
    corner2_hz: float | None = None
    highpass_hz: float | None = None

    def ss(self) -> ct.StateSpace:
        wc = _TWO_PI * self.corner_hz
        out = ct.ss([[-wc]], [[wc]], [[self.gain]], [[0.0]])
        if self.corner2_hz is not None:
            w2 = _TWO_PI * self.corner2_hz
            out = ct.series(out, ct.ss([[-w2]], [[w2]], [[1.0]], [[0.0]]))
        if self.highpass_hz is not None:          # s / (s + wh) = 1 - wh / (s + wh)
            wh = _TWO_PI * self.highpass_hz
            out = ct.series(ct.ss([[-wh]], [[wh]], [[-1.0]], [[1.0]]), out)
        return out

    def magnitude(self, f_hz: np.ndarray) -> np.ndarray:
        f = np.asarray(f_hz, float)
        m = self.gain / np.sqrt(1.0 + (f / self.corner_hz) ** 2)
        if self.corner2_hz is not None:
            m = m / np.sqrt(1.0 + (f / self.corner2_hz) ** 2)
        if self.highpass_hz is not None:
            x = f / self.highpass_hz
            m = m * x / np.sqrt(1.0 + x ** 2)
        return m


@dataclass(frozen=True)
class TrackWeights:
    """W_wd and W_wv fitted to the wheelset-input spectra (our Eq. 20).

    Attributes
    ----------
    displacement : W_wd [m/sqrt(Hz)]
    velocity : W_wv [(m/s)/sqrt(Hz)]
    fit : record of the fit (band, speed, rms log10 error of each)
    """

    displacement: Lowpass
    velocity: Lowpass
    fit: dict = field(default_factory=dict, compare=False)

    def psd_at(self, f_hz: float) -> tuple[float, float]:
        """(|W_wd|^2, |W_wv|^2) at ``f_hz``: the fitted one-sided PSDs [m^2/Hz, (m/s)^2/Hz]."""
        return (float(self.displacement.magnitude(f_hz) ** 2),
                float(self.velocity.magnitude(f_hz) ** 2))


#: Least ratio of the two W_wd corners [-]: a fit that would merge them (a repeated pole,
#: nearly defective eigenvectors in the generalised plant) keeps them this far apart.
MIN_CORNER_RATIO = 2.0
#: The fit band starts at least this factor above v / lambda_max [-].
CUT_MARGIN = 1.25
#: Largest rms log10 misfit of a track weight [decades]; a worse fit is refused.
MAX_FIT_ERROR = 0.3


def _fit_lowpass(f: np.ndarray, psd: np.ndarray, corner_min_hz: float, order: int = 1,
                 highpass_hz: float | None = None,
                 what: str = "track-weight fit") -> tuple[Lowpass, float]:
    keep = (psd > 0) & np.isfinite(psd)
    f, lp = f[keep], np.log10(psd[keep])
    if f.size < 4:
        raise InputError(f"{what}: fewer than 4 usable PSD values in the fit band")
    hp = 1.0 if highpass_hz is None else (f / highpass_hz) ** 2 / (1.0 + (f / highpass_hz) ** 2)

    def resid(p: np.ndarray) -> np.ndarray:
        model = hp * 10.0 ** p[0] / (1.0 + (f / 10.0 ** p[1]) ** 2)
        if order == 2:
            model = model / (1.0 + (f / 10.0 ** (p[1] + p[2])) ** 2)
        return np.log10(model) - lp

    c_lo, c_hi = math.log10(corner_min_hz), math.log10(f[-1]) + 1.0   # a decade above the band
    if not c_lo < c_hi:
        raise InputError(f"{what}: corner bound {corner_min_hz:.4g} Hz is above the fit band "
                         f"(up to {f[-1]:.4g} Hz); expected a longer wavelength_max_m")
    c0 = min(max(c_lo + 1e-9, math.log10(math.sqrt(f[0] * f[-1]))), c_hi - 1e-9)
    p0, lo, hi = [lp[0], c0], [-np.inf, c_lo], [np.inf, c_hi]
    if order == 2:  # second corner as a decade ratio above the first, kept apart
        r_lo = math.log10(MIN_CORNER_RATIO)
        p0, lo, hi = p0 + [0.5], lo + [r_lo], hi + [4.0]
    sol = least_squares(resid, p0, bounds=(lo, hi))
    err = float(np.sqrt(np.mean(sol.fun ** 2)))
    if not err <= MAX_FIT_ERROR:
        raise InputError(f"{what}: rms misfit {err:.3g} decades > {MAX_FIT_ERROR:g} (corner "
                         f"bound {corner_min_hz:.4g} Hz); expected a PSD of the FRA/ORE form "
                         "over the fit band (a longer wavelength_max_m or a higher fit band)")
    c2 = 10.0 ** (sol.x[1] + sol.x[2]) if order == 2 else None
    return Lowpass(math.sqrt(10.0 ** sol.x[0]), 10.0 ** sol.x[1], c2, highpass_hz), err


def fit_track_weights(f_hz: np.ndarray, psd_displacement: np.ndarray,
                      psd_velocity: np.ndarray, speed_ms: float,
                      wavelength_max_m: float = 150.0,
                      band_hz: tuple[float, float] = FIT_BAND_HZ,
                      displacement_order: int = 2, highpass: bool = False) -> TrackWeights:
    """Fit W_wd, W_wv to one-sided wheelset-input PSDs.

    Parameters
    ----------
    f_hz, psd_displacement, psd_velocity
        Frequencies [Hz] and PSDs [m^2/Hz, (m/s)^2/Hz] (e.g. Welch, averaged over wheels).
    speed_ms
        Design speed [m/s]; with ``wavelength_max_m`` [m] it sets ``f_0 = v / lambda_max``,
        the high-pass corner and the lower bound of the first low-pass corner.
    band_hz
        Fit band [Hz]; points are log-spaced by interpolation.
    displacement_order
        1 or 2 corners for W_wd (the displacement PSD falls as f^-2 and then f^-4 above
        v Oc / 2 pi, so two corners fit it; the velocity PSD needs one).
    highpass
        Give both weights the first-order high-pass at ``f_0`` (module docstring).

    Raises
    ------
    InputError
        Bad order, too few PSD values, ``f_0`` above the band, or a misfit above
        :data:`MAX_FIT_ERROR` (e.g. ``wavelength_max_m`` so short that ``f_0`` falls well
        inside the band).
    """
    if not (math.isfinite(speed_ms) and speed_ms > 0):
        raise InputError(f"speed_ms = {speed_ms!r}: expected a positive speed [m/s]")
    if not (math.isfinite(wavelength_max_m) and wavelength_max_m > 0):
        raise InputError(f"wavelength_max_m = {wavelength_max_m!r}: expected a positive "
                         "wavelength [m]")
    fmin = speed_ms / wavelength_max_m
    if displacement_order not in (1, 2):
        raise InputError(f"displacement_order = {displacement_order!r}: expected 1 or 2")
    # the record has no content below f_0: fit from CUT_MARGIN f_0 up (Welch leakage)
    band = (max(float(band_hz[0]), CUT_MARGIN * fmin), float(band_hz[1]))
    if not band[0] < band[1] / 10.0:
        raise InputError(f"wavelength_max_m = {wavelength_max_m:g} m: v / lambda_max = "
                         f"{fmin:.4g} Hz leaves less than a decade of the fit band "
                         f"{band_hz[0]:g}-{band_hz[1]:g} Hz; expected a longer wavelength")
    f = np.asarray(f_hz, float)
    fl = np.geomspace(band[0], band[1], 60)
    sd = np.interp(fl, f, np.asarray(psd_displacement, float))
    sv = np.interp(fl, f, np.asarray(psd_velocity, float))
    fh = fmin if highpass else None
    wd, ed = _fit_lowpass(fl, sd, fmin, displacement_order, fh, "W_wd fit")
    wv, ev = _fit_lowpass(fl, sv, fmin, 1, None, "W_wv fit")
    return TrackWeights(wd, wv, {"band_hz": list(band), "speed_ms": speed_ms,
                                 "corner_min_hz": fmin, "highpass_hz": fh,
                                 "rms_log10_error_displacement": ed,
                                 "rms_log10_error_velocity": ev})


def track_weights_from_inputs(displacement: np.ndarray, velocity: np.ndarray, fs_hz: float,
                              speed_ms: float, wavelength_max_m: float = 150.0,
                              window_s: float = 10.0,
                              displacement_order: int = 2) -> TrackWeights:
    """Fit W_wd, W_wv to Welch PSDs of wheelset inputs (4, n) [m, m/s] (mean over wheels)."""
    from ..comfort.spectrum import psd_welch

    f, pd = psd_welch(np.asarray(displacement, float), fs_hz, window_s=window_s)
    _, pv = psd_welch(np.asarray(velocity, float), fs_hz, window_s=window_s)
    return fit_track_weights(f, pd.mean(axis=0), pv.mean(axis=0), speed_ms, wavelength_max_m,
                             displacement_order=displacement_order)


HINF_NOISE_FACTOR = 1000.0
"""Factor on the seed's W_n level of the validation's H-infinity designs: the lowest
decade (1, 10, 100, 1000) at which every scheme's design at SF 1 and the Table-2 force
level stands car-body mass and suspension changes of +-20 % on the FE-matched design model
(`railride study load-robustness --controllers hinf --hinf-noise 1,10,100,1000`). At the
seed's level the designs lose a car 5 % lighter through a closed-loop mode near 20 Hz, and
none stands the built-in (tare) car's full load, 25 % more car-body mass. The in-band level
becomes 0.1 m/s^2 per unit of noise. Applied to every design model of the validation and
of ``railride simulate``; the rule was argued on the FE-matched one."""


@dataclass(frozen=True)
class NoiseWeight:
    """Measurement-noise weight W_n of seed Eq. 21 (corner frequencies in Hz), its upper pole
    at 1 kHz instead of 10 kHz (module docstring; ``SEED_NOISE_POLE_HZ`` gives the seed's)."""

    gain: float = 0.01
    zero1_hz: float = 0.2
    zero2_hz: float = 100.0
    pole1_hz: float = 0.002
    pole2_hz: float = 1.0e3

    def _parts(self) -> list[ct.TransferFunction]:
        return [ct.tf([1 / (_TWO_PI * self.zero1_hz), 1], [1 / (_TWO_PI * self.pole1_hz), 1]),
                ct.tf([1 / (_TWO_PI * self.zero2_hz), 1], [1 / (_TWO_PI * self.pole2_hz), 1])]

    def ss(self) -> ct.StateSpace:
        a, b = self._parts()
        return _series([self.gain * ct.ss(a), ct.ss(b)])

    def gain_at(self, f_hz: np.ndarray) -> np.ndarray:
        jf = 1j * np.asarray(f_hz, float)
        return np.abs(self.gain * (1 + jf / self.zero1_hz) * (1 + jf / self.zero2_hz)
                      / ((1 + jf / self.pole1_hz) * (1 + jf / self.pole2_hz)))

    def scaled(self, factor: float) -> "NoiseWeight":
        """The same shape at ``factor`` times the level (``factor`` > 0, 1: the seed's)."""
        if not (np.isfinite(factor) and factor > 0):
            raise InputError(f"H-infinity noise weight factor {factor!r}: expected a positive "
                             "number (1: the seed's W_n)")
        return replace(self, gain=self.gain * float(factor))


@dataclass(frozen=True)
class HinfWeights:
    """The complete set of H-infinity weights (SF multiplies Wk at design time)."""

    track: TrackWeights
    actuator: ActuatorWeight = ActuatorWeight()
    noise: NoiseWeight = NoiseWeight()

    def to_dict(self) -> dict:
        from dataclasses import asdict

        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "HinfWeights":
        """Inverse of :meth:`to_dict` (e.g. from a study record)."""
        t = d["track"]
        track = TrackWeights(Lowpass(**t["displacement"]), Lowpass(**t["velocity"]),
                             dict(t.get("fit", {})))
        return cls(track, ActuatorWeight(**d["actuator"]), NoiseWeight(**d["noise"]))
