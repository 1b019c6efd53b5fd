"""What a user sees: figures, ParaView files that read back, CSV tables."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import ufl
from conftest import ROOT
from dolfinx import fem, io
from mpi4py import MPI

from fenics_membrane import Scene, branch, save_json, solve
from fenics_membrane.api import save_csv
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
