"""`factory-sim study` runs a study file into a result folder; `report` summarises the folder."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from contextlib import contextmanager
from pathlib import Path

from factory_sim.limits import MAX_SEED, MAX_STUDY_WORKERS
from factory_sim.study import ResultStore, load_study, run_study
from factory_sim.study.execute import WorkerLost, check_backend
from factory_sim.study.report import fleet_knees, summarise, table, write_csvs
from factory_sim.study.store import STORE_NAME

from .common import bounded_int, progress_bar

#: the signals that stop a study as Ctrl-C does
STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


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
    p.set_defaults(run=cmd_study)

    r = sub.add_parser("report", help="summarise a study's result folder: table, CSV, PNG plots",
                       description="Print the means and 95 % intervals of each group of runs and "
                       "write runs.csv, summary.csv and PNG plots into the folder.")
    r.add_argument("folder", metavar="DIR", type=folder_name,
                   help="a result folder written by factory-sim study")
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
        stored = 0
        if (Path(args.output) / STORE_NAME).exists():
            with ResultStore(args.output, create=False) as store:
                store.check_kind(study)
                stored = len(store.finished_keys() & set(study.keys))
        if args.json:
            print(json.dumps({"study": study.name, "kind": study.kind, "runs": len(study.runs),
                              "stored": stored}))
        else:
            print(f"{study.name}: {len(study.runs)} {study.kind} runs, {stored} already stored "
                  f"in {args.output}")
        return 0
    with ResultStore(args.output) as store, _stopped_by_signals():
        bar = progress_bar(f"{study.name}")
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
    if args.json:
        print(json.dumps({"study": study.name, "kind": study.kind, "runs": progress.total,
                          "stored_before": progress.already_stored, "ran": progress.ran,
                          "failed": progress.failed, "output": str(args.output)}))
        return 0
    failed = f", {progress.failed} failed (see runs.csv after report)" if progress.failed else ""
    print(f"{study.name}: {progress.total} runs, {progress.already_stored} were stored, "
          f"ran {progress.ran}{failed}; results in {args.output}")
    return 0


def _say_stored(store: ResultStore, study, bar, how: str) -> None:
    """One line for a study that ended early: why, and how many of its runs are stored."""
    done = len(store.finished_keys() & set(study.keys))
    if bar is not None:
        print(file=sys.stderr)   # end the progress bar's line
    print(f"factory-sim: {how} with {done} of {len(study.runs)} runs stored; run the same "
          "command again to finish", file=sys.stderr)


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP: what service managers, batch schedulers and a closed terminal send."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@contextmanager
def _stopped_by_signals():
    """Stop on SIGTERM and SIGHUP as on Ctrl-C: workers ended, stored runs kept and counted.
    A second such signal while stopping ends the process at once."""
    def stop(signum, _frame):
        for name in STOP_SIGNALS:
            signal.signal(name, signal.SIG_DFL)
        raise Stopped(signum)

    before = {name: signal.signal(name, stop) for name in STOP_SIGNALS}
    try:
        yield
    finally:
        for name, handler in before.items():
            signal.signal(name, handler)


def _note(text: str) -> None:
    print(f"factory-sim: note: {text}", file=sys.stderr)


def cmd_report(args) -> int:
    folder = Path(args.folder)
    with ResultStore(folder, create=False) as store:
        meta, rows = store.meta(), store.rows()
    varied = meta.get("varied", [])
    groups = summarise(rows, varied)
    written = write_csvs(folder, rows, groups, varied)
    if not args.no_plots:
        from factory_sim.viz.study_plot import plot_study
        written += plot_study(folder, meta, rows)
    knees = fleet_knees(groups, varied) if meta.get("kind") == "shift" and "agvs" in varied \
        else {}
    if args.json:
        print(json.dumps({"study": meta.get("name"), "kind": meta.get("kind"),
                          "runs": len(rows), "stored": sum(r.status is not None for r in rows),
                          "failed": sum(r.status == "error" for r in rows),
                          "groups": [{"params": g.params, "planned": g.planned, "ok": g.ok,
                                      "failed": g.errors,
                                      "metrics": {k: _finite(v) for k, v in g.metrics.items()}}
                                     for g in groups],
                          "paying_fleet": knees, "files": [os.fspath(p) for p in written]}))
        return 0
    stored = sum(r.status is not None for r in rows)
    print(f"{meta.get('name')} ({meta.get('kind')}): {stored} of {len(rows)} runs stored")
    print(table(meta["kind"], groups, varied))
    for label, knee in knees.items():
        where = f" ({label})" if label else ""
        print(f"adding AGVs stops paying after {knee} AGVs{where}" if knee is not None else
              f"every added AGV still paid{where}")
    for path in written:
        print(f"wrote {path}")
    return 0


def _finite(est):
    return [None if x != x else round(x, 6) for x in est]
