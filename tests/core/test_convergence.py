"""Mesh convergence of the multipliers: p0 converges as h^2 for P1 and h^(2k) for P2-P4, and a
graded mesh restores the rate at steep pole layers.

Reference: P4 on 128 cells (its own error is about 1e-13: it agrees with P5 on 96
cells to 1.2e-13), started from the default P2 solution.
"""

import math

import pytest

from fenics_membrane import Scene, points_at, solve


VHAT = 0.75


@pytest.fixture(scope="module")
def reference():
    base = solve(Scene(reduced_volume=VHAT), "oblate")
    ref = solve(Scene(reduced_volume=VHAT, cells=128, degree=4), base)
    assert base.converged and ref.converged
    return base, ref


@pytest.mark.parametrize("degree, cells, low, high", [
    (1, (32, 64), 1.8, 2.3),
    (2, (16, 32), 3.7, 4.4),
    (3, (8, 16), 5.5, 6.6),
    (4, (8, 16), 7.5, 8.6),
])
@pytest.mark.parametrize("key", ["p0", "p_ext"])
def test_observed_order(reference, degree, cells, low, high, key):
    base, ref = reference
    errors = []
    for n in cells:
        res = solve(Scene(reduced_volume=VHAT, cells=n, degree=degree), base)
        assert res.converged
        errors.append(abs(getattr(res, key) - getattr(ref, key)))
    order = math.log2(errors[0] / errors[1])
    assert low <= order <= high, (degree, errors, order)
    assert errors[1] > 1e-11  # the reference is fine enough to see the rate


@pytest.mark.parametrize("degree, cells", [(2, (32, 64)), (3, (16, 32)), (4, (8, 16))])
def test_length_converges(reference, degree, cells):
    """L converges too (at least as h^(k+2)); r(1) = 0 is imposed, so L is well determined."""
    base, ref = reference
    errors = [abs(solve(Scene(reduced_volume=VHAT, cells=n, degree=degree), base).length
                  - ref.length) for n in cells]
    assert math.log2(errors[0] / errors[1]) >= degree + 1.8, errors


def test_default_discretisation_gives_p0_to_1e8(reference):
    base, ref = reference
    assert abs(base.p0 - ref.p0) < 1e-8
    assert abs(base.p_ext - ref.p_ext) < 1e-7


@pytest.mark.parametrize("degree, cells", [(2, 64), (3, 16)])
def test_error_estimate_is_the_true_error(reference, degree, cells):
    """check=True compares with 2N cells; at h^(2k) that is (1 - 2^-2k) of the true error."""
    base, ref = reference
    res = solve(Scene(reduced_volume=VHAT, cells=cells, degree=degree), base, check=True)
    for key in ("p0", "p_ext"):
        true = abs(getattr(res, key) - getattr(ref, key))
        assert 0.8 * true < res.error_estimate[key] < 1.2 * true, (key, true, res.error_estimate)


def test_grading_restores_the_rate_at_steep_pole_layers():
    """Pure-fluid prolate at Vhat = 0.4 (psi_s(0) = 7.2): uniform P4 meshes see the pole
    layer late; grading 0.8 gives h^8 from 16 cells on."""
    base = points_at(Scene(w=1, c_kappa=0, cells=128, degree=3), [0.4], 0.95, "prolate")[1][0]
    ref = solve(Scene(reduced_volume=0.4, w=1, c_kappa=0, cells=256, degree=4, grading=0.8), base)
    err = {}
    for a in (0.0, 0.8):
        for n in (16, 32):
            res = solve(Scene(reduced_volume=0.4, w=1, c_kappa=0, cells=n, degree=4, grading=a),
                        base)
            err[a, n] = abs(res.p0 - ref.p0) / ref.p0
    assert math.log2(err[0.8, 16] / err[0.8, 32]) > 6.5
    assert err[0.8, 32] < 1e-2 * err[0.0, 32]
