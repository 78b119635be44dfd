"""A parameter sweep from Python on a study's result store, resumable (Mesa's `batch_run`).

`sweep(fn, grid={...})` calls `fn(**params, seed=...)` for every point of the grid, `repeats`
times, as `factory-sim study` runs a study file: the same seeds (repeat r of every point gets
`repeat_seed(seed, r)`), run keys, store, resume and workers. `fn` is any callable taking its
parameters and `seed` as keywords that returns a result with `to_dict()` or a dict: `run_round`,
`run_shift`, a function of one's own, or the name it is registered under in `RUNNERS`. The
name of a study file's kind ("round", "shift", "patrol") plans the runs that file would have,
checked as its values are: a sweep and the file then share their stored runs.

A run is keyed by `fn`'s name (where it is defined, or its registered name), its parameters and
its seed, not by `fn`'s code: after changing what `fn` computes, sweep into a new store.
"""

from __future__ import annotations

import difflib
import inspect
import itertools
import json
import math
import pickle
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from factory_sim.limits import MAX_SEED, MAX_STUDY_RUNS, MAX_STUDY_WORKERS
from factory_sim.registry import describe, origin

from .execute import StudyError, run_study
from .params import PARAMS
from .runs import RUNNERS, flat_metrics
from .spec import Run, Study, repeat_seed, run_key, study_in_code
from .store import ResultStore


class RunsFailed(StudyError):
    """Some runs of a sweep raised. Every other run is stored, and in `rows`; a sweep into the
    same store runs the failed ones again."""

    def __init__(self, message: str, rows: list[dict[str, Any]]) -> None:
        super().__init__(message)
        self.rows = rows


class _Fields:
    """Runs a sweep's function and keeps the fields of its result that a row needs: not those
    that repeat the run's parameters or seed (a result that echoes its inputs, as `run_shift`'s
    does). A module-level class, so it pickles to workers by reference, as `fn` does."""

    def __init__(self, fn: Callable[..., Any]) -> None:
        self.fn = fn

    def __call__(self, *, seed: int, **params: Any) -> dict[str, Any]:
        fields = flat_metrics(self.fn(**params, seed=seed))
        given = {**params, "seed": seed}
        return {k: v for k, v in fields.items() if k not in given or given[k] != v}

    def __repr__(self) -> str:
        return describe(self.fn)


def sweep(fn: Callable[..., Any] | str, grid: Mapping[str, Iterable], *,
          fixed: Mapping[str, Any] | None = None, repeats: int = 1, seed: int = 0,
          workers: int | None = 1, store: str | Path | None = None, dask: str | None = None,
          progress: Callable[[int, int], None] | None = None, frame: bool = False):
    """Run `fn` over the cartesian product of `grid`'s values (with `fixed`'s parameters in
    every run), `repeats` times each, and return one row per run in plan order: its
    parameters, `seed` and its result's fields (numbers, yes/no, labels; lists and nested
    records are left out). With `frame`, a pandas DataFrame of the rows.

    `store` is a result folder, as `factory-sim study -o` writes and `factory-sim report`
    reads: runs it holds already are not run again, so a sweep that was stopped resumes. None
    keeps the results only for the call. `workers=1` runs in this process; more use worker
    processes (`fn` must then be importable: defined at a module's top level), or the Dask
    cluster at `dask` ("local" to start one). `progress(done, total)` is called as runs end.
    """
    runner, kind = _runner(fn)
    fixed = _fixed(fixed)
    grid = _grid(grid, fixed)
    _check_counts(grid, repeats, seed, workers)
    if kind in PARAMS:   # a study file's kind: planned as the file of these values would be
        study = study_in_code(kind, name=kind, fixed=fixed, grid=grid, repeats=repeats,
                              seed=seed)
    else:
        _check_accepts(runner, kind, grid, fixed)
        runner = _Fields(runner)
        if workers != 1 or dask is not None:
            _check_pickles(runner)
        study = _plan(runner, kind, grid, fixed, repeats, seed)
    if store is None:
        with tempfile.TemporaryDirectory(prefix="factory-sim-sweep-") as folder:
            rows = _run(study, folder, workers, dask, progress, keep=None)
    else:
        rows = _run(study, store, workers, dask, progress, keep=store)
    return _frame(rows) if frame else rows


def _runner(fn: Callable[..., Any] | str) -> tuple[Callable[..., Any], str]:
    """The callable that runs each run, and the kind its runs are stored as."""
    if isinstance(fn, str):
        if problem := RUNNERS.problem(fn):
            raise StudyError(f"fn: {problem}")
        return RUNNERS[fn], fn
    if not callable(fn):
        raise StudyError(f"fn: expected a callable or a registered kind of run, got "
                         f"{type(fn).__name__}")
    for name in RUNNERS:
        if RUNNERS[name] is fn:
            return fn, name
    where = origin(fn)
    if where is None or "<" in where:
        raise StudyError(f"fn: {describe(fn)} has no name that tells its runs apart in a store; "
                         "pass a function or class defined at a module's top level (fixed= "
                         "gives it constant parameters)")
    return fn, where


def _fixed(fixed: Mapping[str, Any] | None) -> dict[str, Any]:
    if fixed is None:
        return {}
    if not isinstance(fixed, Mapping):
        raise StudyError(f"fixed: expected a mapping of parameter names to values, got "
                         f"{type(fixed).__name__}")
    return {_name("fixed", k): _value(f"fixed.{k}", v) for k, v in fixed.items()}


def _grid(grid: Mapping[str, Iterable], fixed: dict[str, Any]) -> dict[str, list]:
    if not isinstance(grid, Mapping):
        raise StudyError(f"grid: expected a mapping of parameter names to lists of values, got "
                         f"{type(grid).__name__}")
    if not grid:
        raise StudyError("grid: empty; name at least one parameter and its values")
    out: dict[str, list] = {}
    for key, spec in grid.items():
        name = _name("grid", key)
        if name in fixed:
            raise StudyError(f"grid.{name}: already set in fixed")
        if isinstance(spec, str | bytes | Mapping) or not isinstance(spec, Iterable):
            raise StudyError(f"grid.{name}: expected a list of values, got "
                             f"{type(spec).__name__}")
        values, seen = [], set()   # each value's JSON, which keys its runs
        for i, v in enumerate(itertools.islice(spec, MAX_STUDY_RUNS + 1)):
            value = _value(f"grid.{name}[{i}]", v)
            text = json.dumps(value, sort_keys=True)
            if text in seen:
                raise StudyError(f"grid.{name}[{i}]: {value!r:.60} is listed twice")
            seen.add(text)
            values.append(value)
        if not values:
            raise StudyError(f"grid.{name}: an empty list of values")
        if len(values) > MAX_STUDY_RUNS:
            raise StudyError(f"grid.{name}: more than the {MAX_STUDY_RUNS:,} values of "
                             "MAX_STUDY_RUNS")
        out[name] = values
    return out


def _name(section: str, key: Any) -> str:
    if not isinstance(key, str) or not key.isidentifier():
        raise StudyError(f"{section}: {key!r:.60} is not a parameter name")
    if key == "seed":
        raise StudyError(f"{section}.seed: each run's seed comes from the sweep's seed= and the "
                         "repeat")
    return key


def _value(field: str, value: Any) -> Any:
    """A parameter as the store holds it (JSON); a numpy scalar becomes its Python value."""
    value = value.item() if isinstance(value, np.generic) else value
    try:
        json.dumps(value, sort_keys=True)
    except (TypeError, ValueError):
        raise StudyError(f"{field}: {type(value).__name__} {value!r:.40} cannot be stored; a "
                         "parameter is a number, text, yes/no, None, or a list or dict of them"
                         ) from None
    return value


def _check_counts(grid: dict[str, list], repeats: Any, seed: Any, workers: Any) -> None:
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise StudyError(f"repeats: must be an integer of at least 1, got {repeats!r:.40}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise StudyError(f"seed: must be an integer from 0 to {MAX_SEED} (MAX_SEED), got "
                         f"{seed!r:.40}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= MAX_STUDY_WORKERS):
        raise StudyError(f"workers: must be an integer from 1 to {MAX_STUDY_WORKERS} "
                         f"(MAX_STUDY_WORKERS) or None (every core), got {workers!r:.40}")
    runs = math.prod(len(v) for v in grid.values()) * repeats
    if runs > MAX_STUDY_RUNS:
        raise StudyError(f"grid: {runs:,} runs with the repeats, more than the "
                         f"{MAX_STUDY_RUNS:,} of MAX_STUDY_RUNS")


def _check_accepts(fn: Callable[..., Any], kind: str, grid: dict, fixed: dict) -> None:
    """Refuse a parameter `fn` does not take, or one it needs and is not given, before any
    run (each would fail)."""
    try:
        signature = inspect.signature(fn)
    except (TypeError, ValueError):   # a builtin that does not say: its runs will tell
        return
    params = signature.parameters.values()
    named = {p.name: p for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    if not any(p.kind is p.VAR_KEYWORD for p in params):
        for section, given in (("fixed", fixed), ("grid", grid)):
            for name in given:
                if name not in named:
                    close = difflib.get_close_matches(name, list(named), n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise StudyError(f"{section}.{name}: {kind} takes no parameter "
                                     f"{name!r}{hint}")
        if "seed" not in named:
            raise StudyError(f"fn: {kind} takes no keyword 'seed', which the sweep gives "
                             "each run")
    for name, p in named.items():
        if p.default is p.empty and name != "seed" and name not in grid and name not in fixed:
            raise StudyError(f"fn: {kind} needs {name!r}, which neither grid nor fixed gives")


def _check_pickles(fn: _Fields) -> None:
    try:
        pickle.dumps(fn)
    except Exception as err:   # what pickling raises depends on the object
        raise StudyError(f"fn: {describe(fn)} cannot be sent to worker processes ({err}); "
                         "define it at a module's top level, or use workers=1") from None


def _plan(runner: _Fields, kind: str, grid: dict[str, list], fixed: dict,
          repeats: int, seed: int) -> Study:
    """The sweep as a study: one run per point and repeat, repeat r seeded as a study file's."""
    seeds = [repeat_seed(seed, r) for r in range(repeats)]
    runs: dict[str, Run] = {}
    for combo in itertools.product(*grid.values()):
        params = {**fixed, **dict(zip(grid, combo, strict=True))}
        for r, run_seed in enumerate(seeds):
            key = run_key(kind, params, run_seed, files=())
            runs.setdefault(key, Run(index=len(runs), key=key, params=params, inputs=params,
                                     seed=run_seed, repeat=r))
    doc = (inspect.getdoc(runner.fn) or "").partition("\n")[0]
    return Study(name=kind.rpartition(".")[2], kind=kind, description=doc,
                 source=describe(runner), varied=tuple(grid), sampled=(),
                 runs=tuple(runs.values()), routes={}, seed=seed, runner=runner)


def _run(study: Study, folder: str | Path, workers: int | None, dask: str | None, progress,
         keep: str | Path | None) -> list[dict[str, Any]]:
    with ResultStore(folder) as store:
        store.lock()
        store.check_kind(study)
        store.forget_failures(study.keys)
        run_study(study, store, workers=workers, dask=dask, progress=progress,
                  in_process=True)
        rows = store.rows()
    failed = [r for r in rows if r.status != "ok"]
    done = [_row(r) for r in rows if r.status == "ok"]
    if failed:
        first = failed[0]
        where = f"stored in {keep}" if keep is not None else "in the error's rows"
        shown = ", ".join(f"{k}={v!r:.30}" for k, v in first.params.items())
        raise RunsFailed(f"{len(failed)} of {len(rows)} runs failed, the first ({shown}, "
                         f"seed={first.seed}) with {first.error}; the other runs' results are "
                         f"{where}", done)
    return done


def _row(row) -> dict[str, Any]:
    return {**row.params, "seed": row.seed, **row.metrics}


def _frame(rows: list[dict[str, Any]]):
    try:
        import pandas
    except ImportError:
        raise StudyError("frame: a DataFrame needs pandas, which is not installed (pip install "
                         "pandas), or leave frame=False for the rows as dicts") from None
    return pandas.DataFrame(rows)
