"""The studies engine's runner: design-then-simulate over a process pool or a Dask cluster.

:func:`run_cases` takes a study's :class:`~railride.validation.engine.Case` list and its
:class:`~railride.validation.engine.Runner`:

1. finished cases come from the :class:`~railride.validation.engine.CaseStore`;
2. the designs the other cases need and the :class:`~railride.validation.engine.DesignCache`
   lacks are grouped into the runner's chains (one task each);
3. the cases are grouped into the runner's batches (one task each); a batch starts as soon
   as the designs it needs are known, and its results are stored at once.

With ``workers > 1`` one process pool (the only one in the package; :func:`parallel_map`
lends it to figure rendering) runs both kinds of task, at most ``workers`` at a time, chains
first, then batches of several cases, then single cases; each worker receives the runner
once. With ``scheduler`` the tasks run on a Dask cluster instead (the runner goes with each
task). The results do not depend on the number of workers or the order of completion.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Callable, Hashable, Iterator, Sequence

from tqdm import tqdm

from ..errors import InputError
from .engine import Case, CaseStore, DesignCache, DesignKey, Runner

_WORKER: dict[str, Runner] = {}


def _init_worker(runner: Runner) -> None:
    if runner.blas_threads is not None:
        from ..control._threads import set_blas_threads

        set_blas_threads(runner.blas_threads)
    _WORKER["runner"] = runner


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling back to the parent process, else a RuntimeError
    with its type and message (some library errors need extra constructor arguments, and
    an unpicklable error breaks the whole pool instead of reporting itself)."""
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # noqa: BLE001 - any failure to round-trip
        return RuntimeError(f"{type(exc).__name__}: {str(exc).strip()}")


def _design_task(keys: tuple[DesignKey, ...]) -> list[Any]:
    try:
        return _WORKER["runner"].design(keys)
    except Exception as exc:  # noqa: BLE001 - re-raised, in a form the parent can read
        portable = _portable(exc)
        if portable is exc:
            raise
        raise portable from None


def _simulate_task(cases: list[Case], designs: list[Any]) -> list[dict[str, Any]]:
    try:
        return _WORKER["runner"].simulate(cases, designs)
    except Exception as exc:  # noqa: BLE001 - re-raised, in a form the parent can read
        portable = _portable(exc)
        if portable is exc:
            raise
        raise portable from None


def _remote(runner: Runner, kind: str, *args: Any) -> Any:
    """A task on a Dask worker (no pool initializer there: the runner comes along)."""
    with _threads(runner):
        return runner.design(*args) if kind == "design" else runner.simulate(*args)


@contextlib.contextmanager
def _threads(runner: Runner) -> Iterator[None]:
    if runner.blas_threads is None:
        yield
        return
    from ..control._threads import blas_threads

    with blas_threads(runner.blas_threads):
        yield


def run_cases(cases: Sequence[Case], runner: Runner, store: CaseStore | None = None,
              workers: int | None = 1, scheduler: str | None = None,
              designs: DesignCache | None = None, progress: bool = True,
              desc: str = "cases", stats: dict[str, Any] | None = None,
              connect_timeout_s: float = 20.0) -> list[dict[str, Any]]:
    """Results of every case (stored ones reused, the others designed and simulated).

    Parameters
    ----------
    cases
        The study's cases.
    runner
        The study's designer and simulator (picklable).
    store
        Where finished cases are kept and found; ``None`` keeps nothing.
    workers
        Processes of the pool (``None``: the number of CPUs; 1 runs in this process).
    scheduler
        Address of a Dask scheduler (``tcp://host:8786``, needs ``distributed``).
    designs
        Design cache to use and fill (default: a new one for this call).
    progress
        Show tqdm progress bars.
    desc
        Label of the case progress bar.
    stats
        If given, filled with ``cases_computed``, ``designs_built``, ``design_s`` (until the
        last design was known) and ``compute_s`` [s].
    connect_timeout_s
        How long to wait for the Dask scheduler [s].

    Returns
    -------
    list of dict
        One result per case, in case order.
    """
    t0 = time.perf_counter()
    cases = list(cases)
    cache = DesignCache() if designs is None else designs
    results: list[dict[str, Any] | None] = [store.get(c) if store else None for c in cases]
    todo = [i for i, r in enumerate(results) if r is None]
    chains = cache.chains((cases[i].design for i in todo if cases[i].design is not None),
                          runner)
    groups: dict[Hashable, list[int]] = {}
    singles: list[list[int]] = []
    for i in todo:
        b = runner.batch(cases[i])
        if b is None:
            singles.append([i])
        else:
            groups.setdefault(b, []).append(i)
    batches = list(groups.values()) + singles
    timing = {"design_s": 0.0}
    dbar = tqdm(total=sum(map(len, chains)), desc="designs", unit="design",
                disable=not progress or not chains)
    cbar = tqdm(total=len(cases), initial=len(cases) - len(todo), desc=desc, unit="case",
                disable=not progress)
    built0 = cache.built

    def cost(idx: list[int]) -> float:
        return sum(runner.cost(cases[i]) for i in idx)

    def register(keys: tuple[DesignKey, ...], made: list[Any]) -> None:
        cache.add(keys, made)
        dbar.update(len(keys))
        timing["design_s"] = time.perf_counter() - t0

    def ready(idx: list[int]) -> bool:
        return all(cases[i].design is None or cases[i].design in cache for i in idx)

    def task(idx: list[int]) -> tuple[list[Case], list[Any]]:
        cs = [cases[i] for i in idx]
        return cs, [None if c.design is None else cache.get(c.design) for c in cs]

    def finish(idx: list[int], recs: list[dict[str, Any]]) -> None:
        for i, r in zip(idx, recs):
            results[i] = r
            if store:
                store.put(cases[i], r)
        cbar.update(len(idx))

    try:
        n = (os.cpu_count() or 1) if workers is None else workers
        if not todo:
            pass
        elif scheduler:
            _run_dask(runner, chains, batches, scheduler, connect_timeout_s, register,
                      ready, task, finish, cost)
        elif n <= 1 or len(todo) == 1:
            with _threads(runner):
                for keys in chains:
                    register(keys, runner.design(keys))
                for idx in batches:
                    finish(idx, runner.simulate(*task(idx)))
        else:
            n = min(n, len(todo))
            with ProcessPoolExecutor(max_workers=n, initializer=_init_worker,
                                     initargs=(runner,)) as pool:
                _schedule(lambda kind, *a: pool.submit(
                    _design_task if kind == "design" else _simulate_task, *a),
                    lambda fs: wait(fs, return_when=FIRST_COMPLETED)[0], n,
                    chains, batches, register, ready, task, finish, cost=cost)
    finally:
        dbar.close()
        cbar.close()
    if stats is not None:
        stats.update(cases_computed=len(todo), designs_built=cache.built - built0,
                     design_s=timing["design_s"] if chains else 0.0,
                     compute_s=time.perf_counter() - t0 if todo else 0.0)
    missing = [cases[i].kind for i, r in enumerate(results) if r is None]
    if missing:  # pragma: no cover - only if a design chain failed without raising
        raise RuntimeError(f"{len(missing)} cases were not computed")
    return results  # type: ignore[return-value]


def _schedule(submit: Callable[..., Any], wait_first: Callable[[Any], Any], slots: int,
              chains: list[tuple[DesignKey, ...]], batches: list[list[int]],
              register: Callable, ready: Callable, task: Callable, finish: Callable,
              cost: Callable[[list[int]], float] = len) -> None:
    """At most ``slots`` tasks in flight, so a batch that becomes ready is not queued behind
    dozens of short runs: chains first, then the ready batches by decreasing ``cost``
    (default: their number of cases; the runner's :meth:`~railride.validation.engine.
    Runner.cost` in :func:`run_cases`)."""
    futs: dict[Any, tuple[str, Any]] = {}
    queue: list[tuple[str, Any]] = [("design", keys) for keys in chains]
    waiting = list(batches)
    while queue or futs or waiting:
        later = []
        for idx in waiting:
            (queue.append(("sim", idx)) if ready(idx) else later.append(idx))
        waiting = later
        queue.sort(key=lambda t: (t[0] != "design", 0.0 if t[0] == "design" else -cost(t[1])))
        while queue and len(futs) < slots:
            kind, item = queue.pop(0)
            args = (item,) if kind == "design" else task(item)
            futs[submit(kind, *args)] = (kind, item)
        if not futs:  # pragma: no cover - nothing runnable: a design is missing
            break
        for fut in wait_first(list(futs)):
            kind, item = futs.pop(fut)
            (register if kind == "design" else finish)(item, fut.result())


def _run_dask(runner: Runner, chains: list, batches: list, address: str, timeout_s: float,
              register: Callable, ready: Callable, task: Callable, finish: Callable,
              cost: Callable[[list[int]], float] = len) -> None:
    try:
        from distributed import Client, wait as dask_wait
    except ImportError:
        raise InputError(f"--scheduler {address}: Dask is not installed; expected "
                         f"`pip install distributed` (or run without --scheduler)") from None
    try:
        client = Client(address, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect to the Dask scheduler "
                         f"({exc})") from None
    try:
        slots = max(1, sum(client.nthreads().values()))
        _schedule(lambda kind, *a: client.submit(_remote, runner, kind, *a, pure=False),
                  lambda fs: dask_wait(fs, return_when="FIRST_COMPLETED").done, slots,
                  chains, batches, register, ready, task, finish, cost=cost)
    finally:
        client.close()


def parallel_map(fn: Callable[..., Any], arg_lists: Sequence[tuple], workers: int = 1) -> list:
    """``[fn(*args) for args in arg_lists]``, on ``workers`` processes if more than one
    (``fn`` top level, picklable); for work outside a study's cases, e.g. figures."""
    if workers <= 1 or len(arg_lists) <= 1:
        return [fn(*a) for a in arg_lists]
    with ProcessPoolExecutor(max_workers=min(workers, len(arg_lists))) as pool:
        return list(pool.map(fn, *zip(*arg_lists)))
