"""The problem interface: all that continuation, deflation and the other algorithms see.

In the spirit of pacopy (a residual f(u, lambda), its parameter derivative, a Jacobian
solve, an inner product) and of defcon's BifurcationProblem (parameters by name,
functionals), a problem is a discrete nonlinear system F(X; p) = 0 whose unknowns X are
one PETSc vector and whose parameters p are named scalars. ShapeSolver
(fenics_membrane/core/solver.py) implements it; the algorithms never touch its layout.

    problem.parameters                  the names that can be varied
    problem.continuable(name)           None, or why `name` cannot be varied here
    problem.parameter(name)             its value
    problem.set_parameter(name, value)  change it (the discrete structure stays)
    problem.state() / set_state(X)      a copy of the unknowns / set them
    problem.residual(X, F)              F = F(X; p)
    problem.jacobian(X)                 assemble dF/dX at X ...
    problem.solve_linear(b, x)          ... and solve with it: x = (dF/dX)^-1 b
    problem.derivative(name)            dF/d(name) at the current state, a vector like X
    problem.inner(X, Y), norm(X)        the one inner product on states (assembled: it
                                        does not grow with the mesh)
    problem.newton(max_it=None)         Newton from the current state at the current
                                        parameters: (converged, reason, its, seconds)
    problem.residual_tolerances()       (atol, floor) of the residual's l2 norm there
    problem.functionals()               {name: value} of the current state
"""

from typing import Protocol

from petsc4py import PETSc


class Problem(Protocol):
    """The interface above, as a typing.Protocol (for type checkers and readers)."""

    parameters: tuple

    def continuable(self, name: str) -> "str | None": ...

    def parameter(self, name: str) -> float: ...

    def set_parameter(self, name: str, value: float) -> None: ...

    def state(self) -> PETSc.Vec: ...

    def set_state(self, X: PETSc.Vec) -> None: ...

    def residual(self, X: PETSc.Vec, F: PETSc.Vec) -> None: ...

    def jacobian(self, X: PETSc.Vec) -> None: ...

    def solve_linear(self, b: PETSc.Vec, x: PETSc.Vec) -> None: ...

    def derivative(self, name: str, out: "PETSc.Vec | None" = None) -> PETSc.Vec: ...

    def inner(self, X: PETSc.Vec, Y: PETSc.Vec) -> float: ...

    def norm(self, X: PETSc.Vec) -> float: ...

    def newton(self, max_it: "int | None" = None) -> tuple: ...

    def residual_tolerances(self) -> tuple: ...

    def functionals(self) -> dict: ...
