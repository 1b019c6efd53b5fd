"""The generic starts (fenics_membrane/geometry/guesses.py): bead chains with n bulbs at the
scene's area and reduced volume, up-down symmetric, with multipliers that satisfy the virial
identity."""

import numpy as np


def test_the_generic_guesses_have_the_scenes_area_volume_and_bulbs():
    """guesses.bead_chain: n bulbs (maxima of r), up-down symmetric, at the asked area and
    reduced volume, measured on the curve rebuilt from psi (z = L int sin psi), and
    with_multipliers satisfies the virial identity."""
    import math

    from fenics_membrane.geometry import guesses
    trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 deprecates trapz (1.24 lacks trapezoid)
    A = 3.0
    for n in (2, 3, 4, 5):
        g = guesses.bead_chain(n, 0.7, A)
        t, r, psi, L = g["t"], g["r"], g["psi"], g["L"]
        z = np.concatenate([[0.0], np.cumsum(0.5 * (np.sin(psi[1:]) + np.sin(psi[:-1]))
                                            * np.diff(t))]) * L
        area = 2 * math.pi * trapz(r, t) * L
        volume = math.pi * abs(trapz(r**2, z))
        vhat = 3 * volume / (4 * math.pi * (area / (4 * math.pi)) ** 1.5)
        assert abs(area / A - 1) < 1e-6 and abs(vhat - 0.7) < 1e-3
        inner = r[1:-1]
        assert np.sum((inner[1:-1] > inner[:-2]) & (inner[1:-1] > inner[2:])) == n
        assert np.allclose(r, r[::-1], atol=1e-9 * r.max())
        m = guesses.with_multipliers(g, 20.0, w=2.0)
        inertia = 2 * math.pi * trapz(r**3, t) * L
        assert abs(2 * 20.0 * area + 3 * m["p_ext"] * volume + 2 * 4.0 * inertia) < 1e-3 * 20 * A
