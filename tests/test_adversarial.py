"""An adversarial pass on the CLI's promises (README "Exit status"): bad input is one line
on stderr and exit 2, before any solve, and nothing is written; never an internal error,
a traceback, or a silently missing output.

Each case here failed before its fix (the fix named in its docstring). The CLI runs
in-process (fenics_membrane.cli.main), as in tests/test_robust.py.
"""

import json
import os

import pytest
from conftest import run_cli as main, saved_solve

from fenics_membrane import cli


def one_line(code, err, *words):
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("fenics-membrane: error: "), err
    assert all(w in err[0] for w in words), err


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A converged solve (P2/16 at Vhat = 0.8), saved, as a dict."""
    return json.loads(saved_solve(tmp_path_factory)[1].read_text())


def _edited(good, **change):
    d = dict(good, **change)
    return {k: v for k, v in d.items() if v is not _DROP}


_DROP = object()


@pytest.mark.parametrize("change, words", [
    ({"profile": _DROP}, "profile is incomplete"),
    ({"profile": "abc"}, "profile is incomplete"),
    ({"profile": {"s": [0.0, 1.0]}}, "profile is incomplete"),
    ({"profile": {k: [0.0, 1.0] for k in ("s", "r", "z", "psi")} | {"kappa": [0.0]}},
     "of one length"),
])
@pytest.mark.parametrize("command", ["plot", "export"])
def test_a_file_whose_profile_is_broken_is_bad_input(capsys, tmp_path, good, change, words,
                                                     command):
    """A converged solve whose profile is missing or short of r, z, psi or kappa (a
    hand-edited file): plot and export ended in "internal error: KeyError: 'r'", exit 1
    (the status of a result that did not converge). Fix: cli._post checks the profiles
    it draws."""
    src = tmp_path / "in.json"
    src.write_text(json.dumps(_edited(good, **change)))
    out = tmp_path / "out"
    out.mkdir()
    code, stdout, err = main(capsys, command, src, "--out", out / "x")
    one_line(code, err, str(src), words)
    assert stdout == "" and os.listdir(out) == []


@pytest.mark.parametrize("args", [["plot", "{f}"], ["export", "{f}"],
                                  ["solve", "--reduced-volume", "0.8", "--cells", "16",
                                   "--start", "{f}"]])
def test_a_deeply_nested_json_is_bad_input(capsys, tmp_path, args):
    """JSON nested deeper than Python's recursion limit: was "internal error:
    RecursionError", exit 1. Fix: results.load reads it as not a solve or branch JSON."""
    f = tmp_path / "deep.json"
    f.write_text("[" * 100000 + "]" * 100000)
    code, stdout, err = main(capsys, *[a.format(f=f) for a in args])
    one_line(code, err, str(f), "nested too deep")
    assert stdout == ""


def test_the_projects_other_json_files_are_named(capsys, tmp_path):
    """A sweep (or phase, diagram, discover) JSON given to plot, export or --start was
    refused with "Result.__init__() missing 19 required positional arguments: ...", or,
    for a sweep, "(no 'parameter')". Fix: results.load names the file's kind; and a
    schema error no longer says "cannot read FILE: cannot read FILE:" (an InputError,
    itself a ValueError, was wrapped again)."""
    sweep = tmp_path / "sweep.json"
    code, _, _ = main(capsys, "sweep", "--w-values", 0, "--reduced-volumes", 0.9, "--cells", 16,
                      "--json", sweep, "--quiet")
    assert code == 0 and json.loads(sweep.read_text())["kind"] == "sweep"
    for kind in ("phase", "diagram", "solutions"):
        (tmp_path / f"{kind}.json").write_text(json.dumps({"schema": 2, "kind": kind,
                                                           "points": []}))
    for kind in ("sweep", "phase", "diagram", "solutions"):
        f = tmp_path / f"{kind}.json"
        for args in (["plot", f], ["export", f], ["solve", "--reduced-volume", 0.8, "--start", f]):
            code, stdout, err = main(capsys, *args)
            one_line(code, err, f"holds a {kind} JSON, not a solve or branch")
            assert err[0].count("cannot read") == 1 and stdout == ""
    new = tmp_path / "new.json"
    new.write_text(json.dumps({"schema": 99, "kind": "solve"}))
    code, _, err = main(capsys, "plot", new)
    one_line(code, err, "schema 99")
    assert err[0].count("cannot read") == 1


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
def test_an_empty_file_name_is_refused(capsys, monkeypatch, tmp_path, good, args, flag):
    """--json "" (an unset shell variable) ran the solve, wrote nothing and exited 0;
    --out "" wrote beside the input as if no --out were given. Fix: cli._validate
    refuses an empty file name."""
    src = tmp_path / "good.json"
    src.write_text(json.dumps(good))
    monkeypatch.chdir(tmp_path)  # where a relative (empty) name would land
    code, stdout, err = main(capsys, *[str(a).format(good=src) for a in args])
    one_line(code, err, flag, "file name")
    assert stdout == "" and os.listdir(tmp_path) == ["good.json"]


@pytest.mark.parametrize("opts, why", [
    (["-snes_type", "shell"], "SNESShellSetSolve"),
    (["-snes_type", "composite"], "error code"),
    (["-ksp_type", "cg", "-pc_type", "jacobi"], "getDiagonal"),
])
@pytest.mark.parametrize("command", [["solve", "--reduced-volume", 0.8],
                                     ["branch", "--from", 0.9, "--to", 0.85, "--step", 0.05]])
def test_petsc_options_the_solver_cannot_run_with_are_bad_input(capsys, tmp_path, opts, why,
                                                                command):
    """Options PETSc accepts but the solve cannot run with (a shell SNES, a Jacobi
    preconditioner of the bordered matrix, which has no diagonal) ended in "internal
    error: Error: error code 73" and PETSc's call stack, 6 lines on stderr, exit 1.
    Fix: cli.run reports PETSc's error in the solve as bad input, naming the options
    and PETSc's reason, on one line; nothing is written."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, *command, "--cells", 16, "--json", out, *opts)
    one_line(code, err, "PETSc options " + " ".join(opts), why)
    assert not out.exists() and os.listdir(tmp_path) == []


def test_an_internal_error_is_one_line(capsys, monkeypatch):
    """An unexpected error whose message spans lines (PETSc's call stack) printed every
    line. Fix: cli.main prints its first and last line only."""
    def fail(args, comm):
        raise RuntimeError("error code 76\n[0] SNESSolve() at snes.c:4692\n[0] it broke")
    monkeypatch.setattr(cli, "_run", fail)
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8)
    assert code == 1 and stdout == ""
    assert len(err) == 1 and "internal error" in err[0] and "error code 76: it broke" in err[0]


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc")
@pytest.mark.parametrize("args", [
    ["solve", "--reduced-volume", 0.8, "--cells", 16, "--json", "/proc/x.json"],
    ["branch", "--from", 0.9, "--to", 0.85, "--step", 0.05, "--cells", 16, "--csv", "/proc/b.csv"],
    ["phase", "--w-values", 0, "--reduced-volumes", 0.9, "--modes", 1, "--cells", 16,
     "--plot", "/proc/p"],
])
def test_a_folder_where_no_file_can_be_made_is_refused_before_the_solve(capsys, args):
    """/proc passes access(W_OK) for root, but no file can be created there: the solve ran
    (and printed its result) and the write failed after it. Fix: output.why_not_writable
    creates (and removes) the temporary folder the write will use."""
    code, stdout, err = main(capsys, *args)
    one_line(code, err, "/proc", "not writable")
    assert stdout == ""


def test_a_harmonic_given_twice_is_refused(capsys, tmp_path):
    """--guess-harmonics 2:0.1,2:0.2 started from 2:0.2 alone, 2:0.1 silently dropped.
    Fix: cli._harmonics refuses a degree given twice."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 16,
                             "--guess-harmonics", "2:0.1,2:0.2", "--json", out)
    one_line(code, err, "--guess-harmonics", "twice")
    assert stdout == "" and not out.exists()


@pytest.mark.parametrize("flag", [{"converged": "false"}, {"converged": 0}, {"converged": None}])
@pytest.mark.parametrize("args", [["plot", "{f}", "--out", "{o}"], ["export", "{f}", "--out", "{o}"],
                                  ["solve", "--reduced-volume", "0.8", "--cells", "16",
                                   "--start", "{f}", "--json", "{o}.json"]])
def test_a_converged_flag_that_is_not_a_boolean_is_refused(capsys, tmp_path, good, flag, args):
    """"converged": "false" (a hand-edited file; a non-empty string is true in Python)
    was read as converged: plot and export drew it and --start started from it, exit 0.
    Fix: results.load wants true or false."""
    f = tmp_path / "in.json"
    f.write_text(json.dumps(dict(good, **flag)))
    out = tmp_path / "out"
    out.mkdir()
    code, stdout, err = main(capsys, *[a.format(f=f, o=out / "x") for a in args])
    one_line(code, err, str(f), "true or false")
    assert stdout == "" and os.listdir(out) == []


@pytest.mark.parametrize("value", ["abc", "1e3"])
def test_membrane_serial_below_must_be_an_integer(capsys, tmp_path, value):
    """-membrane_serial_below abc was ignored on one rank (exit 0) and, on several, ended
    in "internal error ... PETSc error 63" and MPI_ABORT, exit 1. Fix: cli._check_petsc
    reads it before any work, as it does the SNES options."""
    out = tmp_path / "r.json"
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 16, "--json",
                             out, "-membrane_serial_below", value)
    one_line(code, err, f"-membrane_serial_below {value}")
    assert stdout == "" and not out.exists()


@pytest.mark.parametrize("cells, degree", [(16, 2), (64, 4)])
def test_check_warns_as_the_cheap_estimate_does(capsys, cells, degree):
    """solve warns on stderr when its cheap error estimate exceeds 1e-6 relative, but
    --check, the careful one, said nothing even at 98% (Vhat = 0.5 prolate on P2/32, a
    spurious tethered shape). Fix: api.solve notes a --check estimate above
    ESTIMATE_TOL too. The note is there exactly when the printed err(p0)/p0 exceeds 1e-6."""
    code, out, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", cells,
                          "--degree", degree, "--check")
    p0 = float(out.split("p0=")[1].split()[0])
    est = float(out.split("err(p0)~")[1].split()[0])
    assert code == 0 and out.startswith("converged")
    warned = [e for e in err if "estimated error" in e and f"from {2 * cells} cells" in e]
    assert len(warned) == (est / abs(p0) > 1e-6), (est / p0, err)


@pytest.mark.parametrize("command, kind, blocked", [
    ("export", "solve", "x_profile.xdmf"), ("export", "branch", "x_profile.h5"),
    ("plot", "solve", "x_surface.pdf"), ("plot", "branch", "x_branch.pdf"),
])
def test_plot_and_export_check_every_output_before_writing_any(capsys, tmp_path, good,
                                                               command, kind, blocked):
    """Only X_surface.xdmf (export) or X_surface.png (plot) was checked before writing: a
    folder in the way of X_profile.xdmf (or X_profiles.png, X_branch.pdf) was found after
    the surface's files were written, a half-written set. Fix: cli._outputs names every
    file."""
    src = tmp_path / "in.json"
    d = good if kind == "solve" else {"schema": 2, "kind": "branch", "parameter":
                                      "reduced_volume", "completed": True, "folds": [],
                                      "points": [good, good]}
    src.write_text(json.dumps(d))
    out = tmp_path / "out"
    (out / blocked).mkdir(parents=True)
    code, stdout, err = main(capsys, command, src, "--out", out / "x")
    one_line(code, err, blocked, "folder")
    assert stdout == "" and os.listdir(out) == [blocked]


@pytest.mark.parametrize("args", [["plot", "{f}"], ["export", "{f}"],
                                  ["solve", "--reduced-volume", "0.8", "--start", "{f}"]])
def test_a_pipe_as_input_is_refused_not_waited_on(capsys, tmp_path, args):
    """A named pipe (or /dev/zero, which reads forever and fills the memory) given as the
    JSON to read: the run waited in open() for a writer that never came. Fix:
    results.load reads regular files only. (SIGALRM ends the wait here if it recurs.)"""
    import signal
    f = tmp_path / "pipe.json"
    os.mkfifo(f)

    def late(signum, frame):
        raise TimeoutError("waited on the pipe")
    previous = signal.signal(signal.SIGALRM, late)
    signal.alarm(10)
    try:
        code, stdout, err = main(capsys, *[a.format(f=f) for a in args])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    one_line(code, err, str(f), "not a regular file")
    assert stdout == ""
