"""ParaView output (fenics_membrane/io/paraview.py): the surface of revolution's fields and its
outward orientation, and XDMF files that read back with the shape's area and length."""

import math

import numpy as np
import ufl
from dolfinx import fem, io
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.io.paraview import surface_mesh, write_profile, write_surface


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
