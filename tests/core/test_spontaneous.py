"""The spontaneous-curvature (SC) model: energy c_kappa/2 int (kappa - c0)^2 dA.

Its first variation adds c_kappa c0 (2 K - c0 kappa / 2) to the shape equation
(forms.spontaneous_curvature); at a solution the energy's derivative with respect to c0
at fixed A and V is its partial derivative, -c_kappa int (kappa - c0) dA, and dF/dV =
p_ext still holds. At the unit sphere (project signs, L = H - p0 A - p_ext V) the
linearised force of a normal displacement Y_l (lambda = l (l + 1)) is
(lambda - 2) (p0 - lambda + 2 c0 - c0^2 / 2) Y_l, so the second variation's eigenvalues
are (lambda - 2) (lambda - 2 c0 + c0^2 / 2 - p0) (tests/algorithms/test_stability.py at
c0 = 0).
"""

import math

import numpy as np
import pytest
import ufl
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver, solve
from fenics_membrane.core import compat
from fenics_membrane import forms
from fenics_membrane.studies.drivers import initial_guess
from fenics_membrane.io.results import own_checks
from fenics_membrane.algorithms.stability import Stability


BASE = ("psi_relation", "r_relation", "tension", "pressure")

COMM = MPI.COMM_SELF


@pytest.mark.parametrize("params, extra", [
    (dict(c0=0.0), ("bending",)),
    (dict(c0=0.5), ("bending", "spontaneous")),
    (dict(c0=0.5, w=2.0), ("bending", "spontaneous", "centrifugal")),
    (dict(c0=0.5, c_kappa=0.0, w=1.0), ("centrifugal",)),
])
def test_c0_terms_only_where_c0_is_nonzero(params, extra):
    """No c0 term at c0 = 0 (nor in the energy or the second variation)."""
    s = ShapeSolver(Scene(reduced_volume=0.8, cells=8, **params), COMM)
    assert s.terms == BASE + extra
    if not params["c0"]:  # the energy and the second variation hold no c0 either
        psi, kappa, r = ufl.split(s.u)
        L, dx = s._real_vars[0], ufl.dx
        plain = s.c_kappa / 2 * kappa**2 * 2 * math.pi * r * L * dx
        assert forms.bending_energy(psi, kappa, r, L, s.c_kappa, dx, 0).signature() == \
            plain.signature()
        s.set_guess(initial_guess(s.scene, "oblate"))
        assert Stability(s).c0 == 0.0


def _solved(scene, guess):
    s = ShapeSolver(scene, COMM)
    res = solve(scene, guess=guess, solver=s, comm=COMM)
    assert res.converged, res.summary()
    return s, res


def _kappa_integral(s):
    """int kappa dA at the unit scale."""
    psi, kappa, r = ufl.split(s.u)
    L = s._real_consts[0]
    dx = ufl.dx(metadata={"quadrature_degree": 5 * s.scene.degree + 2})
    return s._scalar(compat.form(kappa * 2 * math.pi * r * L * dx))


@pytest.fixture(scope="module")
def oblate():
    """SC oblate at c0 = 0.5, Vhat = 0.75 (P4, 32 cells)."""
    return _solved(Scene(reduced_volume=0.75, cells=32, degree=4, c0=0.5), "oblate")


def test_dE_dc0(oblate):
    """dE/dc0 = -c_kappa int (kappa - c0) dA at fixed A and V, by central differences."""
    s, mid = oblate
    exact = -(_kappa_integral(s) - mid.c0 * mid.area)
    h = 1e-3
    lo, hi = (solve(s.scene.with_(c0=0.5 + d), guess=mid, comm=COMM) for d in (-h, h))
    assert lo.converged and hi.converged
    fd = (hi.bending_energy - lo.bending_energy) / (2 * h)
    print(f"dE/dc0: finite differences {fd:.12g}, -int (kappa - c0) dA {exact:.12g}, "
          f"relative difference {abs(fd - exact) / abs(exact):.1e}")
    assert abs(fd - exact) < 1e-8 * abs(exact)


@pytest.mark.parametrize("w", [0.0, 2.0])
def test_dF_dV_is_p_ext(w):
    """F = H_c0 - (w^2/2) I stationary at fixed A, V: dF/dV = p_ext with c0, at rest and
    rotating (the centrifugal and spontaneous terms together)."""
    sc = Scene(reduced_volume=0.8, w=w, cells=32, degree=4, c0=0.6)
    mid = solve(sc, "oblate", comm=COMM)
    h = 1e-4
    lo, hi = (solve(sc.with_(reduced_volume=0.8 + d), mid, comm=COMM) for d in (-h, h))
    assert mid.converged and lo.converged and hi.converged
    assert mid.c0 == 0.6 and "spontaneous" in mid.terms
    dF = (hi.effective_energy - lo.effective_energy) / (hi.volume - lo.volume)
    print(f"w = {w}: dF/dV = {dF:.10g}, p_ext = {mid.p_ext:.10g}")
    assert abs(dF - mid.p_ext) < 1e-6 * abs(mid.p_ext), (dF, mid.p_ext)


def test_scaling_remark():
    """c0 scales as 1/R: area 4 pi R^2, c_kappa c, c0 / R give the unit answer with p0 c / R^2,
    p_ext c / R^3, L R, the same energy times c."""
    R, c = 1.7, 0.3
    unit = solve(Scene(reduced_volume=0.8, cells=16, degree=4, c0=0.8), "oblate", comm=COMM)
    big = solve(Scene(reduced_volume=0.8, cells=16, degree=4, c0=0.8 / R, area=4 * math.pi * R**2,
                      c_kappa=c), "oblate", comm=COMM)
    assert unit.converged and big.converged
    for got, want in ((big.p0, c * unit.p0 / R**2), (big.p_ext, c * unit.p_ext / R**3),
                      (big.length, R * unit.length), (big.bending_energy, c * unit.bending_energy)):
        assert got == pytest.approx(want, rel=1e-10)


@pytest.mark.parametrize("c0", [1.0, 0.5])
def test_sphere(c0):
    """The sphere of radius R = 2 with its reported multipliers solves the SC equation
    (to the interpolation error), and at c0 = 2/R its SC energy is zero."""
    R = 2.0
    sc = Scene(reduced_volume=1.0, area=4 * math.pi * R**2, cells=32, degree=4, c0=c0)
    s = ShapeSolver(sc, COMM)
    res = solve(sc, solver=s, comm=COMM)
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1"
    assert res.p0 == pytest.approx(6 / R**2 - 2 * c0 / R + c0**2 / 2)
    assert own_checks(s) is None, own_checks(s)
    expected = 8 * math.pi * (1 - c0 * R / 2) ** 2  # c/2 (2/R - c0)^2 4 pi R^2
    assert abs(res.bending_energy - expected) < 1e-9 * 8 * math.pi
    if c0 * R == 2:
        assert abs(res.bending_energy) < 1e-12


def test_convergence_order():
    """The error of p0 (c0 = 0.5, Vhat = 0.75, oblate) falls as h^(2k), as in the base model."""
    base = Scene(reduced_volume=0.75, c0=0.5)
    ref = solve(base.with_(cells=64, degree=4), "oblate", comm=COMM)
    assert ref.converged
    for k, cells in ((2, (16, 32, 64)), (3, (8, 16, 32))):
        err = []
        for n in cells:
            res = solve(base.with_(cells=n, degree=k), ref, comm=COMM)
            assert res.converged
            err.append(abs(res.p0 - ref.p0))
        orders = [math.log2(a / b) for a, b in zip(err, err[1:])]
        print(f"c0 = 0.5, P{k}: errors of p0 {['%.2e' % e for e in err]} on {cells} cells, "
              f"orders {['%.2f' % o for o in orders]} (h^{2 * k})")
        assert orders[-1] > 2 * k - 0.5


def _unit_sphere(c0, p0, cells=16):
    s = ShapeSolver(Scene(reduced_volume=0.99, cells=cells, degree=4, c0=c0), COMM)
    s.set_guess({"psi": lambda t: math.pi * t, "kappa": lambda t: 2.0 + 0 * t,
                 "r": lambda t: np.sin(math.pi * t), "L": math.pi, "p0": p0,
                 "p_ext": -2 * p0 - c0 * (2 - c0)})
    return s


@pytest.mark.parametrize("c0, p0", [(1.0, 0.0), (-0.5, 3.0)])
def test_sphere_spectrum(c0, p0):
    """The unit sphere's second variation at c0: (lambda - 2)(lambda - 2 c0 + c0^2/2 - p0)."""
    st = Stability(_unit_sphere(c0, p0))
    for m in range(4):
        ls = np.arange(max(m, 2), 6)
        lam = ls * (ls + 1)
        exact = (lam - 2) * (lam - 2 * c0 + c0**2 / 2 - p0)
        res = st.mode(m, "w", n_eigs=len(ls), area=False)
        err = np.max(np.abs(np.array(res["eigenvalues"]) - exact) / np.abs(exact))
        print(f"sphere c0 = {c0}, p0 = {p0}, m = {m}: relative error {err:.1e} (P4, 16 cells)")
        assert res["index"] == 0 and err < 1e-6


def test_neutral_modes():
    """A non-spherical SC shape at w = 0 (prolate, c0 = 0.5, Vhat = 0.75): the axial
    translation (m = 0) and the translation and tilt (m = 1) stay zero eigenvalues to the
    discretisation error, falling with the mesh."""
    near_zero = {}
    guess = "prolate"
    for cells in (16, 32):
        s, guess = _solved(Scene(reduced_volume=0.75, cells=cells, degree=4, c0=0.5), guess)
        st = Stability(s)
        for m, n in ((0, 1), (1, 2)):
            kept = st.mode(m, "w", n_eigs=n + 1, neutral=False)
            near_zero[m, cells] = np.max(np.abs(kept["eigenvalues"][:n]))
            assert abs(kept["eigenvalues"][n]) > 1.0
    for m in (0, 1):
        order = math.log2(near_zero[m, 16] / near_zero[m, 32])
        print(f"SC prolate c0 = 0.5, m = {m}: neutral eigenvalues {near_zero[m, 16]:.1e} "
              f"(16 cells), {near_zero[m, 32]:.1e} (32 cells, P4), order {order:.1f}")
        assert near_zero[m, 32] < 1e-5 and order > 4


def test_c0_on_the_command_line(tmp_path):
    """--c0 reaches the scene and the JSON ("c0", the SC energy); a non-finite c0 is bad
    input (exit 2, one line)."""
    import json
    import subprocess
    import sys
    from conftest import ROOT

    def run(*args):
        return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=300)

    out = tmp_path / "sc.json"
    p = run("solve", "--reduced-volume", "1", "--c0", "2", "--cells", "32", "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["c0"] == 2.0 and "spontaneous" in d["terms"] and abs(d["bending_energy"]) < 1e-12
    bad = run("solve", "--reduced-volume", "0.8", "--c0", "nan")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "c0" in bad.stderr
