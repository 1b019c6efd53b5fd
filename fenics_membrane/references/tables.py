"""The paper's tables of p0 and p_ext, corrected for its printing errors, as package data.

fenics_membrane/references/data/paper_tables.json holds the tables of the paper (Table 1 and the
w-sweeps and w = 4 branches of Figs. 4-9), 3 significant digits as printed; its "about"
field says what was corrected. The tests (tests/conftest.py) and every demo (demos/) read
the tables through paper_tables().
"""

import json
import math
from importlib import resources
from typing import Any, Dict

_FILE = "data/paper_tables.json"


def paper_tables() -> Dict[str, Dict[str, Any]]:
    """Every table of the paper by name, e.g. paper_tables()["table1_elastic_oblate"]["p0"].

    Each table is a dict with "name", "source", the fixed parameters of the scene ("w",
    "c_kappa" or "Vhat"), the swept one as a list, and the lists "p0" and "p_ext".
    A new dict is returned on every call, so callers may change it.
    """
    text = resources.files("fenics_membrane.references").joinpath(_FILE).read_text(encoding="utf-8")
    return {t["name"]: t for t in json.loads(text)["tables"]}


def printed_tolerance(value: float) -> float:
    """Half a unit in the last printed digit of a table entry (0.005 for 13.8)."""
    text = repr(value)
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals)


def printed_as(ours: float, printed: float):
    """How ours, printed to the table's digits, is the table's entry: "rounded",
    "truncated" or None. The paper rounds most entries and truncates some (Fig. 5 at
    Vhat = 0.52 prints 13.8 for 13.8502; Table 1's pure-fluid prolate at Vhat = 0.99
    prints -5.57 for -5.5758)."""
    half = printed_tolerance(printed)
    if abs(ours - printed) <= half:
        return "rounded"
    if abs(math.trunc(ours / (2 * half)) * (2 * half) - printed) < 1e-3 * half:
        return "truncated"
    return None
