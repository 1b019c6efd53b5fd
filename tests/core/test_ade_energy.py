"""The ADE energy holds its digits as alpha grows: it tends to the BC energy (the penalty
mu^2 / (2 k) -> 0), and where the two forms of the penalty, (k/2) (M - M0)^2 and
mu^2 / (2 k), are both accurate they agree."""

import math

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver, solve

COMM = MPI.COMM_SELF
BASE = Scene(reduced_volume=0.75, reduced_area_difference=1.04, cells=16, degree=4)


@pytest.fixture(scope="module")
def bc():
    res = solve(BASE, comm=COMM)
    assert res.converged
    return res


@pytest.mark.parametrize("alpha", [1e12, 1e24, 1e30, 1e100])
def test_the_ade_energy_tends_to_the_bc_energy(bc, alpha):
    res = solve(BASE.with_(alpha=alpha), comm=COMM)
    assert res.converged
    assert res.energy == pytest.approx(bc.energy, rel=1e-10)


@pytest.mark.parametrize("alpha", [10.0, 20.0, 40.0])
def test_both_forms_of_the_penalty_agree(alpha):
    """k = alpha / 16 at the unit scale: 10 uses (k/2) (M - M0)^2, 20 and 40 mu^2 / (2 k);
    each equals the other to 1e-9 of the energy."""
    sc = BASE.with_(alpha=alpha)
    s = ShapeSolver(sc, COMM)
    res = solve(sc, solver=s, comm=COMM)
    assert res.converged
    k = s.ade_stiffness()
    M0 = 8 * math.pi * sc.radius * sc.reduced_area_difference
    direct = sc.alpha * math.pi * sc.c_kappa / (8 * sc.area) * (s.area_difference() - M0) ** 2
    mu = res.area_difference_multiplier * sc.radius / sc.c_kappa  # the solver's units
    assert k == pytest.approx(alpha / 16)
    assert direct == pytest.approx(sc.c_kappa * mu**2 / (2 * k), rel=1e-7, abs=1e-9 * res.energy)
    assert res.energy == pytest.approx(res.bending_energy + direct, rel=1e-9)
