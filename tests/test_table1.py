"""Table 1 of the paper at w = 0, c_kappa = 1, by continuation from Vhat = 0.95."""

import pytest
from conftest import TABLES, exact_vhat, printed_tolerance

from fenics_membrane import Scene
from fenics_membrane.api import points_at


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
