"""The YAML reference pages (docs/reference/*.md), generated from the config dataclasses.

    python -m factory_sim.yaml_reference            # write the pages
    python -m factory_sim.yaml_reference --check    # exit 1 naming the pages that are stale

The dataclasses are the schema the loader checks (`config.build`), so a page made from them lists
exactly the keys, defaults, units and bounds a file is held to; a test compares the committed
pages with what this writes, so they cannot drift from the code.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import re
import sys
import types
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

from factory_sim import limits
from factory_sim.config.amr import AmrConfig
from factory_sim.config.build import describe_bounds
from factory_sim.config.gas import GasArrayConfig
from factory_sim.config.layout import LayoutConfig
from factory_sim.config.lidar import LidarConfig
from factory_sim.config.robot import AgvConfig
from factory_sim.config.scenario import ScenarioConfig
from factory_sim.config.uwb import UwbConfig
from factory_sim.fleet.dispatch import DISPATCH_POLICIES
from factory_sim.fleet.traffic import TRAFFIC_POLICIES
from factory_sim.planning import PLANNERS
from factory_sim.registry import Registry
from factory_sim.search import STRATEGIES
from factory_sim.study import spec
from factory_sim.study.params import PARAMS

#: where the pages live in a checkout
DOCS = Path(__file__).resolve().parents[1] / "docs" / "reference"
_SCALARS = {float: "number", int: "integer", str: "text", bool: "true or false"}
#: text keys that name a plug-in, by key: the page says which registry (its names depend on
#: what is loaded, so they are left to `--help` and the error that lists them)
NAMED: dict[str, Registry] = {"search": STRATEGIES, "planner": PLANNERS,
                              "dispatch": DISPATCH_POLICIES, "traffic": TRAFFIC_POLICIES,
                              "kind": PARAMS}


def _study_example() -> str:
    """The example study in `study.spec`'s docstring, as an indented Markdown code block, so
    the page shows the example the code documents itself with."""
    example = spec.__doc__.split("```yaml\n", 1)[1].split("```", 1)[0]
    return "\n".join(f"    {line}".rstrip() for line in example.splitlines())


@dataclass(frozen=True)
class Page:
    """One kind of file: its page's name, title and opening paragraph, and its schemas: the
    file's top level, or (for a study) one table per labelled section."""

    name: str
    title: str
    intro: str
    tables: tuple[tuple[str, type], ...]


PAGES = (
    Page("layout", "Floor layout files",
         "The guide lines, places, machines and start areas of a floor for AGVs: "
         "`layouts/robot_at_factory_lite.yaml`, `layouts/factory_grid.yaml`, "
         "`layouts/patrol_factory_lines.yaml`. Read by `round`, `shift` and `export-routes` "
         "(`--layout`), a scenario's `fleet.layout` and a round or shift study's `layout`.",
         (("top level", LayoutConfig),)),
    Page("scenario", "Scenario files",
         "A rectangular floor with obstacles for the AMR, with a start, a goal for planning, a "
         "working route and a gas leak for a patrol: `layouts/thesis_*.yaml`, "
         "`layouts/patrol_factory.yaml`, `layouts/open_floor.yaml`. Read by `plan`, `route`, "
         "`patrol`, `serve` and `udp` (`--layout`) and a patrol study's `layout`.",
         (("top level", ScenarioConfig),)),
    Page("amr", "AMR (robot) files",
         "The differential-drive AMR of the patrols: body, wheels, encoders, point-follower "
         "controller and odometry errors: `robots/thesis_amr.yaml`. Read by `plan`, `patrol`, "
         "`serve` and `udp` (`--robot`) and a patrol study's `robot`.",
         (("top level", AmrConfig),)),
    Page("agv", "AGV files",
         "A line-following AGV of the floor level: size, speeds and the times of its "
         "manoeuvres: `robots/raf_lite_agv.yaml` (the kit robot), `robots/factory_agv.yaml`. "
         "Read by `round`, `shift` and `export-routes` (`--robot`; without it, the layout's own "
         "`robot:`), a scenario's `fleet.robot` and a round or shift study's `robot`.",
         (("top level", AgvConfig),)),
    Page("sensors", "Gas sensor files",
         "The AMR's gas sensors, the FIR filter after each, and how their readings combine: "
         "`robots/gas_sensors.yaml`. Readings and concentrations are percent of the ADC's full "
         "scale (the 0-100 scale of the alarm threshold).",
         (("top level", GasArrayConfig),)),
    Page("lidar", "LIDAR files",
         "The AMR's scanning range finder: `robots/hokuyo_urg04lx.yaml` (the Hokuyo URG-04LX); "
         "its defaults are that device, so every key may be left out.",
         (("top level", LidarConfig),)),
    Page("uwb", "UWB ranging files",
         "The AMR's UWB tag ranging to fixed anchors and the Kalman filter fusing the ranges "
         "with its odometry: `robots/pozyx_uwb.yaml` (the thesis' Pozyx); its defaults are "
         "that file, so every key may be left out. The anchors are a scenario's "
         "`uwb_anchors`. Read by `plan`, `route` and `patrol` (`--uwb`, with `--localization "
         "uwb` or `ekf`).",
         (("top level", UwbConfig),)),
    Page("study", "Study files",
         "A what-if study (`studies/*.yaml`, `factory-sim study FILE`): the header below, then "
         "`fixed:` (values every run shares), `grid:` (lists, or `{from: A, to: B, step: S}`, "
         "crossed) and `samples:` (`count:` and `{uniform: [LO, HI]}`, `{integers: [LO, HI]}`, "
         "`{choice: [...]}` or, for a patrol's leak, `free_floor`) over the parameters of its "
         "`kind`, one table each below. `layout` and `robot` are found beside the study file "
         "first, then among the shipped files. From `factory_sim/study/spec.py`:\n\n"
         + _study_example(),
         (("header", spec.StudyHeader),
          *((f"`kind: {kind}` parameters", PARAMS.get(kind)) for kind in PARAMS.names()))),
)


def render(page: Page) -> str:
    """The page's Markdown text."""
    out = [f"# {page.title}", "",
           "Generated from the config dataclasses by `python -m factory_sim.yaml_reference`; "
           "do not edit by hand.", "", page.intro, ""]
    for label, cls in page.tables:
        for path, section in _sections(cls):
            where = label if not path else f"`{path}`"
            out += [f"## {where} ({section.__name__})", ""]
            if section.__doc__ and not section.__doc__.startswith(f"{section.__name__}("):
                out += [_paragraph(section.__doc__), ""]
            out += _table(section, path)
    return "\n".join(out).rstrip() + "\n"


def _sections(cls: type, path: str = "") -> list[tuple[str, type]]:
    """`cls` and every dataclass nested in it, with the dotted key path that leads there
    (`[]` for an item of a list), depth first."""
    found = [(path, cls)]
    for f in dataclasses.fields(cls):
        inner, suffix = _nested(get_type_hints(cls)[f.name])
        if inner is not None:
            found += _sections(inner, (f"{path}.{f.name}" if path else f.name) + suffix)
    return found


def _nested(tp: Any) -> tuple[type | None, str]:
    """The dataclass inside an annotation (alone, optional or as list items), and the path
    suffix that reaches it."""
    origin, args = get_origin(tp), get_args(tp)
    if origin in (Union, types.UnionType):
        return _nested(next(a for a in args if a is not type(None)))
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        inner, suffix = _nested(args[0])
        return inner, "[]" + suffix
    return (tp, "") if dataclasses.is_dataclass(tp) else (None, "")


def _table(cls: type, path: str) -> list[str]:
    rows = ["| key | type | unit | default | bounds |", "| --- | --- | --- | --- | --- |"]
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        key = f"{path}.{f.name}" if path else f.name
        bounds = "; ".join(b for b in (describe_bounds(f.metadata), _length(f.metadata)) if b)
        rows.append(f"| `{f.name}` | {_type(hints[f.name], key)} | {f.metadata.get('unit', '')} "
                    f"| {_default(f)} | {bounds} |")
    return [*rows, ""]


def _type(tp: Any, key: str) -> str:
    origin, args = get_origin(tp), get_args(tp)
    if origin in (Union, types.UnionType):
        return f"{_type(next(a for a in args if a is not type(None)), key)}, or null"
    if origin is Literal:
        return "one of " + ", ".join(f"`{a}`" for a in args)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        return f"list of {_type(args[0], key + '[]')}"
    if origin is tuple:
        return "[" + ", ".join(_type(a, key) for a in args) + "]"
    if origin is dict:
        return f"mapping of names to {_type(args[1], key)}"
    if dataclasses.is_dataclass(tp):
        return f"mapping (`{key}`)"
    name = key.rsplit(".", 1)[-1]
    if tp is str and name in NAMED:
        return f"name of a {NAMED[name].kind}"
    return _SCALARS[tp]


def _length(meta) -> str:
    if "len" in meta:
        return f"exactly {meta['len']} items"
    if "max_len" in meta:
        return f"at most {meta['max_len']} = {getattr(limits, meta['max_len']):,} items"
    return ""


def _default(f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return "required"
    if dataclasses.is_dataclass(value):
        return "its keys' defaults"
    return f"`{_yaml(value)}`"


def _yaml(value: Any) -> str:
    """A default as it would be written in the file."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_yaml(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _paragraph(doc: str) -> str:
    """A docstring as Markdown: its paragraphs, each on one line."""
    text = re.sub(r"(?<=\w-)\n\s*", "", inspect.cleandoc(doc))   # a word broken at a hyphen
    return "\n\n".join(" ".join(p.split()) for p in text.split("\n\n"))


def pages() -> dict[str, str]:
    """Every page by file name (`layout.md`, ...), and the index (`README.md`)."""
    texts = {f"{p.name}.md": render(p) for p in PAGES}
    index = ["# YAML reference", "",
             "Every key of every kind of file, with its unit, default and bounds, generated "
             "from the config dataclasses by `python -m factory_sim.yaml_reference`. A value "
             "out of bounds is refused with one line naming the file, line, key and bound; so "
             "are the rules that tie keys together (a box's `min` below its `max`, a "
             "controller's `goal_tolerance_m` below its `slow_down_m`, ...).", ""]
    index += [f"- [{p.title}]({p.name}.md)" for p in PAGES]
    texts["README.md"] = "\n".join(index) + "\n"
    return texts


def stale(folder: Path = DOCS) -> list[str]:
    """The pages in `folder` that differ from what `pages()` makes now, or are missing."""
    return [name for name, text in pages().items()
            if not (folder / name).is_file() or (folder / name).read_text() != text]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DOCS, help=f"folder (default {DOCS})")
    ap.add_argument("--check", action="store_true",
                    help="write nothing; exit 1 naming the pages that differ")
    args = ap.parse_args(argv)
    if args.check:
        old = stale(args.out)
        for name in old:
            print(f"{args.out / name}: stale (python -m factory_sim.yaml_reference)",
                  file=sys.stderr)
        return 1 if old else 0
    args.out.mkdir(parents=True, exist_ok=True)
    for name, text in pages().items():
        (args.out / name).write_text(text)
    print(f"wrote {len(PAGES) + 1} pages to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
