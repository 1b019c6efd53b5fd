"""The benchmark's peers are trustworthy: they converge to the same equilibrium."""

import math
import pathlib
import sys

import pytest

pytest.importorskip("scipy")
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "benchmarks"))

from baselines import PaperFD, Shooting  # noqa: E402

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
    half nodes decouples odd and even nodes: a sawtooth in psi becomes a near-null
    vector of the Jacobian and round-off, not the mesh, sets the error (the benchmark
    reports it)."""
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
        assert 1.8 < math.log2(errs[0][k] / errs[1][k]) < 2.2, errs
