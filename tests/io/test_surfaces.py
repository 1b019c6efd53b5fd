"""The closed surface of revolution for 3D tools (fenics_membrane/io/surfaces.py): STL and PLY
that read back as a closed, outward surface of the shape's area and volume, with an error of
second order in n_theta; a Surface Evolver datafile whose area, volume and bending energy
Evolver computes as ours to the triangulation's error, also after a few of its own steps at
fixed area and volume; and export --format on the command line.

The triangulation's error at P4/16 (65 profile nodes) and Vhat = 0.9, n_theta = 64: area
-1.6e-3 (the chords of the profile -5e-4, the angles -1.1e-3), volume -2.7e-3, Evolver's
star_perp_sq_mean_curvature energy +1.0e-3 (+2.0e-3 after `g 5`); on the sphere +1.1e-3.
"""

import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.io import results, surfaces
from conftest import one_error_line, run_cli

EVOLVER = "/usr/bin/evolver"
COMM = MPI.COMM_SELF


@pytest.fixture(scope="module")
def oblate():
    res = solve(Scene(reduced_volume=0.9, cells=16, degree=4), comm=COMM)
    assert res.converged
    return res


def area_and_volume(x, cells):
    a, b, c = x[cells[:, 0]], x[cells[:, 1]], x[cells[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    return area, np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6


def assert_closed_and_oriented(cells):
    """Every edge in two triangles, once each way (a closed, consistently oriented manifold)."""
    half = np.concatenate([cells[:, [0, 1]], cells[:, [1, 2]], cells[:, [2, 0]]])
    _, count = np.unique(np.sort(half, axis=1), axis=0, return_counts=True)
    assert (count == 2).all()
    assert len(np.unique(half, axis=0)) == len(half)


@pytest.mark.parametrize("fmt", ["stl", "ply"])
def test_meshio_files_are_the_closed_surface(tmp_path, oblate, fmt):
    meshio = pytest.importorskip("meshio", reason="python3-meshio is not installed")
    path = str(tmp_path / f"s.{fmt}")
    assert surfaces.WRITERS[fmt](oblate, path, 64, COMM) == [path]
    back = meshio.read(path)
    x, cells = back.points, back.cells_dict["triangle"]
    assert len(x) == 63 * 64 + 2  # the rings and one vertex per pole: no seam duplicates
    assert_closed_and_oriented(cells)
    area, volume = area_and_volume(x, cells)
    assert abs(area / oblate.area - 1) < 2e-3
    assert abs(volume / oblate.volume - 1) < 3e-3  # positive: the normals point out


def test_area_error_is_second_order_in_n_theta(oblate):
    """Against the area of the profile's chords swept round (the limit of n_theta -> inf),
    the error falls fourfold per doubling of n_theta."""
    r, z = (np.asarray(oblate.profile[k]) for k in ("r", "z"))
    swept = (math.pi * (r[1:] + r[:-1]) * np.hypot(np.diff(r), np.diff(z))).sum()
    assert abs(swept / oblate.area - 1) < 1e-3
    errors = [swept - area_and_volume(*surfaces.closed_surface(oblate, n)[:2])[0]
              for n in (16, 32, 64)]
    for coarse, fine in zip(errors, errors[1:]):
        assert 3.8 < coarse / fine < 4.2


REPORT = 'printf "AREA %.15g VOLUME %.15g ENERGY %.15g\\n", total_area, body[1].volume, total_energy\n'


def evolver(path, steps=0):
    """Evolver's (area, volume, energy) of the datafile as loaded, and after `g steps`."""
    if not os.path.exists(EVOLVER):
        pytest.skip(f"{EVOLVER} is not installed (Debian: evolver-nox)")
    commands = REPORT + (f"g {steps}\n" + REPORT if steps else "") + "q\nq\n"
    out = subprocess.run([EVOLVER, "-x", path], input=commands, capture_output=True,
                         text=True, timeout=120)
    rows = re.findall(r"^AREA (\S+) VOLUME (\S+) ENERGY (\S+)$", out.stdout, re.M)
    assert out.returncode == 0 and rows, out.stdout[-2000:] + out.stderr
    return [tuple(map(float, row)) for row in rows]


def relative(a, b):
    return abs(a / b - 1)


def test_evolver_loads_the_shape_with_our_area_volume_and_energy(tmp_path, oblate):
    path = str(tmp_path / "s.fe")
    surfaces.write_evolver(oblate, path, 64, COMM)
    text = open(path).read()
    assert f"volume {float(oblate.volume)!r}" in text and "p0 = " in text and "Vhat = " in text
    (area, volume, energy), relaxed = evolver(path, steps=5)
    assert relative(area, oblate.area) < 2e-3
    assert relative(volume, oblate.volume) < 3e-3
    assert relative(energy, oblate.bending_energy) < 2e-3
    # five gradient steps with the area and the volume fixed: those are held, and the
    # energy stays within the triangulation's error of ours
    assert relative(relaxed[0], oblate.area) < 1e-10
    assert relative(relaxed[1], oblate.volume) < 1e-10
    assert relative(relaxed[2], oblate.bending_energy) < 3e-3


def test_evolver_bending_energy_of_the_sphere(tmp_path):
    """H = c_kappa/2 int kappa^2 dA = 8 pi c_kappa (kappa = 2/R): Evolver's energy falls
    toward it at second order, also with a spontaneous curvature (h_zero = c0/2)."""
    for c_kappa, c0 in ((2.0, 0.0), (1.0, 1.0)):
        res = solve(Scene(reduced_volume=1.0, cells=16, degree=4, c_kappa=c_kappa, c0=c0), comm=COMM)
        exact = c_kappa / 2 * (2 - c0) ** 2 * 4 * math.pi  # R = 1
        assert relative(res.bending_energy, exact) < 1e-12
        errors = []
        for n in (32, 64):
            surfaces.write_evolver(res, str(tmp_path / "s.fe"), n, COMM)
            errors.append(relative(evolver(str(tmp_path / "s.fe"))[0][2], exact))
        assert errors[1] < 4e-3 and 3 < errors[0] / errors[1] < 5


def test_evolver_rotation_energy(tmp_path):
    """w > 0: the rotation's -(rho w^2 / 2) int r^2 dA is an energy of the file, so
    Evolver's energy is the effective energy F = H - (w^2/2) I."""
    res = solve(Scene(reduced_volume=0.9, w=1.0, rho=1.5, cells=16, degree=4), comm=COMM)
    assert res.converged and res.effective_energy < res.bending_energy
    surfaces.write_evolver(res, str(tmp_path / "s.fe"), 64, COMM)
    assert relative(evolver(str(tmp_path / "s.fe"))[0][2], res.effective_energy) < 3e-3


def test_export_format_on_the_command_line(tmp_path, capsys, oblate, monkeypatch):
    saved = str(tmp_path / "s.json")
    results.save_json(oblate, saved, COMM)
    stem = str(tmp_path / "out" / "shape")
    os.mkdir(tmp_path / "out")
    code, out, err = run_cli(capsys, "export", saved, "--format", "fe", "--out", stem)
    assert code == 0, err
    assert out.split() == ["wrote", f"{stem}.fe"] and os.listdir(tmp_path / "out") == ["shape.fe"]
    if os.path.exists(EVOLVER):
        assert relative(evolver(f"{stem}.fe")[0][1], oblate.volume) < 3e-3
    code, out, err = run_cli(capsys, "export", saved, "--format", "obj")
    one_error_line(code, err, "--format", "obj")
    code, out, err = run_cli(capsys, "export", saved, "--format", "fe", "--n-theta", "99")
    one_error_line(code, err, "--n-theta", "98")
    monkeypatch.setitem(sys.modules, "meshio", None)  # as if python3-meshio were missing
    code, out, err = run_cli(capsys, "export", saved, "--format", "stl", "--out", stem)
    one_error_line(code, err, "python3-meshio")
    assert not os.path.exists(f"{stem}.stl")
