"""The JSON files the CLI reads (plot, export, --start; fenics_membrane/io/results.py's load):
a broken profile, another kind of file, a nesting too deep, a converged flag that is not a
boolean, a pipe and a bad start profile are each one line on stderr and exit 2, and nothing
is written; a start from another area is rescaled (and said so only where the areas differ
by more than round-off); a point that did not converge is exported with a warning.

The CLI runs in-process (fenics_membrane.cli.main).
"""

import json
import math
import os

import pytest
from conftest import one_error_line, one_line, run_cli as main
from mpi4py import MPI

from fenics_membrane import Branch, Result, Scene, solve
from fenics_membrane.io import results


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
def test_a_file_whose_profile_is_broken_is_bad_input(capsys, tmp_path, good_json, change, words,
                                                     command):
    """A converged solve whose profile is missing or short of r, z, psi or kappa (a
    hand-edited file): plot and export ended in "internal error: KeyError: 'r'", exit 1
    (the status of a result that did not converge). Guarded here: cli/validate.py checks the profiles
    it draws."""
    src = tmp_path / "in.json"
    src.write_text(json.dumps(_edited(good_json, **change)))
    out = tmp_path / "out"
    out.mkdir()
    code, stdout, err = main(capsys, command, src, "--out", out / "x")
    one_error_line(code, err, str(src), words)
    assert stdout == "" and os.listdir(out) == []


@pytest.mark.parametrize("args", [["plot", "{f}"], ["export", "{f}"],
                                  ["solve", "--reduced-volume", "0.8", "--cells", "16",
                                   "--start", "{f}"]])
def test_a_deeply_nested_json_is_bad_input(capsys, tmp_path, args):
    """JSON nested deeper than Python's recursion limit is bad input, not an internal
    RecursionError (exit 1): results.load reads it as not a solve or branch JSON."""
    f = tmp_path / "deep.json"
    f.write_text("[" * 100000 + "]" * 100000)
    code, stdout, err = main(capsys, *[a.format(f=f) for a in args])
    one_error_line(code, err, str(f), "nested too deep")
    assert stdout == ""


def test_the_projects_other_json_files_are_named(capsys, tmp_path):
    """A sweep (or phase, diagram, discover) JSON given to plot, export or --start is
    refused by its kind (results.load names it), not by "Result.__init__() missing 19
    required positional arguments" or "(no 'parameter')"; and a schema error says "cannot
    read FILE" once (an InputError, itself a ValueError, is not wrapped again)."""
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
            one_error_line(code, err, f"holds a {kind} JSON, not a solve or branch")
            assert err[0].count("cannot read") == 1 and stdout == ""
    new = tmp_path / "new.json"
    new.write_text(json.dumps({"schema": 99, "kind": "solve"}))
    code, _, err = main(capsys, "plot", new)
    one_error_line(code, err, "schema 99")
    assert err[0].count("cannot read") == 1


@pytest.mark.parametrize("flag", [{"converged": "false"}, {"converged": 0}, {"converged": None}])
@pytest.mark.parametrize("args", [["plot", "{f}", "--out", "{o}"], ["export", "{f}", "--out", "{o}"],
                                  ["solve", "--reduced-volume", "0.8", "--cells", "16",
                                   "--start", "{f}", "--json", "{o}.json"]])
def test_a_converged_flag_that_is_not_a_boolean_is_refused(capsys, tmp_path, good_json, flag, args):
    """"converged": "false" (a hand-edited file; a non-empty string is true in Python) is
    refused (results.load wants true or false), not read as converged and drawn, exported
    or started from with exit 0."""
    f = tmp_path / "in.json"
    f.write_text(json.dumps(dict(good_json, **flag)))
    out = tmp_path / "out"
    out.mkdir()
    code, stdout, err = main(capsys, *[a.format(f=f, o=out / "x") for a in args])
    one_error_line(code, err, str(f), "true or false")
    assert stdout == "" and os.listdir(out) == []


@pytest.mark.parametrize("args", [["plot", "{f}"], ["export", "{f}"],
                                  ["solve", "--reduced-volume", "0.8", "--start", "{f}"]])
def test_a_pipe_as_input_is_refused_not_waited_on(capsys, tmp_path, args):
    """A named pipe (or /dev/zero, which reads forever and fills the memory) given as the
    JSON to read is refused (results.load reads regular files only), not waited on in
    open() for a writer that never comes. (SIGALRM ends such a wait here.)"""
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
    one_error_line(code, err, str(f), "not a regular file")
    assert stdout == ""


def _profile(res, **change):
    return Result.from_dict(dict(res.as_dict(), profile=dict(res.profile, **change)))


@pytest.mark.parametrize("edit, words", [
    (lambda r: _profile(r, s=[], psi=[], kappa=[], r=[], z=[]), "at least 3"),
    (lambda r: _profile(r, **{k: r.profile[k][:2] for k in ("s", "psi", "kappa", "r", "z")}),
     "at least 3"),
    (lambda r: _profile(r, s=r.profile["s"][::-1]), "increase"),
    (lambda r: Result.from_dict(dict(r.as_dict(), length=-1.0)), "positive"),
    (lambda r: _profile(r, psi=[math.nan] * len(r.profile["psi"])), "non-finite"),
])
def test_bad_start_profiles_are_refused(capsys, tmp_path, good, edit, words):
    path = tmp_path / "start.json"
    results.save_json(edit(good[0]), str(path), MPI.COMM_SELF)
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.8, "--start", path)
    one_line(code, err, "--start", words)


def test_a_start_from_another_area_is_rescaled(capsys, tmp_path):
    """An oblate start at area 100 is the same shape at area 4 pi (the scaling remark)."""
    big = tmp_path / "big.json"
    assert main(capsys, "solve", "--reduced-volume", 0.7, "--area", 100, "--cells", 32,
                "--json", big)[0] == 0
    out = tmp_path / "small.json"
    code, _, err = main(capsys, "solve", "--reduced-volume", 0.7, "--start", big, "--cells", 32,
                        "--json", out)
    assert code == 0 and any("rescaled" in line for line in err)
    d = json.loads(out.read_text())
    ref = solve(Scene(reduced_volume=0.7, cells=32), "oblate", comm=MPI.COMM_SELF)
    assert d["newton_iterations"] <= 3 and abs(d["p0"] - ref.p0) < 1e-8 * abs(ref.p0)


def test_no_rescaling_note_for_a_start_at_round_off_of_the_area(tmp_path, capsys):
    """A start whose area differs from the scene's by round-off (an arclength point had
    12.566370614334584 for 4 pi, 2e-12 relative) is not announced as 'has area 12.5664:
    rescaled to 12.5664'."""
    import json
    from fenics_membrane import cli
    path = tmp_path / "s.json"
    assert cli.main(["solve", "--reduced-volume", "0.75", "--cells", "16", "--json", str(path),
                     "--quiet"]) == 0
    d = json.loads(path.read_text())
    d["area"] *= 1 + 2e-11
    path.write_text(json.dumps(d))
    capsys.readouterr()
    assert cli.main(["solve", "--reduced-volume", "0.75", "--cells", "16", "--start", str(path)]) == 0
    err = capsys.readouterr().err
    assert "rescaled" not in err, err


def test_exporting_a_point_that_did_not_converge_warns(capsys, tmp_path, good):
    res, _ = good
    bad = Result.from_dict(dict(res.as_dict(), converged=False, reason="DIVERGED_MAX_IT"))
    path = tmp_path / "b.json"
    results.save_json(Branch("reduced_volume", False, [res, bad]), str(path), MPI.COMM_SELF)
    code, _, err = main(capsys, "export", path, "--point", 1, "--n-theta", 8, "--quiet")
    assert code == 0 and len(err) == 1 and "warning" in err[0] and "DIVERGED_MAX_IT" in err[0]
    code, _, err = main(capsys, "export", path, "--n-theta", 8, "--quiet")
    assert code == 0 and err == []  # the default point is the last converged one
