"""Ride-comfort figures of a simulation result at the car-body positions.

Both models name the car-body floor accelerations over the front bogie, at the centre and
over the rear bogie ``acc_front``, ``acc_centre``, ``acc_rear`` [m/s^2]. Filters run over
the whole signal and the part before ``metadata["analysis_start_s"]`` (the lead-in from
rest) is then dropped, so no filter transient enters the figures.

:func:`carbody_comfort` adds the lateral and overall figures (EN 12299 N_MV, ISO 2631-1
vibration total value, Wd RMS, Sperling lateral and vertical) at the same positions from
the floor accelerations in three axes: ``acc_<pos>`` (vertical z), ``acc_lat_<pos>``
(lateral y) and ``acc_long_<pos>`` (longitudinal x), each where the result has it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..results import SimulationResult
from ..schemes import POSITIONS
from .spectrum import apply_band_pass, psd_welch
from .summary import ComfortSummary, comfort_summary
from .weighting import apply_weighting

SIGNAL_OF_POSITION = {"front": "acc_front", "centre": "acc_centre", "rear": "acc_rear"}
BAND_HZ = (8.5, 9.5)
#: Result signal of each car-body axis at a position (``{pos}``: front, centre, rear).
AXIS_SIGNALS = {"x": "acc_long_{pos}", "y": "acc_lat_{pos}", "z": "acc_{pos}"}


def _analysed(result: SimulationResult, x: np.ndarray) -> np.ndarray:
    start = float(result.metadata.get("analysis_start_s", 0.0))
    return x[result.time_s >= start - 1e-12]


@dataclass(frozen=True)
class RideMetrics:
    """Weighted, unweighted and band RMS accelerations at front / centre / rear.

    Attributes
    ----------
    rms_wk : dict
        Position -> RMS of the weighted acceleration [m/s^2] (the weighting in
        ``weighting``; ISO 2631-1 Wk by default).
    rms : dict
        Position -> RMS of the unweighted acceleration about its mean [m/s^2].
    rms_band : dict
        Position -> RMS of the band-passed acceleration [m/s^2] (band ``band_hz``).
    weighting : str
        Frequency weighting of ``rms_wk``.
    band_hz : tuple of float
        Pass band of ``rms_band`` [Hz].
    """

    rms_wk: dict[str, float]
    rms: dict[str, float]
    rms_band: dict[str, float]
    weighting: str = "wk"
    band_hz: tuple[float, float] = BAND_HZ

    def to_dict(self) -> dict[str, dict[str, float]]:
        """``{"rms_wk": {...}, "rms": {...}, "rms_band": {...}}``, each keyed by position."""
        return {"rms_wk": dict(self.rms_wk), "rms": dict(self.rms),
                "rms_band": dict(self.rms_band)}


def ride_metrics(result: SimulationResult, weighting: str = "wk",
                 band_hz: tuple[float, float] = BAND_HZ) -> RideMetrics:
    """Weighted RMS, unweighted RMS and band RMS at front / centre / rear [m/s^2].

    Parameters
    ----------
    result : SimulationResult
        A run with ``acc_front``, ``acc_centre``, ``acc_rear`` [m/s^2].
    weighting : str
        Frequency weighting of ``rms_wk`` (ISO 2631-1 Wk by default).
    band_hz : tuple of float
        Pass band of ``rms_band`` [Hz].

    Returns
    -------
    RideMetrics
        The three figures keyed by position; ``to_dict()`` gives
        ``{"rms_wk": {...}, "rms": {...}, "rms_band": {...}}``.
    """
    fs = result.fs_hz
    rms_wk: dict[str, float] = {}
    rms: dict[str, float] = {}
    rms_band: dict[str, float] = {}
    for pos in POSITIONS:
        x = result[SIGNAL_OF_POSITION[pos]]
        rms_wk[pos] = _rms(_analysed(result, apply_weighting(x, fs, weighting)))
        rms[pos] = _rms(_analysed(result, x - np.mean(_analysed(result, x))))
        rms_band[pos] = _rms(_analysed(result, apply_band_pass(x, fs, band_hz)))
    return RideMetrics(rms_wk, rms, rms_band, weighting, tuple(band_hz))


def acceleration_psds(result: SimulationResult, window_s: float = 5.0
                      ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Welch PSDs [(m/s^2)^2/Hz] of the three car-body accelerations (analysed part)."""
    psds = {}
    f = np.empty(0)
    for pos in POSITIONS:
        f, psds[pos] = psd_welch(_analysed(result, result[SIGNAL_OF_POSITION[pos]]),
                                 result.fs_hz, window_s=window_s)
    return f, psds


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


@dataclass(frozen=True)
class CarbodyComfort:
    """Comfort figures at the car-body positions of one simulation result.

    Attributes
    ----------
    positions : dict
        'front', 'centre', 'rear' -> :class:`~railride.comfort.summary.ComfortSummary`, or
        None where a signal holds non-finite samples (a diverged run).
    missing_signals : tuple of str
        Floor-acceleration signals the result does not have (their axes are None).
    non_finite_signals : tuple of str
        Signals with NaN or infinite samples.
    """

    positions: dict[str, ComfortSummary | None]
    missing_signals: tuple[str, ...]
    non_finite_signals: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        out: dict = {pos: (None if s is None else s.to_dict())
                     for pos, s in self.positions.items()}
        out["missing_signals"] = list(self.missing_signals)
        out["non_finite_signals"] = list(self.non_finite_signals)
        if self.missing_signals:
            out["note"] = ("no " + ", ".join(self.missing_signals) + " in the result: those "
                           "axes are null, n_mv and iso2631_av_mps2 need all three axes and are "
                           "null; the *_present_axes values use the axes present (lower bounds)")
        return out


def carbody_comfort(result: SimulationResult) -> CarbodyComfort:
    """Lateral, vertical and overall comfort at front / centre / rear of a result.

    The part before ``metadata["analysis_start_s"]`` is filtered and then dropped (module
    docstring); see :func:`railride.comfort.summary.comfort_summary` for the figures.
    """
    start = float(result.metadata.get("analysis_start_s", 0.0)) - float(result.time_s[0])
    positions: dict[str, ComfortSummary | None] = {}
    missing, bad = [], []
    for pos in POSITIONS:
        acc, finite = {}, True
        for axis, pattern in AXIS_SIGNALS.items():
            name = pattern.format(pos=pos)
            if name not in result.signals:
                missing.append(name)
            elif not np.all(np.isfinite(result[name])):
                bad.append(name)
                finite = False
            else:
                acc[axis] = result[name]
        positions[pos] = (comfort_summary(acc, result.fs_hz, start_s=max(start, 0.0))
                          if finite and acc else None)
    return CarbodyComfort(positions, tuple(missing), tuple(bad))
