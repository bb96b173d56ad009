"""Frequency weightings for whole-body vibration: ISO 2631-1 Wk, Wd and EN 12299 Wb.

Each weighting is a cascade of four analog sections in the Laplace variable s (SI: s in rad/s,
frequencies below in Hz with omega_i = 2 pi f_i):

* band-limiting high-pass (2nd-order Butterworth)   Hh(s) = s² / (s² + sqrt(2) w1 s + w1²)
* band-limiting low-pass  (2nd-order Butterworth)   Hl(s) = w2² / (s² + sqrt(2) w2 s + w2²)
* acceleration-velocity transition
  Ht(s) = (1 + s/w3) / (1 + s/(Q4 w4) + s²/w4²)
* upward step
  Hs(s) = K (1 + s/(Q5 w5) + s²/w5²) / (1 + s/(Q6 w6) + s²/w6²)

``K`` is the gain of Hs at 0 Hz; at high frequency Hs tends to K (f6/f5)².

* ISO 2631-1:1997, Annex A (definition of the weightings): Wk (vertical) f1 = 0.4 Hz,
  f2 = 100 Hz, f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz,
  Q6 = 0.91, and Hs carries the factor (w5/w6)², i.e. K = (f5/f6)² and unit gain at high
  frequency. Wd (horizontal) f3 = f4 = 2 Hz, Q4 = 0.63 and no upward step. Reference values:
  |Wk| = 0.482 at 1 Hz, 1.036 at 8 Hz (ISO 2631-1 Table 3).
* EN 12299:2009 (definition of the weightings): Wb (vertical, rail) f1 = 0.4 Hz,
  f2 = 100 Hz, f3 = f4 = 16 Hz, Q4 = 0.63, f5 = 2.5 Hz, Q5 = 0.8, f6 = 4 Hz, Q6 = 0.8,
  K = 0.4. K multiplies the upward step as written above, so Hs(0) = 0.4 and
  Hs(inf) = 0.4 (4/2.5)² = 1.024. ISO 8041 (and ISO 2631-4:2001) write Wb with Hs normalised
  like Wk and an overall gain K = 1.024, which gives the same asymptotic gains 0.4 and 1.024:
  both conventions put K in the same place. ISO 8041 and ISO 2631-4 use different quality
  factors for Wb, though (Q4 = 0.55, Q5 = 0.9, Q6 = 0.95); their curve differs from the
  EN 12299 one by up to about 13 % near 16 Hz. This module implements the EN 12299 parameters.

Discrete equivalent (:func:`weighting_sos`, :func:`apply_weighting`): each analog section is
mapped to one biquad by the bilinear transform with its own pre-warping frequency

* Hh at f1 (its corner),
* Hl at the top of the accuracy band, f_top = min(30 Hz, 0.4 fs),
* Ht at sqrt((f4² + f_top²) / 2) (minimises the warping error on its 1/f slope up to f_top),
* Hs at sqrt(f5 f6) (the centre of the step),

and the biquads are cascaded as second-order sections (``scipy.signal.sosfilt``). The bilinear
transform compresses frequencies by a relative amount of about (pi f / fs)² / 3, so the
magnitude error grows as (f / fs)². Worst-case |H_digital| / |H_analog| - 1 over 0.5-30 Hz
(and over 0.5-10 Hz in brackets), measured with ``scipy.signal.sosfreqz`` and checked by
``tests/comfort/test_comfort_weighting.py``:

======  ================  ================  ================  ================  ================
fs Hz   200               250               400               500               1000
======  ================  ================  ================  ================  ================
Wk      3.4 % (0.9 %)     2.1 % (0.6 %)     0.80 % (0.23 %)   0.51 % (0.15 %)   0.13 % (0.04 %)
Wd      3.9 % (3.7 %)     2.5 % (2.4 %)     0.94 % (0.90 %)   0.60 % (0.58 %)   0.15 % (0.14 %)
Wb      2.8 % (0.34 %)    1.7 % (0.23 %)    0.66 % (0.09 %)   0.42 % (0.06 %)   0.10 % (0.015 %)
======  ================  ================  ================  ================  ================

Wd's error below 10 Hz is as large as at 30 Hz because its 1/f slope starts at 2 Hz and the
pre-warping of Ht spreads the warping error evenly over 2-30 Hz. For 1 % accuracy up to 30 Hz use
fs >= 400 Hz; at fs = 1 kHz (a 1 ms output step) the error is below 0.2 %.

Module size: a little over 400 lines, most of it this docstring; the analog definitions and
their discrete equivalent stay together because the pre-warping rules and the accuracy table
above are about both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

import numpy as np
from scipy import signal as sps

from railride.comfort import _checks
from railride.errors import InputError

if TYPE_CHECKING:  # pragma: no cover
    import control as ct

__all__ = [
    "WEIGHTING_NAMES",
    "AnalogSection",
    "Weighting",
    "WeightingParameters",
    "apply_weighting",
    "weighting",
    "weighting_sos",
]

_TWO_PI = 2.0 * math.pi
_SQRT2 = math.sqrt(2.0)

#: Upper end (Hz) of the band over which the discrete filters are tuned and documented.
ACCURACY_TOP_HZ = 30.0


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of a four-section weighting (ISO 2631-1 / ISO 8041 / EN 12299 notation).

    Attributes
    ----------
    f1_hz, f2_hz : float
        Band-limiting high-pass and low-pass corner frequencies, Hz.
    f3_hz, f4_hz : float
        Acceleration-velocity transition frequencies, Hz.
    q4 : float
        Quality factor of the transition, -.
    f5_hz, q5, f6_hz, q6 : float or None
        Upward-step frequencies (Hz) and quality factors (-); None for no upward step.
    k_step : float or None
        Gain of the upward step Hs at 0 Hz, -. ISO 2631-1 uses (f5/f6)² (unit gain at high
        frequency); EN 12299 Wb uses K = 0.4.
    """

    f1_hz: float
    f2_hz: float
    f3_hz: float
    f4_hz: float
    q4: float
    f5_hz: float | None = None
    q5: float | None = None
    f6_hz: float | None = None
    q6: float | None = None
    k_step: float | None = None

    def __post_init__(self) -> None:
        for key in ("f1_hz", "f2_hz", "f3_hz", "f4_hz", "q4"):
            _checks.positive(getattr(self, key), key)
        step = ("f5_hz", "q5", "f6_hz", "q6", "k_step")
        given = [getattr(self, key) is not None for key in step]
        if any(given) and not all(given):
            raise InputError(
                "upward step: expected all of f5_hz, q5, f6_hz, q6, k_step or none of them"
            )
        if all(given):
            for key in step:
                _checks.positive(getattr(self, key), key)

    @property
    def has_step(self) -> bool:
        """True if the weighting has an upward-step section."""
        return self.f5_hz is not None


@dataclass(frozen=True)
class AnalogSection:
    """One analog section b(s)/a(s) of a weighting, coefficients highest power of s first.

    Attributes
    ----------
    kind : str
        'highpass', 'lowpass', 'transition' or 'step'.
    num, den : tuple of float
        Numerator and denominator coefficients (3 each, s in rad/s).
    prewarp_hz : float
        Characteristic frequency used for pre-warping ('lowpass' and 'transition' adapt it to
        the sampling rate, see :func:`weighting_sos`), Hz.
    """

    kind: str
    num: tuple[float, float, float]
    den: tuple[float, float, float]
    prewarp_hz: float

    def gain(self, f_hz: np.ndarray) -> np.ndarray:
        """Complex response of this section at frequencies ``f_hz`` (Hz)."""
        s = 1j * _TWO_PI * np.asarray(f_hz, dtype=float)
        return np.polyval(self.num, s) / np.polyval(self.den, s)


@dataclass(frozen=True)
class Weighting:
    """A frequency weighting as a continuous rational transfer function W(s).

    Attributes
    ----------
    name : str
        Short name: 'wk', 'wd' or 'wb'.
    title : str
        Human-readable name with its standard.
    parameters : WeightingParameters
        The defining parameters.
    """

    name: str
    title: str
    parameters: WeightingParameters

    @property
    def sections(self) -> tuple[AnalogSection, ...]:
        """The analog sections Hh, Hl, Ht (and Hs) whose product is W(s)."""
        p = self.parameters
        w1, w2 = _TWO_PI * p.f1_hz, _TWO_PI * p.f2_hz
        w3, w4 = _TWO_PI * p.f3_hz, _TWO_PI * p.f4_hz
        secs = [
            AnalogSection("highpass", (1.0, 0.0, 0.0), (1.0, _SQRT2 * w1, w1 * w1), p.f1_hz),
            AnalogSection("lowpass", (0.0, 0.0, w2 * w2), (1.0, _SQRT2 * w2, w2 * w2), p.f2_hz),
            # (1 + s/w3) / (1 + s/(Q4 w4) + s²/w4²), multiplied through by w4²
            AnalogSection(
                "transition",
                (0.0, w4 * w4 / w3, w4 * w4),
                (1.0, w4 / p.q4, w4 * w4),
                p.f4_hz,
            ),
        ]
        if p.has_step:
            f5, f6 = float(p.f5_hz), float(p.f6_hz)  # type: ignore[arg-type]
            q5, q6, k = float(p.q5), float(p.q6), float(p.k_step)  # type: ignore[arg-type]
            w5, w6 = _TWO_PI * f5, _TWO_PI * f6
            # K (1 + s/(Q5 w5) + s²/w5²) / (1 + s/(Q6 w6) + s²/w6²)
            #   = g (s² + w5 s / Q5 + w5²) / (s² + w6 s / Q6 + w6²),  g = K (w6 / w5)²
            g = k * (w6 / w5) ** 2
            secs.append(
                AnalogSection(
                    "step",
                    (g, g * w5 / q5, g * w5 * w5),
                    (1.0, w6 / q6, w6 * w6),
                    math.sqrt(f5 * f6),
                )
            )
        return tuple(secs)

    @property
    def num(self) -> np.ndarray:
        """Numerator coefficients of W(s), highest power of s first (s in rad/s)."""
        out = np.array([1.0])
        for sec in self.sections:
            out = np.polymul(out, sec.num)
        return np.trim_zeros(out, "f")

    @property
    def den(self) -> np.ndarray:
        """Denominator coefficients of W(s), highest power of s first (s in rad/s)."""
        out = np.array([1.0])
        for sec in self.sections:
            out = np.polymul(out, sec.den)
        return out

    @property
    def lti(self) -> sps.lti:
        """W(s) as a ``scipy.signal.lti`` (transfer-function form, time in s)."""
        return sps.lti(self.num, self.den)

    def gain(self, f_hz: float | np.ndarray) -> np.ndarray:
        """Complex frequency response W(j 2 pi f).

        Parameters
        ----------
        f_hz : float or array_like
            Frequencies, Hz (>= 0).

        Returns
        -------
        numpy.ndarray
            Complex gain (dimensionless), same shape as ``f_hz``. Evaluated as the product of
            the sections, which is better conditioned than the expanded polynomials.
        """
        f = np.asarray(f_hz, dtype=float)
        out = np.ones(f.shape, dtype=complex)
        for sec in self.sections:
            out = out * sec.gain(f)
        return out

    def magnitude(self, f_hz: float | np.ndarray) -> np.ndarray:
        """|W(j 2 pi f)| at frequencies ``f_hz`` (Hz), dimensionless."""
        return np.abs(self.gain(f_hz))

    def as_control_tf(self) -> "ct.TransferFunction":
        """W(s) as a ``control.TransferFunction`` (python-control), e.g. for H-infinity weights.

        Returns
        -------
        control.TransferFunction
            Continuous-time transfer function with the coefficients of :attr:`num` / :attr:`den`.
        """
        import control as ct  # lazy: python-control is only needed by the control design

        return ct.tf(self.num, self.den)

    def sos(self, fs_hz: float) -> np.ndarray:
        """Discrete second-order sections at ``fs_hz``; see :func:`weighting_sos`."""
        return weighting_sos(self, fs_hz)


_WEIGHTINGS: dict[str, Weighting] = {
    "wk": Weighting(
        "wk",
        "Wk, ISO 2631-1:1997 vertical (z) weighting",
        WeightingParameters(
            0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, k_step=(2.37 / 3.35) ** 2
        ),
    ),
    "wd": Weighting(
        "wd",
        "Wd, ISO 2631-1:1997 horizontal (x, y) weighting",
        WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63),
    ),
    "wb": Weighting(
        "wb",
        "Wb, EN 12299:2009 vertical weighting for rail passengers",
        WeightingParameters(0.4, 100.0, 16.0, 16.0, 0.63, 2.5, 0.8, 4.0, 0.8, k_step=0.4),
    ),
}

#: Names accepted by :func:`weighting`.
WEIGHTING_NAMES: tuple[str, ...] = tuple(_WEIGHTINGS)

WeightingLike = Union[str, Weighting]


def weighting(name: WeightingLike) -> Weighting:
    """Return the weighting called ``name`` ('wk', 'wd' or 'wb', case-insensitive).

    Parameters
    ----------
    name : str or Weighting
        Weighting name; a :class:`Weighting` is returned unchanged.

    Returns
    -------
    Weighting

    Raises
    ------
    railride.errors.InputError
        If the name is unknown.
    """
    if isinstance(name, Weighting):
        return name
    key = name.strip().lower() if isinstance(name, str) else None
    if key not in _WEIGHTINGS:
        raise InputError(
            f"weighting name {name!r} is unknown; expected one of {', '.join(WEIGHTING_NAMES)}"
        )
    return _WEIGHTINGS[key]


def _bilinear_biquad(
    num: tuple[float, float, float], den: tuple[float, float, float], fs_hz: float, fp_hz: float
) -> np.ndarray:
    """Bilinear transform of b(s)/a(s) pre-warped at ``fp_hz``: one SOS row [b0 b1 b2 1 a1 a2]."""
    wp = _TWO_PI * fp_hz
    k = wp / math.tan(wp / (2.0 * fs_hz))  # s = k (1 - z^-1) / (1 + z^-1); exact at fp_hz

    def z_coeffs(c: tuple[float, float, float]) -> np.ndarray:
        c2, c1, c0 = c[0] * k * k, c[1] * k, c[2]
        return np.array([c2 + c1 + c0, 2.0 * (c0 - c2), c2 - c1 + c0])

    b, a = z_coeffs(num), z_coeffs(den)
    return np.concatenate([b / a[0], a / a[0]])


def _prewarp_hz(sec: AnalogSection, fs_hz: float) -> float:
    """Pre-warping frequency of one section at ``fs_hz`` (rules in the module docstring)."""
    f_top = min(ACCURACY_TOP_HZ, 0.4 * fs_hz)
    if sec.kind == "lowpass":
        fp = f_top
    elif sec.kind == "transition":
        fp = math.sqrt(0.5 * (sec.prewarp_hz**2 + f_top**2))
    else:
        fp = sec.prewarp_hz
    return min(fp, 0.4 * fs_hz)


def weighting_sos(name: WeightingLike, fs_hz: float) -> np.ndarray:
    """Discrete equivalent of a weighting as second-order sections.

    Parameters
    ----------
    name : str or Weighting
        'wk', 'wd', 'wb' or a :class:`Weighting`.
    fs_hz : float
        Sampling rate, Hz. Accuracy is documented for fs >= 200 Hz (module docstring).

    Returns
    -------
    numpy.ndarray
        Array of shape (n_sections, 6) for ``scipy.signal.sosfilt``: one bilinear-transformed,
        individually pre-warped biquad per analog section.
    """
    w = weighting(name)
    fs = _checks.positive(fs_hz, "fs_hz")
    return np.vstack(
        [_bilinear_biquad(sec.num, sec.den, fs, _prewarp_hz(sec, fs)) for sec in w.sections]
    )


def apply_weighting(
    signal: np.ndarray, fs_hz: float, name: WeightingLike = "wk", axis: int = -1
) -> np.ndarray:
    """Filter a signal with a frequency weighting in the time domain (causal IIR).

    Parameters
    ----------
    signal : array_like
        Acceleration samples (m/s², or any unit: the weighting is dimensionless), time along
        ``axis``.
    fs_hz : float
        Sampling rate, Hz. See the module docstring for the accuracy against the analog
        weighting (about 3-4 % at 30 Hz for fs = 200 Hz, 0.15 % for fs = 1000 Hz).
    name : str or Weighting, optional
        'wk' (default), 'wd', 'wb' or a :class:`Weighting`.
    axis : int, optional
        Time axis, default the last.

    Returns
    -------
    numpy.ndarray
        Weighted signal, same shape and unit as the input. The filter starts from rest, so the
        first seconds contain the start-up transient of the 0.4 Hz high-pass (it decays as
        exp(-1.78 t / s)); discard them when computing an RMS (see ``weighted_rms``).
    """
    x = _checks.as_signal(signal, "signal", axis=axis)
    sos = weighting_sos(name, fs_hz)
    return np.moveaxis(sps.sosfilt(sos, x, axis=-1), -1, axis)
