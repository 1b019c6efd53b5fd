"""Result files (fenics_membrane/io/results.py): JSON and CSV round trips, the schema and the
files of its first format, and results whose numbers are not finite or whose iterate has no
area."""

import csv
import json
import math
import os

import numpy as np
import pytest
from conftest import ROOT
from mpi4py import MPI

from fenics_membrane import Result, Scene, branch, solve
from fenics_membrane.io import output, results
from fenics_membrane.io.results import save_csv
from fenics_membrane.core import scene
from fenics_membrane.core.scene import InputError


def test_branch_csv_matches_json(tmp_path):
    br = branch(Scene(cells=32), "reduced_volume", 0.9, 0.8, 0.05, guess="prolate")
    save_csv(br, str(tmp_path / "b.csv"), comm=MPI.COMM_SELF)
    rows = list(csv.DictReader(open(tmp_path / "b.csv")))
    assert [float(r["reduced_volume"]) for r in rows] == list(br.values("reduced_volume"))
    assert json.loads(json.dumps(br.as_dict()))["points"][0]["p0"] == float(rows[0]["p0"])


def test_results_save_and_load(tmp_path):
    from fenics_membrane import Branch, Result
    res = solve(Scene(reduced_volume=0.8, cells=16))
    res.save(str(tmp_path / "r.json"), comm=MPI.COMM_SELF)
    back = Result.load(str(tmp_path / "r.json"))
    assert back == res
    br = branch(Scene(cells=16), "reduced_volume", 0.9, 0.85, 0.05)
    br.save(str(tmp_path / "b.json"), comm=MPI.COMM_SELF)
    assert Branch.load(str(tmp_path / "b.json")).as_dict() == br.as_dict()


DATA = os.path.join(ROOT, "tests", "data")


def test_files_of_the_first_format_load_and_are_written_back_with_a_schema(tmp_path):
    """tests/data/v1_*.json were written by the version before the schema (commit b25b8f7):
    they load with their values, and save writes them as schema 2, which loads the same."""
    from fenics_membrane.io.results import SCHEMA, Branch, Result, load
    res = Result.load(os.path.join(DATA, "v1_solve.json"))
    assert res.converged and abs(res.p0 - 5.805155207456999) == 0 and res.extra == {}
    br = Branch.load(os.path.join(DATA, "v1_branch.json"))
    assert br.completed and [round(p.reduced_volume, 9) for p in br.points] == [0.8, 0.78, 0.76]
    for obj, name in ((res, "r.json"), (br, "b.json")):
        obj.save(str(tmp_path / name), MPI.COMM_SELF)
        d = json.loads((tmp_path / name).read_text())
        assert d["schema"] == SCHEMA and d["kind"] == ("branch" if obj is br else "solve")
        assert load(str(tmp_path / name)).as_dict() == obj.as_dict()


def test_unknown_keys_are_kept_and_a_newer_schema_is_refused(tmp_path):
    from fenics_membrane.io.results import SCHEMA, Result, load
    d = json.loads(open(os.path.join(DATA, "v1_solve.json")).read())
    d["from_the_future"] = {"a": 1}
    (tmp_path / "x.json").write_text(json.dumps(d))
    res = Result.load(str(tmp_path / "x.json"))
    assert res.extra == {"from_the_future": {"a": 1}}
    res.save(str(tmp_path / "y.json"), MPI.COMM_SELF)
    assert json.loads((tmp_path / "y.json").read_text())["from_the_future"] == {"a": 1}
    d["schema"] = SCHEMA + 1
    (tmp_path / "z.json").write_text(json.dumps(d))
    with pytest.raises(InputError, match="newer"):
        load(str(tmp_path / "z.json"))


def test_non_finite_numbers_are_null_and_refused_as_a_start(tmp_path, good):
    res, _ = good
    bad = Result.from_dict(dict(res.as_dict(), converged=False, p0=math.nan,
                                reduced_volume=complex(0.1, 0.2)))
    bad.profile = dict(bad.profile, r=[math.inf] + bad.profile["r"][1:])
    path = tmp_path / "nan.json"
    results.save_json(bad, str(path), MPI.COMM_SELF)
    d = json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert d["p0"] is None and d["reduced_volume"] is None and d["profile"]["r"][0] is None
    back = Result.load(str(path))
    assert math.isnan(back.p0) and math.isnan(back.profile["r"][0])
    with pytest.raises(scene.InputError, match="non-finite"):
        results.load_start(str(path))


def test_a_negative_area_iterate_is_not_converged():
    from fenics_membrane.core.solver import ShapeSolver
    sc = Scene(reduced_volume=0.8, cells=16)
    solver = ShapeSolver(sc, MPI.COMM_SELF)
    solver.set_guess({"t": None, "L": math.pi, "psi": lambda t: math.pi * t,
                      "kappa": lambda t: 2 + 0 * t, "r": lambda t: -np.sin(math.pi * t)})
    res = results.result_of(solver, True, "CONVERGED_FNORM_ABS", 1, 0.0)
    assert not res.converged and math.isnan(res.reduced_volume)
    assert json.dumps(output.finite_or_none(res.as_dict()), allow_nan=False)
