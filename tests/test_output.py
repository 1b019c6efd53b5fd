"""What a user sees: figures, ParaView files that read back, CSV tables."""

import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import ufl
from conftest import ROOT
from dolfinx import fem, io
from mpi4py import MPI

from fenics_membrane import Scene, branch, save_json, solve
from fenics_membrane.api import save_csv
from fenics_membrane.scene import InputError
from fenics_membrane.paraview import surface_mesh, write_profile, write_surface


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_surface_fields_on_the_sphere():
    res = solve(Scene(reduced_volume=1.0, cells=32, area=4 * math.pi * 4))  # R = 2
    x, cells, fields = surface_mesh(res, n_theta=24)
    assert np.allclose(np.linalg.norm(x, axis=1), 2.0, atol=1e-9)
    assert np.allclose(fields["kappa"], 1.0, atol=1e-9)
    assert np.allclose(fields["K"], 0.25, atol=1e-4)
    assert np.allclose(fields["velocity"], 0.0)
    # every triangle is counter-clockwise seen from outside (normals point out)
    a, b, c = x[cells[:, 0]], x[cells[:, 1]], x[cells[:, 2]]
    normal = np.cross(b - a, c - a)
    assert (np.einsum("ij,ij->i", normal, (a + b + c) / 3) > 0).all()


def test_paraview_files_read_back(tmp_path):
    res = solve(Scene(reduced_volume=0.7, w=2.0, cells=64))
    files = write_surface(res, str(tmp_path / "s"), n_theta=96, comm=MPI.COMM_SELF)
    files += write_profile(res, str(tmp_path / "p"), comm=MPI.COMM_SELF)
    assert str(tmp_path / "s.xdmf") in files and str(tmp_path / "p.xdmf") in files
    with io.XDMFFile(MPI.COMM_SELF, str(tmp_path / "s.xdmf"), "r") as f:
        msh = f.read_mesh(name="mesh")
    area = fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=msh)))
    assert abs(area - res.area) < 1e-3 * res.area  # the triangulation of the surface
    with io.XDMFFile(MPI.COMM_SELF, str(tmp_path / "p.xdmf"), "r") as f:
        line = f.read_mesh(name="mesh")
    length = fem.assemble_scalar(fem.form(1.0 * ufl.dx(domain=line)))
    assert abs(length - res.length) < 1e-4 * res.length
    xdmf = (tmp_path / "s.xdmf").read_text()
    assert all(f'Name="{k}"' in xdmf for k in ("kappa", "K", "velocity"))


def test_plot_export_and_csv_from_the_cli(tmp_path):
    br = branch(Scene(cells=48), "reduced_volume", 0.95, 0.75, 0.1, guess="oblate")
    save_json(br, str(tmp_path / "b.json"), comm=MPI.COMM_SELF)
    p = _cli("plot", str(tmp_path / "b.json"))
    assert p.returncode == 0, p.stderr
    for kind in ("profiles", "surface", "branch"):
        for ext in ("png", "pdf"):
            assert (tmp_path / f"b_{kind}.{ext}").stat().st_size > 5000
    p = _cli("export", str(tmp_path / "b.json"), "--out", str(tmp_path / "e"))
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(tmp_path / "e.csv")))
    assert len(rows) == len(br.points) == 3
    assert float(rows[-1]["p0"]) == br.points[-1].p0 and rows[-1]["converged"] == "True"
    assert (tmp_path / "e_surface.xdmf").exists() and (tmp_path / "e_profile.xdmf").exists()
    assert _cli("plot", str(tmp_path / "missing.json")).returncode == 2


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


# -- the result files' schema (fenics_membrane/results.py) ---------------------------------

DATA = os.path.join(os.path.dirname(__file__), "data")


def test_files_of_the_first_format_load_and_are_written_back_with_a_schema(tmp_path):
    """tests/data/v1_*.json were written by the version before the schema (commit b25b8f7):
    they load with their values, and save writes them as schema 2, which loads the same."""
    from fenics_membrane.results import SCHEMA, Branch, Result, load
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
    from fenics_membrane.results import SCHEMA, Result, load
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
