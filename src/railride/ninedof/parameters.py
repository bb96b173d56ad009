"""Parameters of the simplified vertical model, derived from the vehicle file.

The seed study's Table 1 (the 9-DOF parameters) is missing from its text; every value is
derived here from the full-vehicle description (seed Table A, in the vehicle file) with the
rule stated next to it:

- ``Mc, Jc``: car-body mass and pitch inertia about its centre of gravity, from the car
  body's build-up (:func:`railride.carbody_fe.buildup.carbody_mass_properties`), for both
  car-body options; ``xc`` the centre of gravity's x (the rigid mass matrix carries the
  static moment ``Mc xc``). ``Lc``: car-body length.
- ``Lt``: bogie semi-base; ``Lw``: semi-wheelbase.
- ``Mt, Jt``: bogie-frame mass and pitch inertia. Wheelsets and axle-boxes are unsprung:
  in the 9-DOF model the wheelsets follow the track, so their masses do not enter.
- ``Kp, Cp`` per wheelset and ``Ks, Cs`` per bogie: two elements each; the damping of each
  scheme (residual damping where a mechatronic stage replaces the dampers) comes from the
  one definition both models use, :meth:`railride.vehicle.Vehicle.vertical_damping`.
- Car-body modes (:class:`CarbodyMode`), two options:

  * ``beam`` (the seed's model): three free-free Euler-beam bending modes, seed Eqs. 2-4,
    from ``first_bending_frequency`` and ``first_bending_damping`` (frequencies scale with
    (beta_i L)^2, damping ratios with the frequency); modal mass Mc, shapes Y_i.
  * ``fe`` (matched to the FE body of the 3-D model): every FE mode up to ``fmax_hz`` that
    moves the car body vertically at the secondary suspension or at a sensor, with its
    frequency, damping and mass-normalised vertical shape at those five points (the
    secondary value is the mean over the air-spring floor patches, as the 3-D model's
    bolster attaches there). Modes that do not move those points vertically (torsion,
    lateral) cannot enter a vertical plane model and are left out.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle import Vehicle
from ..schemes import GRAVITY, SCHEME_NAMES

# Free-free Euler-Bernoulli beam: roots of cos(bL) cosh(bL) = 1 (seed Eq. 2).
BETA_L = (4.7300, 7.8532, 10.9956)

SCHEMES = SCHEME_NAMES
"""Scheme names (:mod:`railride.schemes`)."""


SHAPE_POINTS = ("secondary_front", "secondary_rear", "front", "centre", "rear")
"""Points where a car-body mode's vertical shape is given (front = over the front bogie)."""
CARBODY_OPTIONS = ("beam", "fe", "rigid")
DEFAULT_FMAX_HZ = 30.0
"""Highest FE mode of the FE-matched model [Hz] (the 3-D model keeps the same, seed S2.2)."""
MIN_VERTICAL_SHARE = 1e-3
"""A mode whose largest vertical shape value at the five points is below this share of the
largest over all modes is invisible to a vertical plane model and is left out [-]."""


@dataclass(frozen=True)
class CarbodyMode:
    """One flexible car-body mode of the simplified model.

    Attributes
    ----------
    f_hz : natural frequency [Hz]
    damping_ratio : modal damping ratio [-]
    modal_mass : generalised mass of the coordinate [kg] (Mc for the beam's Y_i, 1 for
        mass-normalised FE modes)
    shape : vertical displacement per unit modal coordinate at :data:`SHAPE_POINTS` [m/m]
    label : name of the mode
    shape_x : longitudinal displacement per unit modal coordinate at the traction-link body
        pin (front, rear) and at the air springs' body ends (front, rear) [m/m], used by
        the longitudinal coupling (:class:`Longitudinal`); zero for the beam
    """

    f_hz: float
    damping_ratio: float
    modal_mass: float
    shape: tuple[float, float, float, float, float]
    label: str
    shape_x: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    def to_dict(self) -> dict:
        return {"f_hz": self.f_hz, "damping_ratio": self.damping_ratio, "label": self.label,
                "modal_mass": self.modal_mass,
                "shape": dict(zip(SHAPE_POINTS, self.shape))}


@dataclass(frozen=True)
class Longitudinal:
    """Longitudinal (pitch-plane) coupling of the matched simplified model.

    The traction links, the air springs' shear stiffness and the primary springs and
    traction rods act longitudinally at heights away from the bodies' pitch axes, so they
    couple car-body pitch (and, through the floor's longitudinal motion in a bending mode,
    car-body bending) with bogie pitch. The model adds the longitudinal coordinates of the
    car body (at its CoG height), the two bogies and the four wheelsets. A wheelset rolls:
    its longitudinal inertia is ``m_w + 2 m_axlebox + I_spin / r^2`` (the stiff creep
    makes wheel and spin move together below a few tens of Hz); a weak anchor to the track
    frame (:data:`ANCHOR_HZ`) keeps the free longitudinal translation of the whole vehicle
    off zero frequency, as the 3-D model's eigen-analysis does.

    The axle-boxes turn about the axle, as in the 3-D model: one pitch coordinate per
    wheelset (inertia ``axlebox_inertia``, both boxes), held only by the primary springs'
    shear at ``z_primary_spring - z_rod`` above the axle (the traction rods and dampers act
    at axle height), less the springs' static load ``axlebox_preload`` at that height (an
    inverted pendulum: ``-F h``; the mean load per wheelset, both springs, where the 3-D
    car's lever rule loads the wheelsets slightly unequally). docs/carbody.md says what the
    coordinate changes.

    Heights in m above rail; stiffnesses per element in N/m; mass in kg; inertia in kg m²
    (per wheelset, both boxes); force in N (per wheelset, both springs).
    """

    z_carbody: float
    z_bogie: float
    z_link: float
    k_link: float
    z_air_bogie: float
    z_air_body: float
    k_air: float
    z_primary_spring: float
    k_primary_spring: float
    z_rod: float
    k_rod: float
    wheelset_mass: float
    axlebox_inertia: float
    axlebox_preload: float
    anchor_stiffness: float
    anchor_damping: float


MATCHED_MODEL_VERSION = 2
"""Version of the matched simplified model's equations (2: the axle-boxes' pitch about the
axle); stores of results made on it record it, so older ones are not reused."""

ANCHOR_HZ = 0.05
"""Frequency of the vehicle's longitudinal rigid-body mode on the weak track anchor [Hz]."""


def longitudinal_from_vehicle(vehicle: Vehicle) -> Longitudinal:
    """The longitudinal elements of ``vehicle`` at the 3-D model's positions
    (:mod:`railride.fmbs.geometry`)."""
    from ..carbody_fe.buildup import carbody_mass_properties

    ws, ab, sec, pri = vehicle.wheelset, vehicle.axlebox, vehicle.secondary, vehicle.primary
    m_sprung_below = ws.mass + 2 * ab.mass          # under the primary springs, per wheelset
    m_w = m_sprung_below + ws.inertia_yy / ws.wheel_radius ** 2   # axle-boxes don't spin
    k_anchor = vehicle.total_mass * (2 * np.pi * ANCHOR_HZ) ** 2 / 4
    c_anchor = 2 * 0.7 * np.sqrt(k_anchor * vehicle.total_mass / 4)
    return Longitudinal(
        z_carbody=float(carbody_mass_properties(vehicle).cog[2]),
        z_bogie=vehicle.bogie.cog_height, z_link=sec.traction_link_height,
        k_link=sec.traction_link_bushing_stiffness,
        z_air_bogie=sec.air_spring_height,
        z_air_body=vehicle.carbody.shell.floor_height_above_rail,
        k_air=sec.air_spring_stiffness_x,
        z_primary_spring=ws.wheel_radius + pri.spring_height_above_axle,
        k_primary_spring=pri.spring_stiffness_x, z_rod=ws.wheel_radius,
        k_rod=pri.traction_rod_stiffness, wheelset_mass=float(m_w),
        axlebox_inertia=2.0 * ab.inertia_yy,
        axlebox_preload=float((vehicle.total_mass - 4 * m_sprung_below) * GRAVITY / 4),
        anchor_stiffness=float(k_anchor), anchor_damping=float(c_anchor))


@dataclass(frozen=True)
class NineDofParameters:
    """Physical parameters of the simplified vertical model (SI).

    Attributes
    ----------
    Mc, Jc, Lc : car-body mass [kg], pitch inertia about the CoG [kg m^2], length [m]
    Lt : bogie semi-base [m] (bogie centres at x = +Lt and -Lt)
    Mt, Jt : bogie mass [kg] and pitch inertia [kg m^2]
    Lw : semi-wheelbase [m]
    Kp, Cp : primary stiffness [N/m] and damping [N s/m] per wheelset
    Ks, Cs : secondary stiffness [N/m] and damping [N s/m] per bogie
    modes : flexible car-body modes
    carbody : ``"beam"``, ``"fe"`` or ``"rigid"`` (where the modes come from)
    xc : x of the car body's centre of gravity [m]
    longitudinal : longitudinal coupling (:class:`Longitudinal`), or None (seed's model)
    """

    Mc: float
    Jc: float
    Lc: float
    Lt: float
    Mt: float
    Jt: float
    Lw: float
    Kp: float
    Cp: float
    Ks: float
    Cs: float
    modes: tuple[CarbodyMode, ...]
    carbody: str = "beam"
    xc: float = 0.0
    longitudinal: Longitudinal | None = None

    @property
    def n_bending(self) -> int:
        """Number of flexible car-body modes."""
        return len(self.modes)

    @property
    def bending_frequencies_hz(self) -> np.ndarray:
        """Flexible-mode frequencies [Hz]."""
        return np.array([m.f_hz for m in self.modes])

    @property
    def bending_damping(self) -> np.ndarray:
        """Flexible-mode damping ratios [-]."""
        return np.array([m.damping_ratio for m in self.modes])

    def to_dict(self) -> dict:
        """Values with the names of the seed's nomenclature (for JSON output)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in ("modes", "longitudinal")}
        d["carbody_modes"] = [m.to_dict() for m in self.modes]
        d["longitudinal"] = (dataclasses.asdict(self.longitudinal)
                             if self.longitudinal is not None else None)
        return d


PARAMETER_UNITS = {
    "Mc": "kg", "Jc": "kg m^2", "Lc": "m", "Lt": "m", "Mt": "kg", "Jt": "kg m^2", "Lw": "m",
    "Kp": "N/m per wheelset", "Cp": "N s/m per wheelset", "Ks": "N/m per bogie",
    "Cs": "N s/m per bogie", "carbody": "-", "xc": "m",
}


def beam_modes(Lc: float, Lt: float, f1_hz: float, xi1: float, Mc: float,
               n: int = 3) -> tuple[CarbodyMode, ...]:
    """Free-free Euler-beam bending modes (seed Eqs. 2-4) with shapes at the five points."""
    from .model import bending_shape

    xi = {"secondary_front": Lc / 2 + Lt, "secondary_rear": Lc / 2 - Lt,
          "front": Lc / 2 + Lt, "centre": Lc / 2, "rear": Lc / 2 - Lt}
    out = []
    for i, bl in enumerate(BETA_L[:n]):
        f = f1_hz * (bl / BETA_L[0]) ** 2
        shape = tuple(float(bending_shape(xi[p], bl, Lc)) for p in SHAPE_POINTS)
        out.append(CarbodyMode(float(f), float(xi1 * f / f1_hz), float(Mc), shape,
                               f"bending {i + 1}"))
    return tuple(out)


def fe_modes(vehicle: Vehicle, fmax_hz: float = DEFAULT_FMAX_HZ,
             basis: object | None = None) -> tuple[CarbodyMode, ...]:
    """FE car-body modes up to ``fmax_hz`` [Hz] with vertical shapes at the five points."""
    from ..carbody_fe.basis import modal_basis

    b = modal_basis(vehicle) if basis is None else basis
    modes = np.asarray(b.modes)
    uz = modes[:, 2, :]

    def mean_z(*sets: str) -> np.ndarray:
        idx = [i for s in sets for i in b.interface(s)]
        return uz[idx].mean(axis=0)

    shapes = np.array([mean_z("secondary_front_left", "secondary_front_right"),
                       mean_z("secondary_rear_left", "secondary_rear_right"),
                       mean_z("sensor_front"), mean_z("sensor_centre"), mean_z("sensor_rear")])
    shapes_x = _longitudinal_shapes(vehicle, b)
    keep = np.flatnonzero(np.asarray(b.frequencies) <= fmax_hz)
    peak = np.abs(shapes[:, keep]).max(axis=0) if keep.size else np.zeros(0)
    visible = keep[peak >= MIN_VERTICAL_SHARE * (peak.max() if peak.size else 0.0)]
    return tuple(CarbodyMode(float(b.frequencies[k]), float(b.damping[k]),
                             float(b.modal_mass[k]), tuple(float(v) for v in shapes[:, k]),
                             str(b.labels[k]), tuple(float(v) for v in shapes_x[:, k]))
                 for k in visible)


def _longitudinal_shapes(vehicle: Vehicle, b: object) -> np.ndarray:
    """(4, n) x-displacements of the FE modes at the link pins and air-spring body ends.

    As in the 3-D model (:mod:`railride.fmbs.flexible`), each bogie's secondary elements act
    on a rigid bolster held by the floor patches over the two air springs and over the
    traction pin; the pin's motion is the rigid-body fit of the three patch means.
    """
    from ..carbody_fe.buildup import rigid_fit

    nodes = np.asarray(b.nodes)
    modes = np.asarray(b.modes)
    zf = vehicle.carbody.shell.floor_height_above_rail
    floor = np.flatnonzero(np.abs(nodes[:, 2] - zf) < 1e-3)   # as carbody.SURFACE_TOLERANCE
    ys = vehicle.secondary.air_spring_semi_spacing
    pins, airs = [], []
    for xb in (vehicle.bogie.semi_base, -vehicle.bogie.semi_base):
        sec = vehicle.secondary
        pts = [(xb, ys), (xb, -ys), (xb - sec.traction_link_length, 0.0)]
        patches = []
        for px, py in pts:
            d = np.hypot(nodes[floor, 0] - px, nodes[floor, 1] - py)
            sel = floor[d <= vehicle.carbody.bolster.patch_radius]
            patches.append(sel if sel.size else floor[[np.argmin(d)]])
        centres = np.array([nodes[p].mean(axis=0) for p in patches])
        disp = np.stack([modes[p].mean(axis=0) for p in patches])      # (3, 3, n)
        pin = np.array([xb - sec.traction_link_length, 0.0, sec.traction_link_height])
        fit = rigid_fit(centres, pin)                                    # (6, 9)
        pins.append(fit[0] @ disp.reshape(9, -1))
        airs.append(0.5 * (disp[0, 0] + disp[1, 0]))
    return np.array([pins[0], pins[1], airs[0], airs[1]])


def parameters_from_vehicle(vehicle: Vehicle, scheme: str = "passive", carbody: str = "beam",
                            fmax_hz: float = DEFAULT_FMAX_HZ,
                            basis: object | None = None) -> NineDofParameters:
    """Derive the simplified model's parameters of a vehicle for a suspension scheme.

    Parameters
    ----------
    vehicle
        Validated vehicle description.
    scheme
        One of :data:`SCHEMES`. Mechatronic schemes keep only the residual passive damping
        in the suspension stage that carries the actuators / controlled dampers.
    carbody
        ``"beam"`` (seed Eqs. 2-4), ``"fe"`` (the FE body's modes, see module docstring) or
        ``"rigid"`` (no flexible modes: the partner of the rigid 3-D car body).
    fmax_hz
        Highest FE mode kept [Hz] (``fe`` only).
    basis
        FE modal basis to take the modes from (``fe`` only); default the vehicle's.

    Returns
    -------
    NineDofParameters
    """
    from ..carbody_fe.buildup import carbody_mass_properties

    if scheme not in SCHEMES:
        raise InputError(f"unknown scheme {scheme!r}; expected one of {', '.join(SCHEMES)}")
    if carbody not in CARBODY_OPTIONS:
        raise InputError(f"car-body model {carbody!r}; expected one of "
                         + ", ".join(CARBODY_OPTIONS))
    cb, sec, pri = vehicle.carbody, vehicle.secondary, vehicle.primary
    props = carbody_mass_properties(vehicle)
    damping = vehicle.vertical_damping(scheme)
    lt = vehicle.bogie.semi_base
    if carbody == "beam":
        modes = beam_modes(cb.length, lt, cb.first_bending_frequency, cb.first_bending_damping,
                           props.mass)
    elif carbody == "fe":
        modes = fe_modes(vehicle, fmax_hz, basis)
    else:
        modes = ()
    longitudinal = None if carbody == "beam" else longitudinal_from_vehicle(vehicle)
    return NineDofParameters(
        Mc=props.mass,
        Jc=float(props.inertia[1, 1]),
        Lc=cb.length,
        Lt=lt,
        Mt=vehicle.bogie.mass,
        Jt=vehicle.bogie.inertia_yy,
        Lw=vehicle.wheelset.semi_wheelbase,
        Kp=2 * pri.spring_stiffness_z,
        Cp=damping.per_wheelset,
        Ks=2 * sec.air_spring_stiffness_z,
        Cs=damping.per_bogie,
        modes=modes,
        carbody=carbody,
        xc=float(props.cog[0]),
        longitudinal=longitudinal,
    )
