"""The problem schema declared once: field metadata vs docs/problem-format.md, the grid limit,
the elastic model variants, the one Segment type, non-TOML files and the linear solvers."""
from __future__ import annotations

import dataclasses
import math
import os
import re
import sys
from pathlib import Path

import numpy as np
import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from jbopt import cycle as jcycle
from jbopt.elastic import compliance_for, load_compliance, save_compliance
from jbopt.grid import GRID_LIMITS, FilmGrid, parse_grid
from jbopt.problem import (
    ELASTICITY_VARIANTS,
    Bearing,
    ComplianceFile,
    Contact,
    Cycle,
    CycleSegment,
    Elasticity,
    Grid,
    GridRefine,
    GridRefineAxial,
    Lubricant,
    Misalignment,
    Problem,
    ProblemError,
    Rigid,
    Ring,
    Segment,
    Shaft,
    Solver,
    Supply,
    Surface,
    Surfaces,
    ThinLiner,
    Wear,
)
from jbopt.problem_io import load_problem, problem_from_dict, problem_to_toml, save_problem
from jbopt.schema import REQUIRED, file_fields, file_key, is_required
from jbopt.units import DIMENSIONS, parse_quantity

ROOT = Path(__file__).resolve().parents[2]
TESTRIG = ROOT / "problems" / "testrig.toml"
FORMAT_DOC = ROOT / "docs" / "problem-format.md"


# ----------------------------------------------------------------------------------------------
# the key tables of docs/problem-format.md against the fields
# ----------------------------------------------------------------------------------------------
def doc_tables() -> dict[str, list[dict[str, str]]]:
    """{### heading: rows as {column: cell}} of every table whose first column is ``key``."""
    out, heading, header = {}, None, None
    for line in FORMAT_DOC.read_text(encoding="utf-8").splitlines():
        if line.startswith("### "):
            heading, header = line[4:].strip(), None
        elif not line.startswith("|"):
            header = None
        elif header is None:
            header = [c.strip() for c in line.strip("|").split("|")]
        elif not line.startswith("|---") and header[0] == "key":
            cells = [c.strip() for c in line.strip("|").split("|")]
            out.setdefault(heading, []).append(dict(zip(header, cells)))
    return out


SECTIONS = {  # heading -> class, keys documented under another heading
    "`[bearing]`": (Bearing, {"supply"}),
    "`[[bearing.supply]]` (array of tables; zero or more)": (Supply, set()),
    "`[lubricant]`": (Lubricant, set()),
    "`[surfaces.shell]`, `[surfaces.shaft]`": (Surface, set()),
    "`[contact]` (Greenwood–Tripp)": (Contact, set()),
    "`[wear]` (optional)": (Wear, set()),
    "`[shaft]`": (Shaft, set()),
    "`[shaft.misalignment]` (optional): a tilted shaft": (Misalignment, set()),
    "`[cycle]`": (Cycle, {"segments"}),
    "`[[cycle.segments]]` (array of tables; optional): an explicit cycle": (Segment, set()),
    "`[grid]` (optional: without it the grid is automatic)": (Grid, set()),
    "`[grid.refine]` (optional): a graded grid in θ": (GridRefine, set()),
    "`[grid.refine_axial]` (optional): rows graded towards the edges": (GridRefineAxial, set()),
    "`[solver]` (optional)": (Solver, set()),
}
# what the "dimension" column says for a kind of value
DOC_WORDS = {"str": "string", "int": "integer", "temperature": "absolute temperature",
             "law": "table"}


def keys_of(row) -> list[str]:
    return re.findall(r"`([^`]+)`", row["key"])


def documented_default(f: dataclasses.Field, cell: str):
    """Check the "default" cell against the field (see the docs' conventions)."""
    if cell == "required":
        assert is_required(f), f"{f.name}: documented required, has a default"
        return
    assert not is_required(f), f"{f.name}: documented with a default ({cell}), is required"
    if cell.startswith("required") or cell in ("—", "inferred"):
        return  # required only in some cases, or one of several modes: no default value
    value = f.default
    token = re.match(r"`([^`]+)`", cell)
    if token is None:  # "none (...)", "all the grid resolves": left out
        assert value is None or value == (), (f.name, cell, value)
        return
    text = token.group(1)
    kind = f.metadata["dimension"]
    if kind == "bool":
        assert value is (text == "true"), (f.name, cell, value)
        return
    if text.startswith('"'):
        text = text.strip('"')
        expected = parse_quantity(text, kind) if kind in DIMENSIONS else text
    else:
        expected = float(text)
    assert value == expected, (f.name, cell, value)


def check_dimension(f: dataclasses.Field, row) -> None:
    cell = (row.get("dimension") or row.get("type") or row.get("value", "")).lower()
    if cell == "as above":
        return
    kind = f.metadata["dimension"]
    word = DOC_WORDS.get(kind, kind.replace("_", " "))
    assert word in cell, (f.name, kind, cell)


@pytest.mark.parametrize("heading", list(SECTIONS))
def test_doc_key_tables_match_the_fields(heading):
    cls, elsewhere = SECTIONS[heading]
    rows = doc_tables()[heading]
    fields = {file_key(f): f for f in file_fields(cls)}
    documented = set()
    for row in rows:
        for name in keys_of(row):
            documented.add(name)
            if cls is Segment and name == "acceleration":  # the file's constant acceleration
                continue
            assert name in fields, f"{heading}: documented key {name!r} is not a field"
            check_dimension(fields[name], row)
            documented_default(fields[name], row["default"])
    missing = set(fields) - documented - elsewhere
    assert not missing, f"{heading}: fields not documented: {sorted(missing)}"


def test_doc_elasticity_table_matches_the_variants():
    rows = doc_tables()["`[elasticity]` (optional)"]
    variants = {m: {file_key(f): f for f in file_fields(c)} for m, c in
                ELASTICITY_VARIANTS.items()}
    documented = set()
    for row in rows:
        names = keys_of(row)
        if names == ["model"]:
            assert set(re.findall(r'`"([^"]+)"`', row["accepted"])) == set(variants)
            assert Problem.__dataclass_fields__["elasticity"].default_factory().model == "rigid"
            assert row["default"] == '`"rigid"`'
            continue
        needs = set(re.findall(r"required for `([^`]+)`", row["default"]))
        for name in names:
            documented.add(name)
            owners = {m: v[name] for m, v in variants.items() if name in v}
            assert owners, f"elasticity.{name} is documented but no model has it"
            for m, f in owners.items():
                check_dimension(f, row)
                if m in needs:
                    assert is_required(f), (m, name)
                elif not is_required(f):
                    documented_default(f, re.sub(r"^required for `\w+` \(optional for `\w+`\)$",
                                                 "none", row["default"]))
    every = set().union(*variants.values())
    assert every <= documented, f"not documented: {sorted(every - documented)}"


def test_every_file_field_declares_dimension_and_doc():
    classes = [Problem, Bearing, Supply, Lubricant, Surfaces, Surface, Contact, Wear, Shaft,
               Cycle, Segment, Grid, GridRefine, GridRefineAxial, Solver,
               *ELASTICITY_VARIANTS.values()]
    for cls in classes:
        for f in file_fields(cls):
            kind = f.metadata.get("dimension")
            assert kind in DIMENSIONS or kind in ("str", "int", "bool", "table", "tables", "law"), \
                (cls.__name__, f.name, kind)
            assert f.metadata.get("doc", "").strip(), (cls.__name__, f.name)
    # the reader's table is the fields': every Bearing key, in declaration order
    assert [file_key(f) for f in file_fields(Bearing)] == [
        "diameter", "width", "radial_clearance", "supply"]
    assert [file_key(f) for f in file_fields(Segment)] == [
        "duration", "acceleration_start", "acceleration_end", "drive_torque", "phase"]
    assert Problem.__dataclass_fields__["name"].default is REQUIRED


# ----------------------------------------------------------------------------------------------
# one grid limit
# ----------------------------------------------------------------------------------------------
def test_one_grid_limit_for_problem_files_cli_and_docs():
    for name, (lo, hi) in GRID_LIMITS.items():
        assert Grid.__dataclass_fields__[name].metadata["limits"] == (lo, hi)
        for bad in (lo - 1, hi + 1):
            with pytest.raises(ProblemError, match=rf"\[{lo}, {hi}\]"):
                Grid(**{"circumferential": 64, "axial": 16, name: bad})
            text = f"{bad}x16" if name == "circumferential" else f"64x{bad}"
            with pytest.raises(ValueError, match=rf"grid.{name} = {bad}: .*\[{lo}, {hi}\]"):
                parse_grid(text)
        ok = (hi, 16) if name == "circumferential" else (64, hi)
        assert parse_grid(f"{ok[0]}x{ok[1]}") == ok and Grid(*ok) == Grid(*ok)
    fmt = FORMAT_DOC.read_text(encoding="utf-8")
    cli = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    for name, (lo, hi) in GRID_LIMITS.items():
        assert f"| `{name}` | integer | required (unless `auto`) | {lo} ... {hi} cells" in fmt
        assert f"({lo}..{hi})" in cli
    assert "4096" not in cli.split("`--grid NCxNA`: the film grid")[1].split("\n\n")[0]


# ----------------------------------------------------------------------------------------------
# elasticity: one dataclass per model
# ----------------------------------------------------------------------------------------------
def rig():
    return load_problem(TESTRIG)


def test_elasticity_constructor_returns_the_variant():
    assert Elasticity() == Rigid() and Elasticity().model == "rigid"
    e = Elasticity(model="thin_liner", liner_thickness=2e-3, liner_modulus=70e9,
                   liner_poisson=0.33)
    assert e == ThinLiner(2e-3, 70e9, 0.33) and isinstance(e, ThinLiner)
    ring = Elasticity("ring", shell_thickness=5e-3, shell_modulus=1e11, shell_poisson=0.3,
                      housing=None, file=None)  # None: left out (as an old Elasticity took it)
    assert (ring.housing, ring.plane, ring.axial) == ("rigid", "strain", "slice")
    with pytest.raises(ProblemError, match="not used by model = 'ring' .only by 'file'"):
        Elasticity("ring", shell_thickness=5e-3, shell_modulus=1e11, shell_poisson=0.3, file="x")
    with pytest.raises(ProblemError, match="elasticity.liner_poisson is missing: required"):
        Elasticity("thin_liner", liner_thickness=2e-3, liner_modulus=70e9)
    with pytest.raises(ProblemError, match='elasticity.model = "soft"'):
        Elasticity("soft")
    with pytest.raises(ProblemError, match=r"elasticity.shell_poisson = 0.5: .*\(-1, 0.5\)"):
        Ring(5e-3, 1e11, 0.5)
    with pytest.raises(ProblemError, match='elasticity = "ring": must be one of Rigid, ThinLiner'):
        Problem(**{**{f.name: getattr(rig(), f.name) for f in dataclasses.fields(Problem)},
                   "elasticity": "ring"})  # not a model object
    assert set(ELASTICITY_VARIANTS) == {"rigid", "thin_liner", "ring", "file"}


def test_compliance_file_is_read_once_per_unchanged_file_and_grid(tmp_path):
    p = rig().with_grid(16, 4)
    g = FilmGrid.from_problem(p)
    path = tmp_path / "c.npz"
    save_compliance(path, g.theta, g.y, np.eye(g.n_cells) * 1e-14)
    q = dataclasses.replace(p, elasticity=ComplianceFile(str(path)))  # checked (read) here
    first = q.elasticity.read(g)
    assert load_compliance(path, g) is first  # the model build shares the check's read
    assert compliance_for(q, g).n_modes == 0
    np.testing.assert_array_equal(compliance_for(q, g).local, np.full(g.n_cells, 1e-14))
    other = FilmGrid.from_problem(p, (32, 4))
    assert q.elasticity.read(other) is not first  # another grid: read again
    save_compliance(path, g.theta, g.y, np.eye(g.n_cells) * 2e-14)
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # the file changed
    assert q.elasticity.read(g) is not first
    assert q.elasticity.read(g).matrix()[0, 0] == 2e-14


# ----------------------------------------------------------------------------------------------
# one Segment type
# ----------------------------------------------------------------------------------------------
def test_profile_is_the_trapezoid_bit_for_bit():
    c = rig().cycle
    w = c.top_speed
    expected = (Segment(c.ramp_up, w / c.ramp_up, phase="start-up"),
                Segment(c.hold, 0.0, phase="start-up"),
                Segment(c.ramp_down, -w / c.ramp_down, phase="stopping"),
                Segment(c.rest, 0.0, phase="stopping"))
    assert c.profile() == expected == jcycle.problem_segments(c) == jcycle.trapezoidal_segments(c)
    assert [s.accel_start for s in c.profile()] == [w / 0.5, 0.0, -w / 0.5, 0.0]
    short = c.with_ramp(hold=0.0, rest=0.0)
    assert [s.duration for s in short.profile()] == [c.ramp_up, c.ramp_down]
    assert short.with_ramp() == short and short.top_speed == c.top_speed


def test_one_segment_type_in_cycle_problem_and_simulator(tmp_path):
    assert jcycle.Segment is Segment
    p = rig()
    segs = (Segment(0.1, 3000.0), Segment(0.2, -1500.0, phase="stopping"),
            Segment(0.3, drive_torque=-1.0, torque_driven=True, phase="stopping"))
    q = jcycle.with_segments(p, segs)
    assert q == p.with_segments(segs) and q.cycle == p.cycle.with_segments(segs)
    assert q.cycle.segments == segs and q.cycle.profile() == segs
    save_problem(q, tmp_path / "q.toml")
    assert load_problem(tmp_path / "q.toml").cycle.segments == segs
    assert problem_to_toml(q).count("\n[[cycle.segments]]\n") == 3  # as the docs write them
    written = tomllib.loads(problem_to_toml(q))["cycle"]["segments"]
    assert written[2] == {"duration": "0.3 s", "drive_torque": "-1.0 N*m", "phase": "stopping"}
    # the file-form constructor makes the same type
    s = CycleSegment(0.1, 3000.0)
    assert type(s) is Segment and s == segs[0] and isinstance(s, CycleSegment)
    assert CycleSegment(0.2, -1500.0).phase == "stopping"  # decelerates
    assert s.acceleration_start == s.accel_start == 3000.0
    # a mode mix the file cannot write is refused, naming the file key
    with pytest.raises(ProblemError) as info:
        p.with_segments([Segment(0.1, 5.0, drive_torque=1.0, torque_driven=True)])
    assert info.value.key == "cycle.segments[0].acceleration_start"
    with pytest.raises(ProblemError) as info:
        p.with_segments([Segment(0.1, 5.0, drive_torque=1.0)])
    assert info.value.key == "cycle.segments[0].drive_torque"
    with pytest.raises(ProblemError) as info:
        p.with_segments([Segment(0.1, math.nan)])
    assert info.value.key == "cycle.segments[0].acceleration_start"
    with pytest.raises(ValueError, match="Segment.duration"):
        Segment(0.0)
    with pytest.raises(ValueError, match="Segment.phase"):
        Segment(1.0, phase="stop")


# ----------------------------------------------------------------------------------------------
# a file that is not TOML; the solver keys
# ----------------------------------------------------------------------------------------------
def test_a_csv_file_is_one_clear_line(tmp_path):
    path = tmp_path / "timeseries.csv"
    path.write_text("t,speed_rpm,friction_torque\n0.0,0.0,1.5\n", encoding="utf-8")
    with pytest.raises(ProblemError) as info:
        load_problem(path)
    message = str(info.value)
    assert "\n" not in message and "is missing" not in message
    assert message.startswith(f"{path}: is not a problem file: not valid TOML (")
    assert "line 1" in message and "'t,speed_rpm,friction_torque'" in message
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(ProblemError, match="not UTF-8 text"):
        load_problem(tmp_path / "bin.toml")


def test_linear_solver_values():
    assert Solver().linear_solver == "csparse"
    assert Solver(linear_solver="qr").linear_solver == "qr"
    doc = tomllib.loads(TESTRIG.read_text(encoding="utf-8"))
    doc.setdefault("solver", {})["linear_solver"] = "mumps"
    with pytest.raises(ProblemError) as info:
        problem_from_dict(doc, "t.toml")
    assert str(info.value) == ('t.toml: solver.linear_solver = "mumps": must be "csparse" '
                               '(sparse LU), "qr" (sparse QR) or "klu" (IDAS with KLU for the '
                               'simulations)')
