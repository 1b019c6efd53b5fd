"""sweep in the BC and ADE models, tested by identities with the SC sweep.

An SC solution is the BC solution at its own reduced area difference with mu = 0, and
ADE at alpha = 0 is the SC model (k = 0: mu = k (M0 - M) = 0, no penalty)."""

import json

from mpi4py import MPI

from fenics_membrane import Scene
from fenics_membrane.studies.sweep import sweep


SC = Scene(cells=16, degree=4)

W, V = [0.0, 1.0], [0.9, 0.85]


def _sc():
    ref = sweep(SC, W, V, "oblate", comm=MPI.COMM_SELF)
    assert all(p is not None and p.model == "SC" for row in ref["points"] for p in row)
    return ref


def test_bc_at_the_sc_area_difference_and_ade_at_alpha_0():
    ref = _sc()
    p = ref["points"][1][0]  # w = 1, Vhat = 0.9
    bc = sweep(SC.with_(reduced_area_difference=p.reduced_area_difference), [1.0], V,
               "oblate", comm=MPI.COMM_SELF)["points"][0]
    assert all(q is not None and q.model == "BC" for q in bc)
    assert abs(bc[0].p0 - p.p0) < 1e-8 * abs(p.p0)
    assert abs(bc[0].area_difference_multiplier) < 1e-8
    # further down the branch the area difference stays the prescribed one (mu != 0)
    assert abs(bc[1].reduced_area_difference - p.reduced_area_difference) < 1e-10
    assert abs(bc[1].area_difference_multiplier) > 1e-3
    ade = sweep(SC.with_(reduced_area_difference=1.3, alpha=0.0), W, V, "oblate",
                comm=MPI.COMM_SELF)["points"]
    for row_a, row_s in zip(ade, ref["points"]):
        for a, s in zip(row_a, row_s):
            assert a.model == "ADE" and a.area_difference_multiplier == 0.0
            assert abs(a.p0 - s.p0) < 1e-8 * abs(s.p0)
            assert abs(a.reduced_area_difference - s.reduced_area_difference) < 1e-9


def test_sweep_area_difference_and_alpha_on_the_command_line(tmp_path, capsys):
    """sweep --area-difference (BC) and --alpha (ADE): the points in that model, mu printed."""
    from fenics_membrane import cli
    out = tmp_path / "bc.json"
    assert cli.main(["sweep", "--area-difference", "1.02", "--w-values", "0,0.5",
                     "--reduced-volumes", "0.9,0.88", "--cells", "16", "--degree", "4",
                     "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "mu=" in text and "4 of 4 grid points" in text
    d = json.loads(out.read_text())
    pts = [p for row in d["points"] for p in row]
    assert all(p["model"] == "BC" and abs(p["reduced_area_difference"] - 1.02) < 1e-10
               for p in pts)
    capsys.readouterr()
    assert cli.main(["sweep", "--alpha", "2", "--w-values", "0", "--reduced-volumes",
                     "0.9"]) == 2
    err = capsys.readouterr().err
    assert "needs a reduced" in err and len(err.strip().splitlines()) == 1, err
