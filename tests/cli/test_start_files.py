"""A --start file is read and checked once, before any solve (fenics_membrane/io/results.py:
load and load_start): a profile mirrored to r < 0, numbers given as strings, an unknown or
mismatched "kind", missing fields and fields of the wrong type are each one plain line on
stderr naming what is wrong, exit 2, with no solve run and nothing written. The same file
given to plot and export is refused with the same line.

The CLI runs in-process (fenics_membrane.cli.main).
"""

import json

import pytest
from conftest import one_error_line, run_cli as main

from fenics_membrane.studies import drivers


def _mirrored(d):
    return dict(d, profile=dict(d["profile"], r=[-x for x in d["profile"]["r"]]))


def _strings(d):
    return dict(d, profile=dict(d["profile"], psi=[str(x) for x in d["profile"]["psi"]]))


BAD = [
    (_mirrored, ["2 pi int r ds", "distance from the axis"]),
    (_strings, ["psi is not a list of numbers"]),
    (lambda d: dict(d, p0=str(d["p0"])), ["its p0 is", "not a number"]),
    (lambda d: dict(d, kind="banana"), ['its kind is "banana"', "not solve or branch"]),
    (lambda d: dict(d, kind="branch"), ["its kind is branch", "no points"]),
    (lambda d: {"schema": 2, "kind": "solve"}, ["no converged, reason", "more fields"]),
    (lambda d: dict(d, cells=True), ["its cells is true, not an integer"]),
    (lambda d: dict(d, reason=7), ["its reason is 7, not text"]),
    (lambda d: dict(d, notes=[1]), ["notes are not all text"]),
    (lambda d: {"schema": 2, "kind": "branch", "parameter": "w", "completed": True,
                "points": "abc"}, ["its points are not a list"]),
    (lambda d: {"schema": 2, "kind": "branch", "parameter": "w", "completed": True,
                "points": [{"converged": True}]}, ["its point 0: no reason"]),
]


@pytest.fixture
def no_solve(monkeypatch):
    """A solve or branch started by the command fails the test: the refusal comes first."""
    def refuse(*args, **kwargs):
        raise AssertionError("a solve ran on a start file that should have been refused")
    for name in ("solve", "branch", "arclength"):
        monkeypatch.setattr(drivers, name, refuse)


@pytest.mark.parametrize("edit, words", BAD)
def test_a_bad_start_file_is_one_line_before_any_solve(capsys, tmp_path, good_json, no_solve,
                                                         edit, words):
    f = tmp_path / "start.json"
    f.write_text(json.dumps(edit(good_json)))
    out = tmp_path / "out.json"
    for command in (["solve", "--reduced-volume", 0.8], ["branch", "--from", 0.8, "--to",
                                                         0.75, "--step", 0.05]):
        code, stdout, err = main(capsys, *command, "--cells", 8, "--start", f, "--json", out)
        one_error_line(code, err, "--start", str(f), *words)
        assert "Traceback" not in err[0] and "__init__" not in err[0], err
        assert stdout == "" and not out.exists()


@pytest.mark.parametrize("edit, words", BAD[1:])
def test_plot_and_export_refuse_the_same_files_with_the_same_line(capsys, tmp_path, good_json,
                                                                 edit, words):
    """(The mirrored profile is a start's problem only: plot and export draw what a file
    holds.)"""
    f = tmp_path / "in.json"
    f.write_text(json.dumps(edit(good_json)))
    for command in ("plot", "export"):
        code, stdout, err = main(capsys, command, f, "--out", tmp_path / "x")
        one_error_line(code, err, str(f), *words)
        assert stdout == "" and list(tmp_path.iterdir()) == [f]


def test_the_good_file_starts_a_solve(capsys, tmp_path, good_json):
    """The file the edits above break starts a solve (converged in at most one step)."""
    f = tmp_path / "start.json"
    f.write_text(json.dumps(good_json))
    code, stdout, err = main(capsys, "solve", "--reduced-volume", 0.8, "--cells", 16,
                             "--start", f, "--json", tmp_path / "out.json")
    assert code == 0 and stdout.startswith("converged"), (stdout, err)
    assert json.loads((tmp_path / "out.json").read_text())["newton_iterations"] <= 1
