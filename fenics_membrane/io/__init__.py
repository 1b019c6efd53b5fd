"""Input and output: result files, atomic writes, ParaView, figures.

    results      Result, Branch and every JSON/CSV reader and writer (schema-versioned)
    output       writes that are never half-done, and output errors every rank sees
    paraview     XDMF/VTX of the surface of revolution and of the profile
    surfaces     the closed surface of revolution as STL, PLY and a Surface Evolver datafile
    plotting     matplotlib figures in the paper's style
"""

from ..core.lazy import exports

__getattr__, __dir__, __all__ = exports(__name__, {
    "Result": "results",
    "Branch": "results",
    "load": "results",
    "load_start": "results",
    "save_json": "results",
    "save_csv": "results",
})
