"""Identities every equilibrium satisfies, checked on discrete solutions."""

import math

import pytest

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
