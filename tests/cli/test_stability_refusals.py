"""One rule for the stability of c_kappa = 0 (no bending: the discrete second variation's
index depends on the mesh): solve, branch and diagram --stability and phase refuse it on
the command line with one line, and Python's phase likewise; diagram --stability without
--modes takes the default modes."""

import json

import pytest
from conftest import run_cli

from fenics_membrane import InputError, Scene, phase

SMALL = ["--cells", 8, "--degree", 4]


@pytest.mark.parametrize("args", [
    ["solve", "--reduced-volume", 0.8, "--w", 1, "--c-kappa", 0, "--stability"],
    ["branch", "--from", 0.8, "--to", 0.77, "--step", 0.03, "--w", 1, "--c-kappa", 0,
     "--stability"],
    ["diagram", "--from", 0.8, "--to", 0.77, "--step", 0.03, "--w", 1, "--c-kappa", 0,
     "--stability"],
    ["phase", "--w-values", 1, "--reduced-volumes", 0.8, "--c-kappa", 0],
])
def test_stability_at_c_kappa_0_is_refused(capsys, args):
    code, out, err = run_cli(capsys, *args, *SMALL)
    assert code == 2 and out == "" and len(err) == 1
    assert "c-kappa > 0" in err[0]


def test_phase_at_c_kappa_0_is_refused_in_python():
    with pytest.raises(InputError, match="c-kappa > 0"):
        phase(Scene(c_kappa=0.0, w=1.0, cells=8, degree=4), [0.8], w_values=[1.0])


def test_diagram_stability_without_modes_takes_four(capsys, tmp_path):
    out = tmp_path / "d.json"
    code, _, _ = run_cli(capsys, "diagram", "--from", 0.8, "--to", 0.77, "--step", 0.03,
                         "--stability", "--json", out, *SMALL)
    assert code == 0
    points = [p for b in json.loads(out.read_text())["branches"] for p in b["points"]]
    stable = [p for p in points if p["stability"]]
    assert stable and all(p["stability"]["modes"] == [0, 1, 2, 3, 4] for p in stable)


@pytest.mark.mpi
def test_diagram_stability_without_modes_on_two_ranks(capsys):
    from conftest import assert_collective, run_cli_on_ranks, shared_folder
    with shared_folder() as d:
        codes, errors, err = run_cli_on_ranks(capsys, [
            "diagram", "--from", "0.8", "--to", "0.77", "--step", "0.03", "--stability",
            "--cells", "8", "--degree", "4", "--json", f"{d}/d.json"])
        assert_collective(codes == [0, 0] and errors == 0, msg=f"{codes} {err}")
