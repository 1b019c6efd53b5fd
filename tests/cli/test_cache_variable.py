"""FENICS_MEMBRANE_CACHE, the folder of compiled forms: a file, or a folder that cannot be
made, is refused before any work with one line naming the variable (exit status 2), on one
rank and on two; a missing folder that can be made is not made by the check (FFCx makes it
at the first form), and nothing of the check is left behind."""

import os
import subprocess
import sys

import pytest
from conftest import (ROOT, assert_collective, one_error_line, run_cli, run_cli_on_ranks,
                      shared_folder)

COMMANDS = [["solve", "--reduced-volume", "0.8", "--cells", "8"],
            ["warm", "--degrees", "2"],
            ["branch", "--from", "0.9", "--to", "0.85", "--step", "0.05", "--cells", "8"],
            ["phase", "--w-values", "0", "--reduced-volumes", "0.8", "--cells", "8"]]


def _bad_caches(folder):
    """(a file, a folder below a file, a folder that /proc cannot hold) in folder."""
    path = os.path.join(folder, "a-file")
    with open(path, "w") as f:
        f.write("not a folder")
    return [(path, "not a folder"), (os.path.join(path, "sub"), "cannot make the folder"),
            ("/proc/no-such-cache", "cannot make the folder")]


@pytest.mark.parametrize("argv", COMMANDS, ids=lambda a: a[0])
def test_a_cache_that_is_not_a_folder_is_one_line(capsys, monkeypatch, tmp_path, argv):
    for cache, words in _bad_caches(str(tmp_path)):
        monkeypatch.setenv("FENICS_MEMBRANE_CACHE", cache)
        code, out, err = run_cli(capsys, *argv)
        one_error_line(code, err, f"FENICS_MEMBRANE_CACHE={cache}", words)
        assert out == ""


def test_a_missing_cache_that_can_be_made_passes_and_is_not_left_made(monkeypatch, tmp_path):
    from fenics_membrane.core import compat
    cache = tmp_path / "new" / "deeper" / "cache"
    monkeypatch.setenv("FENICS_MEMBRANE_CACHE", str(cache))
    assert compat.cache_dir(check=True) == str(cache)
    assert os.listdir(tmp_path) == []


def test_the_command_line_refuses_the_variable_without_a_traceback(tmp_path):
    """python -m fenics_membrane, as a user runs it: exit 2, one line, no traceback."""
    (cache, _), = _bad_caches(str(tmp_path))[:1]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    env["FENICS_MEMBRANE_CACHE"] = cache
    for argv in COMMANDS[:2]:
        p = subprocess.run([sys.executable, "-m", "fenics_membrane", *argv], cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=120)
        one_error_line(p.returncode, p.stderr.splitlines(), "FENICS_MEMBRANE_CACHE")
        assert p.stdout == ""


@pytest.mark.mpi
def test_a_bad_cache_is_one_line_on_two_ranks(capsys, monkeypatch):
    """Both ranks exit 2 together (rank 0 checks and tells the other), one line in all."""
    with shared_folder() as d:
        for cache, words in _bad_caches(d):
            monkeypatch.setenv("FENICS_MEMBRANE_CACHE", cache)
            codes, lines, err = run_cli_on_ranks(capsys, COMMANDS[0])
            said = all(words in e and "FENICS_MEMBRANE_CACHE" in e for e in err)
            assert_collective(codes == [2, 2] and lines == 1 and said, msg=f"{codes} {err}")
