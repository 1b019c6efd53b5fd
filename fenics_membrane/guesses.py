"""Initial guesses: geometric profiles sampled in scaled arc length t = s / L.

A guess is a dict with arrays t, psi, kappa, r on [0, 1] (t increasing), the
length L, and optionally p0 and p_ext. The solver interpolates it onto its
mesh, so a guess (or a previous solution) may come from any mesh or degree.
"""

import math

import numpy as np

SAMPLES = 4001


def _cumulative(f, x):
    """Cumulative trapezoidal integral of samples f(x), starting at 0."""
    out = np.zeros_like(f)
    out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(x))
    return out


def from_parametric(theta, r, z, dr, dz, ddr, ddz):
    """A guess from a closed profile (r(theta), z(theta)), theta from pole to pole.

    r, z and their first and second derivatives are sampled on theta; r vanishes
    at both ends and the profile runs counter-clockwise (psi from 0 to pi).
    """
    speed = np.hypot(dr, dz)
    s = _cumulative(speed, theta)
    psi = np.unwrap(np.arctan2(dz, dr))
    k1 = (dr * ddz - dz * ddr) / speed**3
    with np.errstate(divide="ignore", invalid="ignore"):
        k2 = np.where(r > 1e-12 * s[-1], np.sin(psi) / r, k1)
    return {"t": s / s[-1], "psi": psi, "kappa": k1 + k2, "r": r, "L": s[-1]}


def _scaled(guess, factor):
    """The guess for the profile scaled by factor (curvatures scale by 1/factor)."""
    return dict(guess, r=guess["r"] * factor, kappa=guess["kappa"] / factor, L=guess["L"] * factor)


def _area_volume(guess):
    t, r, psi, L = guess["t"], guess["r"], guess["psi"], guess["L"]
    return (2 * math.pi * L * _cumulative(r, t)[-1],
            math.pi * L * _cumulative(r**2 * np.sin(psi), t)[-1])


def to_area(guess, area):
    """Rescale a guess to the given area."""
    a, _ = _area_volume(guess)
    return _scaled(guess, math.sqrt(area / a))


def reduced_volume(guess):
    a, v = _area_volume(guess)
    return 3 * v / (4 * math.pi * (a / (4 * math.pi)) ** 1.5)


def spheroid(aspect, area, n=SAMPLES):
    """The spheroid with polar over equatorial semi-axis ratio `aspect`, of the given area.

    aspect < 1 is oblate, aspect > 1 prolate.
    """
    th = np.linspace(0, math.pi, n)
    a, c = 1.0, float(aspect)
    g = from_parametric(th, a * np.sin(th), -c * np.cos(th), a * np.cos(th), c * np.sin(th),
                        -a * np.sin(th), c * np.cos(th))
    return to_area(g, area)


def spheroid_aspect(vhat, shape):
    """The aspect ratio of the oblate or prolate spheroid of reduced volume vhat."""
    if vhat >= 1:
        return 1.0

    def vh(e):
        return reduced_volume(spheroid(e, 4 * math.pi, n=801))

    lo, hi = (1e-3, 1.0) if shape == "oblate" else (1.0, 1e3)
    for _ in range(60):  # bisection on log(aspect): vh falls away from 1 on both sides
        mid = math.sqrt(lo * hi)
        inside = vh(mid) > vhat
        if shape == "oblate":
            lo, hi = (lo, mid) if inside else (mid, hi)
        else:
            lo, hi = (mid, hi) if inside else (lo, mid)
    return math.sqrt(lo * hi)


def spheroid_of(vhat, area, shape):
    """The oblate or prolate spheroid of the given reduced volume and area."""
    return spheroid(spheroid_aspect(vhat, shape), area)


def sphere_s2(amplitude, area, n=SAMPLES):
    """The paper's start: the unit sphere perturbed by amplitude * P2(cos theta).

    rho(theta) = 1 + amplitude * P2(cos theta) in polar coordinates about the axis,
    rescaled to the area. amplitude > 0 elongates along the axis (prolate),
    amplitude < 0 flattens (oblate).
    """
    return sphere_harmonics({2: amplitude}, area, n)


def sphere_harmonics(amplitudes, area, n=SAMPLES):
    """The unit sphere perturbed by sum_l a_l P_l(cos theta), rescaled to the area.

    amplitudes: {l: a_l}. Odd l break the up-down symmetry (l = 3: a pear).
    """
    from numpy.polynomial import legendre
    th = np.linspace(0, math.pi, n)
    c, s = np.cos(th), np.sin(th)
    R, dR, ddR = np.ones_like(th), np.zeros_like(th), np.zeros_like(th)
    for l, a in amplitudes.items():
        P = legendre.Legendre.basis(int(l))
        d1, d2 = P.deriv(1)(c), P.deriv(2)(c)
        R += a * P(c)
        dR += a * (-s * d1)
        ddR += a * (s**2 * d2 - c * d1)
    # x = R sin, z = -R cos
    r = R * s
    z = -R * c
    dr = dR * s + R * c
    dz = -dR * c + R * s
    ddr = ddR * s + 2 * dR * c - R * s
    ddz = -ddR * c + 2 * dR * s + R * c
    r[0] = r[-1] = 0.0
    return to_area(from_parametric(th, r, z, dr, dz, ddr, ddz), area)


def from_profile(profile, length, p0=None, p_ext=None, w=None):
    """A guess from a solution's profile {s, psi, kappa, r} (any mesh or degree)."""
    s = np.asarray(profile["s"], dtype=float)
    g = {"t": s / s[-1], "L": float(length)}
    for k in ("psi", "kappa", "r"):
        g[k] = np.asarray(profile[k], dtype=float)
    if p0 is not None:
        g["p0"] = float(p0)
    if p_ext is not None:
        g["p_ext"] = float(p_ext)
    if w is not None:
        g["w"] = float(w)
    return g


def sphere(area):
    """The sphere of the given area, as exact functions of t."""
    R = math.sqrt(area / (4 * math.pi))
    return {"t": None, "L": math.pi * R, "psi": lambda t: math.pi * t,
            "kappa": lambda t: np.full_like(t, 2 / R), "r": lambda t: R * np.sin(math.pi * t)}


def make(kind, scene, amplitude=0.1):
    """The named guess for a scene: 'oblate', 'prolate' (spheroids) or 'sphere-s2'."""
    if kind in ("oblate", "prolate"):
        return spheroid_of(scene.reduced_volume, scene.area, kind)
    if kind == "sphere-s2":
        return sphere_s2(amplitude, scene.area)
    raise ValueError(f"unknown guess {kind!r}")
