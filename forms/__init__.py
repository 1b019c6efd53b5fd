"""Pure UFL terms of the axisymmetric shape equation.

The profile curve is parametrised by the scaled arc length t = s / L on [0, 1],
so d/ds = (1/L) d/dt and ds = L dt. Every function here returns a UFL form (or
a UFL expression for the functionals) and knows nothing about meshes, solvers
or assembly. The scene adds up only the terms its parameters need.

Unknowns: the tilt angle psi, the mean curvature kappa = psi_s + sin(psi)/r,
the distance to the axis r; the reals L (profile length), p0 (tension, the
multiplier of the area) and p_ext (pressure, the multiplier of the volume).
Test functions: chi (psi slot), xi (kappa slot), eta (r slot).

All equations are multiplied by r, so nothing divides by r = 0 at the poles.
The whole weak form, built from these terms and solved, is demos/demo_weak_form.py;
the paper writes the shape equation as its eqs. (eq1)-(eq5).
"""

import math

import ufl


def d_s(f, L):
    """Derivative with respect to arc length, d/ds = (1/L) d/dt."""
    return f.dx(0) / L


def psi_relation(psi, kappa, r, chi, L, dx):
    """kappa = psi_s + sin(psi)/r, as (r psi_s - r kappa + sin psi) tested with chi_s.

    Testing with chi_s (chi(0) = 0) projects the first-order residual onto
    discontinuous P_{k-1}: a staggered grid, free of the odd-even mode of plain
    Galerkin.
    """
    return (r * d_s(psi, L) - r * kappa + ufl.sin(psi)) * d_s(chi, L) * L * dx


def r_relation(r, psi, eta, L, dx):
    """r_s = cos(psi), tested with eta_s (eta(0) = 0)."""
    return (d_s(r, L) - ufl.cos(psi)) * d_s(eta, L) * L * dx


def bending(psi, kappa, r, xi, L, c_kappa, dx):
    """Helfrich bending force, c_kappa ((1/r)(r kappa_s)_s + kappa^3/2 - 2 K kappa), times r.

    The second derivative is integrated by parts; the boundary term r kappa_s xi
    vanishes at the poles, so pole regularity of kappa is natural.
    r K = psi_s sin(psi).
    """
    return c_kappa * (-r * d_s(kappa, L) * d_s(xi, L)
                      + (r * kappa**3 / 2 - 2 * d_s(psi, L) * ufl.sin(psi) * kappa) * xi) * L * dx


def spontaneous_curvature(psi, kappa, r, xi, L, c_kappa, c0, dx):
    """The force of the spontaneous curvature c0, c_kappa c0 (2 K - c0 kappa / 2), times r.

    The energy c_kappa/2 int (kappa - c0)^2 dA is the Helfrich energy plus
    -c_kappa c0 int kappa dA + c_kappa c0^2 A / 2. For a normal displacement phi,
    d int kappa dA = int 2 K phi dA and dA' = int kappa phi dA, so these add
    -c_kappa c0 (2 K - c0 kappa / 2) to the first variation; the shape equation
    (minus the first variation, as `bending`) gains this term. With `bending` it is
    c_kappa ((1/r)(r kappa_s)_s + (kappa - c0)(kappa (kappa + c0)/2 - 2 K)).
    On a sphere of radius R it vanishes at c0 = 2/R. r K = psi_s sin(psi).
    """
    return c_kappa * c0 * (2 * d_s(psi, L) * ufl.sin(psi) - c0 * r * kappa / 2) * xi * L * dx


def area_difference(psi, xi, mu, L, dx):
    """The force of the multiplier mu of the area difference M = int kappa dA, mu 2 K, times r.

    d M = int 2 K phi dA for a normal displacement phi (see spontaneous_curvature), and
    mu enters the residual as p0 does with the area (the Lagrangian H - p0 A - p_ext V
    - mu M): so dE/dM0 = mu at a solution, and the SC model's c0-linear force is this
    term at mu = c_kappa c0. r K = psi_s sin(psi).
    """
    return mu * 2 * d_s(psi, L) * ufl.sin(psi) * xi * L * dx


def tension(kappa, r, xi, p0, L, dx):
    """Surface tension p0 kappa, times r."""
    return p0 * r * kappa * xi * L * dx


def pressure(r, xi, p_ext, L, dx):
    """Osmotic pressure p_ext, times r."""
    return p_ext * r * xi * L * dx


def centrifugal(psi, r, xi, rho, w, L, dx):
    """Centrifugal force of the rigid rotation w about the axis, times r.

    The shape equation has -rho w^2 r (r psi_s / 2 + 3/2 sin psi) on its left side;
    moved to the right and multiplied by r it reads + rho w^2 r^2 (...).
    """
    return rho * w**2 * r**2 * (r * d_s(psi, L) / 2 + 3 * ufl.sin(psi) / 2) * xi * L * dx


# Global functionals: the constraints are turning = pi, area = A, volume = V --------

def turning(psi, L, dx):
    """int psi_s ds, the total turning of the tangent; pi from pole to pole (pairs with L)."""
    return d_s(psi, L) * L * dx


def area(r, L, dx):
    """2 pi int r ds: the area of the surface of revolution (pairs with p0)."""
    return 2 * math.pi * r * L * dx


def volume(psi, r, L, dx):
    """pi int r^2 sin(psi) ds: the enclosed volume (pairs with p_ext)."""
    return math.pi * r**2 * ufl.sin(psi) * L * dx


def integrated_mean_curvature(kappa, r, L, dx):
    """M = int kappa dA (8 pi R on a sphere): the leaflets' area difference over their
    distance (pairs with mu in the BC and ADE models)."""
    return kappa * 2 * math.pi * r * L * dx


def bending_energy(psi, kappa, r, L, c_kappa, dx, c0=0):
    """Helfrich energy c_kappa/2 int (kappa - c0)^2 dA with dA = 2 pi r ds (c0 = 0: the
    form of c_kappa/2 int kappa^2 dA itself)."""
    k = kappa if isinstance(c0, (int, float)) and c0 == 0 else kappa - c0
    return c_kappa / 2 * k**2 * 2 * math.pi * r * L * dx


def moment_of_inertia(r, rho, L, dx):
    """I = rho int r^2 dA, the membrane's moment of inertia about the axis."""
    return rho * r**2 * 2 * math.pi * r * L * dx
