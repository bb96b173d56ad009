"""Linearisations of the 3-D vehicle and what is computed from them, kept once per process.

A study runs many cases on the same 3-D vehicle: the same vehicle at the same speed with
the same stage's residual damping is linearised for every run and again for the stability
evidence of every controller on it. :class:`ResultCache` keeps such results under a key of
everything they depend on, so a process computes each once and hands the same object to
every case (the cached result is the one a fresh computation returns: the computations are
deterministic, and the key holds all their inputs):

* :func:`system_key`: what the Exudyn system of a built
  :class:`~railride.fmbs.simulate.FmbsVehicle` and its static state depend on: the
  vehicle's values, the speed, the car body (rigid, or the content of the flexible modal
  basis), the solver settings (the car body's formulation, the static solver), the
  vertical damping of every element (the scheme's
  residual damping), the floor sensors and the rails' contact offsets at the time of the
  linearisation (the run settles on the rails at t = 0);
* :func:`build_key`: the same from the inputs of :class:`FmbsVehicle`, before it is built
  (the rails as built: no offsets), so a cached result needs no Exudyn system at all;
* :func:`array_digest`: content hash of arrays (matrices a computation takes).

The caches hold at most :attr:`ResultCache.maxsize` entries (the oldest dropped first).
The keys take the Exudyn system to be the one ``FmbsVehicle`` builds from its inputs: a
system changed by hand after the build (other than the rails' offsets) is not told apart;
such a run is linearised afresh only if it is perturbed (``perturb``, never cached) or after
``LINEARISED.clear()``.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from typing import Any, Callable, Hashable

import numpy as np

from ..vehicle import Vehicle


def array_digest(*arrays: Any) -> str:
    """SHA-256 of arrays' dtypes, shapes and bytes (and of any other value's ``repr``)."""
    h = hashlib.sha256()
    for a in arrays:
        if isinstance(a, np.ndarray):
            a = np.ascontiguousarray(a)
            h.update(f"{a.dtype.str}{a.shape}".encode())
            h.update(a.tobytes())
        else:
            h.update(repr(a).encode())
        h.update(b"|")
    return h.hexdigest()


def basis_digest(basis: Any) -> str:
    """Content hash of a modal basis (:class:`railride.carbody_fe.ModalBasis`)."""
    return array_digest(basis.nodes, basis.nodal_mass, basis.modes, basis.modal_mass,
                        basis.modal_stiffness, basis.frequencies, basis.damping,
                        tuple(basis.labels), tuple(basis.interfaces))


def build_key(vehicle: Vehicle, speed_ms: float, flexible: Any, settings: Any,
              damping: Any, floor_positions: tuple = ()) -> tuple:
    """What a built :class:`~railride.fmbs.simulate.FmbsVehicle` depends on.

    Parameters
    ----------
    vehicle
        The vehicle (its values: a frozen, hashable dataclass).
    speed_ms
        Forward speed [m/s].
    flexible
        ``False`` (rigid car body), the flexible car body's modal basis (as given to the
        vehicle, before truncation) or ``True`` (the vehicle's default basis).
    settings
        The :class:`~railride.fmbs.settings.SolverSettings` (the car body's formulation,
        the static solver's settings; all of it is in the key).
    damping
        The vertical damping of every element (:class:`railride.vehicle.StageDamping`).
    floor_positions
        Extra floor sensors, ``((name, (x, y, z)), ...)`` [m].
    """
    if flexible is False or flexible is None:
        body: tuple = ("rigid",)
    elif flexible is True:                      # the vehicle's default basis
        body = ("flexible", "default")
    else:
        body = ("flexible", basis_digest(flexible))
    return (vehicle, float(speed_ms), body, settings, damping, tuple(floor_positions))


def contact_offsets(fm: Any) -> tuple[float, ...]:
    """The contact connectors' rail offsets of a built vehicle, now (wheel order)."""
    mbs = fm.mbs
    return tuple(float(x) for tag in fm.model.wheel_names
                 for x in np.asarray(mbs.GetObjectParameter(fm.model.contact[tag][0],
                                                            "offset"), dtype=float).ravel())


def system_key(fm: Any) -> tuple | None:
    """Key of a built vehicle's Exudyn system and its current rail offsets, or ``None``
    where the car body is not one :func:`build_key` knows (a cache then computes)."""
    carbody = fm.carbody
    basis = getattr(carbody, "full_basis", None)
    if basis is None and type(carbody).__name__ != "RigidCarbody":
        return None
    floor = tuple((k, tuple(v)) for k, v in sorted(fm.sensors.floor_positions.items()))
    return build_key(fm.vehicle, fm.speed_ms, False if basis is None else basis,
                     fm.settings, fm.damping, floor) \
        + (contact_offsets(fm),)


class ResultCache:
    """Results by key, each computed once (bounded; the oldest entry dropped first).

    Attributes
    ----------
    maxsize : most entries kept
    hits, misses : look-ups answered from the cache / computed
    """

    def __init__(self, maxsize: int = 64) -> None:
        self.maxsize = int(maxsize)
        self._items: OrderedDict[Hashable, Any] = OrderedDict()
        self.hits = 0
        self.misses = 0

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, key: Hashable) -> bool:
        return key in self._items

    def get(self, key: Hashable | None, compute: Callable[[], Any]) -> Any:
        """The result of ``key`` (``compute()`` on a miss; ``key=None``: always computed,
        nothing kept)."""
        if key is None:
            self.misses += 1
            return compute()
        try:
            value = self._items[key]
        except KeyError:
            pass
        else:
            self.hits += 1
            self._items.move_to_end(key)
            return value
        self.misses += 1
        value = compute()
        self._items[key] = value
        while len(self._items) > self.maxsize:
            self._items.popitem(last=False)
        return value

    def clear(self) -> None:
        self._items.clear()
        self.hits = self.misses = 0


LINEARISED = ResultCache(maxsize=32)
"""The process's linearisations of the run (:func:`railride.fmbs.linear_system.
linearised_vehicle`), by :func:`system_key` after the static equilibrium."""
