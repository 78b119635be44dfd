"""`factory-sim study` runs a study file into a result folder; `report` summarises the folder."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from contextlib import suppress
from dataclasses import dataclass, field
from pathlib import Path

from factory_sim.limits import MAX_SEED, MAX_STUDY_WORKERS
from factory_sim.study import ResultStore, load_study, run_study
from factory_sim.study.estimate import estimate
from factory_sim.study.execute import StudyError, WorkerLost, check_backend
from factory_sim.study.report import fleet_knees, side_by_side, summarise, table, write_csvs
from factory_sim.study.store import STORE_NAME

from .common import UsageError, bounded_int
from .progress import add_quiet_option, progress_bar
from .signals import Stopped, stopped_by_signals


def add_parsers(sub) -> None:
    """The `study` and `report` sub-commands."""
    p = sub.add_parser("study", help="run a parameter sweep into a resumable result folder",
                       description="Run every run of a study file that the result folder does "
                       "not hold yet: again after a crash or an edit, only what is missing runs.")
    p.add_argument("file", metavar="STUDY.yaml", help="the study file (see studies/)")
    p.add_argument("-o", "--output", metavar="DIR", required=True, type=folder_name,
                   help="result folder (created if need be)")
    p.add_argument("--workers", type=bounded_int(1, MAX_STUDY_WORKERS), default=None,
                   help="worker processes, or Dask workers for --dask local "
                   "(default: every core)")
    p.add_argument("--dask", metavar="ADDRESS",
                   help="run on the Dask cluster at ADDRESS (tcp://host:8786), or 'local' to "
                   "start one on this machine (needs the dask extra)")
    p.add_argument("--dry-run", action="store_true",
                   help="check the study and say how many runs it has and how many are stored")
    p.add_argument("--seed", type=bounded_int(0, MAX_SEED), default=None,
                   help="replace the study file's seed (another replicate of the whole study)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object on stdout: runs planned, stored before, run, failed")
    add_quiet_option(p)
    p.set_defaults(run=cmd_study)

    r = sub.add_parser("report", help="summarise a study's result folder: table, CSV, PNG plots",
                       description="Print the means and 95 % intervals of each group of runs and "
                       "write runs.csv, summary.csv and PNG plots into the folder.")
    r.add_argument("folder", metavar="DIR", type=folder_name, nargs="+",
                   help="a result folder written by factory-sim study; several (the same "
                   "study under other seeds) are shown side by side, a column each")
    r.add_argument("--json", action="store_true", help="the summary as one JSON object on stdout")
    r.add_argument("--no-plots", action="store_true", help="write the CSV files only")
    r.set_defaults(run=cmd_report)


def folder_name(text: str) -> str:
    """A result folder's name: never empty, which would be the working directory."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty folder name; name the result folder")
    return text


def cmd_study(args) -> int:
    # Everything that can refuse the study does so before anything is created.
    study = load_study(args.file, seed=args.seed)
    check_backend(args.dask)
    if args.dry_run:
        return _dry_run(args, study)
    made = _folders_made_for(Path(args.output))
    new_store = not (Path(args.output) / STORE_NAME).exists()
    with ResultStore(args.output) as store, stopped_by_signals():
        bar = progress_bar(study.name, args.quiet)
        try:
            progress = run_study(study, store, workers=args.workers, dask=args.dask,
                                 progress=bar, notice=_note)
        except KeyboardInterrupt as stop:
            how = f"stopped by {stop}" if isinstance(stop, Stopped) else "interrupted"
            _say_stored(store, study, bar, how)
            return 128 + getattr(stop, "signum", signal.SIGINT)
        except WorkerLost as err:
            _say_stored(store, study, bar, f"error: {err}")
            return 2
        except StudyError:   # the cluster was not reached: the store is as it was opened
            store.close()
            _remove_unused(Path(args.output), new_store, made)
            raise
    if args.json:
        print(json.dumps({"study": study.name, "kind": study.kind, "runs": progress.total,
                          "stored_before": progress.already_stored, "ran": progress.ran,
                          "failed": progress.failed, "output": str(args.output)}))
        return 0
    failed = f", {progress.failed} failed (see runs.csv after report)" if progress.failed else ""
    print(f"{study.name}: {progress.total} runs, {progress.already_stored} were stored, "
          f"ran {progress.ran}{failed}; results in {args.output}")
    return 0


def _dry_run(args, study) -> int:
    """Say what the study holds, what the folder has of it and how long the rest will take
    (timed on a few sample runs, which are not stored: a dry run creates nothing)."""
    stored: set[str] = set()
    if (Path(args.output) / STORE_NAME).exists():
        with ResultStore(args.output, create=False) as store:
            store.check_kind(study)
            stored = store.finished_keys() & set(study.keys)
    pending = [r for r in study.runs if r.key not in stored]
    guess = estimate(study.kind, pending, args.workers or os.cpu_count() or 1)
    if args.json:
        print(json.dumps({"study": study.name, "kind": study.kind, "runs": len(study.runs),
                          "stored": len(stored), "estimate_s": round(guess.seconds, 1),
                          "estimate": guess.describe()}))
    else:
        print(f"{study.name}: {len(study.runs)} {study.kind} runs, {len(stored)} already "
              f"stored in {args.output}; {guess.describe()}")
    return 0


def _folders_made_for(folder: Path) -> list[Path]:
    """The folders that opening a result store in `folder` creates, deepest first."""
    made = []
    while not folder.exists() and folder != folder.parent:
        made.append(folder)
        folder = folder.parent
    return made


def _remove_unused(folder: Path, new_store: bool, made: list[Path]) -> None:
    """Remove what a study that stored nothing made: the empty store, if it was new, and the
    folders made for it, unless something else was put in them meanwhile."""
    if new_store:
        for name in (STORE_NAME, f"{STORE_NAME}-wal", f"{STORE_NAME}-shm"):
            (folder / name).unlink(missing_ok=True)
    for made_folder in made:
        with suppress(OSError):
            made_folder.rmdir()


def _say_stored(store: ResultStore, study, bar, how: str) -> None:
    """One line for a study that ended early: why, and how many of its runs are stored."""
    done = len(store.finished_keys() & set(study.keys))
    if bar is not None:
        bar.break_line()
    print(f"factory-sim: {how} with {done} of {len(study.runs)} runs stored; run the same "
          "command again to finish", file=sys.stderr)


def _note(text: str) -> None:
    print(f"factory-sim: note: {text}", file=sys.stderr)


@dataclass
class _Summary:
    """One result folder read and summarised, and the files its report wrote."""

    folder: Path
    meta: dict
    rows: list
    groups: list
    knees: dict
    written: list = field(default_factory=list)

    @property
    def varied(self) -> list[str]:
        return self.meta.get("varied", [])

    @property
    def stored(self) -> int:
        return sum(row.status is not None for row in self.rows)


def cmd_report(args) -> int:
    """One folder: its table. Several (a study's replicates under other seeds): each folder's
    files as for one, and one table with a column per folder under each metric."""
    reports = [_summarise(Path(folder)) for folder in dict.fromkeys(args.folder)]
    _check_comparable(reports)   # before any folder's files are written
    for r in reports:
        r.written = write_csvs(r.folder, r.rows, r.groups, r.varied)
        if not args.no_plots:
            from factory_sim.viz.study_plot import plot_study
            r.written += plot_study(r.folder, r.meta, r.rows)
    if args.json:
        objects = [_report_json(r) for r in reports]
        print(json.dumps(objects[0] if len(objects) == 1 else {"reports": objects}))
        return 0
    many = len(reports) > 1
    for r in reports:
        print(f"{r.meta.get('name')} ({r.meta.get('kind')}): {r.stored} of {len(r.rows)} runs "
              "stored" + (f" in {r.folder}" if many else ""))
    first = reports[0]
    if many:
        print(side_by_side(first.meta["kind"], [(_label(r, reports), r.groups) for r in reports],
                           first.varied))
    else:
        print(table(first.meta["kind"], first.groups, first.varied))
    for r in reports:
        for label, knee in r.knees.items():
            where = ", ".join(filter(None, [label, str(r.folder) if many else ""]))
            where = f" ({where})" if where else ""
            print(f"adding AGVs stops paying after {knee} AGVs{where}" if knee is not None
                  else f"every added AGV still paid{where}")
    for r in reports:
        for path in r.written:
            print(f"wrote {path}")
    return 0


def _summarise(folder: Path) -> _Summary:
    with ResultStore(folder, create=False) as store:
        meta, rows = store.meta(), store.rows()
    varied = meta.get("varied", [])
    groups = summarise(rows, varied)
    knees = fleet_knees(groups, varied) if meta.get("kind") == "shift" and "agvs" in varied \
        else {}
    return _Summary(folder, meta, rows, groups, knees)


def _check_comparable(reports: list[_Summary]) -> None:
    """Side by side only what has the same rows: one kind of study, the same parameters
    varied."""
    first = reports[0]
    for r in reports[1:]:
        kind, first_kind = r.meta.get("kind"), first.meta.get("kind")
        if kind != first_kind:
            raise UsageError(f"report: {r.folder} holds a {kind} study, {first.folder} a "
                             f"{first_kind} study; side by side needs one kind of study")
        if r.varied != first.varied:
            raise UsageError(f"report: {r.folder} varies {_names(r.varied)}, {first.folder} "
                             f"varies {_names(first.varied)}; side by side needs the same "
                             "parameters varied")


def _names(varied: list[str]) -> str:
    return ", ".join(varied) or "nothing"


def _label(r: _Summary, reports: list[_Summary]) -> str:
    """A folder's column heading: its seed when the seeds tell the folders apart, else its
    folder."""
    seeds = [other.meta.get("seed") for other in reports]
    by_seed = None not in seeds and len(set(seeds)) == len(seeds)
    return f"seed {r.meta['seed']}" if by_seed else str(r.folder)


def _report_json(r: _Summary) -> dict:
    return {"study": r.meta.get("name"), "kind": r.meta.get("kind"), "folder": str(r.folder),
            "seed": r.meta.get("seed"), "runs": len(r.rows), "stored": r.stored,
            "failed": sum(row.status == "error" for row in r.rows),
            "groups": [{"params": g.params, "planned": g.planned, "ok": g.ok,
                        "failed": g.errors,
                        "metrics": {k: _finite(v) for k, v in g.metrics.items()}}
                       for g in r.groups],
            "paying_fleet": r.knees, "files": [os.fspath(p) for p in r.written]}


def _finite(est):
    return [None if x != x else round(x, 6) for x in est]
