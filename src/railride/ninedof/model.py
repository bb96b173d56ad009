"""The 9-DOF vertical model of the seed study (Eqs. 1-7) as matrices and a state space.

Generalised coordinates ``q`` (in this order)::

    Zc, theta_c, Zt1, theta_t1, Zt2, theta_t2, q1, ..., qn

(n = 3 bending modes for the seed's Euler-beam car body; the FE-matched car body has one
coordinate per FE mode, see :mod:`railride.ninedof.parameters`).

Z are vertical displacements (up positive) [m]; theta are pitch angles [rad], positive
nose up (the point at +x rises: Zc + Lt theta_c at the front bogie, as in seed Eq. 6-7);
q_i are modal coordinates: for the beam the unnormalised free-free shapes Y_i of Eq. 2,
whose modal mass is Mc (the integral of Y_i^2 over the length is Lc); for the FE body
mass-normalised shapes (modal mass 1). Zc and theta_c are the rigid motion at the body
centre (x = 0); a centre of gravity at ``xc`` adds the static moment ``Mc xc`` to the mass
matrix. Bogie 1 is the front
bogie (x = +Lt), wheelsets 1-4 from the front.

The state is ``x = [q, dq/dt]`` (18 states for the beam). Inputs are the track (wheelset displacements
z_w1..4 then velocities dz_w1..4, seed Eq. 13) followed by the control forces of the scheme
(u_s1, u_s2 for secondary, u_p1..u_p4 for primary schemes; none for passive). A control
force acts like the suspension force it adds to (seed Eq. 7): u_s pushes the car body up
and the bogie down; u_p pushes the bogie up.

Every suspension element has a stroke ``e = g . q (+ z_w)`` measured as (lower end minus
upper end) so that its force ``k e + c de/dt`` pushes the upper body up; stiffness and
damping matrices are sums of ``k g g^T``, symmetric by construction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

from .parameters import NineDofParameters

RIGID_COORDINATES = ("Zc", "theta_c", "Zt1", "theta_t1", "Zt2", "theta_t2")
RIGID_LABELS = ("car-body bounce", "car-body pitch", "bogie 1 bounce", "bogie 1 pitch",
                "bogie 2 bounce", "bogie 2 pitch")
LONGITUDINAL_COORDINATES = ("Xc", "Xt1", "Xt2", "Xw1", "Xw2", "Xw3", "Xw4",
                            "theta_ab1", "theta_ab2", "theta_ab3", "theta_ab4")
LONGITUDINAL_LABELS = ("car-body longitudinal", "bogie 1 longitudinal", "bogie 2 longitudinal",
                       "wheelset 1 longitudinal", "wheelset 2 longitudinal",
                       "wheelset 3 longitudinal", "wheelset 4 longitudinal",
                       "axle-boxes 1 pitch", "axle-boxes 2 pitch", "axle-boxes 3 pitch",
                       "axle-boxes 4 pitch")
#: Coordinates of the seed's 9-DOF model (beam car body with three bending modes).
COORDINATES = RIGID_COORDINATES + ("q1", "q2", "q3")
TRACK_INPUTS = tuple(f"z_w{i}" for i in range(1, 5)) + tuple(f"dz_w{i}" for i in range(1, 5))
CONTROL_INPUTS = {
    "secondary": ("u_s1", "u_s2"),
    "primary": ("u_p1", "u_p2", "u_p3", "u_p4"),
    None: (),
}
ACCELERATION_OUTPUTS = ("acc_front", "acc_centre", "acc_rear", "acc_bogie1", "acc_bogie2")
STROKE_OUTPUTS = ("stroke_s1", "stroke_s2", "stroke_p1", "stroke_p2", "stroke_p3", "stroke_p4")
VREL_OUTPUTS = ("vrel_s1", "vrel_s2", "vrel_p1", "vrel_p2", "vrel_p3", "vrel_p4")
OUTPUTS = ACCELERATION_OUTPUTS + STROKE_OUTPUTS + VREL_OUTPUTS


def bending_shape(xi: np.ndarray | float, beta_l: float, length: float) -> np.ndarray:
    """Free-free Euler beam mode shape Y_i of seed Eq. 2 (unnormalised).

    Parameters
    ----------
    xi
        Position along the beam from its rear end [m], 0 <= xi <= length.
    beta_l
        Dimensionless root beta_i L (4.7300, 7.8532, 10.9956).
    length
        Beam length L_c [m].
    """
    b = beta_l / length
    bx = b * np.asarray(xi, dtype=float)
    ratio = (np.cos(beta_l) - np.cosh(beta_l)) / (np.sin(beta_l) - np.sinh(beta_l))
    return (np.cos(bx) + np.cosh(bx)) - ratio * (np.sin(bx) + np.sinh(bx))


@dataclass(frozen=True)
class LinearSystem:
    """Continuous state space ``dx/dt = A x + B u``, ``y = C x + D u`` with names."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    def input_index(self, names: tuple[str, ...] | list[str]) -> list[int]:
        """Column indices of named inputs."""
        return [self.input_names.index(n) for n in names]

    def output_index(self, names: tuple[str, ...] | list[str]) -> list[int]:
        """Row indices of named outputs."""
        return [self.output_names.index(n) for n in names]

    def to_control(self):  # -> control.StateSpace
        """As a python-control ``StateSpace`` with the signal names."""
        import control as ct

        return ct.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                     inputs=list(self.input_names), outputs=list(self.output_names))


@dataclass(frozen=True)
class NineDofModel:
    """Matrices of the 9-DOF model: ``M q'' + C q' + K q = Bw w + Bu u``.

    Build with :meth:`from_parameters`. ``control_stage`` is ``"secondary"``,
    ``"primary"`` or ``None`` (passive: no control inputs).
    """

    params: NineDofParameters
    control_stage: str | None
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Bw: np.ndarray
    Bu: np.ndarray
    sensor_rows: dict[str, np.ndarray] = field(repr=False)
    stroke_rows: np.ndarray = field(repr=False)
    stroke_track: np.ndarray = field(repr=False)

    @property
    def coordinates(self) -> tuple[str, ...]:
        """Names of the generalised coordinates."""
        lon = LONGITUDINAL_COORDINATES if self.params.longitudinal is not None else ()
        return RIGID_COORDINATES + tuple(f"q{i + 1}" for i in range(self.params.n_bending)) + lon

    @property
    def coordinate_labels(self) -> tuple[str, ...]:
        """Descriptions of the generalised coordinates (mode labels for the car body)."""
        lon = LONGITUDINAL_LABELS if self.params.longitudinal is not None else ()
        return RIGID_LABELS + tuple(m.label for m in self.params.modes) + lon

    @classmethod
    def from_parameters(cls, p: NineDofParameters, control_stage: str | None = None) -> "NineDofModel":
        """Assemble the model (seed Eqs. 3, 5, 7)."""
        if control_stage not in CONTROL_INPUTS:
            raise InputError(f"control_stage must be 'secondary', 'primary' or None, got "
                             f"{control_stage!r}")
        nb = p.n_bending
        lon = p.longitudinal
        n = len(RIGID_COORDINATES) + nb + (len(LONGITUDINAL_COORDINATES) if lon else 0)
        shape = np.array([m.shape for m in p.modes]).reshape(nb, 5).T  # (5 points, nb)
        s_front, s_rear, y_front, y_centre, y_rear = shape

        def body_point(sign: float, shape: np.ndarray) -> np.ndarray:
            g = np.zeros(n)
            g[0], g[1], g[6:6 + nb] = 1.0, sign * p.Lt, shape
            return g

        def bogie_point(bogie: int, offset: float) -> np.ndarray:
            g = np.zeros(n)
            g[2 + 2 * bogie], g[3 + 2 * bogie] = 1.0, offset
            return g

        # Strokes: secondary = bogie centre - body point; primary = wheel - bogie point.
        g_sec = [bogie_point(0, 0.0) - body_point(+1, s_front),
                 bogie_point(1, 0.0) - body_point(-1, s_rear)]
        g_pri = [-bogie_point(b, s * p.Lw) for b in (0, 1) for s in (+1, -1)]
        G = np.array(g_sec + g_pri)                      # (6, 9) stroke rows
        k = np.array([p.Ks] * 2 + [p.Kp] * 4)
        c = np.array([p.Cs] * 2 + [p.Cp] * 4)
        K = G.T @ (k[:, None] * G)
        C = G.T @ (c[:, None] * G)
        omega = 2 * np.pi * p.bending_frequencies_hz
        mm = np.array([m.modal_mass for m in p.modes])
        modal = slice(6, 6 + nb)
        K[modal, modal] += np.diag(mm * omega**2)
        C[modal, modal] += np.diag(2 * p.bending_damping * omega * mm)
        M = np.diag([p.Mc, p.Jc + p.Mc * p.xc ** 2, p.Mt, p.Jt, p.Mt, p.Jt] + list(mm))
        if lon is not None:
            M = np.diag(list(np.diag(M)) + [p.Mc, p.Mt, p.Mt] + [lon.wheelset_mass] * 4
                        + [lon.axlebox_inertia] * 4)
            k_lon, c_lon = _longitudinal_matrices(p, n)
            K, C = K + k_lon, C + c_lon
        M[0, 1] = M[1, 0] = p.Mc * p.xc  # static moment of an off-centre centre of gravity
        # Track: primary stroke e = g.q + z_w, force -k g e on q.
        Gp = np.array(g_pri)                             # (4, 9)
        Bw = np.hstack([-(p.Kp * Gp).T, -(p.Cp * Gp).T])  # (9, 8)
        if control_stage == "secondary":
            Bu = -np.array(g_sec).T
        elif control_stage == "primary":
            Bu = -Gp.T
        else:
            Bu = np.zeros((n, 0))
        stroke_track = np.zeros((6, 4))
        stroke_track[2:, :] = np.eye(4)
        sensors = {
            "acc_front": body_point(+1, y_front),
            "acc_centre": body_point(0, y_centre),
            "acc_rear": body_point(-1, y_rear),
            "acc_bogie1": bogie_point(0, 0.0),
            "acc_bogie2": bogie_point(1, 0.0),
        }
        return cls(p, control_stage, M, C, K, Bw, Bu, sensors, G, stroke_track)

    @property
    def control_names(self) -> tuple[str, ...]:
        """Names of the control inputs of this model."""
        return CONTROL_INPUTS[self.control_stage]

    def gravity_load(self, g: float = 9.81) -> np.ndarray:
        """Generalised gravity forces [N, N m] (bodies' weights; bending gets none:
        a uniform load is orthogonal to the free-free bending shapes)."""
        p = self.params
        f = np.zeros(self.M.shape[0])
        f[0], f[1], f[2], f[4] = -p.Mc * g, -p.Mc * p.xc * g, -p.Mt * g, -p.Mt * g
        return f

    def state_space(self) -> LinearSystem:
        """First-order form with track inputs, control inputs and all :data:`OUTPUTS`."""
        n = self.M.shape[0]
        Minv = np.linalg.inv(self.M)
        B_all = np.hstack([self.Bw, self.Bu])
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C]])
        B = np.vstack([np.zeros((n, B_all.shape[1])), Minv @ B_all])
        nu = self.Bu.shape[1]
        # Accelerations: h . q'' with q'' from the equations of motion.
        acc_C, acc_D = [], []
        for name in ACCELERATION_OUTPUTS:
            h = self.sensor_rows[name]
            acc_C.append(np.concatenate([-(h @ Minv @ self.K), -(h @ Minv @ self.C)]))
            acc_D.append(h @ Minv @ B_all)
        G = self.stroke_rows
        zeros_u = np.zeros((6, nu))
        stroke_C = np.hstack([G, np.zeros_like(G)])
        stroke_D = np.hstack([self.stroke_track, np.zeros((6, 4)), zeros_u])
        vrel_C = np.hstack([np.zeros_like(G), G])
        vrel_D = np.hstack([np.zeros((6, 4)), self.stroke_track, zeros_u])
        Cm = np.vstack([np.array(acc_C), stroke_C, vrel_C])
        Dm = np.vstack([np.array(acc_D), stroke_D, vrel_D])
        states = self.coordinates + tuple(f"d{c}" for c in self.coordinates)
        return LinearSystem(A, B, Cm, Dm, states, TRACK_INPUTS + self.control_names, OUTPUTS)


def _longitudinal_matrices(p: NineDofParameters, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping of the longitudinal elements (see ``parameters.Longitudinal``).

    A point at height z moves longitudinally by ``X - (z - z_ref) theta`` on a body whose
    reference (CoG) height is ``z_ref`` (nose-up pitch positive), plus the FE modes'
    longitudinal shape on the car body. Strokes are (lower body minus upper body).
    """
    lon = p.longitudinal
    nb = p.n_bending
    i_x = 6 + nb                      # Xc, Xt1, Xt2, Xw1..4

    def body(z: float, k_shape: int) -> np.ndarray:
        g = np.zeros(n)
        g[i_x], g[1] = 1.0, -(z - lon.z_carbody)
        g[6:6 + nb] = [m.shape_x[k_shape] for m in p.modes]
        return g

    def bogie(b: int, z: float) -> np.ndarray:
        g = np.zeros(n)
        g[i_x + 1 + b], g[3 + 2 * b] = 1.0, -(z - lon.z_bogie)
        return g

    def wheelset(w: int, z_above_axle: float = 0.0) -> np.ndarray:
        """A point of the wheelset's axle-boxes ``z_above_axle`` above the axle: the
        axle-boxes turn about the axle (their pitch coordinate, nose-up positive)."""
        g = np.zeros(n)
        g[i_x + 3 + w] = 1.0
        g[i_x + 7 + w] = -z_above_axle
        return g

    h = lon.z_primary_spring - lon.z_rod      # axle-box: primary spring above the rod
    rows, k = [], []
    for b in (0, 1):
        rows.append(bogie(b, lon.z_link) - body(lon.z_link, b))
        k.append(lon.k_link)
        rows.append(bogie(b, lon.z_air_bogie) - body(lon.z_air_body, 2 + b))
        k.append(2 * lon.k_air)
        for w in (2 * b, 2 * b + 1):
            rows.append(wheelset(w, h) - bogie(b, lon.z_primary_spring))
            k.append(2 * lon.k_primary_spring)
            rows.append(wheelset(w) - bogie(b, lon.z_rod))
            k.append(2 * lon.k_rod)
    g = np.array(rows)
    K = g.T @ (np.array(k)[:, None] * g)
    C = np.zeros((n, n))
    for w in range(4):
        K[i_x + 7 + w, i_x + 7 + w] -= lon.axlebox_preload * h
        K[i_x + 3 + w, i_x + 3 + w] += lon.anchor_stiffness
        C[i_x + 3 + w, i_x + 3 + w] += lon.anchor_damping
    return K, C
