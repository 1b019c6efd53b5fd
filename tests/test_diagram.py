"""Deflated continuation maps the branches over Vhat without a start file."""

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, diagram

pytestmark = pytest.mark.heavy

# the stomatocyte's fold, located by tests/test_arclength.py on P4/48
FOLD = 0.66085032


def test_w0_diagram_finds_the_three_families_and_the_stomatocyte_fold():
    """At rest over Vhat 0.6 .. 0.69 (P4/32): deflation from the named guesses finds the
    oblate, prolate and stomatocyte families at 0.6; the stomatocyte branch cannot be
    continued past 0.66, is followed by arclength through its fold, which is located at
    the fold of the arclength test (to the mesh's difference, 1e-6), and back down."""
    d = diagram.diagram(Scene(cells=32, degree=4), "reduced-volume", [0.6, 0.63, 0.66, 0.69],
                        comm=MPI.COMM_SELF)
    classes = [b["class"] for b in d["branches"]]
    assert {"oblate", "prolate", "stomatocyte"} <= set(classes), classes
    for b in d["branches"]:
        assert all(p.converged for p in b["points"])
    assert len(d["folds"]) == 1
    fold = d["folds"][0]
    assert fold["located"] and abs(fold["reduced_volume"] - FOLD) < 1e-6
    cup = d["branches"][fold["branch"]]
    assert cup["class"] == "stomatocyte" and cup["points"][-1].reduced_volume == \
        pytest.approx(fold["reduced_volume"], abs=1e-9)
    # both halves of the fold, on the grid below it: two cups at each Vhat, the lower p0
    # the half past the fold (found by the search or solved from the fold)
    for v in (0.6, 0.63, 0.66):
        cups = sorted(p.p0 for b in d["branches"] for p in b["points"]
                      if abs(p.reduced_volume - v) < 1e-9 and p.klass == "stomatocyte"
                      and p.p0 < 3)
        assert len(cups) == 2 and cups[1] - cups[0] > 0.2, (v, cups)
    # every branch that reaches 0.69 has a distinct solution there
    assert diagram.count(d, 0.69) == sum(1 for b in d["branches"] if b["ended"] is None)
