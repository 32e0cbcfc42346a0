"""A constrained surrogate search: Latin hypercube, Gaussian process, UCB (sec. 3.2, eq. 10).

:func:`maximize` maximises a black-box ``objective(x)`` over ``{lower ≤ x ≤ upper, A_ub x ≤ b_ub}``:
``n_initial`` space-filling feasible points (:meth:`Polytope.latin_hypercube`), then
``n_rounds`` rounds of ``batch_size`` points each maximising ``μ + ξσ`` of a Gaussian process
fitted to everything evaluated so far (:mod:`._surrogate`). A batch is built by the *kriging
believer*: after each point of the batch, the process is refitted (hyperparameters kept) as if
the objective there equalled the prediction, and the next point is sought.

**Constraints an evaluation reveals, and failures.** ``constraints`` names outcomes the objective
reports in its ``info`` mapping that must not exceed a limit (e.g. ``{"max_peak_kPa": 3.3}``, the
``p_max ≤ p_lim`` of a belt); a point over a limit is recorded with status ``"infeasible"`` (its
score and outcomes kept: ``Evaluation.score``, ``.constraints``; journalled as ``infeasible_value``,
``value`` staying null). An objective may also raise :class:`Infeasible` itself (with ``value``
and ``info`` when it knows them). An evaluation that raises anything else, or returns a
non-finite value, is recorded with status ``"failed"`` (its error in ``error``). None of them ends
the run, and none distorts the score model:

* the score process is fitted to every point whose score is known — feasible or not: a limit on
  the peak pressure does not make the score there low, and a made-up value (e.g. the worst score
  seen) would put a cliff where the constrained optimum usually lies, on the limit, and drive the
  search away from it;
* every constraint gets its own process (fitted to the outcome wherever it was reported), and the
  points that failed (or were infeasible without a reported outcome over its limit, e.g. a belt
  that slides) a ±1 label process (+1 there, −1 at every other point; its prior mean 0 gives a
  point far from every evaluation a probability ½ of evaluating);
* the acquisition is UCB weighted by the probability of feasibility,
  ``(μ + ξσ − f₀) · Π_k Φ((c_k − μ_k)/s_k)`` (:class:`._surrogate.Acquisition`).

**Reproducibility and resume.** Every random choice of round ``r`` (the Latin hypercube at
``r = 0``, the hyperparameter restarts and the random starts of the acquisition) comes from
``numpy.random.default_rng([seed, r])``, and the surrogate is fitted to the journalled ``x``
values in (round, index) order, so a run depends only on its settings and seed. With a
``journal``, every finished evaluation is appended at once (one JSON line, flushed and
fsync-ed, :class:`supportfem.journal.Journal` keyed by the bounds, constraints, budget, ``xi``,
seed and the caller's ``objective_key``); a rerun reads it back, evaluates only what is
missing and returns the same result as an uninterrupted run.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from .._typing import FloatArray
from .._validation import check_array, check_int, check_real, fail
from ..journal import Journal
from ._evaluations import Evaluation, Infeasible, _apply_constraints, _Call, _evaluation
from ._polytope import SAMPLER, Polytope
from ._surrogate import propose

__all__ = ["Evaluation", "Infeasible", "OptimizeResult", "maximize"]



@dataclass(frozen=True)
class OptimizeResult:
    """The outcome of :func:`maximize`.

    Attributes
    ----------
    x
        (d,) the best evaluated point (NaN when no evaluation succeeded).
    fun
        The objective there (NaN when no evaluation succeeded).
    history
        Every evaluation, in (round, index) order.
    best_per_round
        (n_rounds + 1,) best value found up to the end of each round (entry 0: the initial design).
    success
        Whether at least one evaluation succeeded.
    message
        A one-line account (evaluations, failures, how many were read from the journal).
    acquisition_seconds
        (n_rounds,) wall time of the surrogate fit and acquisition of every round [s] (0 for a round
        read back from the journal).
    resumed
        How many evaluations were read from the journal instead of being computed.
    acquisition_cpu_seconds
        (n_rounds,) CPU time of this process for the same steps [s] (on a loaded machine the wall
        time can be many times larger).
    """

    x: FloatArray
    fun: float
    history: tuple[Evaluation, ...]
    best_per_round: FloatArray
    success: bool
    message: str
    acquisition_seconds: FloatArray
    resumed: int = 0
    acquisition_cpu_seconds: FloatArray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_evaluations(self) -> int:
        """Number of evaluations."""
        return len(self.history)


# ---------------------------------------------------------------------------------------------- validation
def _check_bounds(bounds: ArrayLike) -> tuple[FloatArray, FloatArray]:
    b = check_array(bounds, "bounds")
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise fail("bounds", "a (d, 2) array of (lower, upper) pairs, d >= 1", f"shape {b.shape}")
    if np.any(b[:, 1] <= b[:, 0]):
        k = int(np.flatnonzero(b[:, 1] <= b[:, 0])[0])
        raise fail("bounds", "lower < upper for every variable", f"{tuple(b[k])} for variable {k}")
    return b[:, 0].copy(), b[:, 1].copy()


def _check_constraints(A_ub: ArrayLike | None, b_ub: ArrayLike | None, d: int) -> tuple[FloatArray, FloatArray]:
    if A_ub is None and b_ub is None:
        return np.zeros((0, d)), np.zeros(0)
    if A_ub is None or b_ub is None:
        raise fail("A_ub" if A_ub is None else "b_ub", "given together with " + ("b_ub" if A_ub is None else "A_ub"),
                   None)
    A = check_array(A_ub, "A_ub")
    if A.ndim == 1:
        A = A[None, :]
    if A.ndim != 2 or A.shape[1] != d:
        raise fail("A_ub", f"an (m, {d}) array (one column per variable)", f"shape {A.shape}")
    b = check_array(b_ub, "b_ub").ravel()
    if b.shape != (A.shape[0],):
        raise fail("b_ub", f"an ({A.shape[0]},) array (one bound per row of A_ub)", f"shape {b.shape}")
    return A, b


def _check_limits(constraints: Any, objective: Any) -> dict[str, float]:
    if constraints is None:
        constraints = getattr(objective, "outcome_constraints", None) or {}
    if not isinstance(constraints, Mapping):
        raise fail("constraints", "None or a mapping {info key: upper limit}", type(constraints).__name__)
    out: dict[str, float] = {}
    for k, v in constraints.items():
        if not isinstance(k, str):
            raise fail("constraints", "string keys (names of the objective's info entries)", k)
        out[k] = check_real(v, f"constraints[{k!r}]")
    return out


def _objective_key(objective: Any, key: Any) -> Any:
    if key is not None:
        return key
    own = getattr(objective, "journal_key", None)
    if own is not None:
        return own
    target = getattr(objective, "func", objective)  # functools.partial
    return f"{getattr(target, '__module__', '?')}.{getattr(target, '__qualname__', type(target).__qualname__)}"


# ---------------------------------------------------------------------------------------------- the search
def maximize(
    objective: Callable[[FloatArray], Any],
    bounds: ArrayLike,
    *,
    A_ub: ArrayLike | None = None,
    b_ub: ArrayLike | None = None,
    n_initial: int = 24,
    n_rounds: int = 30,
    xi: float = 2.0,
    batch_size: int = 1,
    executor: Executor | None = None,
    journal: str | Path | Journal | None = None,
    objective_key: Any = None,
    seed: int | None = None,
    progress: bool = False,
    strategy: Literal["surrogate", "random"] = "surrogate",
    constraints: Mapping[str, float] | None = None,
) -> OptimizeResult:
    """Maximise ``objective`` over ``{x : lower ≤ x ≤ upper, A_ub x ≤ b_ub}`` (see the module docstring).

    Parameters
    ----------
    objective
        ``objective(x) -> float`` or ``-> (float, info mapping)`` for ``x`` (d,); may raise
        (:class:`Infeasible` for an infeasible point). Picklable for a process-pool executor.
    bounds
        (d, 2) ``(lower, upper)`` of every variable.
    A_ub, b_ub
        (m, d) and (m,) linear constraints ``A_ub x ≤ b_ub`` (both or neither). Every evaluated
        point satisfies them and the bounds to round-off.
    n_initial
        Size of the initial space-filling design (≥ 2).
    n_rounds
        Rounds of the surrogate search (≥ 0); ``n_initial + n_rounds · batch_size`` evaluations in all.
    xi
        UCB exploration weight ``ξ`` ≥ 0 on the standardised objective (default 2).
    batch_size
        Points per round (kriging believer), evaluated concurrently on ``executor``.
    executor
        Any :class:`concurrent.futures.Executor` (a process pool, a dask ``Client.get_executor()``);
        ``None`` evaluates in this process. Not shut down.
    journal
        A path (a journal is opened or created there) or a :class:`~supportfem.journal.Journal` of
        kind ``"optimize"`` with :func:`search_settings`-equal settings; ``None``: no journal.
    objective_key
        What identifies the objective in the journal's key (JSON-able); default the objective's
        ``journal_key`` attribute, else its qualified name.
    seed
        Seed of the random streams (required with a journal); ``None`` draws fresh entropy.
    progress
        A tqdm progress bar on stderr.
    strategy
        ``"surrogate"`` (the search above) or ``"random"``: the same budget, rounds, journal and
        executor, but every point drawn uniformly from the feasible set (independent hit-and-run
        samples from round ``r``'s stream) — the baseline a surrogate search must beat.
    constraints
        ``{name: limit}``: outcomes ``info[name] ≤ limit`` the objective reports (returned with its
        value, or in an :class:`Infeasible`'s ``info``); a point over a limit (or not reporting it) is
        infeasible, and each outcome gets its own surrogate (see the module docstring). Default: the
        objective's ``outcome_constraints`` attribute, else none.
    """
    if not callable(objective):
        raise fail("objective", "a callable objective(x) -> float", type(objective).__name__)
    lower, upper = _check_bounds(bounds)
    d = lower.size
    A, b = _check_constraints(A_ub, b_ub, d)
    n0 = check_int(n_initial, "n_initial", low=2)
    nr = check_int(n_rounds, "n_rounds", low=0)
    q = check_int(batch_size, "batch_size", low=1)
    ucb = check_real(xi, "xi", low=0.0)
    if seed is None:
        if journal is not None:
            raise fail("seed", "an integer when a journal is given (a resumed run must replay the same streams)", None)
        root = int(np.random.SeedSequence().entropy % (2**63))  # type: ignore[operator]
    else:
        root = check_int(seed, "seed", low=0)
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise fail("executor", "None or a concurrent.futures.Executor (with submit())", type(executor).__name__)
    if not isinstance(progress, bool):
        raise fail("progress", "a bool", progress)
    if strategy not in ("surrogate", "random"):
        raise fail("strategy", "'surrogate' or 'random'", strategy)
    limits = _check_limits(constraints, objective)
    span = upper - lower
    poly = Polytope(A * span[None, :], b - A @ lower)
    settings = search_settings(lower, upper, A, b, n0, nr, q, ucb, root, _objective_key(objective, objective_key))
    if strategy == "random":
        settings["strategy"] = "random"
    if limits:
        settings["constraints"] = limits
    jr = _open_journal(journal, settings)
    done: dict[tuple[int, int], dict[str, Any]] = {}
    if jr is not None:
        for rec in jr.records():
            if {"round", "index", "x", "status"} <= rec.keys():
                done.setdefault((int(rec["round"]), int(rec["index"])), rec)
    call = _Call(objective)
    history: list[Evaluation] = []
    resumed = 0
    bar = None
    if progress:
        from tqdm.auto import tqdm  # type: ignore[import-untyped]

        bar = tqdm(total=n0 + nr * q, desc="optimize", unit="eval", file=sys.stderr)

    def to_x(z: FloatArray) -> FloatArray:
        return np.asarray(np.clip(lower + z * span, lower, upper), dtype=float)

    def evaluate(r: int, xs: list[FloatArray]) -> None:
        nonlocal resumed
        recs: dict[int, dict[str, Any]] = {}
        pending: dict[Future[Any], int] = {}
        for j, x in enumerate(xs):
            if (r, j) in done:
                recs[j] = done[(r, j)]
                resumed += 1
                if bar is not None:
                    bar.update(1)
            elif executor is None:
                recs[j] = _finish(r, j, x, call(x))
            else:
                pending[executor.submit(call, x)] = j
        if pending:
            from concurrent.futures import as_completed

            for fut in as_completed(pending):
                j = pending[fut]
                try:
                    out = fut.result()
                except Exception as exc:  # the executor itself failed (a worker died, a pickling error)
                    out = {"value": None, "status": "failed", "error": f"{type(exc).__name__}: {exc}", "info": {},
                           "seconds": 0.0}
                recs[j] = _finish(r, j, xs[j], out)
        history.extend(_evaluation(recs[j]) for j in range(len(xs)))

    def _finish(r: int, j: int, x: FloatArray, out: Mapping[str, Any]) -> dict[str, Any]:
        rec = {"round": r, "index": j, "x": [float(v) for v in x], **_apply_constraints(dict(out), limits)}
        if jr is not None:
            jr.append(rec)
        done[(r, j)] = rec
        if bar is not None:
            bar.update(1)
        return rec

    best: list[float] = []
    seconds: list[float] = []
    cpu: list[float] = []
    try:
        # round 0: the initial design (or its journalled points)
        if all((0, j) in done for j in range(n0)):
            xs0 = [np.asarray(done[(0, j)]["x"], dtype=float) for j in range(n0)]
        else:
            rng0 = np.random.default_rng([root, 0])
            z0 = poly.latin_hypercube(n0, rng0) if strategy == "surrogate" else poly.uniform(n0, rng0)
            xs0 = [to_x(z) for z in z0]
        evaluate(0, xs0)
        best.append(_best(history))
        for r in range(1, nr + 1):
            t0, c0 = time.perf_counter(), time.process_time()
            if all((r, j) in done for j in range(q)):
                xs = [np.asarray(done[(r, j)]["x"], dtype=float) for j in range(q)]
                seconds.append(0.0)
                cpu.append(0.0)
            elif strategy == "random":
                xs = [to_x(z) for z in poly.uniform(q, np.random.default_rng([root, r]))]
                seconds.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            else:
                from threadpoolctl import threadpool_limits  # type: ignore[import-untyped]

                with threadpool_limits(1):  # small dense algebra: threads only contend
                    xs = propose(history, poly, lower, span, q, ucb, np.random.default_rng([root, r]), done, r,
                                  to_x, tuple(limits.values()))
                seconds.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            evaluate(r, xs)
            best.append(_best(history))
    finally:
        if bar is not None:
            bar.close()
    ok = [e for e in history if e.status == "ok"]
    n_fail = sum(e.status == "failed" for e in history)
    n_inf = sum(e.status == "infeasible" for e in history)
    msg = (f"{len(history)} evaluations ({len(ok)} ok, {n_inf} infeasible, {n_fail} failed; "
           f"{resumed} read from the journal)")
    if ok:
        top = max(ok, key=lambda e: e.value)
        x_best, f_best = top.x.copy(), top.value
    else:
        x_best, f_best = np.full(d, np.nan), math.nan
    return OptimizeResult(x_best, f_best, tuple(history), np.asarray(best, dtype=float), bool(ok), msg,
                          np.asarray(seconds, dtype=float), resumed, np.asarray(cpu, dtype=float))


def search_settings(lower: FloatArray, upper: FloatArray, A: FloatArray, b: FloatArray, n_initial: int,
                    n_rounds: int, batch_size: int, xi: float, seed: int, objective: Any) -> dict[str, Any]:
    """The settings that key a search's journal (JSON-able).

    ``"sampler"`` names the feasible-set sampler (:data:`SAMPLER`): the points a seed draws depend
    on it, so a journal written with another sampler is not resumed.
    """
    return {"bounds": np.column_stack([lower, upper]).tolist(), "A_ub": A.tolist(), "b_ub": b.tolist(),
            "n_initial": n_initial, "n_rounds": n_rounds, "batch_size": batch_size, "xi": xi, "seed": seed,
            "objective": objective, "sampler": SAMPLER}


def _open_journal(journal: Any, settings: dict[str, Any]) -> Journal | None:
    if journal is None:
        return None
    if isinstance(journal, Journal):
        from ..errors import JournalMismatchError
        from ..journal import _clean

        if journal.kind != "optimize" or journal.settings.get("search") != _clean(settings):
            raise JournalMismatchError(
                f"The journal {journal.path} was opened with other settings than this search's "
                "(kind 'optimize', settings {'search': search_settings(...)}).", differences=["search"])
        return journal
    if not isinstance(journal, (str, Path)):
        raise fail("journal", "None, a path or a Journal", type(journal).__name__)
    return Journal(journal, kind="optimize", settings={"search": settings})


def _best(history: list[Evaluation]) -> float:
    vals = [e.value for e in history if e.status == "ok"]
    return max(vals) if vals else math.nan
