"""The second variation at axisymmetric equilibria (fenics_membrane/algorithms/stability.py),
serially and on 2 ranks.

Signs: the project's Lagrangian is L = H - p0 A - p_ext V - (w^2/2) I_zz (the shape
equation is dL = 0 with the p0 of forms/__init__.py), so at the sphere of radius 1 the
mode-m eigenvalues are lambda_l = (l - 1)(l + 2)(l (l + 1) - p0), l >= max(m, 2):
(A Lagrangian written with + p0 A has the opposite sign of p0: its p0 in {0, 6, -3} are
ours in {0, -6, 3}, the values tested here.) On 2 ranks (the mesh split over the ranks, the
border rows on the last rank) the indices equal the serial ones and the eigenvalues agree to
1e-8 relative; every assert there is collective.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import math

import numpy as np
import pytest
from conftest import assert_collective
from mpi4py import MPI

from fenics_membrane import solve
from fenics_membrane.core.scene import Scene
from fenics_membrane.core.solver import ShapeSolver
from fenics_membrane.algorithms.stability import Stability, stability


def sphere(cells, degree, p0, comm=MPI.COMM_SELF):
    """A ShapeSolver holding the unit sphere (interpolated) with tension p0, p_ext = -2 p0."""
    s = ShapeSolver(Scene(reduced_volume=0.99, cells=cells, degree=degree), comm)
    s.set_guess({"psi": lambda t: math.pi * t, "kappa": lambda t: 2.0 + 0 * t,
                 "r": lambda t: np.sin(math.pi * t), "L": math.pi, "p0": p0, "p_ext": -2 * p0})
    return s


def sphere_errors(cells, p0, degree=4):
    st = Stability(sphere(cells, degree, p0))
    errors = {}
    for m in range(5):
        ls = np.arange(max(m, 2), 7)
        exact = (ls - 1) * (ls + 2) * (ls * (ls + 1) - p0)
        # area and volume are first-order dependent at the sphere: keep the volume only
        res = st.mode(m, "w", n_eigs=len(ls), area=False)
        assert res["index"] == 0 and res["zero_pivots"] == 0
        errors[m] = np.max(np.abs(np.array(res["eigenvalues"]) - exact) / np.abs(exact))
    return errors


@pytest.mark.parametrize("p0", [0.0, -6.0, 3.0])
def test_sphere_spectrum(p0):
    coarse, fine = sphere_errors(16, p0), sphere_errors(32, p0)
    for m in range(5):
        order = math.log2(coarse[m] / fine[m])
        print(f"sphere p0 = {p0:+g}, m = {m}: relative error {coarse[m]:.2e} (16 cells), "
              f"{fine[m]:.2e} (32 cells, P4), observed order {order:.2f}")
        assert fine[m] < 1e-8
        assert order > 5


def test_sphere_index_under_tension():
    """p0 = 10 > 6: l = 2 has lambda = -16, one unstable direction for m = 0, 1, 2."""
    st = Stability(sphere(16, 4, 10.0))
    for m in range(5):
        res = st.mode(m, "w", n_eigs=1, area=False)
        assert res["index"] == (1 if m <= 2 else 0)
        assert abs(res["eigenvalues"][0] - (-16.0 if m <= 2 else 20.0 if m == 3 else 180.0)) < 1e-4


def at_rest(guess, cells, vhat=0.75, degree=4):
    s = ShapeSolver(Scene(reduced_volume=vhat, cells=cells, degree=degree), MPI.COMM_SELF)
    from fenics_membrane import solve
    assert solve(s.scene, guess=guess, solver=s, comm=MPI.COMM_SELF).converged
    return s


@pytest.mark.parametrize("guess", ["oblate", "prolate"])
def test_neutral_modes(guess):
    """w = 0: m = 0 has the axial translation, m = 1 the translation and the tilt as zero
    eigenvalues (kept in with neutral=False), converging to 0 with the mesh; removed, they
    are not counted, and the rest of the spectrum stays."""
    near_zero = {}
    for cells in (16, 32):
        st = Stability(at_rest(guess, cells))
        for m, n in ((0, 1), (1, 2)):
            kept = st.mode(m, "w", n_eigs=n + 2, neutral=False)
            removed = st.mode(m, "w", n_eigs=2)
            assert removed["index"] == 0 and removed["neutral"] == n
            near_zero[m, cells] = np.max(np.abs(kept["eigenvalues"][:n]))
            # the next eigenvalues of the full operator are those with the neutral modes removed
            assert np.allclose(kept["eigenvalues"][n:], removed["eigenvalues"], rtol=1e-7)
            assert kept["eigenvalues"][n] > 10.0
    for m in (0, 1):
        order = math.log2(near_zero[m, 16] / near_zero[m, 32])
        print(f"{guess} Vhat = 0.75, m = {m}: neutral eigenvalues {near_zero[m, 16]:.1e} (16 cells), "
              f"{near_zero[m, 32]:.1e} (32 cells, P4), observed order {order:.1f}")
        assert near_zero[m, 32] < 1e-5 and order > 4


def test_fixed_w_equals_fixed_J_at_rest():
    from fenics_membrane.algorithms.stability import stability
    out, inertia = stability(at_rest("prolate", 16), modes=3, n_eigs=3)
    assert out["fixed_w"] == out["fixed_J"]
    assert out["stable_fixed_w"] == out["stable_fixed_J"]
    assert inertia["I_zz"] < inertia["I_xx"] and not inertia["tumbles"]


@pytest.fixture(scope="module")
def fig5():
    """Fig. 5's dumbbell, w = 4, Vhat = 0.48, by the demo's route on P4, 32 cells (a Result)."""
    from fenics_membrane import branch
    coarse = Scene(cells=32, degree=4)
    rest = branch(coarse, "reduced_volume", 0.95, 0.48, 0.01, guess="prolate", comm=MPI.COMM_SELF)
    spun = branch(coarse.with_(reduced_volume=0.48), "w", 0, 4, 0.5, guess=rest.points[-1],
                  comm=MPI.COMM_SELF)
    assert rest.completed and spun.completed
    return spun.points[-1]


@pytest.fixture(scope="module")
def dumbbell(fig5):
    """Fig. 5's dumbbell on 192 cells (P4): a ShapeSolver at the solution."""
    from fenics_membrane import solve
    fine = Scene(reduced_volume=0.48, w=4.0, cells=192, degree=4)
    s = ShapeSolver(fine, MPI.COMM_SELF)
    res = solve(fine, guess=fig5, solver=s, comm=MPI.COMM_SELF)
    assert res.converged and abs(res.p0 - 15.73) < 0.01  # Fig. 5 at 0.48: p0 = 15.7
    return s


def test_rigid_tilt_closed_formulas(dumbbell):
    """A rigid rotation by alpha changes F by w^2 alpha^2 (I_zz - I_xx) / 2 at fixed w:
    along the tilt, the m = 1 forms equal
    w^2 (I_zz - I_xx) (fixed w) and w^2 I_zz (I_zz - I_xx) / I_xx (fixed J)."""
    st = Stability(dumbbell)
    for fixed in ("w", "J"):
        q, closed = st.rigid_tilt(fixed)
        print(f"dumbbell w = 4, Vhat = 0.48, fixed {fixed}: tilt form {q:.10g}, closed {closed:.10g}")
        assert abs(q - closed) < 1e-8 * abs(closed)
        assert closed < 0


def test_dumbbell_unstable(dumbbell):
    from fenics_membrane.algorithms.stability import stability
    out, inertia = stability(dumbbell, modes=2, n_eigs=2)
    assert inertia["tumbles"] and inertia["I_zz"] < inertia["I_xx"]
    assert not out["stable_fixed_w"] and not out["stable_fixed_J"]
    for fixed in ("fixed_w", "fixed_J"):
        assert out[fixed]["1"]["index"] >= 1 and out[fixed]["1"]["eigenvalues"][0] < 0
        assert out[fixed]["1"]["neutral"] == 1  # the translation; the tilt is not neutral at w = 4


def test_inertia_against_lapack(dumbbell):
    """MUMPS's LDL^T count (Stability.negative_count) against LAPACK's eigvalsh of the
    same KKT matrix, on a coarser copy of the dumbbell."""
    from fenics_membrane import solve
    from fenics_membrane.io.results import result_of
    coarse = Scene(reduced_volume=0.48, w=4.0, cells=64, degree=4)
    s = ShapeSolver(coarse, MPI.COMM_SELF)
    guess = result_of(dumbbell, True, "", 0, 0.0)
    assert solve(coarse, guess=guess, solver=s, comm=MPI.COMM_SELF).converged
    st = Stability(s)
    for m in (0, 1, 2):
        for fixed in ("w", "J"):
            K, M, k, _ = st.matrices(m, fixed)
            dense = K.copy().convert("dense").getDenseArray().copy()
            assert st.negative_count(K)[0] == int(np.sum(np.linalg.eigvalsh(dense) < 0))
    # P2 on many cells: rows ranging over 1e9 (m^4 / r^3 at the poles); without the
    # equilibration MUMPS's null-pivot test took zeros here
    st = Stability(at_rest("oblate", 192, degree=2))
    for m in (2, 3, 4):
        K, M, k, _ = st.matrices(m, "w")
        dense = K.copy().convert("dense").getDenseArray().copy()
        assert st.negative_count(K) == (int(np.sum(np.linalg.eigvalsh(dense) < 0)), 0)


def test_cli_contract(tmp_path):
    """branch --stability --modes M: every point has "stability" and "inertia" as the CLI's
    contract says, and the CSV the two stability columns; bad --modes is one line, exit 2."""
    import csv
    import json
    import subprocess
    import sys
    from conftest import ROOT

    def run(*args):
        return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=300)

    out, table = tmp_path / "b.json", tmp_path / "b.csv"
    p = run("branch", "--from", "0.75", "--to", "0.7", "--step", "0.05", "--guess", "prolate",
            "--cells", "16", "--degree", "4", "--stability", "--modes", "2",
            "--json", str(out), "--csv", str(table))
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("stability: fixed w: stable") == 2
    points = json.loads(out.read_text())["points"]
    for d in points:
        s = d["stability"]
        assert set(s) == {"modes", "fixed_w", "fixed_J", "stable_fixed_w", "stable_fixed_J"}
        assert s["modes"] == [0, 1, 2]
        for fixed in ("fixed_w", "fixed_J"):
            assert set(s[fixed]) == {"0", "1", "2"}
            for m, v in s[fixed].items():
                assert set(v) == {"index", "eigenvalues", "neutral"}
                assert isinstance(v["index"], int) and v["eigenvalues"] == sorted(v["eigenvalues"])
                assert v["neutral"] == {"0": 1, "1": 2, "2": 0}[m]
        assert s["stable_fixed_w"] is True and s["stable_fixed_J"] is True
        assert set(d["inertia"]) == {"I_zz", "I_xx"}
        assert abs(d["inertia"]["I_zz"] - d["moment_of_inertia"]) < 1e-10 * d["moment_of_inertia"]
        assert d["inertia"]["I_zz"] < d["inertia"]["I_xx"]  # prolate
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == 2 and all(r["stable_fixed_w"] == r["stable_fixed_J"] == "True" for r in rows)
    p = run("solve", "--reduced-volume", "0.75", "--stability", "--modes", "-1")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--modes" in p.stderr


def test_pitchfork_on_fig5(fig5):
    """The up-down symmetry-breaking branch point of Fig. 5's branch (w = 4): the m = 0
    index goes from 0 to 1, and the sign change of the lowest eigenvalue locates it.
    Measured: 0.6184458 on P4 with 32 and 64 cells (agreeing to 1e-9); the docs'
    0.6176 came from sampling the Jacobian's determinant, 8.5e-4 off."""
    from fenics_membrane import branch
    from fenics_membrane.algorithms.stability import stability
    from fenics_membrane.studies.spectra import zero_crossing
    scene = Scene(reduced_volume=0.48, w=4.0, cells=32, degree=4)
    br = branch(scene, "reduced_volume", 0.48, 0.61, 0.01, guess=fig5, comm=MPI.COMM_SELF)
    assert br.completed
    v, seen = zero_crossing(scene, br.points[-1], 0.61, 0.625, tol=1e-5, comm=MPI.COMM_SELF)
    print(f"Fig. 5 branch (w = 4): the m = 0 eigenvalue changes sign at Vhat = {v:.7f}")
    assert abs(v - 0.6176) < 1e-3 and abs(v - 0.6184458) < 1e-6
    index = {}
    for vhat in (0.61, 0.625):
        s = ShapeSolver(scene.with_(reduced_volume=vhat), MPI.COMM_SELF)
        from fenics_membrane import solve
        assert solve(s.scene, guess=br.points[-1], solver=s, comm=MPI.COMM_SELF).converged
        out, _ = stability(s, modes=0, n_eigs=1)
        index[vhat] = (out["fixed_w"]["0"]["index"], out["fixed_J"]["0"]["index"])
        # the crossing mode breaks the up-down symmetry: u(L - s) = -u(s)
        u = Stability(s).lowest_mode(0, "w")["u"]
        assert np.max(np.abs(u + u[::-1])) < 1e-8
    assert index[0.61] == (0, 0) and index[0.625] == (1, 1)


def test_stomatocyte_fold():
    """w = 0: the stomatocyte branch (docs/stability.md: --guess-harmonics 2:-0.2,3:0.2, P4, 48 cells,
    arclength) turns at Vhat = 0.6608; the m = 0 index is 1 on the part through the start and
    0 past the fold, and on both parts the lowest eigenvalue tends to zero there:
    lambda^2 is linear in Vhat_fold - Vhat near a fold, which locates it."""
    from fenics_membrane.studies import drivers
    from fenics_membrane.geometry import guesses
    from fenics_membrane import solve
    from fenics_membrane.studies.spectra import attach
    scene = Scene(reduced_volume=0.59, cells=48, degree=4)
    start = solve(scene, guess=guesses.sphere_harmonics({2: -0.2, 3: 0.2}, scene.area),
                  comm=MPI.COMM_SELF)
    br = drivers.arclength(scene, "reduced_volume", 0.59, 0.8, 0.01, guess=start, comm=MPI.COMM_SELF)
    assert len(br.folds) == 1
    k = br.folds[0]["index"]
    before, after = br.points[k - 1], br.points[k + 1]  # either side of the sampled fold
    folds = []
    for part, index in ((before, 1), (after, 0)):
        near = drivers.branch(scene, "reduced_volume", None, None, None, guess=part,
                          values=[part.reduced_volume, 0.655, 0.66, 0.6605], comm=MPI.COMM_SELF)
        assert near.completed
        attach(near, modes=0, comm=MPI.COMM_SELF)
        lam = [p.stability["fixed_w"]["0"]["eigenvalues"][0] for p in near.points[-2:]]
        assert all(p.stability["fixed_w"]["0"]["index"] == index for p in near.points)
        assert all(p.stability["fixed_w"] == p.stability["fixed_J"] for p in near.points)
        (v1, l1), (v2, l2) = zip((0.66, 0.6605), lam)
        folds.append(v2 + l2**2 * (v2 - v1) / (l1**2 - l2**2))
        print(f"stomatocyte, m = 0 index {index}: lambda = {l1:.4f} at 0.66, {l2:.4f} at 0.6605, "
              f"fold from lambda^2 at Vhat = {folds[-1]:.5f}")
    assert all(abs(f - 0.6608) < 1e-3 for f in folds)


def test_lowest_mode_on_the_sphere(tmp_path):
    """The lowest mode m = 2 at the unit sphere (p0 = 0) is l = 2: u ~ sin(theta)^2 =
    sin(pi t)^2, with lambda = 24; plot_mode draws it."""
    from fenics_membrane.io import plotting
    from fenics_membrane.io.results import result_of
    s = sphere(16, 4, 0.0)
    mode = Stability(s).lowest_mode(2, "w")
    exact = np.sin(mode["s"])**2
    assert abs(mode["eigenvalue"] - 24.0) < 1e-5
    assert np.max(np.abs(mode["u"] - exact)) < 1e-5
    ax = plotting.plot_mode(result_of(s, True, "", 0, 0.0), mode, 2)
    assert len(ax.lines) == 4
    plotting.save(ax.figure, str(tmp_path / "mode"))


def _stability(scene, guess, comm):
    s = ShapeSolver(scene, comm)
    res = solve(scene, guess=guess, solver=s, comm=comm)
    out, inertia = stability(s, modes=2, n_eigs=3)
    return res.converged, out, inertia


@pytest.mark.mpi
@pytest.mark.parametrize("scene, guess", [
    (Scene(reduced_volume=0.75, w=2.0, cells=16, degree=4), "prolate"),
    (Scene(reduced_volume=0.75, cells=16, degree=4), "oblate"),
])
def test_stability_on_two_ranks_equals_serial(scene, guess):
    ok_w, par, in_par = _stability(scene, guess, MPI.COMM_WORLD)
    ok_s, ser, in_ser = _stability(scene, guess, MPI.COMM_SELF)
    same = ok_w and ok_s
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            a, b = par[fixed][m], ser[fixed][m]
            same &= a["index"] == b["index"] and a["neutral"] == b["neutral"]
            same &= all(abs(x - y) <= 1e-8 * max(1.0, abs(y))
                        for x, y in zip(a["eigenvalues"], b["eigenvalues"]))
            same &= len(a["eigenvalues"]) == len(b["eigenvalues"]) == 3
    same &= all(abs(in_par[k] - in_ser[k]) <= 1e-10 * in_ser[k] for k in ("I_zz", "I_xx"))
    assert_collective(same, msg=f"parallel {par} != serial {ser}")
