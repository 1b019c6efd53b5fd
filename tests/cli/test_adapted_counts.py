"""What discover and diagram count and list is converged: with --adapt, a solution that
does not converge on its adapted mesh is not counted, not listed among discover's
solutions (kept apart in the JSON, not_converged), and a diagram's branch with no such
point is not counted; none converged is exit status 1."""

import json

import pytest
from conftest import run_cli

DISCOVER = ["discover", "--reduced-volume", 0.8, "--cells", 8, "--degree", 4, "--passes", "none"]


@pytest.mark.heavy
def test_solutions_that_do_not_adapt_are_not_counted(capsys, tmp_path):
    out = tmp_path / "d.json"
    code, stdout, _ = run_cli(capsys, *DISCOVER, "--adapt", "1e-300", "--max-cells", 64,
                              "--json", out)
    assert code == 1
    assert "0 distinct embedded solutions" in stdout
    d = json.loads(out.read_text())
    assert d["solutions"] == [] and d["not_converged"]
    assert not any(s["converged"] for s in d["not_converged"])


@pytest.mark.heavy
def test_every_listed_solution_converged(capsys, tmp_path):
    out = tmp_path / "d.json"
    code, stdout, _ = run_cli(capsys, *DISCOVER, "--adapt", 1, "--json", out)
    d = json.loads(out.read_text())
    assert all(s["converged"] for s in d["solutions"])
    assert code == (0 if d["solutions"] else 1)
    assert f"{d['embedded']} distinct embedded solutions" in stdout


def test_diagram_branches_that_do_not_adapt_are_not_counted(capsys, tmp_path):
    """The same for diagram: a branch none of whose points converged on its adapted mesh
    is kept in the JSON (converged false) and not counted; none counted is exit 1."""
    out = tmp_path / "d.json"
    code, stdout, _ = run_cli(capsys, "diagram", "--from", 0.8, "--to", 0.77, "--step", 0.03,
                              "--cells", 8, "--degree", 4, "--adapt", "1e-300", "--max-cells",
                              64, "--json", out)
    assert code == 1
    assert stdout.splitlines()[-1].startswith("0 branches of embedded shapes")
    d = json.loads(out.read_text())
    assert d["branches"] and not any(b["converged"] for b in d["branches"])
    assert not any(p["converged"] for b in d["branches"] for p in b["points"])
