"""Energies along branches: dF/dV = p_ext, and where branches exchange the lower energy."""

import pytest

from fenics_membrane import Scene, branch, solve
from fenics_membrane.studies.energy import crossings


@pytest.mark.parametrize("w, guess", [(0.0, "oblate"), (4.0, "oblate"), (4.0, "prolate")])
def test_dF_dV_is_p_ext(w, guess):
    """F = H - (w^2/2) I is stationary at fixed A and V; along a branch dF/dV = p_ext."""
    sc = Scene(reduced_volume=0.8, w=w, cells=48, degree=4)
    mid = solve(sc, guess)
    h = 1e-4
    lo, hi = (solve(sc.with_(reduced_volume=0.8 + d), mid) for d in (-h, h))
    assert mid.converged and lo.converged and hi.converged
    dF = (hi.effective_energy - lo.effective_energy) / (hi.volume - lo.volume)
    assert abs(dF - mid.p_ext) < 1e-6 * abs(mid.p_ext), (dF, mid.p_ext)
    assert mid.effective_energy == pytest.approx(
        mid.bending_energy - w**2 / 2 * mid.moment_of_inertia, rel=1e-14)


def test_oblate_prolate_energy_crossing_at_rest():
    """Seifert et al. (1991): the oblate and prolate energies cross at Vhat = 0.652; this
    project and two independent codes give 0.6511 (P4 on 32, 48 and 96 cells agree to
    1e-7, steps 0.01 and 0.005 to 2e-7: the crossing is 0.651076)."""
    sc = Scene(cells=48, degree=4)
    ob = branch(sc, "reduced_volume", 0.95, 0.6, 0.01, guess="oblate")
    pr = branch(sc, "reduced_volume", 0.95, 0.6, 0.01, guess="prolate")
    assert ob.completed and pr.completed
    (vhat,) = crossings(ob, pr)
    assert abs(vhat - 0.652) < 0.002
    assert abs(vhat - 0.6511) < 5e-5  # to the four digits of the independent references
    # below the crossing the oblate shape has the lower energy, above it the prolate
    at = lambda br, v: min(br.points, key=lambda p: abs(p.reduced_volume - v))  # noqa: E731
    assert at(ob, 0.62).bending_energy < at(pr, 0.62).bending_energy
    assert at(ob, 0.70).bending_energy > at(pr, 0.70).bending_energy
