"""Eigen-analysis of the 9-DOF model: frequencies, damping ratios and mode labels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import NineDofModel


@dataclass(frozen=True)
class Mode:
    """One oscillatory mode.

    Attributes
    ----------
    f_hz : undamped natural frequency |lambda| / 2 pi [Hz]
    zeta : damping ratio -Re(lambda) / |lambda| [-]
    label : dominant coordinate(s) by kinetic-energy share
    energy_share : share of kinetic energy in the dominant coordinate [-]
    """

    f_hz: float
    zeta: float
    label: str
    energy_share: float

    def to_dict(self) -> dict[str, float | str]:
        return {"f_hz": self.f_hz, "zeta": self.zeta, "label": self.label}


def _label(shares: np.ndarray, phase: np.ndarray, labels: tuple[str, ...]) -> tuple[str, float]:
    order = np.argsort(shares)[::-1]
    top, second = order[0], order[1]
    label = labels[top]
    # Bogie modes come in pairs: name the pair when both bogies move alike.
    pair = {2: 4, 4: 2, 3: 5, 5: 3}
    if top in pair and second == pair[top] and shares[second] > 0.3 * shares[top]:
        kind = "bounce" if top in (2, 4) else "pitch"
        same = np.cos(phase[top] - phase[second]) > 0
        label = f"bogie {kind} ({'in phase' if same else 'anti-phase'})"
        return label, float(shares[top] + shares[second])
    return label, float(shares[top])


def eigenmodes(model: NineDofModel) -> list[Mode]:
    """Oscillatory modes of the model, sorted by frequency.

    Overdamped (real) eigenvalues are not listed. The label is the coordinate with the
    largest kinetic energy ``M_jj |lambda phi_j|^2`` in the mode.
    """
    sys = model.state_space()
    lam, vec = np.linalg.eig(sys.A)
    n = model.M.shape[0]
    modes = []
    for k in np.flatnonzero(lam.imag > 1e-9):
        phi = vec[:n, k]
        energy = np.diag(model.M) * np.abs(lam[k] * phi) ** 2
        label, share = _label(energy / energy.sum(), np.angle(phi), model.coordinate_labels)
        modes.append(Mode(float(abs(lam[k]) / (2 * np.pi)), float(-lam[k].real / abs(lam[k])),
                          label, share))
    modes.sort(key=lambda m: m.f_hz)
    return _name_degenerate_bogie_pairs(modes)


def _name_degenerate_bogie_pairs(modes: list[Mode]) -> list[Mode]:
    """Equal-frequency bogie modes (uncoupled bogies) get one name: their eigenvectors are
    any mix of the two bogies, so a per-bogie label would be arbitrary."""
    out = list(modes)
    for i in range(len(out) - 1):
        a, b = out[i], out[i + 1]
        if a.label.startswith("bogie") and b.label.startswith("bogie") \
                and abs(a.f_hz - b.f_hz) <= 1e-6 * a.f_hz:
            kind = "bounce" if "bounce" in a.label else "pitch"
            name = f"bogie {kind} (both bogies, uncoupled)"
            out[i] = Mode(a.f_hz, a.zeta, name, a.energy_share)
            out[i + 1] = Mode(b.f_hz, b.zeta, name, b.energy_share)
    return out
