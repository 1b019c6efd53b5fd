"""The stability of results and branches (attach, summary) and where an eigenvalue
changes sign along a branch (zero_crossing), on the second variation of
fenics_membrane/algorithms/stability.py."""


from mpi4py import MPI
from petsc4py import PETSc


from ..algorithms.stability import MIN_NODES, Stability, release, solver_for, stability



def attach(obj, modes=4, comm=MPI.COMM_WORLD, grading=0.0, n_eigs=4, after_point=None):
    """Set .stability (the JSON contract) on a Result or on every point of a Branch.

    Each converged point is solved again on its own mesh from its profile (Newton
    converges in one or two steps: the profile holds the P_k nodes) and its second
    variation is computed there. Points that did not converge, and the sphere (Vhat = 1,
    where the area and volume constraints are dependent), get None. after_point() is
    called after each point (the CLI's safe point for an interrupt on several ranks).
    """
    from . import arguments
    from .drivers import solve
    arguments.check(obj=obj, modes=modes, comm=comm, grading=grading, n_eigs=n_eigs)
    arguments.optional(after_point=after_point)
    points = obj.points if hasattr(obj, "points") else [obj]
    solver = st = None
    for p in points:
        if after_point and p is not points[0]:
            after_point()
        p.stability = None
        if p.converged and p.reason == "SPHERE_AT_VHAT_1":  # its discrete Vhat is below 1
            p.notes.append("stability: not computed at Vhat = 1 (the sphere, the only shape "
                           "of its area and volume)")
            continue
        if p.converged and p.c_kappa == 0:  # see cli.py: the index depends on the mesh
            p.notes.append("stability: not computed at c_kappa = 0 (without bending the "
                           "discrete second variation has spurious modes)")
            continue
        if not p.converged or p.reduced_volume >= 1 - 1e-9:
            continue
        if p.cells * p.degree < MIN_NODES:  # checked here: MUMPS on Debian 13 does not fail
            p.notes.append(f"stability: not computed: too few cells for the modes' "
                           f"constraints (cells x degree must be at least {MIN_NODES}; take "
                           f"more --cells)")
            continue
        solver, st, scene = solver_for(solver, st, p, grading, comm)
        again = solve(scene, guess=p, comm=comm, solver=solver)
        if not again.converged:
            p.notes.append(f"stability: the re-solve on its mesh did not converge ({again.reason})")
            continue
        st = st or Stability(solver)
        try:
            p.stability, _ = stability(solver, modes, n_eigs, st=st)
            release(comm)
        except PETSc.Error as e:  # a failed factorisation
            from ..core import interrupt
            if interrupt.pending:  # Ctrl-C inside PETSc (petsc4py 3.22 makes it an error)
                raise KeyboardInterrupt from None
            p.notes.append(f"stability: not computed: a factorisation failed (PETSc error "
                           f"{e.ierr}): too few cells for the modes' constraints? (take more "
                           f"--cells)")
            continue
        if "p_ext" in p.fixed:
            p.notes.append("stability: at fixed area and volume (the given p_ext fixed the "
                           "shape; the second variation at fixed p_ext, V free, is not computed)")
    return obj


def summary(res):
    """One line: the indices per mode at fixed w and fixed J, and the tumbling criterion."""
    if not res.stability:
        return "stability: not computed"
    s = res.stability
    parts = []
    for fixed in ("w", "J"):
        idx = ",".join(str(s["fixed_" + fixed][str(m)]["index"]) for m in s["modes"])
        state = "stable" if s["stable_fixed_" + fixed] else "UNSTABLE"
        parts.append(f"fixed {fixed}: {state} (index m=0..{s['modes'][-1]}: {idx})")
    line = "stability: " + "; ".join(parts)
    if res.inertia:
        line += (f"; I_zz={res.inertia['I_zz']:.6g} I_xx={res.inertia['I_xx']:.6g}"
                 + (" (I_zz < I_xx: tumbles)" if res.inertia["I_zz"] < res.inertia["I_xx"]
                    and res.w != 0 else ""))
    return line


def zero_crossing(scene, guess, lo, hi, m=0, fixed="w", tol=1e-4, comm=MPI.COMM_WORLD):
    """Where the lowest eigenvalue of mode m changes sign between reduced volumes lo and hi
    on the branch through guess (a Result near lo): regula falsi (Illinois) on
    lambda(Vhat), each value from a solve at fixed Vhat started from the nearest solution.
    Returns (Vhat, [(Vhat, lambda), ...] evaluated)."""
    from .drivers import solve
    from ..core.solver import ShapeSolver
    solver = ShapeSolver(scene.with_(reduced_volume=lo), comm)
    st, start, seen = None, guess, []

    def lam(v):
        nonlocal st, start
        res = solve(scene.with_(reduced_volume=v), guess=start, comm=comm, solver=solver)
        if not res.converged:
            raise RuntimeError(f"no solution at Vhat = {v} ({res.reason})")
        start = res
        if st is None:
            st = Stability(solver)
        else:
            st.update()
        value = st.mode(m, fixed, n_eigs=1)["eigenvalues"][0]
        seen.append((v, value))
        return value

    a, b = lo, hi
    fa, fb = lam(a), lam(b)
    if fa * fb > 0:
        raise ValueError(f"no sign change of the mode-{m} eigenvalue between {lo} and {hi}")
    small = 1e-8 * max(abs(fa), abs(fb))  # the eigenvalues' own accuracy, about
    while abs(b - a) > tol:
        c = b - fb * (b - a) / (fb - fa)
        fc = lam(c)
        if abs(fc) < small:
            return c, seen
        if fc * fb < 0:
            a, fa = b, fb
        else:
            fa /= 2  # Illinois: the retained end's value halved
        b, fb = c, fc
    return b - fb * (b - a) / (fb - fa), seen
