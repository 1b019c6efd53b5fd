"""Adaptive profile meshes (fenics_membrane/studies/adapt.py): against fine uniform solves, the
estimator's reliability, the budget, the CLI's --adapt, and on two ranks the same meshes and
answer as alone on one (adapt decides from gathered profiles).

The long measurements (the uniform meshes each shape needs) are benchmarks/accuracy/adapt.py.
"""

import json
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, assert_collective
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver, branch, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.adapt import adapt, relative_error


TOL = 1e-8


def true_error(res, ref, scene):
    return relative_error(res, {q: abs(getattr(res, q) - getattr(ref, q)) for q in ("p0", "p_ext")},
                          scene)


def shot_chain(q):
    """A bead chain at w = 4, Vhat = 0.48 from fenics_membrane/references/scan.py's scan, shot from its pole
    values q = (kappa(0), p0, p_ext)."""
    import scipy.optimize as so
    from fenics_membrane.references.scan import HalfShooting
    sh = HalfShooting(0.48, w=4.0, rtol=1e-10)
    q = so.root(sh.residual, q, method="hybr", options={"xtol": 1e-12, "maxfev": 60}).x
    prof, L = sh.profile(q, n=1001)
    return guesses.from_profile(prof, L, q[1], q[2], 4.0)


# (pole values, necks, reference: uniform P4 cells, which benchmarks/accuracy/adapt.py measured
# 3e-14 and 8e-13 from P5/8192)
CHAINS = {"four necks": ((-11.6691, 45.958917, -205.30399), 4, 512),
          "seven necks": ((25.1776, 343.766807, -1443.25369), 7, 1024)}


@pytest.mark.heavy
@pytest.mark.parametrize("name", CHAINS)
def test_adapted_chain_meets_the_tolerance(name):
    """Bead chains (four necks, the narrowest r = 0.089 R; seven, 0.028 R): adapted from 64
    P4 cells within 512, p0 and p_ext agree with a fine uniform P4 solve to TOL, and the
    estimate is within a factor 3 of the true error (measured: 0.96, 0.99)."""
    q, necks, fine = CHAINS[name]
    chain = shot_chain(q)
    scene = Scene(reduced_volume=0.48, w=4.0, cells=64, degree=4)
    res = adapt(scene, chain, tol=TOL, max_cells=512)
    ref = solve(scene.with_(cells=fine), chain)
    assert res.converged and ref.converged and res.error_estimate["adapt"]["converged"]
    assert len(res.necks) == necks and res.cells <= 512
    true = true_error(res, ref, scene)
    est = res.error_estimate["adapt"]["estimate"]
    assert true <= TOL
    assert true / 3 <= est <= 3 * true
    # the uniform mesh of as many cells misses the tolerance (benchmarks/accuracy/adapt.py: uniform
    # P4 needs 98 and 374 cells)
    uniform = true_error(solve(scene.with_(cells=res.cells), chain), ref, scene)
    print(f"{name}: adapted {res.cells} cells, error {true:.1e}; uniform {res.cells}: "
          f"{uniform:.1e}")
    assert uniform > TOL


@pytest.mark.heavy
def test_adapted_thin_layers_of_the_w128_disc():
    """Fig. 4's disc at w = 128 (boundary layers at the rim): from 16 P4 cells the adapted
    mesh reaches TOL against uniform P4/256 (1e-13 from P5/512) with fewer cells than the
    uniform mesh needs (32 cells: 2.4e-7; 64: 3.6e-9)."""
    rest = branch(Scene(cells=64, degree=4), "reduced_volume", 0.95, 0.51, 0.04, guess="oblate")
    spin = branch(Scene(reduced_volume=0.51, cells=64, degree=4), "w", 0, 128, 4,
                  guess=rest.points[-1])
    assert spin.completed and abs(spin.points[-1].p0 + 16775.160) < 0.01
    scene = Scene(reduced_volume=0.51, w=128.0, cells=16, degree=4)
    res = adapt(scene, spin.points[-1], tol=TOL, max_cells=512)
    ref = solve(scene.with_(cells=256), spin.points[-1])
    assert res.converged and ref.converged
    true = true_error(res, ref, scene)
    assert true <= TOL and res.error_estimate["adapt"]["estimate"] >= true / 3
    assert res.cells < 32
    assert true_error(solve(scene.with_(cells=32), spin.points[-1]), ref, scene) > TOL


@pytest.mark.heavy
def test_budget_spent_is_not_converged():
    """A tolerance the budget cannot reach: NOT CONVERGED, said why, cells within budget."""
    scene = Scene(reduced_volume=0.75, cells=8, degree=4)
    res = adapt(scene, "oblate", tol=1e-14, max_cells=16)
    assert not res.converged and res.reason.startswith("ADAPT_FAILED")
    assert res.cells <= 16 and not res.error_estimate["adapt"]["converged"]
    assert res.error_estimate["adapt"]["estimate"] > 1e-14
    assert "adaptation stopped at the budget of 16 cells" in res.notes[0]


@pytest.mark.heavy
def test_vertices_replace_the_uniform_mesh():
    """ShapeSolver(vertices=...) at the uniform positions is the uniform mesh; bad vertices
    are refused."""
    scene = Scene(reduced_volume=0.75, cells=16, degree=3)
    same = solve(scene, solver=ShapeSolver(scene, vertices=np.linspace(0, 1, 17)))
    assert abs(same.p0 - solve(scene).p0) < 1e-12
    for bad in (np.linspace(0, 1, 16), np.linspace(0, 1, 17)[::-1], np.linspace(0, 0.9, 17)):
        with pytest.raises(ValueError):
            ShapeSolver(scene, vertices=bad)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                          capture_output=True, text=True)


@pytest.mark.heavy
def test_adapt_on_the_command_line(tmp_path):
    out = tmp_path / "a.json"
    p = _cli("solve", "--reduced-volume", "0.75", "--degree", "4", "--cells", "8",
             "--adapt", "1e-10", "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    rec = d["error_estimate"]["adapt"]
    assert d["converged"] and rec["converged"] and d["cells"] == rec["cells"] > 8
    assert rec["estimate"] <= 1e-10 and rec["steps"][0]["cells"] == 8
    assert len(d["profile"]["s"]) == 4 * d["cells"] + 1
    p = _cli("solve", "--reduced-volume", "0.75", "--adapt", "1e-8", "--check")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--adapt" in p.stderr
    # branch --adapt: every point on its own adapted mesh
    out = tmp_path / "b.json"
    p = _cli("branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", "--degree", "4",
             "--cells", "8", "--adapt", "1e-10", "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["completed"] and len(d["points"]) == 2
    for pt in d["points"]:
        assert pt["error_estimate"]["adapt"]["converged"] and pt["cells"] > 8
        assert pt["error_estimate"]["adapt"]["estimate"] <= 1e-10


def _agrees_with_a_fine_uniform_solve(d, scene):
    """d: a result's JSON; its p0 and p_ext against P4 on 192 uniform cells started from
    it, to 3 x TOL relative (the estimate is held below TOL)."""
    from fenics_membrane.io.results import Result
    res = Result.from_dict(d)
    ref = solve(scene.with_(cells=192, degree=4), res)
    assert ref.converged
    return d["error_estimate"]["adapt"]["converged"] and true_error(res, ref, scene) <= 3 * TOL


@pytest.mark.heavy
def test_discover_and_diagram_adapt(tmp_path):
    """discover --adapt and diagram --adapt: every solution (every diagram point) on its
    own adapted mesh, and each equal to a fine uniform solve to the tolerance."""
    out = tmp_path / "d.json"
    p = _cli("discover", "--w", "4", "--reduced-volume", "0.85", "--degree", "4", "--cells",
             "8", "--max-solutions", "3", "--adapt", str(TOL), "--json", str(out))
    assert p.returncode == 0, p.stderr
    sols = json.loads(out.read_text())["solutions"]
    assert len(sols) >= 2
    scene = Scene(w=4.0, reduced_volume=0.85)
    assert all(_agrees_with_a_fine_uniform_solve(d, scene) for d in sols)
    assert len({round(d["p0"], 5) for d in sols}) == len(sols)  # distinct after adapting
    out = tmp_path / "g.json"
    p = _cli("diagram", "--from", "0.8", "--to", "0.75", "--step", "0.05", "--degree", "4",
             "--cells", "8", "--max-branches", "2", "--adapt", str(TOL), "--json", str(out))
    assert p.returncode == 0, p.stderr
    branches = json.loads(out.read_text())["branches"]
    pts = [q for b in branches for q in b["points"]]
    assert pts and all(_agrees_with_a_fine_uniform_solve(q, Scene(
        reduced_volume=q["reduced_volume"])) for q in pts)
    p = _cli("diagram", "--from", "0.8", "--to", "0.75", "--step", "0.05", "--adapt", "1e-8",
             "--stability")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--adapt" in p.stderr


@pytest.mark.mpi
def test_adapt_on_two_ranks_equals_one():
    scene = Scene(reduced_volume=0.75, w=2.0, cells=8, degree=4)
    both = adapt(scene, "oblate", tol=1e-10, comm=MPI.COMM_WORLD)
    alone = adapt(scene, "oblate", tol=1e-10, comm=MPI.COMM_SELF)
    steps = lambda r: [s["cells"] for s in r.error_estimate["adapt"]["steps"]]  # noqa: E731
    assert_collective(both.converged and alone.converged and both.ranks == 2)
    assert_collective(steps(both) == steps(alone) and both.cells == alone.cells)
    assert_collective(abs(both.p0 - alone.p0) < 1e-10 * abs(alone.p0)
                      and abs(both.p_ext - alone.p_ext) < 1e-10 * abs(alone.p_ext))
