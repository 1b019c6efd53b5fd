"""Transition lines (fenics_membrane/studies/transitions.py): their slope against the Clapeyron
relation, and the c0 = 0 lines against Seifert et al. and the energy crossings."""

from fenics_membrane import Scene
from fenics_membrane.studies.energy import crossings
from fenics_membrane.studies.transitions import _energy_at, clapeyron_slope, family, lines_at


SCENE = Scene(cells=32, degree=4)


def _pieces(c0, names=("oblate", "prolate"), lo=0.62, hi=0.69):
    return {n: family(SCENE.with_(c0=c0), n, lo, hi, 0.01) for n in names}


def test_oblate_prolate_line_obeys_clapeyron():
    """Along the line E_oblate = E_prolate in the (v, c0) plane, dv*/dc0 =
    -(dE/dc0 difference) / (dE/dv difference), with dE/dc0 = -c_kappa (M - c0 A) and
    dE/dv = p_ext dV/dv: the slope from the crossings at c0 = +-0.02 (central
    differences, error O(0.02^2)) equals the one from the derivatives at c0 = 0."""
    at = {}
    for c0 in (-0.02, 0.0, 0.02):
        (row,) = lines_at(_pieces(c0))
        assert row["pair"] == ("oblate", "prolate")  # oblate below, prolate above
        at[c0] = row["reduced_volume"]
    assert abs(at[0.0] - 0.6511) < 5e-5  # Seifert et al. 0.652; two independent codes 0.6511
    fd = (at[0.02] - at[-0.02]) / 0.04
    p = _pieces(0.0)
    exact = clapeyron_slope(p["oblate"][0], p["prolate"][0], at[0.0])
    assert fd < 0  # c0 > 0 favours the prolate shapes (Seifert et al., Fig. 8)
    assert abs(fd - exact) < 5e-4 * abs(exact), (fd, exact)  # measured 6e-5


def test_stomatocyte_line_at_rest():
    """The stomatocyte/oblate transition at c0 = 0 (0.5912; Seifert et al. 0.592) from the
    families, equal to the crossing of the two branches (energy.crossings), and only on
    the lower envelope: the stomatocyte's upper part (before its fold) crosses nothing."""
    p = {n: family(SCENE.with_(cells=48), n, 0.57, 0.67, 0.01) for n in ("oblate",
                                                                          "stomatocyte")}
    rows = lines_at(p)
    assert [r["pair"] for r in rows] == [("stomatocyte", "oblate")]
    assert abs(rows[0]["reduced_volume"] - 0.5912) < 5e-5
    direct = [v for piece in p["stomatocyte"] for v in crossings(p["oblate"][0], piece)]
    assert min(abs(v - rows[0]["reduced_volume"]) for v in direct) < 1e-12


def test_ade_line_obeys_clapeyron():
    """The same in the ADE model (alpha = 1.4, c0 = 0) over (v, Delta a0), with
    dE/dDelta a0 = 8 pi R mu."""
    sc = SCENE.with_(alpha=1.4, reduced_area_difference=1.0)
    at, p = {}, None
    for da in (0.99, 1.0, 1.01):
        pieces = {n: family(sc.with_(reduced_area_difference=da), n, 0.67, 0.74, 0.01)
                  for n in ("oblate", "prolate")}
        (row,) = lines_at(pieces)
        assert row["pair"] == ("oblate", "prolate")
        at[da] = row["reduced_volume"]
        p = pieces if da == 1.0 else p
    fd = (at[1.01] - at[0.99]) / 0.02
    exact = clapeyron_slope(p["oblate"][0], p["prolate"][0], at[1.0], "reduced_area_difference")
    assert fd < 0  # a larger area difference favours the prolate shapes
    assert abs(fd - exact) < 5e-4 * abs(exact), (fd, exact)


def test_pear_line_one_locus_three_ways():
    """The pear pitchfork of the prolate shapes is one locus, whichever axis crosses it and
    in which model: at Vhat = 0.75 the ADE prolate (alpha = 1.4) followed in Delta a0 meets
    it at Delta a0*, where its effective spontaneous curvature c0 R + mu R / c_kappa equals
    the c0* at which the SC prolate followed in c0 meets it (an odd mode changes none of A,
    V and M, so the ADE and SC odd spectra at one shape agree); and the ADE prolate at
    Delta a0* followed down in Vhat from 0.99 (pear_line) meets it at Vhat = 0.75."""
    from fenics_membrane.studies.transitions import pear_line, pear_line_across
    sc = Scene(cells=16, degree=4)
    ade = sc.with_(alpha=1.4, reduced_area_difference=2.0)
    (a,) = pear_line_across(ade, "reduced_area_difference", [0.75], 2.0, 3.2, 0.1)
    (s,) = pear_line_across(sc, "c0", [0.75], 2.0, 4.0, 0.25)
    assert 2.0 < a["reduced_area_difference"] < 3.2 and 2.0 < s["c0"] < 4.0
    assert abs(a["c0_effective"] - s["c0"]) < 1e-7  # measured 1e-14
    (v,) = pear_line(ade, "reduced_area_difference", [a["reduced_area_difference"]])
    assert abs(v["reduced_volume"] - 0.75) < 1e-6  # measured 1e-15


def test_ade_stomatocyte_line_obeys_clapeyron():
    """The ADE stomatocyte/oblate line (alpha = 1.4), the stomatocytes reached from the SC
    one by arclength in Delta a0 (transitions._from_sc) and then in Vhat both ways: at
    Delta a0 = 0.85 it lies below the SC model's 0.5912 and moves down as Delta a0 grows
    (a smaller area difference favours the stomatocytes), with the Clapeyron slope
    (measured: 9e-4 relative at step 0.005, 5e-5 at 0.0025)."""
    sc = SCENE.with_(alpha=1.4, reduced_area_difference=0.85)
    at, keep = {}, None
    for da in (0.845, 0.85, 0.855):
        s = sc.with_(reduced_area_difference=da)
        p = {"stomatocyte": family(s, "stomatocyte", 0.55, 0.62, 0.005,
                                   via=("reduced_area_difference", None)),
             "oblate": family(s, "oblate", 0.55, 0.62, 0.005)}
        (row,) = lines_at(p)
        assert row["pair"] == ("stomatocyte", "oblate")
        at[da], keep = row["reduced_volume"], (p if da == 0.85 else keep)
    assert 0.57 < at[0.85] < 0.5912
    fd = (at[0.855] - at[0.845]) / 0.01
    lower = min((q for q in keep["stomatocyte"] if _energy_at(q, at[0.85]) is not None),
                key=lambda q: _energy_at(q, at[0.85]))
    exact = clapeyron_slope(lower, keep["oblate"][0], at[0.85], "reduced_area_difference")
    assert fd < 0 and abs(fd - exact) < 3e-3 * abs(exact), (fd, exact)
