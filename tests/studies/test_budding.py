"""The spontaneous-curvature model's budding: the neck condition of its limit shapes.

Along a budding branch at fixed c0 (demos/demo_budding.py) the neck closes, the two lobes
become spheres of radii R1, R2 (measured as 2 / kappa at their poles), and the residual of
the neck condition 1/R1 + 1/R2 = c0 goes to zero with the neck radius, about linearly.
The other form found in the literature, 1/R1 + 1/R2 = c0/2, cannot hold there: its
residual is this one plus c0/2. Two spheres that share p0 and p_ext satisfy p0 = c0^2/2 -
c0 (1/R1 + 1/R2) (the sphere's balance, docs/stability.md), so p0 tends to -c0^2/2: a check of the
same limit that does not measure the radii.
"""

import numpy as np
import pytest
from mpi4py import MPI

from fenics_membrane import Scene, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.studies.drivers import arclength


pytestmark = pytest.mark.heavy

C0 = 3.0

COMM = MPI.COMM_SELF


class Unresolved(Exception):
    """The first point whose neck the mesh cannot resolve (its closure check fails)."""


@pytest.fixture(scope="module")
def budding():
    """Arclength in Vhat at c0 = 3 (P4, 128 cells) from a pear at Vhat = 0.85, up through the
    fold at Vhat = 0.8904 and down the budding branch, until the mesh stops resolving the
    neck; the points past the fold, their neck radii and residuals 1/R1 + 1/R2 - c0."""
    scene = Scene(reduced_volume=0.85, c0=C0, cells=128, degree=4)
    pear = solve(scene, guesses.sphere_harmonics({2: 0.3, 3: 0.3, 4: 0.1}, scene.area), comm=COMM)
    assert pear.converged and pear.necks
    points = []

    def keep(i, n, res):
        if not res.converged:
            raise Unresolved
        points.append(res)

    try:  # arclength stops by itself where no step passes the checks, or keep raises
        br = arclength(scene, "reduced_volume", 0.85, 0.99, 0.005, guess=pear,
                       bounds=(0.72, 0.95), max_points=400, progress=keep, comm=COMM)
        assert not br.completed and "no solution within" in " ".join(br.points[-1].notes)
    except Unresolved:
        pass
    top = int(np.argmax([p.reduced_volume for p in points]))
    assert abs(points[top].reduced_volume - 0.8904) < 1e-3
    pts = points[top:]
    neck = np.array([min(n["r"] for n in p.necks) for p in pts])
    R = np.array([(2 / p.profile["kappa"][0], 2 / p.profile["kappa"][-1]) for p in pts])
    return pts, neck, 1 / R[:, 0] + 1 / R[:, 1] - C0


def test_neck_closes_past_the_fold(budding):
    pts, neck, _ = budding
    assert np.all(np.diff(neck) < 0) and neck[-1] < 0.025 < 0.09 < neck[0]
    assert np.all(np.diff([p.reduced_volume for p in pts]) < 0)


def test_neck_condition_residual_goes_to_zero_with_the_neck(budding):
    """1/R1 + 1/R2 - c0 falls monotonically with the neck radius a, as a^p with p near 1
    (0.95 measured), and extrapolates (a quadratic in a over a < 0.05) to zero at a closed
    neck, within 2% of the c0/2 form's residual there (c0/2 = 1.5)."""
    pts, neck, res = budding
    assert np.all(res > 0) and np.all(np.diff(res) < 0)
    small = neck < 0.05
    order = np.polyfit(np.log(neck[small]), np.log(res[small]), 1)[0]
    closed = np.polyfit(neck[small], res[small], 2)[-1]
    print(f"residual ~ neck^{order:.3f}; at a closed neck {closed:.4f}; at neck {neck[-1]:.4f}: "
          f"{res[-1]:.4f}")
    assert 0.85 < order < 1.15
    assert abs(closed) < 0.02 * (C0 / 2) and abs(closed) < 0.1 * res[-1]


def test_p0_tends_to_minus_c0_squared_over_two(budding):
    """p0 + c0^2/2 -> 0 as the neck closes, monotonically over a < 0.05 (the c0/2 form would
    need p0 -> 0; p0 stays near -c0^2/2 = -4.5)."""
    pts, neck, _ = budding
    gap = np.array([p.p0 for p in pts]) + C0**2 / 2
    small = neck < 0.05
    assert np.all(np.diff(np.abs(gap[small])) < 0)
    closed = np.polyfit(neck[small], gap[small], 2)[-1]
    print(f"p0 + c0^2/2 at a closed neck {closed:.4f}, at neck {neck[-1]:.4f}: {gap[-1]:.4f}")
    assert abs(closed) < 0.05 * abs(gap[small][0]) and abs(closed) < 0.02 * C0**2 / 2
