"""Algorithms on the problem interface (fenics_membrane.core.problem).

    continuation natural-parameter and pseudo-arclength continuation, fold location
    deflation    the deflation operator and the deflated search from a list of starts
    stability    the second variation for Fourier modes m: inertia counts and spectra
"""

from ..core.lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "Deflation": "deflation",
    "Stability": "stability",
    "natural": "continuation",
})
