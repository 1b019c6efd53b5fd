"""Studies built on the algorithms: what a user asks for.

    drivers      solve one scene; follow a branch (natural, arclength); points_at
    discover     the distinct solutions at one scene, and the passes that make starts
    options      the tuning of discover's search and of the phase diagram (dataclasses)
    bifurcation  branch points on m = 0 and switching onto the other branch
    spectra      stability attached to results and branches, eigenvalue zero crossings
    adapt        adaptive meshes from an a-posteriori estimate
    diagram      deflated continuation: every branch over one parameter
    phase        phase diagrams: the lowest-energy stable state over (w or J, Vhat)
    transitions  transition lines and families (oblate, prolate, stomatocyte)
    energy       energy crossings of branches
    sweep        many independent solves over (w, Vhat), spread over the ranks
    warm         fill the compiled-form cache
"""

from ..core.lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "solve": "drivers",
    "branch": "drivers",
    "arclength": "drivers",
    "points_at": "drivers",
    "attach": "spectra",
})
