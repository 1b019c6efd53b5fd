"""The second variation at axisymmetric equilibria (fenics_membrane/stability.py).

Signs: the project's Lagrangian is L = H - p0 A - p_ext V - (w^2/2) I_zz (the shape
equation is dL = 0 with the p0 of forms/__init__.py), so at the sphere of radius 1 the
mode-m eigenvalues are lambda_l = (l - 1)(l + 2)(l (l + 1) - p0), l >= max(m, 2):
shared/notes/stability.md section 4 writes + p0 for a Lagrangian with + p0 A, i.e. its
p0 is minus ours. Its acceptance values p0 in {0, 6, -3} are ours in {0, -6, 3}.
"""

import math

import numpy as np
import pytest
from mpi4py import MPI

from fenics_membrane.scene import Scene
from fenics_membrane.solver import ShapeSolver
from fenics_membrane.stability import Stability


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
