"""Pure UFL terms of the second variation at an axisymmetric equilibrium.

A normal displacement phi(s, theta) = u(s) cos(m theta) of the profile (psi, r) is
written as the exact perturbed surface at one angle theta, in the local cylindrical
frame (e_r, e_theta, e_z) (an orthonormal, right-handed frame that turns with theta):

    X = (r + phi sin psi) e_r + (z - phi cos psi) e_z,    outward normal n = (sin psi, 0, -cos psi),
    d/dtheta (A e_r + B e_theta + C e_z) = (A_theta - B) e_r + (B_theta + A) e_theta + C_theta e_z.

Its first and second derivatives give the metric, the normal and the second fundamental
form, hence kappa = -g^ij b_ij (2 on the unit sphere) and dA = |X_s x X_theta| ds dtheta,
with no hand-derived Hessian: ufl.derivative of these densities, taken twice at phi = 0,
is the Hessian. z itself never appears (only z_s = sin psi).

The displacement enters through `Perturbation`: phi and its derivatives at one angle,
with (c, s) = (cos m theta, sin m theta) given as numbers or Constants and beta ~ u_s a
second unknown (P_k Lagrange is not H^2: beta_s stands for u_ss).

Signs: the project's multipliers enter the Lagrangian as
    L = H - p0 A - p_ext V - (w^2/2) I_zz
(the shape equation of forms/__init__.py is dL = 0 with this sign; dF/dV = p_ext).
Every density is per ds dtheta; the caller multiplies by L dt and integrates theta.
"""

import ufl


def _cross(a, b):
    return ufl.as_vector([a[1] * b[2] - a[2] * b[1],
                          a[2] * b[0] - a[0] * b[2],
                          a[0] * b[1] - a[1] * b[0]])


class Perturbation:
    """phi = u c, phi_theta = -m u s, phi_thetatheta = -m^2 u c, phi_s = beta c,
    phi_ss = beta_s c, phi_stheta = -m beta s, at one angle with (c, s) given.

    beta (the L2 projection of u_s) stands for u_s everywhere, so that its strong pole
    conditions (beta = 0 for m = 0 and m >= 2) hold where the terms u_s / r need them.
    """

    def __init__(self, u, beta, m, c, s, L):
        u_s, beta_s = beta, beta.dx(0) / L
        self.phi, self.phi_s, self.phi_ss = u * c, u_s * c, beta_s * c
        self.phi_t, self.phi_tt, self.phi_st = -m * u * s, -m**2 * u * c, -m * u_s * s


def surface(psi, kappa, r, L, p):
    """The perturbed surface's derivatives at one angle: dict of X_s, X_t, X_ss, X_st, X_tt
    (components in the local frame) and a = r + phi sin psi, the distance to the axis.

    psi_ss comes from the psi relation psi_s = kappa - sin(psi)/r (with r_s = cos psi):
    psi_ss = kappa_s - cos(psi) psi_s / r + sin(psi) cos(psi) / r^2. Measured on the
    oblate and prolate shapes at Vhat = 0.75 (P4): the neutral modes' eigenvalues fall as
    h^7 to h^8 with it, and only as h^4 with the cellwise second derivative of P_k psi.
    """
    psi_s = psi.dx(0) / L
    S, C = ufl.sin(psi), ufl.cos(psi)
    psi_ss = kappa.dx(0) / L - C * psi_s / r + S * C / r**2
    phi, phi_s, phi_ss, phi_t, phi_tt, phi_st = (p.phi, p.phi_s, p.phi_ss, p.phi_t, p.phi_tt,
                                                 p.phi_st)
    a = r + phi * S
    a_s = C + phi_s * S + phi * C * psi_s
    a_ss = -S * psi_s + phi_ss * S + 2 * phi_s * C * psi_s + phi * (-S * psi_s**2 + C * psi_ss)
    a_t, a_tt = phi_t * S, phi_tt * S
    a_st = phi_st * S + phi_t * C * psi_s
    d_s = S - phi_s * C + phi * S * psi_s
    d_ss = C * psi_s - phi_ss * C + 2 * phi_s * S * psi_s + phi * (C * psi_s**2 + S * psi_ss)
    d_t, d_tt = -phi_t * C, -phi_tt * C
    d_st = -phi_st * C + phi_t * S * psi_s
    v = ufl.as_vector
    return {"X_s": v([a_s, 0, d_s]), "X_t": v([a_t, a, d_t]), "X_ss": v([a_ss, 0, d_ss]),
            "X_st": v([a_st, a_s, d_st]), "X_tt": v([a_tt - a, 2 * a_t, d_tt]), "a": a}


def area_density(g):
    """|X_s x X_theta|: dA = area_density ds dtheta."""
    n = _cross(g["X_t"], g["X_s"])
    return ufl.sqrt(ufl.dot(n, n))


def mean_curvature(g):
    """kappa = -g^ij b_ij with the outward normal X_theta x X_s / |.| (2 on the unit sphere)."""
    Xs, Xt = g["X_s"], g["X_t"]
    n = _cross(Xt, Xs)
    N = n / ufl.sqrt(ufl.dot(n, n))
    E, F, G = ufl.dot(Xs, Xs), ufl.dot(Xs, Xt), ufl.dot(Xt, Xt)
    e, f, h = ufl.dot(g["X_ss"], N), ufl.dot(g["X_st"], N), ufl.dot(g["X_tt"], N)
    return -(G * e - 2 * F * f + E * h) / (E * G - F**2)


def bending(g, c_kappa, c0=0):
    """Helfrich energy density c_kappa/2 (kappa - c0)^2 |X_s x X_theta| (c0: the
    spontaneous curvature; c0 = 0 gives the form of c_kappa/2 kappa^2 itself)."""
    k = mean_curvature(g)
    if not (isinstance(c0, (int, float)) and c0 == 0):
        k = k - c0
    return c_kappa / 2 * k**2 * area_density(g)


def area_difference(g, mu):
    """The term -mu kappa |X_s x X_theta| of the Lagrangian (-mu M, M = int kappa dA: the
    multiplier of the BC and ADE models, as forms.area_difference)."""
    return -mu * mean_curvature(g) * area_density(g)


def area_difference_row(u, psi, L):
    """dM = int 2 K u dA per ds dtheta, divided by 2 pi (r K = psi_s sin psi)."""
    return 2 * psi.dx(0) / L * ufl.sin(psi) * u


def tension(g, p0):
    """-p0 times the area density (the multiplier of the area, project sign)."""
    return -p0 * area_density(g)


def centrifugal(g, rho, w):
    """-(w^2/2) rho a^2 |X_s x X_theta|: minus w^2/2 times I_zz about the axis."""
    return -w**2 / 2 * rho * g["a"]**2 * area_density(g)


def pressure(p, kappa, r, p_ext):
    """-p_ext times the volume to second order, V + int phi dA + 1/2 int kappa phi^2 dA
    (exact to second order for a normal displacement; needs no z)."""
    return -p_ext * (p.phi + kappa * p.phi**2 / 2) * r


def slope_constraint(u, beta, mu, L):
    """(beta - u_s) mu: its multiplier mu makes beta the L2 projection of u_s."""
    return (beta - u.dx(0) / L) * mu


def mass(u, v, r):
    """u v r: the normal displacement's int u v dA per ds dtheta (theta weight outside)."""
    return u * v * r


# First variations (rows of the constraints and of the low-rank terms), per ds dtheta with
# the mode's theta factor taken out --------------------------------------------------------

def area_row(u, kappa, r):
    """dA = int kappa phi dA."""
    return kappa * u * r


def volume_row(u, r):
    """dV = int phi dA."""
    return u * r


def inertia_row(u, psi, kappa, r, rho):
    """dI_zz = rho int (2 r sin psi + r^2 kappa) phi dA (m = 0)."""
    return rho * (2 * r * ufl.sin(psi) + r**2 * kappa) * u * r


def centroid_row(u, psi, kappa, r):
    """d int x dA = int (n_x + x kappa) phi dA for phi = u cos theta, over cos theta."""
    return (ufl.sin(psi) + r * kappa) * u * r


def product_of_inertia_row(u, psi, kappa, r, z, rho):
    """dI_xz = -rho d int x z dA = -rho int (n_x z + x n_z + x z kappa) phi dA (m = 1, cos
    family, z about the centroid), over cos theta."""
    return -rho * (ufl.sin(psi) * z - r * ufl.cos(psi) + r * z * kappa) * u * r
