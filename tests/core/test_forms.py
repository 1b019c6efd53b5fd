"""The residual's terms (forms/): which a scene compiles, and the Jacobian they give against
central differences of the residual."""

import numpy as np
import pytest
from mpi4py import MPI

from fenics_membrane import Scene, ShapeSolver
from fenics_membrane.studies.drivers import initial_guess


BASE = ("psi_relation", "r_relation", "tension", "pressure")


@pytest.mark.parametrize("params, extra", [
    (dict(), ("bending",)),
    (dict(w=4.0), ("bending", "centrifugal")),
    (dict(c_kappa=0.0, w=1.0), ("centrifugal",)),
])
def test_scene_compiles_only_its_terms(params, extra):
    s = ShapeSolver(Scene(reduced_volume=0.8, cells=8, **params), MPI.COMM_SELF)
    assert s.terms == BASE + extra


def test_structure_is_fixed_per_solver():
    s = ShapeSolver(Scene(reduced_volume=0.8, cells=8), MPI.COMM_SELF)
    with pytest.raises(ValueError):
        s.set_parameters(Scene(reduced_volume=0.8, cells=8, w=1.0))


@pytest.mark.parametrize("params", [dict(), dict(w=3.0, rho=0.7, c_kappa=0.5, area=2.0),
                                    dict(c0=0.7, w=1.5, c_kappa=0.5, area=2.0)])
def test_jacobian_matches_finite_differences(params):
    """The bordered Jacobian (fields, real columns, rows, corner) against central differences."""
    scene = Scene(reduced_volume=0.8, cells=6, degree=2, **params)
    s = ShapeSolver(scene, MPI.COMM_SELF)
    s.set_guess(initial_guess(scene, "prolate"))
    X = s.state()
    rng = np.random.default_rng(1)
    s._jacobian(None, X, s.J, s.J)
    J = s.J.convert("dense").getDenseArray().copy()
    F = s.Fvec.duplicate()

    def residual(x):
        Y = X.duplicate()
        Y.setArray(x)
        s._residual(None, Y, F)
        return F.getArray().copy()

    x0 = X.getArray().copy()
    for _ in range(3):
        v = rng.standard_normal(len(x0))
        eps = 1e-6
        fd = (residual(x0 + eps * v) - residual(x0 - eps * v)) / (2 * eps)
        assert np.linalg.norm(J @ v - fd) < 1e-8 * np.linalg.norm(fd)
