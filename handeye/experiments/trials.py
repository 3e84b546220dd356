"""Running Monte Carlo trials and summarising their errors, the same way in every experiment.

* :func:`worker_pool` and :func:`run_trials` — one process-pool helper and one trial loop with one
  progress bar (:func:`handeye.core.console.progress_bar`: on stderr, off when it is not a terminal);
* :func:`errors_deg_mm` — the error of an estimate against the truth, (degrees, mm);
* :func:`summarise_errors` — median, RMS and 95th percentile with bootstrap 95 % intervals.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike
from ..core.metrics import x_error
from ..core.console import progress_bar
from ..core.validation import Array

Job = TypeVar("Job")
Result = TypeVar("Result")

#: Below this many jobs a pool costs more than it saves.
MIN_JOBS_FOR_POOL = 20


def _ignore_interrupt() -> None:
    """A worker's initializer: Ctrl-C is the parent's to handle (one message), not every worker's (a traceback each)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def worker_pool(workers: int) -> Iterator[Executor | None]:
    """A process pool of `workers` processes (None for one worker), shut down on exit.

    The workers ignore Ctrl-C; on any error in the parent the trials not yet started are cancelled, and on Ctrl-C
    the workers are stopped at once (so that the command ends in a moment, not when the running trials end).

    Parameters
    ----------
    workers : int
        Processes (≥ 1); 1 runs the trials in this process.

    Yields
    ------
    Executor or None
        The pool, or None for one worker (what :func:`run_trials` takes as `pool`).
    """
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"`workers`: expected a whole number ≥ 1, got {workers!r}")
    if workers == 1:
        yield None
        return
    import multiprocessing

    # The executor has no public list of its worker processes (``_processes`` is private and may change): they are
    # this process's multiprocessing children that did not exist before the pool (started lazily, when jobs arrive).
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=int(workers), initializer=_ignore_interrupt)
    try:
        yield pool
    except BaseException as exc:
        if isinstance(exc, KeyboardInterrupt):  # the user wants out now: the running trials' results are not wanted either
            for process in set(multiprocessing.active_children()) - before:
                process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def run_trials(trial: Callable[[Job], Result], jobs: Sequence[Job], *, pool: Executor | None = None, progress: bool = False,
               desc: str = "trials") -> list[Result]:
    """``[trial(job) for job in jobs]``, in order, in `pool` if given (and worth it), with a progress bar.

    Parameters
    ----------
    trial : callable
        One trial, job → result; a module-level function (it is pickled to the worker processes).
    jobs : sequence
        The jobs, each everything a trial needs (seeds included: the results do not depend on the pool).
    pool : Executor, optional
        From :func:`worker_pool`; None (or fewer than :data:`MIN_JOBS_FOR_POOL` jobs) runs them here.
    progress : bool
        A progress bar on stderr.
    desc : str
        The progress bar's label.

    Returns
    -------
    list
        The results, in the order of `jobs`.
    """
    jobs = list(jobs)
    if pool is None or len(jobs) < MIN_JOBS_FOR_POOL:
        return list(progress_bar(map(trial, jobs), total=len(jobs), desc=desc, enabled=progress, unit="trial"))
    chunk = max(1, len(jobs) // (8 * getattr(pool, "_max_workers", 2)))
    # Chunks submitted one by one, not pool.map: on Ctrl-C map's iterator cancels its futures from this thread while
    # the pool's own thread, seeing the workers stopped (worker_pool), marks them failed — a race that ends in
    # InvalidStateError and a hang at exit on Python 3.11.  Untouched here, only the pool's thread settles them.
    futures = [pool.submit(_run_chunk, trial, jobs[k:k + chunk]) for k in range(0, len(jobs), chunk)]
    results: list[Result] = []
    with progress_bar(total=len(jobs), desc=desc, enabled=progress, unit="trial") as bar:
        for future in futures:
            part = future.result()
            results.extend(part)
            bar.update(len(part))
    return results


def _run_chunk(trial: Callable[[Job], Result], jobs: Sequence[Job]) -> list[Result]:
    """``[trial(job) for job in jobs]`` in a worker process (one pickling round trip per chunk, as ``map``'s chunksize)."""
    return [trial(job) for job in jobs]


def errors_deg_mm(estimate: ArrayLike, truth: ArrayLike) -> tuple[float, float]:
    """(rotation error in degrees, translation error in mm) of `estimate` against `truth`; NaN if not finite.

    Parameters
    ----------
    estimate, truth : array_like, shape (4, 4)
        The estimated and the true transform, same frames (e.g. X, gripper → camera), mm.

    Returns
    -------
    rotation_deg, translation_mm : float
        Angle of the rotation error (:func:`~handeye.core.metrics.x_error`), degrees, and the
        distance between the translations, mm; both NaN when `estimate` is not finite.
    """
    E = np.asarray(estimate, dtype=float)
    if not np.all(np.isfinite(E)):
        return float("nan"), float("nan")
    e = x_error(estimate=E, truth=truth)
    return float(np.degrees(np.linalg.norm(e[:3]))), float(np.linalg.norm(e[3:]))


def rms(x: ArrayLike, axis: int = -1) -> Array:
    """Root mean square along `axis`.

    Parameters
    ----------
    x : array_like
        The values.
    axis : int
        The axis reduced.

    Returns
    -------
    ndarray
        ``√mean(x²)`` along `axis`.
    """
    return np.sqrt(np.mean(np.square(x), axis=axis))


def p95(x: ArrayLike, axis: int = -1) -> Array:
    """95th percentile along `axis`.

    Parameters
    ----------
    x, axis
        As for :func:`rms`.

    Returns
    -------
    ndarray
        The 95th percentile (numpy's linear interpolation) along `axis`.
    """
    return np.percentile(x, 95, axis=axis)


STATISTICS: dict[str, Callable[..., Array]] = {"median": np.median, "rms": rms, "p95": p95}


def summarise_errors(values: ArrayLike, *, rng: np.random.Generator, n_boot: int = 300) -> dict[str, Any]:
    """Median, RMS and 95th percentile of the finite `values`, each with a bootstrap 95 % interval.

    The intervals are percentile bootstrap intervals [1]_ [2]_: `n_boot` resamples with replacement of
    the finite values, the 2.5th and 97.5th percentiles of the statistic over them.

    Parameters
    ----------
    values : array_like
        The errors (any shape, flattened); NaN and inf (failed trials) are left out.
    rng : numpy.random.Generator
        The source of the resamples.
    n_boot : int
        Bootstrap resamples.

    Returns
    -------
    dict
        ``{"median", "median_ci", "rms", "rms_ci", "p95", "p95_ci", "n"}``: a statistic is None
        when no finite value remains, an interval when fewer than two do; ``n`` counts the finite values.

    References
    ----------
    .. [1] B. Efron, "Bootstrap methods: another look at the jackknife," *The Annals of Statistics*,
       vol. 7, no. 1, pp. 1–26, 1979.
    .. [2] B. Efron and R. J. Tibshirani, *An Introduction to the Bootstrap*, Chapman & Hall, 1993,
       ch. 13 (the percentile interval).
    """
    x = np.asarray(values, dtype=float).ravel()
    x = x[np.isfinite(x)]
    out: dict[str, Any] = {"n": int(x.size)}
    idx = rng.integers(0, x.size, (n_boot, x.size)) if x.size >= 2 else None
    for name, stat in STATISTICS.items():
        out[name] = float(stat(x[None], axis=1)[0]) if x.size else None
        if idx is None:
            out[name + "_ci"] = None
            continue
        boots = stat(x[idx], axis=1)
        out[name + "_ci"] = [float(np.percentile(boots, 2.5)), float(np.percentile(boots, 97.5))]
    return out
