"""Where the CLI writes: every output path is checked before the computation (one line, exit 2,
nothing computed or written), plot and export check every file they would write before
writing any, and a result that failed goes beside the file it would replace; a branch that
fails keeps its converged points.

The CLI runs in-process (fenics_membrane.cli.main).
"""

import json
import os
import time

import pytest
from conftest import one_error_line, one_line, run_cli as main


@pytest.mark.parametrize("args, words", [
    (["solve", "--reduced-volume", "0.8", "--json", "/nonexistent/x.json"], "no folder"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--csv", "/nonexistent/b.csv"],
     "no folder"),
    (["solve", "--reduced-volume", "0.8", "--json", "/tmp"], "folder"),
    (["solve", "--reduced-volume", "0.8", "--json", "/dev/null"], "not a regular file"),
])
def test_output_paths_are_checked_before_the_computation(capsys, args, words):
    t0 = time.process_time()
    code, out, err = main(capsys, *args)
    one_line(code, err, words)
    assert out == "" and time.process_time() - t0 < 2


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc")
@pytest.mark.parametrize("args", [
    ["solve", "--reduced-volume", 0.8, "--cells", 16, "--json", "/proc/x.json"],
    ["branch", "--from", 0.9, "--to", 0.85, "--step", 0.05, "--cells", 16, "--csv", "/proc/b.csv"],
    ["phase", "--w-values", 0, "--reduced-volumes", 0.9, "--modes", 1, "--cells", 16,
     "--plot", "/proc/p"],
])
def test_a_folder_where_no_file_can_be_made_is_refused_before_the_solve(capsys, args):
    """/proc passes access(W_OK) for root, but no file can be created there: it is refused
    before the solve (output.why_not_writable creates, and removes, the temporary folder
    the write will use), not found out by the write after the solve printed its result."""
    code, stdout, err = main(capsys, *args)
    one_error_line(code, err, "/proc", "not writable")
    assert stdout == ""


@pytest.mark.parametrize("command, kind, blocked", [
    ("export", "solve", "x_profile.xdmf"), ("export", "branch", "x_profile.h5"),
    ("plot", "solve", "x_surface.pdf"), ("plot", "branch", "x_branch.pdf"),
])
def test_plot_and_export_check_every_output_before_writing_any(capsys, tmp_path, good_json,
                                                               command, kind, blocked):
    """Only X_surface.xdmf (export) or X_surface.png (plot) was checked before writing: a
    folder in the way of X_profile.xdmf (or X_profiles.png, X_branch.pdf) was found after
    the surface's files were written, a half-written set. Guarded here: cli/common.py's _outputs names every
    file."""
    src = tmp_path / "in.json"
    d = good_json if kind == "solve" else {"schema": 2, "kind": "branch", "parameter":
                                           "reduced_volume", "completed": True, "folds": [],
                                           "points": [good_json, good_json]}
    src.write_text(json.dumps(d))
    out = tmp_path / "out"
    (out / blocked).mkdir(parents=True)
    code, stdout, err = main(capsys, command, src, "--out", out / "x")
    one_error_line(code, err, blocked, "folder")
    assert stdout == "" and os.listdir(out) == [blocked]


def test_a_result_that_failed_does_not_replace_a_file(capsys, tmp_path, good):
    path = tmp_path / "r.json"
    path.write_bytes(good[1].read_bytes())
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.75, "--cells", 16, "--json",
                        path, "-snes_max_it", 1)
    assert code == 1 and path.read_bytes() == good[1].read_bytes()
    other = tmp_path / "r.not-converged.json"
    assert not json.loads(other.read_text())["converged"] and any(str(other) in e for e in err)


def test_where_a_failed_result_would_go_is_checked_before_the_computation(capsys, tmp_path,
                                                                          good):
    """r.json exists and r.not-converged.json is a folder: one line naming it, exit 2,
    before any solve (not after it, when the failed result cannot be written)."""
    path = tmp_path / "r.json"
    path.write_bytes(good[1].read_bytes())
    (tmp_path / "r.not-converged.json").mkdir()
    t0 = time.process_time()
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.75, "--cells", 16, "--json",
                        path, "-snes_max_it", 1)
    one_line(code, err, "r.not-converged.json", "folder")
    assert time.process_time() - t0 < 1.0 and path.read_bytes() == good[1].read_bytes()


def test_a_branch_that_fails_keeps_its_converged_points(capsys, tmp_path):
    """The oblate branch on 16 cells stops near Vhat = 0.12: exit 1, and the JSON and CSV
    hold every converged point before it, and the failed one, marked."""
    path, table = tmp_path / "b.json", tmp_path / "b.csv"
    code, _, err = main(capsys, "branch", "--from", 0.6, "--to", 0.05, "--step", 0.05,
                        "--cells", 16, "--json", path, "--csv", table)
    d = json.loads(path.read_text())
    assert code == 1 and not d["completed"] and any("continuation stopped" in e for e in err)
    assert all(p["converged"] for p in d["points"][:-1]) and not d["points"][-1]["converged"]
    assert len(d["points"]) >= 10 and table.read_text().count("\n") == len(d["points"]) + 1
