"""Identities every discrete equilibrium satisfies: the virial identity, the constraints, and
the scaling laws in the area (at rest, and rotating: the paper's remark) and in c_kappa."""

import math

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, solve


@pytest.mark.parametrize("vhat, guess", [(0.75, "oblate"), (0.6, "prolate"), (0.9, "prolate")])
def test_virial_identity(vhat, guess):
    """2 p0 A + 3 p_ext V + 2 rho w^2 I = 0: stationarity of H - w^2 I / 2 under dilation.

    H is scale invariant, A grows as R^2, V as R^3, I as R^4. The discrete
    solution satisfies it to discretisation error, not by construction.
    """
    res = solve(Scene(reduced_volume=vhat, cells=64, degree=3), guess)
    assert res.converged
    lhs = 2 * res.p0 * res.area + 3 * res.p_ext * res.volume \
        + 2 * res.rho * res.w**2 * res.moment_of_inertia
    assert abs(lhs) < 1e-7 * res.p0 * res.area


def test_constraints_hold():
    res = solve(Scene(reduced_volume=0.7), "oblate")
    assert res.converged
    assert abs(res.area - 4 * math.pi) < 1e-10
    assert abs(res.reduced_volume - 0.7) < 1e-10
    prof = res.profile
    assert abs(prof["psi"][0]) < 1e-14 and abs(prof["psi"][-1] - math.pi) < 1e-10
    assert abs(prof["r"][0]) < 1e-14 and abs(prof["r"][-1]) < 1e-14
    # The replaced row of E3 at the far pole holds too: the discrete first integral.
    assert abs(res.closure_residual) < 1e-9


@pytest.mark.parametrize("area", [1e-4, 9.0, 1e4])
def test_scaling_with_area(area):
    """Gamma -> Gamma / R: p0 R^2, p_ext R^3 and H do not depend on the area (w = 0)."""
    ref = solve(Scene(reduced_volume=0.75, cells=64), "oblate")
    res = solve(Scene(reduced_volume=0.75, cells=64, area=area), "oblate")
    R = math.sqrt(area / (4 * math.pi))
    assert res.converged and ref.converged
    assert abs(res.p0 * R**2 / ref.p0 - 1) < 1e-10
    assert abs(res.p_ext * R**3 / ref.p_ext - 1) < 1e-10
    assert abs(res.bending_energy / ref.bending_energy - 1) < 1e-10
    assert abs(res.length / R / ref.length - 1) < 1e-10


@pytest.mark.parametrize("area", [1e-3, 1e3])
def test_scaling_remark_with_rotation(area):
    """Gamma -> Gamma/R, p0 -> R^2 p0, p_ext -> R^3 p_ext, w -> R^2 w (the paper's remark)."""
    R = math.sqrt(area / (4 * math.pi))
    unit = solve(Scene(reduced_volume=0.8, w=4.0, cells=64, degree=3), "oblate")
    scaled = solve(Scene(reduced_volume=0.8, w=4.0 / R**2, area=area, cells=64, degree=3),
                   "oblate")
    assert unit.converged and scaled.converged
    assert abs(scaled.p0 * R**2 / unit.p0 - 1) < 1e-10
    assert abs(scaled.p_ext * R**3 / unit.p_ext - 1) < 1e-10
    assert abs(scaled.length / R / unit.length - 1) < 1e-10
    assert abs(scaled.moment_of_inertia / R**4 / unit.moment_of_inertia - 1) < 1e-10


def test_c_kappa_is_scaled_out():
    """c_kappa = 1e-8 (w = 0) is c_kappa times the c_kappa = 1 solution."""
    one = solve(Scene(reduced_volume=0.75, cells=32), comm=MPI.COMM_SELF)
    tiny = solve(Scene(reduced_volume=0.75, cells=32, c_kappa=1e-8), comm=MPI.COMM_SELF)
    assert tiny.converged
    for k in ("p0", "p_ext", "bending_energy"):
        assert abs(getattr(tiny, k) - 1e-8 * getattr(one, k)) < 1e-10 * abs(1e-8 * getattr(one, k))
    assert abs(tiny.length - one.length) < 1e-12
    # a start from c_kappa = 1 has its multipliers scaled too (from them unscaled, SNES's
    # tolerance scaled with p0 / c_kappa = 5e8 accepted a residual of 6e-8: CHECK_FAILED)
    again = solve(Scene(reduced_volume=0.75, cells=32, c_kappa=1e-8), one, comm=MPI.COMM_SELF)
    assert again.converged and abs(again.p0 - tiny.p0) < 1e-10 * abs(tiny.p0)
