# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: light
#       format_version: '1.5'
# ---

# # The mixed weak form of the shape equation, by hand
#
# This demo writes the weak form that fenics_membrane solves on the page, builds it with
# dolfinx from the pure-UFL terms of `forms/` (installed as `fenics_membrane.forms`), and
# solves it by a plain Newton method on the assembled bordered system, for one small case:
# a vesicle at rest (w = 0, c_kappa = 1) of area A = 4 pi and reduced volume
# Vhat = 3V / (4 pi) = 0.75 on the oblate branch, P2 on 64 cells. It prints the surface
# tension p0 and the pressure p_ext beside Table 1 of the paper, and beside
# `fenics_membrane.solve`, which does the same with PETSc SNES.
#
# ## The equations
#
# The profile curve (r(s), z(s)), s in [0, L], is described by its tilt angle psi, with
# r_s = cos psi, z_s = sin psi and the mean curvature kappa = psi_s + sin(psi)/r. In the
# scaled arc length t = s/L on [0, 1] (so d/ds = (1/L) d/dt and ds = L dt) the unknowns
# are psi, kappa, r in P_k and the three reals L, p0, p_ext. With test functions chi, xi,
# eta, every equation multiplied by r so that nothing divides by r = 0 at the poles:
#
# $$ \int (r\psi_s - r\kappa + \sin\psi)\, \chi_s \, ds = 0
#    \quad \forall \chi,\ \chi(0) = 0, $$
#
# $$ \int \Big[ -c_\kappa r \kappa_s \xi_s
#    + \Big( c_\kappa \big(\tfrac{r\kappa^3}{2} - 2\psi_s \sin\psi\, \kappa\big)
#    + p_0 r \kappa + p_{ext} r \Big) \xi \Big] ds = 0 \quad \forall \xi, $$
#
# $$ \int (r_s - \cos\psi)\, \eta_s \, ds = 0 \quad \forall \eta,\ \eta(0) = 0, $$
#
# with psi(0) = 0 and r(0) = r(L) = 0, and the three constraints that pair with the reals:
#
# $$ \int \psi_s\, ds = \pi \ (L), \qquad 2\pi \int r\, ds = A \ (p_0), \qquad
#    \pi \int r^2 \sin\psi\, ds = V \ (p_{ext}). $$
#
# The first and third equations are tested with chi_s and eta_s: that projects their
# first-order residuals onto discontinuous P_{k-1}, a staggered grid without the odd-even
# mode of plain Galerkin. The continuous problem has one redundant condition, so
# r(L) = 0 takes the place of the r relation tested at the far pole.
#
# ## Implementation

# +
import argparse
import math

import numpy as np
import ufl
from ufl.algorithms import expand_derivatives
from dolfinx import fem, mesh
from dolfinx.fem.petsc import assemble_matrix, assemble_vector
from mpi4py import MPI
from petsc4py import PETSc

from fenics_membrane import Scene, paper_tables, solve
from fenics_membrane.core import compat
from fenics_membrane.geometry import guesses
from fenics_membrane import forms

parser = argparse.ArgumentParser(description="the mixed weak form, built and solved by hand")
parser.add_argument("--cells", type=int, default=64)
parser.add_argument("--degree", type=int, default=2)
parser.add_argument("--vhat", type=float, default=0.75)
args = parser.parse_args()
# -

# The mesh of [0, 1] in t and the mixed space of (psi, kappa, r), three P_k fields
# (compat.mixed_space hides the one difference between dolfinx 0.5 and 0.9).

msh = mesh.create_interval(MPI.COMM_SELF, args.cells, [0.0, 1.0])
W = compat.mixed_space(msh, args.degree, 3)
u = fem.Function(W)
psi, kappa, r = ufl.split(u)
chi, xi, eta = ufl.TestFunctions(W)

# The three reals are dolfinx Constants, each wrapped once in a ufl.variable so that
# ufl.diff gives the residual's derivative with respect to it (the bordered columns).

consts = [fem.Constant(msh, PETSc.ScalarType(v)) for v in (1.0, 0.0, 0.0)]
L, p0, p_ext = (ufl.variable(k) for k in consts)
c_kappa = fem.Constant(msh, PETSc.ScalarType(1.0))
A, V = 4 * math.pi, args.vhat * 4 * math.pi / 3

# The residual is the sum of the terms of `forms/`, one function per physical term; one
# quadrature degree for all, so the Jacobian is the exact derivative of the residual.

dx = ufl.dx(metadata={"quadrature_degree": 5 * args.degree + 2})
F = (forms.psi_relation(psi, kappa, r, chi, L, dx)
     + forms.r_relation(r, psi, eta, L, dx)
     + forms.bending(psi, kappa, r, xi, L, c_kappa, dx)
     + forms.tension(kappa, r, xi, p0, L, dx)
     + forms.pressure(r, xi, p_ext, L, dx))
g = [forms.turning(psi, L, dx), forms.area(r, L, dx), forms.volume(psi, r, L, dx)]
targets = [math.pi, A, V]

# The blocks of the bordered Jacobian: dF/du by ufl.derivative, dF/d(L, p0, p_ext) by
# ufl.diff, the constraint rows dg/du, and the corner dg/dL (the constraints do not
# depend on p0 and p_ext).


def compiled(a: ufl.Form) -> "fem.Form":
    """The dolfinx form of a UFL form, its derivatives expanded."""
    return compat.form(expand_derivatives(a))


v = ufl.TestFunction(W)
F_form, J_form = compiled(F), compiled(ufl.derivative(F, u, ufl.TrialFunction(W)))
F_cols = [compiled(ufl.diff(F, x)) for x in (L, p0, p_ext)]
g_forms = [compiled(gi) for gi in g]
g_rows = [compiled(ufl.derivative(gi, u, v)) for gi in g]
g_dL = [compiled(ufl.diff(gi, L)) for gi in g]

# The strong conditions psi(0) = 0, r(0) = 0 and r(1) = 0 replace their rows by identity
# rows.

left = mesh.locate_entities_boundary(msh, 0, lambda x: np.isclose(x[0], 0.0))
right = mesh.locate_entities_boundary(msh, 0, lambda x: np.isclose(x[0], 1.0))
strong = np.concatenate([fem.locate_dofs_topological(W.sub(0), 0, left),
                         fem.locate_dofs_topological(W.sub(2), 0, left),
                         fem.locate_dofs_topological(W.sub(2), 0, right)])

# The bordered system in the unknowns X = (u, L, p0, p_ext): n field rows, then the three
# constraint rows. It is small, so Newton solves it densely.

n = u.x.array.size


def residual() -> np.ndarray:
    """F(u; L, p0, p_ext) with the strong rows, then g(u; L) - targets."""
    Fu = assemble_vector(F_form).array.copy()
    Fu[strong] = u.x.array[strong]
    gv = [fem.assemble_scalar(a) - t for a, t in zip(g_forms, targets)]
    return np.concatenate([Fu, gv])


def jacobian() -> np.ndarray:
    """The (n + 3) x (n + 3) bordered Jacobian, dense."""
    M = assemble_matrix(J_form)
    M.assemble()
    ai, aj, av = M.getValuesCSR()
    Jd = np.zeros((n + 3, n + 3))
    Jd[np.repeat(np.arange(n), np.diff(ai)), aj] = av
    for k, a in enumerate(F_cols):
        Jd[:n, n + k] = assemble_vector(a).array
    for k, (row, dL) in enumerate(zip(g_rows, g_dL)):
        Jd[n + k, :n] = assemble_vector(row).array
        Jd[n + k, n] = fem.assemble_scalar(dL)
    Jd[strong, :] = 0.0
    Jd[strong, strong] = 1.0
    return Jd


# The start: the oblate spheroid of the same area and reduced volume, its samples
# interpolated onto the mesh, and its length for L.

start = guesses.spheroid_of(args.vhat, A, "oblate")
for i, key in enumerate(("psi", "kappa", "r")):
    u.sub(i).interpolate(lambda x, f=start[key]: np.interp(x[0], start["t"], f))
u.x.array[strong] = 0.0
consts[0].value = start["L"]

# Newton's method: solve J dX = -F, update the fields and the reals, until the residual
# is at round-off. It converges quadratically in a few steps.

print(f"Newton, P{args.degree} on {args.cells} cells, Vhat = {args.vhat:g}")
for it in range(25):
    res = residual()
    norm = np.linalg.norm(res)
    print(f"{it:3d}  |F| = {norm:.3e}")
    if norm < 1e-10:
        break
    dX = np.linalg.solve(jacobian(), -res)
    u.x.array[:] += dX[:n]
    for k, d in zip(consts, dX[n:]):
        k.value = float(k.value) + d
else:
    raise SystemExit("Newton did not converge")

# The multipliers beside Table 1 (printed to 3 digits) and beside the package's own
# solve of the same scene (PETSc SNES on the same forms).

table = paper_tables()["table1_elastic_oblate"]
paper = dict(zip(table["Vhat"], zip(table["p0"], table["p_ext"])))
ref = solve(Scene(reduced_volume=args.vhat, cells=args.cells, degree=args.degree), "oblate")
p0_paper, pe_paper = paper.get(round(args.vhat, 2), (float("nan"), float("nan")))
print(f"{'':8} {'this demo':>14} {'solve()':>14} {'Table 1':>8}")
print(f"{'p0':8} {float(consts[1].value):14.8f} {ref.p0:14.8f} {p0_paper:8g}")
print(f"{'p_ext':8} {float(consts[2].value):14.8f} {ref.p_ext:14.8f} {pe_paper:8g}")
print(f"{'L':8} {float(consts[0].value):14.8f} {ref.length:14.8f}")
