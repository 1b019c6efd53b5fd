"""Profile geometry on NumPy: no dolfinx, no PETSc.

    guesses      initial profiles (spheroids, harmonics, bead chains, waves, ripples)
    limit        limit shapes: closed components touching at the axis, as starts
    diagnostics  necks, self-intersection, axis crossing of a profile
    classify     the shape class (oblate, prolate, stomatocyte, dumbbell, ...)
    inertia      principal moments of inertia of a surface of revolution
"""

from ..core.lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "shape_class": "classify",
    "shape_report": "diagnostics",
    "principal_moments": "inertia",
})
