"""Fill the compiled-form cache, so that later processes start warm.

FFCx compiles each form to C on first use and dolfinx keeps the result in its cache
(compat.cache_dir(): ~/.cache/fenics/membrane): a cold solve spends about 4 s there per set of terms and
degree, a warm one a few milliseconds per form. The forms depend on the terms a scene
needs (ShapeSolver.terms_of: bending, rotation, spontaneous curvature, area difference)
and on the degree, not on the mesh or the parameter values; so one tiny solver per term
set and degree compiles everything a later solve, branch or diagram of those needs, and
with stability=True the second-variation forms too. `fenics-membrane warm` runs it; the
install step (docs/install.md) and the image call it.
"""

import time

from mpi4py import MPI

# One scene per term set (names as ShapeSolver.terms_of gives them)
SCENES = {
    "rest": {},
    "rotating": {"w": 1.0},
    "spontaneous curvature": {"c0": 1.0},
    "spontaneous curvature, rotating": {"c0": 1.0, "w": 1.0},
    "area difference (BC, ADE)": {"c0": 1.0, "reduced_area_difference": 1.05},
    "area difference, rotating": {"c0": 1.0, "reduced_area_difference": 1.05, "w": 1.0},
    "area difference at c0 = 0": {"reduced_area_difference": 1.05},
    "pure fluid (c_kappa = 0)": {"c_kappa": 0.0, "w": 1.0},
}
DEGREES = (2, 4)


def warm(degrees=DEGREES, stability=True, comm=MPI.COMM_SELF, progress=None):
    """Compile the forms of every term set at each degree; returns [(degree, name,
    seconds)]. progress(degree, name, seconds) is called after each."""
    from .drivers import initial_guess
    from ..core.scene import Scene
    from ..core.solver import ShapeSolver
    from ..algorithms.stability import Stability
    done = []
    for k in degrees:
        for name, params in SCENES.items():
            t0 = time.perf_counter()
            scene = Scene(reduced_volume=0.75, cells=4, degree=k, **params)
            s = ShapeSolver(scene, comm)
            if stability and scene.c_kappa != 0:  # none without bending
                s.set_guess(initial_guess(scene, "oblate"))  # a shape to expand about
                Stability(s)
            done.append((k, name, time.perf_counter() - t0))
            if progress:
                progress(*done[-1])
    return done
