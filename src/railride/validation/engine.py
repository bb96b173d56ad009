"""The studies engine: cases, their store, controller designs and the runner protocol.

Every study in :mod:`railride.validation` (the 9-DOF Section-4 study, the 3-D validation)
is a list of :class:`Case` objects and a :class:`Runner` that knows how to design and
simulate them; :func:`railride.validation.runner.run_cases` does the rest:

* a :class:`Case` is frozen and carries typed objects: the :class:`~railride.vehicle.Vehicle`,
  the :class:`~railride.schemes.Scheme`, the study's frozen settings (``setup``), an optional
  robustness :class:`Variant` and the :class:`DesignKey` of the controller it runs. Its
  :meth:`Case.to_json` is the plain record of all of that, and :meth:`Case.key` a hash of it;
* :class:`CaseStore` keeps each finished case's result in ``<dir>/<key>.json`` (written
  atomically), so an interrupted study resumes and a repeated one recomputes nothing;
* :class:`DesignCache` holds each controller design once, keyed by its :class:`DesignKey`
  (frozen, hashable; designs that share a key, e.g. the active and semi-active scheme of a
  stage, share one design).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Hashable, Iterable, Iterator, Sequence

from ..results import write_json_atomic
from ..schemes import Scheme
from ..vehicle import Vehicle


@lru_cache(maxsize=32)
def vehicle_record(vehicle: Vehicle) -> str:
    """Canonical JSON text of a vehicle (:meth:`Vehicle.to_dict`), computed once per vehicle."""
    return json.dumps(vehicle.to_dict(), sort_keys=True, separators=(",", ":"))


def vehicle_id(vehicle: Vehicle) -> str:
    """Short stable hash of a vehicle's values (its identity in keys and records)."""
    return hashlib.sha256(vehicle_record(vehicle).encode("utf-8")).hexdigest()[:20]


def _plain(x: Any) -> Any:
    """JSON-native form of a value: ``to_dict()`` objects, tuples as lists."""
    if hasattr(x, "to_dict"):
        return _plain(x.to_dict())
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


def digest(record: Any) -> str:
    """Stable 20-hex-digit hash of a JSON-like record (canonical JSON, sorted keys)."""
    text = json.dumps(_plain(record), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:20]


@dataclass(frozen=True)
class Variant:
    """A perturbed vehicle of a robustness case: car-body mass and suspension factors.

    Attributes
    ----------
    name : label in tables (e.g. ``"car-body mass +20 %"``)
    carbody_mass : factor on every part of the car body's mass [-]
    suspension : factor on every primary/secondary stiffness and damping [-]
    """

    name: str
    carbody_mass: float = 1.0
    suspension: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "carbody_mass": self.carbody_mass,
                "suspension": self.suspension}


@dataclass(frozen=True)
class DesignKey:
    """What a controller design depends on (hashable: the :class:`DesignCache` key).

    Attributes
    ----------
    vehicle : the nominal vehicle the design model is built from
    stage : ``"secondary"`` or ``"primary"``; the design is made on the stage's plant
        (``device`` says which), a semi-active scheme attaches its clipping law when it runs
    controller : ``"hinf"`` or ``"lqg"``
    sf : scaling factor [-]
    tr_s : device response time inside the design plant [s]
    fs_hz : controller rate [Hz]
    setup : the study's frozen design settings (weights, design model, track, ...), with
        ``to_dict()``
    device : ``"active"``: the stage's full-active design, which its semi-active scheme
        shares under the seed's rule; ``"semi-active"``: a semi-active scheme's own design
        (:mod:`railride.control.semi_active_design`, rule ``"about-passive"``)
    """

    vehicle: Vehicle
    stage: str
    controller: str
    sf: float
    tr_s: float
    fs_hz: float
    setup: Any
    device: str = "active"

    def to_json(self) -> dict[str, Any]:
        return {"vehicle": vehicle_id(self.vehicle), "stage": self.stage,
                "controller": self.controller, "sf": self.sf, "tr_s": self.tr_s,
                "fs_hz": self.fs_hz, "setup": _plain(self.setup), "device": self.device}


@dataclass(frozen=True)
class DesignFailure:
    """A design that could not be made; kept in the cache like a design (not retried)."""

    message: str


@dataclass(frozen=True)
class Case:
    """One run of a study: its inputs, typed.

    Attributes
    ----------
    study : tag of the study and of the code version that evaluates it (part of the key)
    kind : what the case is within its study (``"sf"``, ``"passive"``, ``"speed"``, ...)
    vehicle : the nominal vehicle
    scheme : the suspension scheme
    setup : the study's frozen settings shared by its cases (track, durations, rates,
        solver settings), with ``to_dict()``
    controller : ``"hinf"``, ``"lqg"``, ``"zero"`` (controller off) or ``None`` (passive)
    sf : scaling factor [-] or ``None``
    speed_kmh : running speed [km/h] or ``None`` (the setup's)
    tr_s : device response time [s] or ``None``
    variant : perturbed vehicle of a robustness case, or ``None`` (nominal)
    design : the controller design the case runs, or ``None``
    options : further inputs as sorted ``(name, value)`` pairs (JSON values), e.g.
        ``("history", True)``
    """

    study: str
    kind: str
    vehicle: Vehicle
    scheme: Scheme
    setup: Any
    controller: str | None = None
    sf: float | None = None
    speed_kmh: float | None = None
    tr_s: float | None = None
    variant: Variant | None = None
    design: DesignKey | None = None
    options: tuple[tuple[str, Any], ...] = field(default=())

    def option(self, name: str, default: Any = None) -> Any:
        """Value of an option (``default`` if the case has none of that name)."""
        return dict(self.options).get(name, default)

    def label(self) -> str:
        """A short description for messages, e.g. ``"fmbs semi-active-primary hinf SF 1 at
        120 km/h, car-body mass +20 %"``."""
        parts = [self.kind, self.scheme.name]
        if self.controller is not None:
            parts.append(self.controller)
        if self.sf is not None:
            parts.append(f"SF {self.sf:g}")
        if self.speed_kmh is not None:
            parts.append(f"at {self.speed_kmh:g} km/h")
        if self.tr_s is not None:
            parts.append(f"response {self.tr_s * 1e3:g} ms")
        if self.option("formulation") is not None:
            parts.append(f"({self.option('formulation')})")
        text = " ".join(parts)
        return text if self.variant is None else f"{text}, {self.variant.name}"

    def to_json(self) -> dict[str, Any]:
        """All inputs as a JSON-native dict (the vehicle as its full record)."""
        return {"study": self.study, "kind": self.kind,
                "vehicle": json.loads(vehicle_record(self.vehicle)),
                "scheme": self.scheme.name, "setup": _plain(self.setup),
                "controller": self.controller, "sf": self.sf, "speed_kmh": self.speed_kmh,
                "tr_s": self.tr_s, "variant": _plain(self.variant),
                "design": None if self.design is None else self.design.to_json(),
                "options": {k: _plain(v) for k, v in self.options}}

    def key(self) -> str:
        """Stable hash of :meth:`to_json` (20 hex digits): the store's file name."""
        return digest(self.to_json())


def _say_again(caught: Iterable[warnings.WarningMessage], prefix: str = "") -> None:
    """Issue recorded warnings again, under the caller's filters."""
    for w in caught:
        warnings.warn_explicit(f"{prefix}{w.message}", w.category, w.filename, w.lineno)


def labelled_warnings(case: Case, run: Callable[..., Any], *args: Any) -> Any:
    """``run(case, *args)``, each warning it issues issued again with the case's
    :meth:`~Case.label` in front (one line that says which case it came from)."""
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            return run(case, *args)
    finally:      # after the recording context: under the caller's filters
        _say_again(caught, f"{case.label()}: ")


@contextlib.contextmanager
def kept_user_warnings(keep: bool) -> Iterator[list[str]]:
    """With ``keep``, the user warnings issued inside are kept (their messages appended to
    the yielded list once the block ends) instead of said; every other warning is issued
    again after the block under the caller's filters, and if the block raises, all of
    them are. Without ``keep`` nothing is caught."""
    kept: list[str] = []
    if not keep:
        yield kept
        return
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("default")
            yield kept
    except BaseException:
        _say_again(caught)
        raise
    kept.extend(str(w.message) for w in caught if issubclass(w.category, UserWarning))
    _say_again(w for w in caught if not issubclass(w.category, UserWarning))


def make_options(**values: Any) -> tuple[tuple[str, Any], ...]:
    """``Case.options`` from keyword arguments (sorted by name)."""
    return tuple(sorted(values.items()))


class CaseStore:
    """Finished cases, one JSON file ``<key>.json`` each (``key``, ``case``, ``result``).

    A file that cannot be read, is not JSON, or holds another case is ignored (the case is
    computed again and the file replaced); files are written atomically, so an interrupted
    write never leaves a half file under a case's name.
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, case: Case) -> Path:
        return self.directory / f"{case.key()}.json"

    def get(self, case: Case) -> dict[str, Any] | None:
        """Stored result of a case, or None."""
        key = case.key()
        try:
            data = json.loads((self.directory / f"{key}.json").read_text("utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(data, dict) or data.get("key") != key \
                or digest(data.get("case")) != key:
            return None
        result = data.get("result")
        return result if isinstance(result, dict) else None

    def put(self, case: Case, result: dict[str, Any]) -> None:
        write_json_atomic(self.path(case), {"key": case.key(), "case": case.to_json(),
                                            "result": result})


class Runner:
    """How a study designs and simulates its cases (subclass per study).

    An instance is sent once to every worker process (so it may hold large inputs, e.g.
    the wheelset inputs of the study's track) and must be picklable.

    Attributes
    ----------
    blas_threads : BLAS threads of the processes that run its work (``None``: leave them)
    """

    blas_threads: int | None = None

    def chain(self, key: DesignKey) -> Hashable:
        """Designs with the same chain are made in order by one task (default: alone)."""
        return key

    def chain_order(self, key: DesignKey) -> Any:
        """Sort key of a design within its chain."""
        return 0

    def chain_rank(self, chain: Hashable) -> Any:
        """Sort key of a chain: lower first (long chains first keeps the pool busy)."""
        return 0

    def design(self, keys: Sequence[DesignKey]) -> list[Any]:
        """Designs of one chain, in the order of ``keys`` (a design or a
        :class:`DesignFailure` each)."""
        raise NotImplementedError

    def batch(self, case: Case) -> Hashable | None:
        """Cases with the same (not ``None``) batch are simulated by one call."""
        return None

    def cost(self, case: Case) -> float:
        """Expected time of simulating ``case`` relative to a typical case of the study
        (default 1): the longest tasks start first, so that none is left for the end."""
        return 1.0

    def simulate(self, cases: Sequence[Case], designs: Sequence[Any]) -> list[dict[str, Any]]:
        """Result records of ``cases`` (``designs[i]``: case i's design, a
        :class:`DesignFailure`, or ``None`` without a design)."""
        raise NotImplementedError


class DesignCache:
    """Controller designs by :class:`DesignKey`; each is built once.

    Attributes
    ----------
    built : number of designs this cache has built (or been given by a runner's workers)
    """

    def __init__(self) -> None:
        self._designs: dict[DesignKey, Any] = {}
        self.built = 0

    def __contains__(self, key: DesignKey) -> bool:
        return key in self._designs

    def __len__(self) -> int:
        return len(self._designs)

    def get(self, key: DesignKey) -> Any:
        return self._designs[key]

    def add(self, keys: Sequence[DesignKey], designs: Sequence[Any]) -> None:
        """Keep designs made elsewhere (e.g. by a worker process)."""
        for k, d in zip(keys, designs):
            if k not in self._designs:
                self._designs[k] = d
                self.built += 1

    def missing(self, keys: Iterable[DesignKey]) -> list[DesignKey]:
        """The keys without a design, each once, in first-seen order."""
        return [k for k in dict.fromkeys(keys) if k not in self._designs]

    def chains(self, keys: Iterable[DesignKey], runner: Runner) -> list[tuple[DesignKey, ...]]:
        """The missing designs grouped into the runner's chains, each chain in its order,
        the chains by the runner's rank."""
        groups: dict[Hashable, list[DesignKey]] = {}
        for k in self.missing(keys):
            groups.setdefault(runner.chain(k), []).append(k)
        ranked = sorted(groups.items(), key=lambda kv: runner.chain_rank(kv[0]))
        return [tuple(sorted(ks, key=runner.chain_order)) for _, ks in ranked]

    def build(self, key: DesignKey, runner: Runner) -> Any:
        """The design of ``key``, made by ``runner`` in this process if not yet known."""
        if key not in self._designs:
            self.add([key], runner.design([key]))
        return self._designs[key]


DESIGNS = DesignCache()
"""The process's design cache: the 3-D validation's (:func:`run_validation` passes it to
:func:`railride.validation.runner.run_cases`) and
:func:`railride.validation.scheme_controller.design_scheme_controller`'s."""
