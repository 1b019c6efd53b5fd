"""The FEM solver's peers are trustworthy (fenics_membrane/references/baselines.py: the paper's
finite differences, shooting): they converge to the same equilibrium."""

import math

import pytest


pytest.importorskip("scipy")

from fenics_membrane.references.baselines import PaperFD, Shooting  # noqa: E402

from fenics_membrane import Scene, solve  # noqa: E402


@pytest.fixture(scope="module")
def reference():
    return solve(Scene(reduced_volume=0.75, cells=32, degree=4))


def test_shooting_agrees_with_the_fem(reference):
    sh = Shooting(0.75, rtol=1e-11)
    q, ok, _, _ = sh.solve([reference.profile["kappa"][0] * 0.9, 6.0, -14.0])
    assert ok
    assert abs(q[1] - reference.p0) < 1e-9 * reference.p0
    assert abs(q[2] - reference.p_ext) < 1e-9 * abs(reference.p_ext)


def test_paper_fd_converges_at_second_order_on_coarse_grids(reference):
    """Second order from N = 40 to 80. Beyond, the central difference of psi on the
    half nodes decouples odd and even nodes: a sawtooth in psi is a null
    vector of the Jacobian and round-off, not the mesh, sets the error (the benchmark
    reports it). Even at N = 40 and 80 the discrete solutions form a one-parameter family
    (PaperFD.with_p0), and which member Newton reaches depends on round-off in the
    factorisation of the singular Jacobian: on an earlier machine the observed orders lay
    in 1.8 to 2.2, on another (same packages) they are 2.34 (p0) and 1.90 (p_ext). So the
    band is 1.6 to 2.6: second order, not first or fourth."""
    errs = []
    for N in (40, 80):
        fd = PaperFD(N, 0.75)
        x0 = fd.initial(reference.guess())
        x0[-2], x0[-1] = reference.p0, reference.p_ext
        x, ok, _, _ = fd.solve(x0)
        assert ok
        _, _, _, p0, pe = fd.split(x)
        errs.append((abs(p0 - reference.p0), abs(pe - reference.p_ext)))
    for k in (0, 1):
        assert 1.6 < math.log2(errs[0][k] / errs[1][k]) < 2.6, errs


@pytest.fixture(scope="module")
def dumbbell():
    """Fig. 5's first dumbbell at w = 4, Vhat = 0.44 (the prolate shape spun up)."""
    from fenics_membrane import branch
    sc = Scene(cells=64)
    rest = branch(sc, "reduced_volume", 0.95, 0.44, 0.01, guess="prolate")
    spun = branch(sc.with_(reduced_volume=0.44), "w", 0, 4, 0.5, guess=rest.points[-1])
    assert rest.completed and spun.completed
    return spun.points[-1]


def test_paper_fd_solutions_come_in_families(dumbbell):
    """The paper's scheme has a null vector at its solutions, a sawtooth in psi that
    moves p0 and p_ext as well; along it lies a second solution with Fig. 6's p0 = 14.0
    at Vhat = 0.44, sawtoothed, beside Fig. 5's (p0 = 18.3, itself slightly sawtoothed).
    The FEM has no second dumbbell there: this is what we take Fig. 6 to be."""
    import numpy as np
    from scipy.optimize._numdiff import approx_derivative
    fd = PaperFD(60, 0.44, w=4.0)
    x0 = fd.initial(dumbbell.guess())
    x0[-2], x0[-1] = dumbbell.p0, dumbbell.p_ext
    x, ok, _, _ = fd.solve(x0)
    assert ok and abs(x[-2] - dumbbell.p0) < 0.3               # the smooth one, to O(h^2)
    _, s, Vt = np.linalg.svd(approx_derivative(fd.residual, x, method="3-point"))
    assert s[-1] < 1e-12 * s[0] < s[-2] * 1e-3                  # exactly one null vector
    null_psi = fd.split(Vt[-1])[1][1:-1]
    assert np.mean(null_psi[1:] * null_psi[:-1] < 0) > 0.9     # it alternates: a sawtooth
    assert abs(Vt[-1][-2]) > 1e-2 and abs(Vt[-1][-1]) > 1e-2    # and moves p0 and p_ext
    y, ok = fd.with_p0(x, 14.0)
    psi = fd.split(y)[1][1:-1]
    assert ok and np.linalg.norm(fd.residual(y)) < 1e-9
    saw = np.abs(np.diff(psi, 2)).max()                        # the smooth part's is O(h^2)
    assert saw > 1.0 and saw > 5 * np.abs(np.diff(fd.split(x)[1][1:-1], 2)).max()
    assert -70 < y[-1] < -60                                    # Fig. 6 prints -64.6
