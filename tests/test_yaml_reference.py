"""The generated YAML reference: committed pages match the dataclasses, and say what the loader
enforces."""

import dataclasses
import math
from pathlib import Path

import pytest

from factory_sim.config.build import bound_problem, describe_bounds
from factory_sim.yaml_reference import PAGES, _sections, main, pages, stale

COMMITTED = Path(__file__).resolve().parents[1] / "docs" / "reference"


def test_the_committed_pages_are_what_the_generator_writes_now():
    assert stale(COMMITTED) == [], "run: python -m factory_sim.yaml_reference"


def test_check_names_a_stale_page_and_fails(tmp_path, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    assert main(["--out", str(tmp_path), "--check"]) == 0
    (tmp_path / "agv.md").write_text("edited by hand\n")
    assert main(["--out", str(tmp_path), "--check"]) == 1
    err = capsys.readouterr().err
    assert "agv.md: stale" in err and err.count("\n") == 1


SECTIONS = [(page.name, path, cls) for page in PAGES for _, root in page.tables
            for path, cls in _sections(root)]


@pytest.mark.parametrize(("page", "path", "cls"), SECTIONS,
                         ids=[f"{p}:{path or cls.__name__}" for p, path, cls in SECTIONS])
def test_every_key_has_a_row_with_its_bounds(page, path, cls):
    text = pages()[f"{page}.md"]
    rows = {line.split("|")[1].strip(" `"): line for line in
            text.split(f"({cls.__name__})\n", 1)[1].split("\n## ", 1)[0].splitlines()
            if line.startswith("| `")}
    fields = [f for f in dataclasses.fields(cls) if f.init]
    assert list(rows) == [f.name for f in fields]
    for f in fields:
        assert describe_bounds(f.metadata) in rows[f.name]
        assert ("required" in rows[f.name]) == (f.default is dataclasses.MISSING
                                               and f.default_factory is dataclasses.MISSING)


BOUNDED = [(cls.__name__, f) for _, _, cls in SECTIONS for f in dataclasses.fields(cls)
           if {"min", "gt", "max"} & set(f.metadata)]


@pytest.mark.parametrize(("owner", "f"), BOUNDED, ids=[f"{o}.{f.name}" for o, f in BOUNDED])
def test_a_page_states_the_bound_the_loader_refuses_with(owner, f):
    """Just past each declared bound the loader's message names a bound the page lists."""
    stated = describe_bounds(f.metadata)
    for key, step in (("min", -1), ("gt", 0), ("max", 1)):
        if key not in f.metadata:
            continue
        edge = float(f.metadata[key])
        value = edge if step == 0 else edge + step * max(1.0, abs(edge))
        problem = bound_problem(value, f.metadata)
        assert problem is not None and math.isfinite(value)
        bound = problem.split("must be ", 1)[1].split(", got", 1)[0].split(" (", 1)[0]
        assert bound in stated
