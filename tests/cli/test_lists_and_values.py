"""Lists of values, the folder of plot and export, c_kappa = 0 at rest and a diagram's
shapes that are not membranes:

- a list flag (phase's and sweep's --w-values, --reduced-volumes, --angular-momenta) with
  an empty item, or a value given twice, is one line naming the flag, exit 2, in phase and
  sweep alike; the Python API refuses a repeated value too;
- phase's lines say how many solutions it checked only where it counted them (never "None
  checked");
- an --out that names a folder (ends in / or is one) puts plot's and export's files in it
  under the JSON's name;
- c_kappa = 0 at w = 0 (no bending, no rotation: every shape an equilibrium) is refused by
  Scene, so by solve, branch (a branch to it) and sweep, with one line saying why;
- diagram lists the branches of shapes through the axis apart and marks them in the JSON.

The CLI runs in-process (fenics_membrane.cli.main).
"""

import json
import math

import pytest
from conftest import one_error_line, run_cli as main
from mpi4py import MPI

from fenics_membrane import InputError, Scene, branch, phase, sweep
from fenics_membrane.studies import drivers

SMALL = ("--cells", 8, "--degree", 2)


@pytest.mark.parametrize("flag", ["--w-values", "--reduced-volumes"])
@pytest.mark.parametrize("command", ["phase", "sweep"])
@pytest.mark.parametrize("text, words", [("0.8,,0.7", "an empty item"),
                                         ("0.8,0.7,", "an empty item"),
                                         (",", "an empty item"),
                                         ("0.8,0.7,0.8", "gives 0.8 twice")])
def test_a_list_with_an_empty_item_or_a_repeat_is_refused(capsys, command, flag, text, words):
    other = {"--w-values": "0", "--reduced-volumes": "0.9"}
    args = dict(other, **{flag: text})
    code, stdout, err = main(capsys, command, *[x for kv in args.items() for x in kv], *SMALL)
    one_error_line(code, err, flag, words)
    assert stdout == ""


def test_the_python_api_refuses_a_repeated_value_as_the_cli_does():
    sc = Scene(reduced_volume=0.9, cells=8)
    with pytest.raises(InputError, match="vhat_values gives 0.9 twice"):
        sweep(sc, [0.0], [0.9, 0.9], comm=MPI.COMM_SELF)
    with pytest.raises(InputError, match="w_values gives 1.0 twice"):
        sweep(sc, [1.0, 0.0, 1.0], [0.9], comm=MPI.COMM_SELF)
    with pytest.raises(InputError, match="reduced_volumes gives 0.8 twice"):
        phase(sc, [0.8, 0.8], w_values=[0.0], comm=MPI.COMM_SELF)
    with pytest.raises(InputError, match="w_values gives 0.0 twice"):
        phase(sc, [0.8], w_values=[0.0, 0.0], comm=MPI.COMM_SELF)


@pytest.mark.parametrize("full", [[], ["--full-stability"]])
def test_phase_lines_name_the_checked_count_only_where_it_is_counted(capsys, full):
    code, stdout, err = main(capsys, "phase", "--w-values", 0, "--reduced-volumes", 0.8,
                             "--modes", 1, *SMALL, *full)
    assert code == 0, err
    (line,) = stdout.splitlines()
    assert "None" not in line and ("checked" in line) == (not full), line


@pytest.mark.parametrize("slash", ["/", ""])
def test_an_out_folder_holds_the_files_under_the_jsons_name(capsys, tmp_path, good, slash):
    _, path = good
    folder = tmp_path / "figs"
    folder.mkdir()
    code, stdout, err = main(capsys, "plot", path, "--out", f"{folder}{slash}")
    assert code == 0, err
    code, stdout2, err = main(capsys, "export", path, "--out", f"{folder}{slash}", "--n-theta", 8)
    assert code == 0, err
    names = sorted(p.name for p in folder.iterdir())
    assert names and all(n.startswith(path.stem + "_") for n in names), names
    assert {"good_profiles.png", "good_surface.pdf", "good_surface.xdmf",
            "good_profile.xdmf"} <= set(names)
    assert stdout.count(str(folder / "good_")) == 4 and stdout2.count(str(folder / "good_")) >= 2


def test_an_out_folder_that_does_not_exist_is_refused(capsys, tmp_path, good):
    _, path = good
    code, stdout, err = main(capsys, "plot", path, "--out", f"{tmp_path / 'none'}/")
    one_error_line(code, err, "no folder", str(tmp_path / "none"))


def test_c_kappa_0_at_rest_is_refused_with_the_reason(capsys, monkeypatch):
    for kw in (dict(c_kappa=0.0), dict(c_kappa=0.0, w=0.0, p_ext=-1.0),
               dict(c_kappa=0.0, w=1.0, angular_momentum=0.0)):
        with pytest.raises(InputError, match="c-kappa 0 needs a rotation.*every shape"):
            Scene(reduced_volume=0.8, **kw)
    for kw in (dict(c_kappa=0.0, w=1.0), dict(c_kappa=0.0, angular_momentum=2.0)):
        Scene(reduced_volume=0.8, **kw)  # rotating: a problem with its equilibria

    def refuse(*args, **kwargs):
        raise AssertionError("a solve ran")
    monkeypatch.setattr(drivers, "solve", refuse)
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--c-kappa", 0, *SMALL)
    one_error_line(code, err, "c-kappa 0 needs a rotation", "equilibrium")
    code, stdout, err = main(capsys, "branch", "--parameter", "c-kappa", "--reduced-volume",
                             0.8, "--from", 1, "--to", 0, "--step", 0.5, *SMALL)
    one_error_line(code, err, "--to", "c-kappa 0 needs a rotation")
    code, stdout, err = main(capsys, "sweep", "--c-kappa", 0, "--w-values", "1,0",
                             "--reduced-volumes", 0.9, *SMALL)
    one_error_line(code, err, "--w-values", "c-kappa 0 needs a rotation")


def test_a_python_branch_to_c_kappa_0_at_rest_is_refused_before_it_starts():
    """Not a 'converged' point at c_kappa = 0 where every shape is one: problem_for poses
    every value of the branch first."""
    sc = Scene(reduced_volume=0.8, cells=8)
    with pytest.raises(InputError, match="c-kappa 0 needs a rotation"):
        branch(sc, "c_kappa", 1.0, 0.0, 0.5, comm=MPI.COMM_SELF)
    with pytest.raises(InputError, match="c-kappa 0 needs a rotation"):
        branch(sc, "c_kappa", None, None, None, values=[1.0, 0.5, 0.0], comm=MPI.COMM_SELF)


def test_c_kappa_0_in_rotation_still_solves(capsys):
    code, stdout, err = main(capsys, "sweep", "--c-kappa", 0, "--w-values", "1,2",
                             "--reduced-volumes", 0.9, *SMALL)
    assert code == 0 and "2 of 2 grid points" in stdout, err


def test_a_diagram_lists_its_shapes_through_the_axis_apart(capsys, tmp_path):
    """At rest over 0.6 .. 0.63 (P4/32) deflation finds one-point shapes through the axis
    beside the oblate, prolate and stomatocyte branches: listed after them with their mark,
    counted apart, and kept in the JSON with "embedded": false."""
    out = tmp_path / "d.json"
    code, stdout, err = main(capsys, "diagram", "--from", 0.6, "--to", 0.63, "--step", 0.03,
                             "--cells", 32, "--degree", 4, "--json", out)
    assert code == 0, err
    lines = stdout.splitlines()
    d = json.loads(out.read_text())
    flags = [b["embedded"] for b in d["branches"]]
    n, m = sum(flags), len(flags) - sum(flags)
    assert n >= 3 and m >= 1, flags
    assert lines[-1] == (f"{n} branches of embedded shapes; {m} more of shapes that cross the "
                         f"axis or intersect themselves (solutions of the equations, not "
                         f"membranes)")
    listed = lines[:-1]
    marked = ["[not a membrane: crosses the axis]" in line for line in listed]
    assert marked == [False] * n + [True] * m, listed
    # each line names its branch's index in the JSON, whose flag agrees with the mark
    for line, mark in zip(listed, marked):
        i = int(line.split()[1])
        assert d["branches"][i]["embedded"] is (not mark)
        if mark:
            assert all(p["crosses_axis"] or p["self_intersecting"]
                       for p in d["branches"][i]["points"])
    assert all(math.isfinite(p["p0"]) for b in d["branches"] for p in b["points"])
