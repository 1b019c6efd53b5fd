"""The cheap error estimate (a solve on half the cells, Richardson for the h^(2k) rate)
says when it cannot be trusted: on meshes too coarse for the asymptotic range it was 3
to 256 times low; it is the same on 1 and 2 ranks."""

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, solve

UNTRUSTED = "not to be trusted"


def _estimate(cells, comm=MPI.COMM_SELF, vhat=0.9):
    res = solve(Scene(reduced_volume=vhat, cells=cells, degree=4), estimate=True, comm=comm)
    assert res.converged
    return res, any(UNTRUSTED in n for n in res.notes)


@pytest.mark.parametrize("cells", [2, 4])
def test_a_coarse_mesh_estimate_says_it_is_not_to_be_trusted(cells):
    reference, _ = _estimate(64)
    res, untrusted = _estimate(cells)
    true = abs(res.p0 - reference.p0)
    assert untrusted
    assert res.error_estimate["p0"] < true  # low indeed: the note is needed


@pytest.mark.parametrize("cells", [8, 16, 32])
def test_an_asymptotic_mesh_estimate_is_trusted_and_close(cells):
    reference, _ = _estimate(64)
    res, untrusted = _estimate(cells)
    true = abs(res.p0 - reference.p0)
    assert not untrusted
    assert 0.25 * true <= res.error_estimate["p0"] <= 4 * true


@pytest.mark.mpi
@pytest.mark.parametrize("cells", [2, 4, 16])
def test_the_estimate_does_not_depend_on_the_ranks(cells):
    serial, untrusted = _estimate(cells, MPI.COMM_SELF)
    both, untrusted2 = _estimate(cells, MPI.COMM_WORLD)
    assert both.error_estimate["p0"] == pytest.approx(serial.error_estimate["p0"], rel=1e-6)
    assert untrusted == untrusted2
