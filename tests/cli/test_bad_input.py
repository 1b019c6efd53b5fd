"""Bad input to the CLI (docs/cli.md): one line on stderr and exit 2, before any solve,
nothing on stdout; options a command does not use are refused; an internal error is one line
too (exit 1). On 2 ranks the line is printed once and every rank exits alike.

Most cases run the CLI in-process (fenics_membrane.cli.main, one import for all);
the MPI ones run it on both ranks.

    mpirun -n 2 --allow-run-as-root --oversubscribe /usr/bin/python3 -m pytest -q -m mpi tests
"""

import json
import os

import pytest
from conftest import assert_collective, one_error_line, one_line, run_cli as main
from conftest import run_cli_on_ranks as _run
from mpi4py import MPI

from fenics_membrane import cli


comm = MPI.COMM_WORLD


@pytest.mark.parametrize("args, flag", [
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--w", "3"], "--w"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--p-ext", "3"], "--p-ext"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--angular-momentum", "3"],
     "--angular-momentum"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--start", "x.json"], "--start"),
    (["sweep", "--w-values", "0", "--reduced-volumes", "0.9", "--reduced-volume", "0.8"],
     "--reduced-volume"),
    (["discover", "--reduced-volume", "0.8", "--start", "x.json"], "--start"),
    (["discover", "--reduced-volume", "0.8", "--guess", "prolate"], "--guess"),
    (["discover", "--reduced-volume", "0.8", "--check"], "--check"),
    (["branch", "--parameter", "w", "--reduced-volume", "0.8", "--from", "0", "--to", "1",
      "--step", "0.5", "--w", "3"], "--w"),
    (["solve", "--reduced-volume", "0.8", "--guess-amplitude", "0.2"], "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess", "prolate", "--start", "x.json"], "--start"),
    (["solve", "--reduced-volume", "0.8", "--guess", "prolate", "--guess-harmonics", "2:0.1"],
     "--guess-harmonics"),
])
def test_options_a_command_does_not_use_are_refused(capsys, args, flag):
    code, out, err = main(capsys, *args)
    one_line(code, err, flag)
    assert out == ""


def test_branch_options_of_plot_and_export_are_refused_for_a_solve(capsys, good):
    code, _, err = main(capsys, "export", good[1], "--point", 0)
    one_line(code, err, "--point")
    code, _, err = main(capsys, "plot", good[1], "--x", "w")
    one_line(code, err, "--x")


def test_json_and_csv_on_one_file_and_export_n_theta(capsys, tmp_path, good):
    x = tmp_path / "x"
    code, _, err = main(capsys, "branch", "--from", 0.9, "--to", 0.8, "--step", 0.05,
                        "--json", x, "--csv", x)
    one_line(code, err, "same file")
    code, _, err = main(capsys, "export", good[1], "--n-theta", 0, "--out", tmp_path / "e")
    one_line(code, err, "--n-theta")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("args, flag", [
    (["solve", "--reduced-volume", 0.8, "--cells", 16, "--json", ""], "--json"),
    (["branch", "--from", 0.9, "--to", 0.85, "--step", 0.05, "--cells", 16, "--csv", ""],
     "--csv"),
    (["sweep", "--w-values", 0, "--reduced-volumes", 0.9, "--cells", 16, "--json", ""],
     "--json"),
    (["export", "{good}", "--out", ""], "--out"),
    (["plot", "{good}", "--out", ""], "--out"),
    (["plot", ""], "FILE"),
])
def test_an_empty_file_name_is_refused(capsys, monkeypatch, tmp_path, good_json, args, flag):
    """--json "" (an unset shell variable) ran the solve, wrote nothing and exited 0;
    --out "" wrote beside the input as if no --out were given. Guarded here: cli/validate.py's _validate
    refuses an empty file name."""
    src = tmp_path / "good.json"
    src.write_text(json.dumps(good_json))
    monkeypatch.chdir(tmp_path)  # where a relative (empty) name would land
    code, stdout, err = main(capsys, *[str(a).format(good=src) for a in args])
    one_error_line(code, err, flag, "file name")
    assert stdout == "" and os.listdir(tmp_path) == ["good.json"]


def test_a_harmonic_given_twice_is_refused(capsys, tmp_path):
    """--guess-harmonics 2:0.1,2:0.2 started from 2:0.2 alone, 2:0.1 silently dropped.
    Guarded here: cli/validate.py's _harmonics refuses a degree given twice."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 16,
                             "--guess-harmonics", "2:0.1,2:0.2", "--json", out)
    one_error_line(code, err, "--guess-harmonics", "twice")
    assert stdout == "" and not out.exists()


@pytest.mark.parametrize("args, words", [
    (["solve", "--reduced-volume", "0.8", "-snes_type", "nonsense"], "-snes_type nonsense"),
    (["solve", "--reduced-volume", "0.8", "-snes_rtol", "abc"], "-snes_rtol abc"),
    (["solve", "--reduced-volume", "0.8", "-snes_max_it", "-5"], "-snes_max_it -5"),
    (["solve", "--reduced-volume", "0.8", "--w", "1e308"], "w"),
    (["solve", "--reduced-volume", "0.8", "--area", "1e308"], "area"),
    (["solve", "--reduced-volume", "0.8", "--cells", "1000000000"], "cells"),
    (["solve", "--reduced-volume", "0.8", "--degree", "100"], "degree"),
    (["solve", "--reduced-volume", "0.8", "--guess", "sphere-s2", "--guess-amplitude", "nan"],
     "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess", "sphere-s2", "--guess-amplitude", "1e300"],
     "--guess-amplitude"),
    (["solve", "--reduced-volume", "0.8", "--guess-harmonics", "2:inf"], "--guess-harmonics"),
    (["solve", "--reduced-volume", "0.8", "--guess-harmonics", "2:1e300"], "--guess-harmonics"),
    (["solve", "--reduced-volume", "0.8", "--cells", "1", "--degree", "1"], "cells"),
    (["solve", "--reduced-volume", "0.8", "--w", "-inf"], "w must be a finite"),
    (["sweep", "--w-values", "-1,nan", "--reduced-volumes", "0.9"], "--w-values"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "1e-300"], "--step"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "1e-300", "--method", "arclength"],
     "--step"),
    (["branch", "--from", "0.59", "--to", "0.8", "--step", "10", "--method", "arclength"],
     "--step"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--max-points", "0"],
     "--max-points"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.05", "--max-points", "-1"],
     "--max-points"),
    (["branch", "--from", "0.9", "--to", "inf", "--step", "0.05"], "--to"),
    (["branch", "--from", "0.9", "--to", "1.5", "--step", "0.05"], "--to"),
    (["export", "x.json", "--n-theta", "100000000"], "--n-theta"),
    (["solve", "--reduced-volume", "1", "--p-ext", "-12"], "--p-ext"),
    (["branch", "--parameter", "w", "--reduced-volume", "1", "--from", "0", "--to", "1",
      "--step", "0.5"], "rotating sphere"),
])
def test_bad_input_is_exit_2_and_one_line(capsys, args, words):
    code, out, err = main(capsys, *args)
    one_line(code, err, words)
    assert out == ""


def test_an_internal_error_is_one_line(capsys, monkeypatch):
    """An unexpected error whose message spans lines (PETSc's call stack) printed every
    line. Guarded here: cli.main prints its first and last line only."""
    def fail(args, comm):
        raise RuntimeError("error code 76\n[0] SNESSolve() at snes.c:4692\n[0] it broke")
    monkeypatch.setattr(cli, "_run", fail)
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8)
    assert code == 1 and stdout == ""
    assert len(err) == 1 and "internal error" in err[0] and "error code 76: it broke" in err[0]


@pytest.mark.mpi
def test_too_few_cells_for_the_ranks_is_refused(capsys):
    codes, lines, err = _run(capsys, ["solve", "--reduced-volume", "0.8", "--cells", "1"])
    assert_collective(codes == [2, 2] and lines == 1, msg=str(err))
    assert_collective(comm.rank != 0 or "--cells 1 on 2 ranks" in err[0], msg=str(err))


@pytest.mark.mpi
def test_bad_input_is_printed_once(capsys):
    codes, lines, err = _run(capsys, ["solve", "--reduced-volume", "0.8", "-snes_type", "x"])
    assert_collective(codes == [2, 2] and lines == 1, msg=str(err))


@pytest.mark.mpi
def test_an_error_of_ours_with_petsc_options_stays_an_internal_error(monkeypatch):
    """The agreement converts only PETSc's errors: where every rank fails with another
    error (a bug of ours while PETSc options are given), every rank raises it again, as
    without options (cli.main then prints it as an internal error and ends the ranks)."""
    def fail(args, comm):
        raise ZeroDivisionError("ours")
    monkeypatch.setattr(cli, "_run", fail)
    try:
        cli.run(["solve", "--reduced-volume", "0.8", "-ksp_type", "cg"])
        raised = None
    except ZeroDivisionError:
        raised = "ours"
    assert_collective(raised == "ours")
