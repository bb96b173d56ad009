"""The README's user-written controller (skyhook on the secondary stage) runs in 3-D."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from railride.comfort.ride import ride_metrics
from railride.fmbs import ActuatorInput, simulate_track
from railride.track import Irregularity

README = Path(__file__).resolve().parents[2] / "README.md"


def _readme_controller():
    """The class defined by the README's skyhook snippet (its run part is not executed)."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    code = next(b for b in blocks if "class Skyhook" in b)
    head, sep, _ = code.partition("\nvehicle = load_vehicle()")
    assert sep, "the README snippet defines the controller before the run"
    namespace: dict = {}
    exec(compile(head, str(README), "exec"), namespace)
    return namespace["Skyhook"]


class ZeroForce:
    """No force: the secondary stage with only its residual damping."""

    dt_s = 2e-3
    measurement_names = ("acc_front", "acc_rear")

    def step(self, acc):
        return np.zeros(2)


@pytest.fixture(scope="module")
def runs(vehicle, speed):
    skyhook = _readme_controller()
    track = Irregularity.from_spectrum("fra5", length_m=300.0, seed_or_rng=3)
    out = {}
    for name, ctrl in (("skyhook", skyhook()), ("zero", ZeroForce())):
        out[name] = simulate_track(vehicle, track, speed, duration_s=2.0, lead_in_s=1.0,
                                   channels=("vertical",),
                                   actuators=ActuatorInput(ctrl, "secondary"))
    return out


def test_readme_skyhook_runs_in_3d_and_damps_the_body(runs):
    sky, zero = runs["skyhook"], runs["zero"]
    keep = sky.time_s >= sky.metadata["analysis_start_s"]
    force = sky["force_s1"][keep]
    assert np.all(np.isfinite(force)) and np.max(np.abs(force)) > 100.0
    # the vertical secondary dampers are replaced by the devices; skyhook damping of the
    # body's absolute velocity must calm it against the residual-damping car (same track,
    # same stage; measured here: 0.58 front, 0.70 rear of its RMS over a 3 s record)
    for pos in ("front", "rear"):
        assert ride_metrics(sky).rms[pos] < 0.9 * ride_metrics(zero).rms[pos]
    assert sky.metadata["actuators"]["devices"] == ["s1", "s2"]
