"""The independent shooting scan (fenics_membrane/references/scan.py) against the FEM solver."""

import numpy as np
import pytest
from conftest import TABLES


pytest.importorskip("scipy")

from fenics_membrane.references.scan import counts, fem_check, scan  # noqa: E402

# a box of (kappa(0), p0, p_ext) around Fig. 5's dumbbell (p0 = 15.7, p_ext = -72.9 at
# Vhat = 0.48); the full box is fenics_membrane/references/scan.py's DEFAULT_BOX (the docs' counts)
BOX = {"kappa0": (4.5, 6.5, 11), "p0": (14.0, 18.0, 17), "p_ext": (-80.0, -65.0, 16)}


@pytest.fixture(scope="module")
def scanned():
    sols, _ = scan(4.0, 0.48, box=BOX)
    print("scan at w = 4, Vhat = 0.48:", counts(sols))
    return sols


def test_the_scan_finds_fig5s_dumbbell(scanned):
    t = TABLES["fig5_dumbbell_I"]
    p0, pe = t["p0"][t["Vhat"].index(0.48)], t["p_ext"][t["Vhat"].index(0.48)]
    hits = [s for s in scanned if abs(s["p0"] - p0) < 0.05 and abs(s["p_ext"] - pe) < 0.05]
    assert len(hits) == 1 and hits[0]["embedded"] and hits[0]["class"] == "prolate"


def test_every_embedded_scanned_solution_is_an_fem_solution(scanned):
    """The FEM solve started from each embedded scanned profile converges to its p0 and
    p_ext: the two methods (P4 FEM, DOP853 shooting) agree to their discretisation
    (1e-8 on 96 cells; 1e-6 on 64). Shapes with a closing neck (r < 0.02 R) are left out:
    the uniform mesh does not resolve them."""
    embedded = [s for s in scanned if s["embedded"] and not s["neck_closing"]]
    assert len(embedded) >= 3
    for s, r in fem_check(embedded, 4.0, 0.48, cells=96):
        print(f"scan p0 {s['p0']:.9f}  FEM p0 {r.p0:.9f}  {r.klass}")
        assert r.converged
        assert abs(r.p0 - s["p0"]) < 1e-6 * max(1, abs(s["p0"]))
        assert abs(r.p_ext - s["p_ext"]) < 1e-6 * max(1, abs(s["p_ext"]))
        assert len(r.necks) == s["necks"] and not r.self_intersecting
        assert r.klass == s["class"]


def test_scanned_solutions_are_up_down_symmetric_roots(scanned):
    for s in scanned:
        prof = s["profile"]
        assert np.allclose(prof["r"], prof["r"][::-1], atol=1e-12)
        assert abs(np.cos(prof["psi"][len(prof["psi"]) // 2])) < 1e-6
