"""The class of an axisymmetric equilibrium, from its profile: a pure function.

shape_class(profile, reduced_volume, radius) names the shape of a profile
{s, r, z, psi, kappa} (s from the lower pole, s = 0, to the upper, s = L; psi the
tangent angle, 0 at the lower pole and pi at the upper for a convex shape). R is the
radius of the sphere of the same area. The quantities it looks at:

- up-down symmetric: the profile is its own mirror image about its middle, r(s) =
  r(L - s) and z(s) + z(L - s) = z(0) + z(L), within SYMMETRY_TOL * R at every s;
- invaginated: z is not monotone along s, i.e. psi leaves [0, pi] by more than
  INVAGINATION_TOL (a dimple at a pole, or a pole pushed inside);
- bulbs: interior maxima of r with a prominence of at least BULB_DEPTH * R (the
  prominence as for the necks of fenics_membrane/geometry/diagnostics.py, applied to -r): how
  many bodies the shape has along its axis; necks between them are bulbs - 1 (shallow
  ripples of a tube, such as those of Fig. 5's dumbbell, are neither bulbs nor necks);
- height H = max z - min z and width W = 2 max r.

The classes, first match wins:

- "sphere": |Vhat - 1| < SPHERE_TOL;
- up-down symmetric shapes:
  - "bead chain": three or more bulbs (the class's `necks` = bulbs - 1);
  - "sand watch": two bulbs and H < 2 W (each half is oblate: two flattened bodies joined
    by a neck at the equator, Fig. 7 of the paper);
  - "prolate": two bulbs and H >= 2 W (the dumbbell, Fig. 5 and Table 1's prolate
    branch below Vhat of about 0.75), or one bulb and H > W (the prolate ellipsoid);
  - "oblate": one bulb and H <= W: the oblate ellipsoid and the biconcave discocyte
    (dimpled poles: invaginated but symmetric), widest at the equator;
- up-down asymmetric shapes:
  - "stomatocyte": invaginated (one pole region folded into the body);
  - "bead chain": three or more bulbs;
  - "pear": otherwise (one body, or two unequal bodies).

The paper's "oblique" branches (Figs. 8 and 9) are named after the branch, not the
shape: at Vhat = 0.85 and w = 4 Fig. 8's shape is a single up-down symmetric body
taller than wide ("prolate" here), below 0.5 it has four and more necks ("bead chain").
No geometric class "oblique" is defined here.
"""

import math

import numpy as np

from .diagnostics import NECK_DEPTH, _necks

SPHERE_TOL = 1e-4
SYMMETRY_TOL = 1e-3
INVAGINATION_TOL = 1e-3
BULB_DEPTH = 0.05
SAMPLES = 801


def _uniform(profile):
    """The profile resampled on SAMPLES equispaced s (linear interpolation)."""
    s = np.asarray(profile["s"], dtype=float)
    t = np.linspace(s[0], s[-1], SAMPLES)
    return t, {k: np.interp(t, s, np.asarray(profile[k], dtype=float)) for k in ("r", "z", "psi")}


def features(profile, radius):
    """The quantities the classes are made of (see the module docstring)."""
    _, p = _uniform(profile)
    r, z, psi = p["r"], p["z"], p["psi"]
    asym = max(np.abs(r - r[::-1]).max(), np.abs(z + z[::-1] - z[0] - z[-1]).max()) / radius
    bulbs = _bulbs(r, radius)
    return {"asymmetry": float(asym), "symmetric": bool(asym < SYMMETRY_TOL),
            "invaginated": bool(psi.min() < -INVAGINATION_TOL
                                or psi.max() > math.pi + INVAGINATION_TOL),
            "bulbs": bulbs, "height": float(z.max() - z.min()), "width": float(2 * r.max())}


def _bulbs(r, radius):
    """Interior maxima of r with a prominence of at least BULB_DEPTH * radius."""
    # _necks finds minima deeper than NECK_DEPTH * its radius argument: scale it
    return len(_necks(-r, radius * BULB_DEPTH / NECK_DEPTH))


def shape_class(profile, reduced_volume, radius):
    """The class of the profile's shape: (name, features), see the module docstring."""
    f = features(profile, radius)
    H, W, n = f["height"], f["width"], f["bulbs"]
    if abs(reduced_volume - 1) < SPHERE_TOL:
        name = "sphere"
    elif f["symmetric"]:
        if n >= 3:
            name = "bead chain"
        elif n == 2:
            name = "sand watch" if H < 2 * W else "prolate"
        else:
            name = "oblate" if H <= W else "prolate"
    elif f["invaginated"]:
        name = "stomatocyte"
    else:
        name = "bead chain" if n >= 3 else "pear"
    f["necks"] = max(n - 1, 0)
    return name, f
