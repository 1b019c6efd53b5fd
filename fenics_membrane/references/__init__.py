"""Independent references the tests and benchmarks check against.

    tables       the paper's tables, corrected, as package data
    baselines    the paper's finite differences and a shooting method, in SciPy
    scan         a completeness scan of the up-down symmetric equilibria by shooting
"""

from ..core.lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "paper_tables": "tables",
})
