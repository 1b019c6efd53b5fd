"""The second variation of the bilayer-coupling (BC) and area-difference-elasticity (ADE)
models (fenics_membrane/algorithms/stability.py) against the independent numpy-only method of
fenics_membrane/references/second_variation_fd.py: finite differences of the full nonlinear
Lagrangian of the 3D surface, extended by the area-difference terms (M = int kappa dA of
the perturbed surface, on the (s, theta) grid):

    BC:   c_kappa/2 int (kappa - c0)^2 dA - p0 A - p_ext V - mu M    (constraint M = M0)
    ADE:  c_kappa/2 int (kappa - c0)^2 dA - p0 A - p_ext V + (k/2) (M - M0)^2,
          k = alpha pi c_kappa / (4 A),

with the equilibrium's p0, p_ext, mu (BC) and the scene's M0, k (ADE); nothing of the module
enters the independent side but these numbers and the converged profile. The module's
Stability.quadratic_form (for BC: K(u, u) with the density's -mu M; for ADE also the
rank-one term k (dM)^2 of m = 0 from its border row) must equal d^2 L / d eps^2 along
u cos(m theta) n for m = 0 and m = 2, and its m = 0 border rows dA, dV, dM the first
derivatives. Both equilibria have c0 != 0 (c0 R = 1) and mu != c_kappa c0 (the BC and
ADE shapes are not SC shapes).

Measured (P4, Vhat = 0.75 prolate, w = 0; `python3 -m pytest -s -q
tests/algorithms/test_ade_stability_fd.py`), relative differences on 32 -> 64 cells:
    BC  (Delta a = 1.19, mu = 4.36):           m = 0: 3.9e-7 -> 7.9e-9,  m = 2: 4.8e-8 -> 9.2e-10
    ADE (Delta a0 = 1.25, alpha = 2, mu = 0.22): m = 0: 3.7e-9 -> 4.9e-11, m = 2: 1.1e-7 -> 1.9e-9
(about h^6, as the SC test's), the rows dA, dV, dM to 1e-10. Leaving the area-difference
term out of the independent side changes the values by 5 to 110 %.
"""

import pytest

from fenics_membrane.references.second_variation_fd import Case, lagrangian, measures, taylor


C0 = 1.0  # c0 R (the unit scale: A = 4 pi, c_kappa = 1)

MODELS = {  # name: Scene fields; the SC prolate at c0 R = 1 has Delta a = 1.180
    "BC": dict(c0=C0, reduced_area_difference=1.19),
    "ADE": dict(c0=C0, reduced_area_difference=1.25, alpha=2.0),
}

# u = r^m (a0 + a1 z + a2 z^2 + a3 cos psi) as in second_variation_fd.Case, with a z^2 part:
# without it dA, dV and dM of m = 0 reduce to A/2, A/2 and 4 pi (Gauss-Bonnet) on the
# up-down symmetric shapes, whatever the row's weights away from the constant
COEFFICIENTS = {0: (0.5, -0.4, 0.3, 0.7), 2: (0.5, -0.4, 0.3, 0.7)}

# the fit of psi (series degree, nodes): the BC shape's curvature varies more (0.73 to 3.1
# against 1.4 to 3.5): (60, 160) fitted its kappa to 9e-5 only, (90, 240) to 8e-7 (64 cells)
FIT = {"BC": (90, 240), "ADE": (60, 160)}


def independent(case, model, m, u, **drop):
    """d^2 L / d eps^2 of the model's Lagrangian along u cos(m theta) n; drop: leave a
    term out (mu=0, ade=None) to show that it matters."""
    s = case.solver
    terms = {"c0": C0}
    if model == "BC":
        terms["mu"] = case.reals["mu"]
    else:
        terms["ade"] = (s.ade_stiffness(), s.reference_area_difference())
    terms.update(drop)
    return taylor(lambda e: lagrangian(case.P, u, m, e, case.reals, I0=case.I0, **terms), 2)


@pytest.fixture(scope="module")
def cases():
    out = {}
    for cells in (32, 64):
        for name, extra in MODELS.items():
            case = Case("prolate", 0.0, cells=cells, fit=FIT[name], **extra)
            assert case.solver.scene.model == name
            out[name, cells] = case
    return out


def test_equilibria_are_not_sc(cases):
    """mu differs from c_kappa c0 (the BC shape at the SC value of mu would be the SC shape),
    and ADE's mu is k (M0 - M)."""
    for name in MODELS:
        case = cases[name, 64]
        mu = case.reals["mu"]
        assert abs(mu - C0) > 0.1, (name, mu)
        if name == "ADE":
            s = case.solver
            M = measures(case.P, 0 * case.P.s, 0, 0.0)["M"]
            k, M0 = s.ade_stiffness(), s.reference_area_difference()
            assert abs(mu - k * (M0 - M)) < 1e-8 * abs(mu), (mu, k * (M0 - M))


def test_second_variation_against_fd(cases):
    """m = 0 and m = 2, fixed w (w = 0): the module's quadratic form equals the independent
    second derivative to 1e-6 relative (the SC test's tolerance), and the area-difference
    term is visible: leaving it out of the independent side changes the value by far more.
    The difference falls with the mesh (32 -> 64 cells)."""
    print(f"\n{'model':5s} {'cells':>5s} {'m':>2s} {'module':>18s} {'independent':>18s} "
          f"{'rel diff':>9s} {'w/o term':>9s}")
    diffs = {}
    for (name, cells), case in cases.items():
        # the solver's kappa against its psi, largest in the pole cells (as in the SC test)
        assert case.kappa_misfit < (1e-4 if cells == 32 else 1e-6), (name, cells,
                                                                      case.kappa_misfit)
        for m in (0, 2):
            u = case.set_u(m, COEFFICIENTS[m])
            q = case.st.quadratic_form(m, "w", case.u_ufl)
            fd = independent(case, name, m, u)
            without = independent(case, name, m, u, **({"mu": 0.0} if name == "BC"
                                                        else {"ade": None}))
            rel, effect = abs(q - fd) / abs(fd), abs(without - fd) / abs(fd)
            diffs[name, cells, m] = rel
            print(f"{name:5s} {cells:5d} {m:2d} {q:18.12g} {fd:18.12g} {rel:9.1e} {effect:9.1e}")
            assert effect > 1e-2, (name, cells, m, effect)
            if cells == 64:
                assert rel < 1e-6, (name, m, q, fd)
    for name in MODELS:
        for m in (0, 2):
            assert diffs[name, 64, m] < diffs[name, 32, m] / 16, (name, m, diffs)


def test_constraint_rows_against_fd(cases):
    """The m = 0 border rows dA, dV and dM (BC: the constraint; ADE: the rank-one term's
    row) applied to u, against the independent first derivatives; m = 2 has no such rows
    (dA, dV, dM vanish for cos 2 theta)."""
    for name in MODELS:
        case = cases[name, 64]
        _, border = case.st.border(0, "w")
        corners = {key: c for key, _, c in border}
        assert corners["area_difference"] == (0.0 if name == "BC"
                                              else -1 / case.solver.ade_stiffness())
        rows = case.rows(0, COEFFICIENTS[0], fixed="w")
        assert {"area", "volume", "area_difference"} <= set(rows)
        for key, (module, fd) in rows.items():
            print(f"{name}, m = 0, d {key}: module {module:.12g}, independent {fd:.12g}")
            assert abs(module - fd) < 1e-8 * max(1.0, abs(fd)), (name, key, module, fd)
        _, border2 = case.st.border(2, "w")
        assert border2 == []
        u2 = case.set_u(2, COEFFICIENTS[2])
        for key in ("A", "V", "M"):
            d = taylor(lambda e, key=key, P=case.P, u2=u2: measures(P, u2, 2, e)[key], 1)
            assert abs(d) < 1e-10, (name, key, d)
