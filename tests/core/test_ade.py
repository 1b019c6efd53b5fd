"""The bilayer-coupling (BC) and area-difference-elasticity (ADE) models, serially and on 2 ranks.

M = int kappa dA (8 pi R on a sphere), Delta a = M / (8 pi R). BC fixes M = M0 with the
multiplier mu; ADE adds (k/2) (M - M0)^2, k = alpha pi c_kappa / (4 A). Convention (as p0
and p_ext): the Lagrangian is E - p0 A - p_ext V - mu M, so the residual gains + mu 2 K
(forms.area_difference) and dE/dM0 = mu. The SC energy c_kappa/2 int (kappa - c0)^2 dA
is H - c_kappa c0 M + c_kappa c0^2 A / 2: an SC solution is the BC solution at its own
M with mu = +c_kappa c0 and p0 lower by c_kappa c0^2 / 2, an exact identity of the
discrete equations (the same forms). A BC and an ADE solve on two ranks (the fifth real
mu on the last rank) match the serial ones, with Keller's bordering and with the LU of
the whole bordered matrix.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import math

import numpy as np
import pytest
from conftest import assert_collective, assert_parameter_derivatives
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, ShapeSolver, solve
from fenics_membrane.geometry import guesses
from fenics_membrane.core.scene import InputError
from fenics_membrane.core.solver import NR, PARAMETERS
from fenics_membrane.algorithms.stability import Stability


COMM = MPI.COMM_SELF

# area and c_kappa off the unit scale, so that the units of M0, mu and k are checked too
BASE = Scene(reduced_volume=0.75, area=9.0, c_kappa=1.5, cells=16, degree=4)

C0 = 0.7


@pytest.fixture(scope="module")
def pair():
    """SC at c0 = 0.7 and BC at c0 = 0 with the SC solution's reduced area difference."""
    sc = solve(BASE.with_(c0=C0), "oblate", comm=COMM)
    bc = solve(BASE.with_(reduced_area_difference=sc.reduced_area_difference), sc, comm=COMM)
    assert sc.converged and bc.converged, (sc.summary(), bc.summary())
    return sc, bc


def test_terms_and_reals():
    """No area-difference term or real in the SC model; one of each in BC and ADE."""
    assert ShapeSolver(BASE.with_(cells=4), COMM).nr == NR
    for extra in (dict(reduced_area_difference=1.1), dict(reduced_area_difference=1.1, alpha=2.0)):
        s = ShapeSolver(BASE.with_(cells=4, **extra), COMM)
        assert s.nr == NR + 1 and "area_difference" in s.terms
        assert s.n_global == s.n_fields + NR + 1


def test_bc_reproduces_sc(pair):
    """The same shape, mu = +c_kappa c0, p0_BC = p0_SC - c_kappa c0^2 / 2, the same p_ext,
    and E_SC = H - c_kappa c0 M + c_kappa c0^2 A / 2."""
    sc, bc = pair
    c = BASE.c_kappa
    assert bc.model == "BC" and sc.model == "SC" and sc.area_difference_multiplier is None
    assert bc.reduced_area_difference == pytest.approx(sc.reduced_area_difference, abs=1e-12)
    assert abs(bc.length - sc.length) < 1e-9
    for key in ("r", "psi", "kappa"):
        assert np.max(np.abs(np.subtract(bc.profile[key], sc.profile[key]))) < 1e-9, key
    print(f"mu {bc.area_difference_multiplier!r} (c_kappa c0 = {c * C0!r}), p0 {bc.p0!r} "
          f"(SC {sc.p0!r} - c c0^2/2 = {sc.p0 - c * C0**2 / 2!r})")
    assert bc.area_difference_multiplier == pytest.approx(c * C0, abs=1e-9)
    assert bc.p0 == pytest.approx(sc.p0 - c * C0**2 / 2, abs=1e-9)
    assert bc.p_ext == pytest.approx(sc.p_ext, abs=1e-9)
    M = 8 * math.pi * BASE.radius * bc.reduced_area_difference
    assert bc.energy == bc.bending_energy
    assert sc.energy == pytest.approx(bc.energy - c * C0 * M + c * C0**2 * BASE.area / 2,
                                      rel=1e-11)


def test_ade_tends_to_bc_as_alpha_grows(pair):
    """ADE at alpha -> BC, its distance falling as 1/alpha; ADE at alpha = 0 is SC (c0 = 0)."""
    sc, bc = pair
    diffs = []
    for alpha in (1e4, 1e5, 1e6):
        ade = solve(BASE.with_(reduced_area_difference=bc.reduced_area_difference, alpha=alpha),
                    bc, comm=COMM)
        assert ade.converged and ade.model == "ADE", ade.summary()
        diffs.append((abs(ade.p0 - bc.p0),
                      abs(ade.area_difference_multiplier - bc.area_difference_multiplier),
                      abs(ade.reduced_area_difference - bc.reduced_area_difference)))
    diffs = np.array(diffs)
    print("ADE - BC at alpha = 1e4, 1e5, 1e6 (p0, mu, Delta a):", diffs.tolist())
    assert np.all(np.abs(diffs[:-1] / diffs[1:] / 10 - 1) < 0.1), diffs
    zero = solve(BASE.with_(reduced_area_difference=1.2, alpha=0.0), sc, comm=COMM)
    plain = solve(BASE, sc, comm=COMM)
    assert zero.converged and plain.converged
    assert zero.area_difference_multiplier == 0.0
    for key in ("p0", "p_ext", "length", "energy", "reduced_area_difference"):
        assert getattr(zero, key) == pytest.approx(getattr(plain, key), rel=1e-10, abs=1e-10), key


@pytest.mark.parametrize("alpha", [None, 50.0])
def test_dE_dM0_is_the_multiplier(pair, alpha):
    """dE/dM0 = mu along BC (alpha None) and ADE solutions, E the model's energy, by
    central differences in Delta a0 with one Richardson step (error h^4). The discrete
    identity holds to the discretisation error: 1.9e-7 on P4/16, 9e-10 on P4/32 (h^8)."""
    sc, bc = pair
    a0 = bc.reduced_area_difference
    scene = BASE.with_(reduced_area_difference=a0, alpha=alpha, cells=32)
    mid = solve(scene, bc, comm=COMM)
    assert mid.converged

    def central(h):
        lo, hi = (solve(scene.with_(reduced_area_difference=a0 + d), mid, comm=COMM)
                  for d in (-h, h))
        assert lo.converged and hi.converged
        return (hi.energy - lo.energy) / (2 * h * 8 * math.pi * BASE.radius)

    h = 4e-5
    fd = (4 * central(h / 2) - central(h)) / 3
    mu = mid.area_difference_multiplier
    print(f"{mid.model}: dE/dM0 {fd!r}, mu {mu!r}, relative difference {abs(fd - mu) / abs(mu):.1e}")
    assert abs(fd - mu) < 1e-8 * abs(mu)


@pytest.mark.parametrize("extra", [dict(reduced_area_difference=1.05),
                                   dict(reduced_area_difference=1.05, alpha=30.0)])
def test_parameter_derivative_is_the_residuals(extra):
    """derivative(name) = (F(p + h) - F(p - h)) / 2h at a fixed state (not a solution) for
    the parameters the area-difference row depends on."""
    sc = BASE.with_(cells=8, degree=3, c0=0.4, **extra)
    s = ShapeSolver(sc, COMM)
    g = guesses.make("oblate", sc)
    s.set_guess(dict(g, mu=0.3))
    X = s.state()
    names = [n for n in PARAMETERS if s.continuable(n) is None]
    assert ("alpha" in names) == ("alpha" in extra) and "reduced_area_difference" in names
    assert_parameter_derivatives(s, X, [n for n in ("reduced_area_difference", "alpha", "area",
                                                    "c_kappa") if n in names])


def test_bc_p0_converges_as_h_to_the_2k():
    """p0 of a BC oblate shape: P2 on 16 and 32 cells against P4 on 32, order 4."""
    scene = BASE.with_(reduced_area_difference=1.04)
    ref = solve(scene.with_(cells=32), "oblate", comm=COMM)
    errs = [abs(solve(scene.with_(cells=n, degree=2), ref, comm=COMM).p0 - ref.p0)
            for n in (16, 32)]
    order = math.log2(errs[0] / errs[1])
    print(f"BC p0 errors P2/16, P2/32: {errs}, order {order:.2f}")
    assert 3.6 < order < 4.4


def test_sphere_and_bad_input():
    """At Vhat = 1 the BC model has the sphere only at Delta a0 = 1; bad input is one line."""
    sphere = solve(BASE.with_(reduced_volume=1.0, reduced_area_difference=1.0), comm=COMM)
    assert sphere.converged and sphere.reduced_area_difference == pytest.approx(1, abs=1e-9)
    other = solve(BASE.with_(reduced_volume=1.0, reduced_area_difference=1.1), comm=COMM)
    assert not other.converged and other.reason == "NO_EQUILIBRIUM_AT_VHAT_1"
    with pytest.raises(InputError, match="needs a reduced area difference"):
        Scene(alpha=1.0)
    with pytest.raises(InputError, match="alpha must be non-negative"):
        Scene(reduced_area_difference=1.0, alpha=-1.0)
    with pytest.raises(InputError, match="finite"):
        Scene(reduced_area_difference=math.nan)


def test_second_variation_of_bc_is_sc_with_the_constraint_dm(pair):
    """The second variations of SC and of BC at the same shape have the same density (the
    term -mu M at mu = c_kappa c0 is the SC energy's c0-linear part): equal spectra for
    m = 2; for m = 0 BC adds the constraint dM = 0, so its eigenvalues interlace the SC
    ones (the SC's second, 939, is removed); ADE's rank-one term k (dM)^2 tends to that
    constraint as alpha grows. The row dM itself: Gauss-Bonnet."""
    sc, bc = pair
    spectra = []
    for scene, guess in ((BASE.with_(c0=C0), sc),
                         (BASE.with_(reduced_area_difference=bc.reduced_area_difference), bc),
                         (BASE.with_(reduced_area_difference=bc.reduced_area_difference,
                                     alpha=1e6), bc)):
        s = ShapeSolver(scene, COMM)
        assert solve(scene, guess, comm=COMM, solver=s).converged
        st = Stability(s)
        spectra.append({m: st.mode(m, "w", n_eigs=3) for m in (0, 2)})
        if scene.model == "BC":  # the row dM at the uniform displacement u = 1 is
            # int 2 K dA = 8 pi (Gauss-Bonnet), whatever the shape
            one = fem.Function(st.W)
            one.sub(0).interpolate(lambda x: np.ones_like(x[0]))
            row = st._row("area_difference", st._set_mode(0))
            gauss_bonnet = COMM.allreduce(row @ one.x.array[: st.n_owned])
            assert abs(gauss_bonnet - 8 * math.pi) < 1e-8, gauss_bonnet
    (a, b, c) = spectra
    print("m = 0 eigenvalues SC, BC, ADE(1e6):", [x[0]["eigenvalues"] for x in spectra])
    assert a[2]["index"] == b[2]["index"] == 1
    assert np.allclose(a[2]["eigenvalues"], b[2]["eigenvalues"], rtol=1e-9)
    sc0, bc0 = np.array(a[0]["eigenvalues"]), np.array(b[0]["eigenvalues"])
    assert a[0]["index"] == b[0]["index"] == 0
    assert np.all(sc0[:-1] - 1e-9 * abs(sc0[:-1]) <= bc0[:-1]) and np.all(bc0[:-1] <= sc0[1:] * (1 + 1e-9))
    assert abs(bc0[0] - sc0[0]) < 1e-9 * sc0[0] and bc0[1] > 2 * sc0[1]  # 939 is gone
    assert np.allclose(c[0]["eigenvalues"], bc0, rtol=1e-3)


def test_area_difference_and_alpha_on_the_command_line(tmp_path, capsys):
    """--area-difference and --alpha: the JSON fields; bad combinations are one line, exit 2."""
    import json

    from fenics_membrane import cli
    out = tmp_path / "ade.json"
    assert cli.main(["solve", "--reduced-volume", "0.75", "--area-difference", "1.04",
                     "--alpha", "5", "--cells", "16", "--degree", "4", "--quiet",
                     "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["model"] == "ADE" and d["alpha"] == 5.0 and d["reference_area_difference"] == 1.04
    M, M0 = (8 * math.pi * a for a in (d["reduced_area_difference"], 1.04))
    k = 5 * math.pi / (4 * 4 * math.pi)
    assert d["area_difference_multiplier"] == pytest.approx(k * (M0 - M), rel=1e-9)
    assert d["energy"] == pytest.approx(d["bending_energy"] + k / 2 * (M - M0) ** 2, rel=1e-12)
    # (sweep's --area-difference and --alpha: tests/studies/test_sweep_models.py)
    for argv, message in ((["solve", "--reduced-volume", "0.75", "--alpha", "5"], "needs a reduced"),
                          (["sweep", "--alpha", "5", "--w-values", "0", "--reduced-volumes",
                            "0.9"], "needs a reduced")):
        capsys.readouterr()
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err


def test_diagram_and_phase_in_the_area_difference_models():
    """diagram and phase in BC and ADE. Identities: the SC oblate at Vhat = 0.75 is the BC
    solution at its own area difference (mu = 0), so a BC diagram there holds it; ADE at
    alpha = 0 is the SC model, so its phase line is SC's, class and energy."""
    from fenics_membrane.studies import diagram, phase
    sc = Scene(cells=24, degree=4)
    ob = solve(sc.with_(reduced_volume=0.75), "oblate")
    d = diagram.diagram(sc.with_(reduced_area_difference=ob.reduced_area_difference),
                        "reduced_volume", [0.75], comm=MPI.COMM_SELF, rounds=0)
    pts = [p for b in d["branches"] for p in b["points"]]
    assert pts and all(p.model == "BC" for p in pts)
    hit = min(pts, key=lambda p: abs(p.p0 - ob.p0))
    assert abs(hit.p0 - ob.p0) < 1e-8 * abs(ob.p0) and abs(hit.area_difference_multiplier) < 1e-8
    vh = [0.7, 0.62]
    ref = phase.phase(sc, vh, w_values=[0.0], comm=MPI.COMM_SELF)["points"]
    ade = phase.phase(sc.with_(reduced_area_difference=1.0, alpha=0.0), vh, w_values=[0.0],
                      comm=MPI.COMM_SELF)["points"]
    assert [p["class"] for p in ref] == ["prolate", "oblate"]  # Seifert et al.'s line
    for a, b in zip(ade, ref):
        assert a["class"] == b["class"] and abs(a["energy"] - b["energy"]) < 1e-8 * b["energy"]


def test_ade_is_sc_at_the_effective_c0():
    """The ADE shape equation is SC's with c_kappa c0_eff = c_kappa c0 + mu, mu = k (M0 - M),
    i.e. c0_eff R = c0 R + (alpha pi / 2) (Delta a0 - Delta a): the SC solution at c0_eff from
    the ADE shape is that shape (profiles to 1e-10), with the same p_ext, p0 higher by
    c_kappa (c0_eff^2 - c0^2) / 2, and E_SC = H - c_kappa c0_eff M + c_kappa c0_eff^2 A / 2
    with H = E_ADE - (k/2)(M - M0)^2 + c_kappa c0 M - c_kappa c0^2 A / 2."""
    from fenics_membrane.studies.transitions import effective_c0
    sc = BASE.with_(reduced_volume=0.85, c0=0.3)
    a = solve(sc.with_(alpha=1.4, reduced_area_difference=2.4), "prolate", comm=COMM)
    R = math.sqrt(sc.area / (4 * math.pi))
    c0 = effective_c0(a) / R
    M, M0 = (8 * math.pi * R * d for d in (a.reduced_area_difference, 2.4))
    k = 1.4 * math.pi * sc.c_kappa / (4 * sc.area)
    assert a.converged and a.klass == "prolate"
    assert abs(c0 * R - (0.3 * R + 1.4 * math.pi / 2 * (2.4 - a.reduced_area_difference))) < 1e-12
    s = solve(sc.with_(c0=c0), a, comm=COMM)
    assert s.converged and s.model == "SC"
    for key in ("r", "z"):
        assert np.max(np.abs(np.asarray(a.profile[key]) - np.asarray(s.profile[key]))) < 1e-10
    assert abs(s.p_ext - a.p_ext) < 1e-9 * abs(a.p_ext)
    assert abs(s.p0 - a.p0 - sc.c_kappa * (c0**2 - 0.3**2) / 2) < 1e-9 * abs(s.p0)
    H = a.energy - k / 2 * (M - M0) ** 2 + sc.c_kappa * 0.3 * M - sc.c_kappa * 0.3**2 * sc.area / 2
    assert abs(s.energy - (H - sc.c_kappa * c0 * M + sc.c_kappa * c0**2 * sc.area / 2)) < 1e-9 * s.energy


@pytest.mark.mpi
@pytest.mark.parametrize("bordering, alpha", [("keller", None), ("full", 40.0)])
def test_bc_and_ade_on_two_ranks_match_serial(bordering, alpha):
    scene = Scene(reduced_volume=0.75, reduced_area_difference=1.04, alpha=alpha, cells=24,
                  degree=3)
    opts = PETSc.Options()
    opts["membrane_bordering"] = bordering
    try:
        out = [solve(scene, "oblate", comm=comm, solver=ShapeSolver(scene, comm))
               for comm in (MPI.COMM_WORLD, MPI.COMM_SELF)]
    finally:
        opts.delValue("membrane_bordering")
    par, ser = out
    keys = ("p0", "p_ext", "length", "area_difference_multiplier", "reduced_area_difference",
            "energy")
    close = all(abs(getattr(par, k) - getattr(ser, k)) <= 1e-10 * max(1.0, abs(getattr(ser, k)))
                for k in keys)
    assert_collective(par.converged and ser.converged and close and par.ranks == MPI.COMM_WORLD.size,
                      msg=f"{par.summary()} vs {ser.summary()}")
