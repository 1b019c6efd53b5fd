"""The second variation (fenics_membrane/algorithms/stability.py) against an independent one:
finite differences of the full nonlinear Lagrangian of the 3D surface, numpy only
(fenics_membrane/references/second_variation_fd.py, which describes the method).

Stability.quadratic_form (the raw Hessian K(u, u) plus the mode's low-rank terms: the
centre of mass for m = 1, and at fixed J the (dI_zz)^2 and (dI_xz)^2 terms listed in
fenics_membrane/algorithms/stability.py's docstring) must equal d^2 L / d eps^2 along
u cos(m theta) n, and the module's border rows applied to u the first derivatives of A, V,
I_zz, int x dA and I_xz. The method itself is checked on the sphere against the exact
spectrum (tests/algorithms/test_stability.py's formula).

Measured (P4, 64 cells, Vhat = 0.75; printed by `python3 -m pytest -s -q
tests/algorithms/test_stability_fd.py`, and for more shapes and meshes by
benchmarks/accuracy/stability_fd.py): every m = 0..3 agrees to 3e-8 relative or better, the
rows to 1e-10.
"""

import math

import numpy as np
import pytest

from fenics_membrane.references.second_variation_fd import (COEFFICIENTS, Case, SmoothProfile,
                                                            lagrangian, measures, richardson,
                                                            taylor)


def test_fd_on_the_sphere():
    """The independent side alone, at the unit sphere with p0 = 3, p_ext = -6: the second
    derivative along Y_lm equals lambda_l int u^2 dA, lambda_l = (l - 1)(l + 2)(l (l + 1) - p0)
    (tests/algorithms/test_stability.py), for m = 0..3, and A, V, H are exact."""
    ss = np.linspace(0, math.pi, 201)
    P = SmoothProfile(ss, ss, math.pi, degree=3)
    base = measures(P, 0 * P.s, 0, 0.0)
    assert abs(base["A"] - 4 * math.pi) < 1e-12 and abs(base["H"] - 8 * math.pi) < 1e-12
    assert abs(base["V"] - 4 * math.pi / 3) < 1e-12
    reals = {"p0": 3.0, "p_ext": -6.0, "w": 0.0}
    c, s = np.cos(P.s), np.sin(P.s)
    for m, u, l in ((0, (3 * c**2 - 1) / 2, 2), (1, s * c, 2), (2, s**2, 2), (2, s**2 * c, 3),
                    (3, s**3, 3)):
        exact = ((l - 1) * (l + 2) * (l * (l + 1) - reals["p0"]) * (2 if m == 0 else 1)
                 * math.pi * np.sum(P.w * u**2 * s))
        f = lambda e, u=u, m=m: lagrangian(P, u, m, e, reals)  # noqa: E731
        q, q_real = taylor(f, 2), richardson(f, 2)
        assert abs(q - exact) < 1e-10 * abs(exact), (m, l, q, exact)
        assert abs(q_real - exact) < 1e-7 * abs(exact), (m, l, q_real, exact)


SHAPES = {  # name: (guess, w), all at Vhat = 0.75, P4 on 64 cells
    "oblate w=0": ("oblate", 0.0),
    "prolate w=0": ("prolate", 0.0),
    "oblate w=2": ("oblate", 2.0),
    "prolate w=2": ("prolate", 2.0),
}


@pytest.fixture(scope="module")
def cases():
    return {name: Case(*args) for name, args in SHAPES.items()}


def test_second_variation_against_fd(cases):
    """Every shape, m = 0..3, fixed w and (rotating) fixed J: the module's quadratic form
    equals the independent second difference to 1e-6 relative (measured: 3e-8; the
    difference falls as h^6 and is 1e-10 on 128 cells, benchmarks/accuracy/stability_fd.py)."""
    print(f"\n{'shape':12s} {'m':>2s} {'fixed':>5s} {'module':>18s} {'independent':>18s} "
          f"{'rel diff':>9s}")
    worst = 0.0
    for name, case in cases.items():
        # largest in the pole cells, the same for any fit of psi: the solver's kappa against
        # its psi (P4: 5e-6, 3e-7, 2e-8 on 32, 64, 128 cells)
        assert case.kappa_misfit < 1e-6, (name, case.kappa_misfit)
        for m in range(4):
            for fixed in ("w", "J") if case.reals["w"] else ("w",):
                q, fd = case.second_variation(m, COEFFICIENTS[m], fixed)
                rel = abs(q - fd) / abs(fd)
                worst = max(worst, rel)
                print(f"{name:12s} {m:2d} {fixed:>5s} {q:18.12g} {fd:18.12g} {rel:9.1e}")
                assert rel < 1e-6, (name, m, fixed, q, fd)
    print(f"worst relative difference {worst:.1e}")


def test_first_variations_against_fd(cases):
    """The border rows of the rotating shapes (all five present at fixed J, w != 0):
    dA, dV, dI_zz (m = 0), d int x dA and dI_xz (m = 1) of the displacement u cos(m theta) n,
    against central first differences of the independent measures."""
    for name in ("oblate w=2", "prolate w=2"):
        case = cases[name]
        for m, names in ((0, {"area", "volume", "inertia"}), (1, {"centroid", "product"})):
            rows = case.rows(m, COEFFICIENTS[m])
            assert set(rows) == names
            for key, (module, fd) in rows.items():
                print(f"{name}, m = {m}, d {key}: module {module:.12g}, independent {fd:.12g}")
                assert abs(module - fd) < 1e-8 * max(1.0, abs(fd)), (name, m, key, module, fd)
