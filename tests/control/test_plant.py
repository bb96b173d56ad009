"""The scheme plant: device lag in series, exact bogie-pitch reduction, exact sampling."""

from __future__ import annotations

import numpy as np
import pytest

from railride.control import ControlPlant, DesignError  # noqa: F401  (import check)
from railride.control.plant import BOGIE_PITCH_STATES, stage_of
from railride.errors import InputError
from railride.ninedof import NineDofModel, frequency_response, parameters_from_vehicle
from railride.ninedof.model import ACCELERATION_OUTPUTS


@pytest.mark.parametrize("scheme", ["active-secondary", "semi-active-primary"])
def test_lag_in_series_with_the_control_input(vehicle, scheme):
    p = ControlPlant.from_vehicle(vehicle, scheme)
    stage = stage_of(scheme)
    raw = NineDofModel.from_parameters(parameters_from_vehicle(vehicle, scheme), stage).state_space()
    f = np.array([0.3, 2.0, 9.0, 20.0])
    H = frequency_response(p.system, f)
    H0 = frequency_response(raw, f)
    lag = 1.0 / (1.0 + 2j * np.pi * f * p.lag.time_constant_s)         # Eq. 8
    rows = p.system.output_index(list(ACCELERATION_OUTPUTS))
    cols = p.system.input_index(list(p.command_names))
    cols0 = raw.input_index(list(raw.input_names[8:]))
    np.testing.assert_allclose(H[:, rows][:, :, cols], H0[:, rows][:, :, cols0] * lag[:, None, None],
                               rtol=1e-9, atol=0)
    # track inputs unchanged, force outputs equal the lagged commands
    np.testing.assert_allclose(H[:, rows, :8], H0[:, rows, :8], rtol=1e-9, atol=0)
    fr = p.system.output_index(list(p.force_names))
    np.testing.assert_allclose(H[:, fr][:, :, cols], lag[:, None, None] * np.eye(p.n_devices),
                               atol=1e-12)
    assert (p.semi_active is not None) == scheme.startswith("semi")


@pytest.mark.parametrize("carbody", ["beam", "fe", "rigid"])
@pytest.mark.parametrize("scheme", ["active-secondary", "active-primary"])
def test_design_model_is_exact(vehicle, scheme, carbody):
    # The design model keeps every transfer from track and commands to the 5 accelerations
    # of the model the loop runs on (to rounding). In the seed's vertical model (beam) bogie
    # pitch never reaches them in the secondary stage, so it is dropped. In the FE-matched
    # and rigid matched models the traction links couple bogie pitch to the car body, so
    # it stays (dropping it there makes the car-centre response about 6x too small at 7 Hz).
    p = ControlPlant.from_vehicle(vehicle, scheme, carbody=carbody)
    m = p.design_model(ACCELERATION_OUTPUTS)
    dropped = len(BOGIE_PITCH_STATES) if (scheme.endswith("secondary")
                                          and carbody == "beam") else 0
    assert m.A.shape[0] == p.system.A.shape[0] - dropped
    f = np.geomspace(0.1, 50, 40)
    rows = p.system.output_index(list(ACCELERATION_OUTPUTS))
    Hr, Hf = frequency_response(m, f), frequency_response(p.system, f)[:, rows]
    scale = np.abs(Hf).max(axis=(0, 1))                   # per input column
    np.testing.assert_allclose(Hr / scale, Hf / scale, rtol=0, atol=1e-9)


def test_matched_secondary_model_needs_bogie_pitch(vehicle):
    # What the exactness check protects against: held at zero, bogie pitch of the FE-matched
    # model changes the car-centre response to one track profile under the four axles
    # (120 km/h) by a factor of about 6 at 7 Hz, and little at 2 Hz (car-body bounce).
    p = ControlPlant.from_vehicle(vehicle, "active-secondary", carbody="fe")
    s = p.system
    keep = [i for i, n in enumerate(s.state_names) if n not in BOGIE_PITCH_STATES]
    rows = s.output_index(["acc_centre"])
    cut = type(s)(s.A[np.ix_(keep, keep)], s.B[keep], s.C[np.ix_(rows, keep)], s.D[rows],
                  tuple(s.state_names[i] for i in keep), s.input_names, ("acc_centre",))
    tau = (max(vehicle.axle_x) - np.array(vehicle.axle_x)) / (120.0 / 3.6)

    def centre(system, row, f_hz):
        w = 2j * np.pi * f_hz
        track = np.concatenate([np.exp(-w * tau), w * np.exp(-w * tau)])   # z_w, dz_w
        return abs(frequency_response(system, np.array([f_hz]))[0, row, :8] @ track)

    assert centre(s, rows[0], 7.0) > 5.0 * centre(cut, 0, 7.0)    # 5.9 measured
    assert centre(s, rows[0], 2.0) == pytest.approx(centre(cut, 0, 2.0), rel=0.01)


def test_discrete_plant_force_is_exact_lag_step(plants):
    p = plants["active-secondary"]
    dt = 1e-3
    P = p.discretise(dt)
    x = np.zeros(P.Ad.shape[0])
    i = P.output_names.index("force_s1")
    out = []
    for _ in range(30):
        x = P.Ad @ x + P.Bu @ np.array([1.0, 0.0])
        out.append(P.C[i] @ x)
    t = dt * np.arange(1, 31)
    np.testing.assert_allclose(out, 1 - np.exp(-t / p.lag.time_constant_s), atol=1e-12)


def test_passive_is_not_a_mechatronic_scheme(vehicle):
    with pytest.raises(InputError, match="passive"):
        ControlPlant.from_vehicle(vehicle, "passive")
