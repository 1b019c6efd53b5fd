"""Stability attached to results (fenics_membrane/studies/spectra.py): the sphere is skipped as
the sphere, the pure fluid refused, the eigenvalues scale with c_kappa, a given pressure's
result says which constraint the second variation binds, and a mesh too small for the
constraints gives no stability and a note; on 2 MPI ranks the same as serial (every assert
there is collective).

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import subprocess
import sys

import pytest
from conftest import ROOT, assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.studies.spectra import attach


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_stability_at_the_sphere_is_not_a_failed_solve():
    """solve --reduced-volume 1 --stability: the sphere (Vhat of the discrete sphere
    0.999996 on 16 cells) is skipped as the sphere, not re-solved until DIVERGED_MAX_IT
    and reported as a solve that did not converge."""
    from fenics_membrane import Scene, solve
    from fenics_membrane.studies.spectra import attach
    res = solve(Scene(reduced_volume=1.0, cells=16, degree=2))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1"
    attach(res, modes=1)
    assert res.stability is None
    text = " ".join(res.notes)
    assert "did not converge" not in text, text
    assert "stability" in text and "sphere" in text, text


def test_stability_of_the_pure_fluid_is_refused():
    """c_kappa = 0 (the pure fluid): without bending the discrete second variation has a
    spurious mesh-dependent eigenvalue (m = 0 at Vhat = 0.75, w = 1: 6.0, 2.6, 0.85, -0.19
    on P2 with 16, 64, 256, 1024 cells; -2.4 on P1/128), so the index depends on the mesh.
    --stability refuses it as bad input, before any solve; the API leaves it None, with a
    note."""
    p = run("solve", "--reduced-volume", "0.75", "--c-kappa", "0", "--w", "1", "--cells", "16",
            "--stability")
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "--stability" in p.stderr and "c-kappa" in p.stderr and not p.stdout, p.stderr
    from fenics_membrane import Scene, solve
    from fenics_membrane.studies.spectra import attach
    res = solve(Scene(reduced_volume=0.75, c_kappa=0.0, w=1.0, cells=16))
    assert res.converged
    attach(res, modes=0)
    assert res.stability is None and any("c_kappa = 0" in n for n in res.notes), res.notes


def test_stability_scales_with_c_kappa():
    """The shape at (c_kappa, w) = (4, 2) is that of (1, 1), with p0 and p_ext times 4; so
    is its second variation: eigenvalues times 4, the same indices. (p0 and p_ext in the
    scene's units with c_kappa at the unit scale, 1, would give at c_kappa = 4 the oblate's
    m = 0 eigenvalue -111 for 4 x 62.6, index 1 for 0.)"""
    from fenics_membrane import Scene, solve
    from fenics_membrane.studies.spectra import attach
    out = []
    for ck, w in ((1.0, 1.0), (4.0, 2.0)):
        res = solve(Scene(reduced_volume=0.75, c_kappa=ck, w=w, cells=16))
        assert res.converged
        out.append(attach(res, modes=2).stability)
    a, b = out
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            assert b[fixed][m]["index"] == a[fixed][m]["index"], (fixed, m)
            for x, y in zip(a[fixed][m]["eigenvalues"], b[fixed][m]["eigenvalues"]):
                assert abs(y - 4 * x) < 1e-6 * abs(4 * x), (fixed, m, x, y)


def test_stability_under_a_given_pressure_says_its_constraint():
    """solve --p-ext P --stability: the second variation binds the volume (fixed A and V,
    as the stability contract has it), not the given pressure; the result says so rather
    than passing the fixed-volume index off as the pressure-controlled one."""
    from fenics_membrane import Scene, solve
    from fenics_membrane.studies.spectra import attach
    res = solve(Scene(reduced_volume=0.75, p_ext=-14.0, cells=16))
    assert res.converged and "p_ext" in res.fixed
    attach(res, modes=0)
    assert res.stability is not None
    assert any("fixed area and volume" in n and "p_ext" in n for n in res.notes), res.notes


def test_stability_on_a_mesh_too_small_for_its_constraints(tmp_path):
    """P1 on 3 cells: four nodes, and m = 0 has three constraints (A, V, the axial
    translation), m = 1 two (translation, tilt) on its two inner nodes; the shift-and-invert
    factorisation is singular. The result is saved, its stability None, and a note says
    why: no internal error with a PETSc stack (exit 1) and the converged solve's --json
    written."""
    import json
    out = tmp_path / "r.json"
    p = run("solve", "--reduced-volume", "0.75", "--cells", "3", "--degree", "1", "--stability",
            "--modes", "1", "--json", str(out))
    assert "internal error" not in p.stderr and "[0]" not in p.stderr, p.stderr
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["converged"] and d["stability"] is None
    assert any(n.startswith("stability: not computed") for n in d["notes"]), d["notes"]


@pytest.mark.mpi
def test_stability_at_c_kappa_4_on_two_ranks():
    """attach at c_kappa = 4, w = 2 on COMM_WORLD equals 4 x the c_kappa = 1, w = 1
    result computed alone on each rank; the sphere is skipped on every rank alike."""
    world = attach(solve(Scene(reduced_volume=0.75, c_kappa=4.0, w=2.0, cells=16),
                         comm=MPI.COMM_WORLD), modes=2, comm=MPI.COMM_WORLD).stability
    alone = attach(solve(Scene(reduced_volume=0.75, c_kappa=1.0, w=1.0, cells=16),
                         comm=MPI.COMM_SELF), modes=2, comm=MPI.COMM_SELF).stability
    ok = world is not None and alone is not None
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            a, b = alone[fixed][m], world[fixed][m]
            ok = ok and a["index"] == b["index"] and all(
                abs(y - 4 * x) < 1e-6 * abs(4 * x) for x, y in zip(a["eigenvalues"], b["eigenvalues"]))
    assert_collective(ok, msg=f"{world} against 4 x {alone}")
    sphere = attach(solve(Scene(reduced_volume=1.0, cells=16), comm=MPI.COMM_WORLD), modes=1,
                    comm=MPI.COMM_WORLD)
    assert_collective(sphere.converged and sphere.stability is None
                      and not any("did not converge" in n for n in sphere.notes), msg=sphere.notes)
