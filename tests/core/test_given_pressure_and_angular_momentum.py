"""The paper's variants of a scene: p_ext given in place of Vhat, J given in place of w; each
gives back the shape of the scene it replaces."""

import pytest

from fenics_membrane import Scene, solve


def _same_shape(a, b, tol):
    keys = ("p0", "p_ext", "length", "reduced_volume", "w", "bending_energy",
            "moment_of_inertia")
    return all(abs(getattr(a, k) - getattr(b, k)) <= tol * max(1.0, abs(getattr(b, k)))
               for k in keys)


@pytest.mark.parametrize("w, guess", [(0.0, "oblate"), (4.0, "prolate")])
def test_given_pressure_gives_back_the_volume(w, guess):
    ref = solve(Scene(reduced_volume=0.7, w=w, cells=64, degree=3), guess)
    # Only p_ext (and A, w) are prescribed; Vhat shapes the guess, a spheroid. A given
    # pressure has several shapes (on the oblate branch p_ext = -15.1 also at Vhat = 0.12),
    # so the guess decides which one Newton finds.
    res = solve(Scene(reduced_volume=0.7, p_ext=ref.p_ext, w=w, cells=64, degree=3), guess)
    assert ref.converged and res.converged
    assert res.fixed == ["area", "p_ext", "w"]
    assert _same_shape(res, ref, 1e-9), (res.summary(), ref.summary())


@pytest.mark.parametrize("vhat, w, guess", [(0.75, 4.0, "oblate"), (0.6, 2.0, "prolate")])
def test_given_angular_momentum_gives_back_w(vhat, w, guess):
    ref = solve(Scene(reduced_volume=vhat, w=w, cells=64, degree=3), guess)
    J = ref.w * ref.moment_of_inertia
    # w starts 20% off; J = w I decides it
    res = solve(Scene(reduced_volume=vhat, angular_momentum=J, w=0.8 * w, cells=64, degree=3),
                guess)
    assert ref.converged and res.converged and "centrifugal" in res.terms
    assert res.fixed == ["area", "reduced_volume", "angular_momentum"]
    assert abs(res.w - w) < 1e-9 * w
    assert abs(res.angular_momentum - J) < 1e-9 * J
    assert _same_shape(res, ref, 1e-9)


def test_zero_angular_momentum_is_the_resting_shape():
    ref = solve(Scene(reduced_volume=0.75, cells=64), "oblate")
    res = solve(Scene(reduced_volume=0.75, angular_momentum=0.0, cells=64), "oblate")
    assert res.converged and "centrifugal" not in res.terms
    assert res.w == 0 and _same_shape(res, ref, 1e-10)
