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


def spheroid_reduced_volume(aspect):
    """The reduced volume of the spheroid of polar over equatorial semi-axis ratio
    `aspect`, in closed form (semi-axes 1 and c: V = 4 pi c / 3, and the area
    A = 2 pi (1 + c^2 atanh(e) / e), e^2 = 1 - c^2, oblate; A = 2 pi (1 + c asin(e) / e),
    e^2 = 1 - 1 / c^2, prolate)."""
    c = float(aspect)
    if abs(c - 1) < 1e-12:
        return 1.0
    if c < 1:
        e = math.sqrt(1 - c * c)
        area = 2 * math.pi * (1 + c * c * math.atanh(e) / e)
    else:
        e = math.sqrt(1 - 1 / (c * c))
        area = 2 * math.pi * (1 + c * math.asin(e) / e)
    return c / (area / (4 * math.pi)) ** 1.5


def spheroid_aspect(vhat, shape):
    """The aspect ratio of the oblate or prolate spheroid of reduced volume vhat."""
    if vhat >= 1:
        return 1.0
    lo, hi = (1e-3, 1.0) if shape == "oblate" else (1.0, 1e3)
    for _ in range(60):  # bisection on log(aspect): Vhat falls away from 1 on both sides
        mid = math.sqrt(lo * hi)
        inside = spheroid_reduced_volume(mid) > vhat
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


def from_tangent(psi, dpsi, area, n=SAMPLES):
    """The closed profile whose tangent angle is psi(t) (dpsi its derivative), t = s / L in
    [0, 1], rescaled to the area; None if r is not positive inside.

    psi(1 - t) = pi - psi(t) closes the profile (r(1) = int cos psi = 0) with its two
    halves mirror images: an up-down symmetric shape.
    """
    t = np.linspace(0, 1, n)
    p, dp = psi(t), dpsi(t)
    r = _cumulative(np.cos(p), t)
    r[-1] = 0.0
    if not (r[1:-1] > 0).all():
        return None
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where(r > 0, dp + np.sin(p) / r, 2 * dp)
    kappa[0], kappa[-1] = 2 * dp[0], 2 * dp[-1]
    return to_area({"t": t, "psi": p, "kappa": kappa, "r": r, "L": 1.0}, area)


def bead_chain_psi(bulbs, depth, stretch=0.0):
    """The tangent angle of a chain of `bulbs` bulbs: psi = (1 - a) pi t + a pi/2 (1 -
    cos((2n - 1) pi t)) + stretch sin(2 pi t), a = depth in [0, 1) (0: the sphere, towards
    1 the necks close; psi then swings between 0 and pi 2n - 1 times); stretch > 0
    elongates the chain, < 0 squashes it. Returns (psi, dpsi)."""
    m, a, b = 2 * int(bulbs) - 1, float(depth), float(stretch)
    return (lambda t: (1 - a) * math.pi * t + a * math.pi / 2 * (1 - np.cos(m * math.pi * t))
            + b * np.sin(2 * math.pi * t),
            lambda t: (1 - a) * math.pi + a * math.pi**2 * m / 2 * np.sin(m * math.pi * t)
            + 2 * math.pi * b * np.cos(2 * math.pi * t))


def wave_psi(k, amplitude):
    """psi = pi t + amplitude sin(2 k pi t): the sphere with k waves of its tangent angle
    (k = 1: spheroid-like; amplitude > 0 prolate, < 0 oblate). Returns (psi, dpsi)."""
    return (lambda t: math.pi * t + amplitude * np.sin(2 * k * math.pi * t),
            lambda t: math.pi + 2 * k * math.pi * amplitude * np.cos(2 * k * math.pi * t))


def at_reduced_volume(family, vhat, area, hi=1.0, tol=1e-4):
    """family(x) -> (psi, dpsi), the sphere at x = 0 with Vhat falling as x grows towards
    hi: the member of reduced volume vhat (bisection on x), or None if the family does not
    reach it while r stays positive."""
    lo, up = 0.0, float(hi)
    for _ in range(40):
        mid = 0.5 * (lo + up)
        g = from_tangent(*family(mid), area, n=801)
        if g is not None and reduced_volume(g) > vhat:
            lo = mid
        else:
            up = mid
    g = from_tangent(*family(lo), area)
    return g if g is not None and abs(reduced_volume(g) - vhat) < tol * 10 else None


def bead_chain(bulbs, vhat, area, stretch=0.0):
    """The chain of `bulbs` bulbs (bead_chain_psi) of the given reduced volume and area,
    its neck depth chosen for vhat; None if the family does not reach vhat."""
    return at_reduced_volume(lambda a: bead_chain_psi(bulbs, a, stretch), vhat, area)


def wave(k, sign, vhat, area):
    """The sphere with k waves of its tangent angle (wave_psi) of the given reduced volume
    and area, its amplitude of the given sign chosen for vhat; None if not reached."""
    return at_reduced_volume(lambda x: wave_psi(k, 1.5 * sign * x), vhat, area)


def with_multipliers(guess, p0, w=0.0, rho=1.0):
    """The guess with the tension p0 and the pressure from the virial identity of the
    equilibria, 2 p0 A + 3 p_ext V + 2 rho w^2 I = 0 (I = int r^2 dA): the starting
    multipliers of Newton (by default it starts from p0 = 6 c_kappa / R^2, where the
    spheroids leave the sphere; a chain's necks need larger tensions)."""
    t, r, L = guess["t"], guess["r"], guess["L"]
    area, volume = _area_volume(guess)
    inertia = 2 * math.pi * L * _cumulative(r**3, t)[-1]
    return dict(guess, p0=float(p0),
                p_ext=float(-(2 * p0 * area + 2 * rho * w**2 * inertia) / (3 * volume)))


def ripple_psi(elongation, ripples):
    """psi = pi t + elongation sin(2 pi t) + sum_k a_k sin(2 k pi t), ripples = {k: a_k}
    (k >= 2): a spheroid-like shape (elongation > 0 prolate) with ripples along its
    profile, up-down symmetric. Returns (psi, dpsi)."""
    items = [(1, float(elongation))] + [(int(k), float(a)) for k, a in ripples.items()]
    return (lambda t: math.pi * t + sum(a * np.sin(2 * k * math.pi * t) for k, a in items),
            lambda t: math.pi + sum(2 * k * math.pi * a * np.cos(2 * k * math.pi * t)
                                    for k, a in items))


def random_ripples(count, vhat, area, modes=8, amplitude=0.4, c_kappa=1.0, w=0.0, rho=1.0,
                   seed=0):
    """`count` rippled prolates (ripple_psi) at the given reduced volume and area: ripple
    amplitudes a_k (k = 2 .. modes) uniform in [-amplitude, amplitude] from a seeded
    generator, the elongation chosen for vhat (bisection); draws whose family does not
    reach vhat are skipped. Each carries the tension of its ripples' wave number,
    p0 = c_kappa (2 pi k / L)^2, k the mean of 1 + k weighted by |a_k| (a ripple of
    wavelength l is where bending and tension balance: p0 ~ c_kappa (2 pi / l)^2), and
    the pressure from the virial identity (with_multipliers). Returns a list of
    (ripples, guess)."""
    rng = np.random.default_rng(seed)
    ks = np.arange(2, int(modes) + 1)
    out = []
    for _ in range(int(count)):
        rip = dict(zip(ks.tolist(), rng.uniform(-amplitude, amplitude, len(ks)).tolist()))
        g = rippled(rip, vhat, area, c_kappa, w, rho)
        if g is not None:
            out.append((rip, g))
    return out


def rippled(ripples, vhat, area, c_kappa=1.0, w=0.0, rho=1.0):
    """The rippled prolate (ripple_psi) with ripples = {k: a_k} at the given reduced volume
    and area, with the tension of its ripples' wave number and the virial pressure (see
    random_ripples); None if its family does not reach vhat."""
    g = at_reduced_volume(lambda x: ripple_psi(1.5 * x, ripples), vhat, area)
    if g is None:
        return None
    ks, a = np.array(list(ripples), dtype=float), np.array(list(ripples.values()), dtype=float)
    k = 1 + float(np.sum(np.abs(a) * ks) / max(np.sum(np.abs(a)), 1e-300))
    return with_multipliers(g, c_kappa * (2 * math.pi * k / g["L"]) ** 2, w, rho)
