"""Table 1 of the paper by continuation from Vhat = 0.95: the elastic rows at w = 0, c_kappa = 1,
and the pure fluid's (c_kappa = 0) at w = 1."""

import pytest
from conftest import TABLES, exact_vhat, matches_printed, printed_tolerance

from fenics_membrane import Scene
from fenics_membrane.studies.drivers import points_at


def table_branch(name, guess):
    """Follow the branch from 0.95 through the table's Vhat, both ways."""
    t = TABLES[name]
    completed, points = points_at(Scene(), exact_vhat(t["Vhat"]), 0.95, guess)
    assert completed
    return t, points


@pytest.mark.parametrize("name, guess", [("table1_elastic_oblate", "oblate"),
                                         ("table1_elastic_prolate", "prolate")])
def test_table1_w0(name, guess):
    t, points = table_branch(name, guess)
    for p, p0, pe in zip(points, t["p0"], t["p_ext"]):
        assert p.converged and abs(p.closure_residual) < 1e-9
        assert abs(p.p0 - p0) <= printed_tolerance(p0), (p.reduced_volume, p.p0, p0)
        assert abs(p.p_ext - pe) <= printed_tolerance(pe), (p.reduced_volume, p.p_ext, pe)


@pytest.mark.parametrize("name, guess", [("table1_fluid_oblate", "oblate"),
                                         ("table1_fluid_prolate", "prolate")])
def test_table1_pure_fluid(name, guess):
    t = TABLES[name]
    scene = Scene(w=t["w"], c_kappa=t["c_kappa"])
    completed, points = points_at(scene, exact_vhat(t["Vhat"]), 0.95, guess)
    assert completed and "bending" not in points[0].terms
    for p, p0, pe in zip(points, t["p0"], t["p_ext"]):
        assert matches_printed(p.p0, p0), (p.reduced_volume, p.p0, p0)
        assert matches_printed(p.p_ext, pe), (p.reduced_volume, p.p_ext, pe)
