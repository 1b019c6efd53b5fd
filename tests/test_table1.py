"""Table 1 of the paper at w = 0, c_kappa = 1, by continuation from Vhat = 0.95."""

import pytest
from conftest import TABLES, exact_vhat, printed_tolerance

from fenics_membrane import Scene, branch


def table_branch(name, guess):
    """Follow the branch from 0.95 through the table's Vhat, both ways."""
    t = TABLES[name]
    vhat = exact_vhat(t["Vhat"])
    down = [0.95] + sorted((v for v in vhat if v < 0.95), reverse=True)
    up = [0.95] + sorted(v for v in vhat if v > 0.95)
    points = []
    for values in (down, up):
        br = branch(Scene(), "reduced_volume", None, None, None, guess=guess, values=values)
        assert br.completed
        points += br.points[1:] if values[0] not in vhat else br.points
    found = {round(p.reduced_volume, 9): p for p in points}
    return t, [found[round(v, 9)] for v in vhat]


@pytest.mark.parametrize("name, guess", [("table1_elastic_oblate", "oblate"),
                                         ("table1_elastic_prolate", "prolate")])
def test_table1_w0(name, guess):
    t, points = table_branch(name, guess)
    for p, p0, pe in zip(points, t["p0"], t["p_ext"]):
        assert p.converged and abs(p.closure_residual) < 1e-5
        assert abs(p.p0 - p0) <= printed_tolerance(p0), (p.reduced_volume, p.p0, p0)
        assert abs(p.p_ext - pe) <= printed_tolerance(pe), (p.reduced_volume, p.p_ext, pe)
