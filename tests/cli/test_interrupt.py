"""Ctrl-C (SIGINT) to a real branch run: exit 130, one line, the converged points on disk,
alone, under mpirun and during the stability analysis."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT
from conftest import staged_leftovers as _leftovers


MPIRUN = ["mpirun", "-n", "2", "--allow-run-as-root", "--oversubscribe"]


def _open_mpi_major():
    out = subprocess.run(["mpirun", "--version"], capture_output=True, text=True).stdout
    m = re.search(r"Open MPI\) (\d+)", out)
    return int(m.group(1)) if m else 0


def _interrupt(args, after=1.0, launcher=()):
    """Start a run with -snes_monitor, and send SIGINT `after` seconds after its first
    Newton iteration (so that the run is past its start-up, however loaded the machine)."""
    # without this process's own MPI environment (mpi4py ran MPI_Init here as a singleton)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_"))}
    p = subprocess.Popen([*launcher, sys.executable, "-m", "fenics_membrane", *map(str, args),
                          "-snes_monitor"], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env)
    for line in p.stdout:
        if "SNES Function norm" in line:
            break
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the interrupted run hangs")
    return p.returncode, [e for e in err.splitlines() if e.startswith("fenics-membrane")]


@pytest.mark.parametrize("method, launcher", [("natural", ()), ("arclength", ()),
                                              ("natural", MPIRUN)])
def test_ctrl_c_saves_the_converged_points(tmp_path, method, launcher):
    """SIGINT to a real branch run: exit 130, one line, the converged points on disk.
    Under mpirun (which passes Ctrl-C on to its ranks as SIGTERM, and kills them 1 s
    later) the ranks stop together at the next point and save; mpirun exits with 1. The
    run has -snes_monitor on: mpirun stops reading the ranks' terminal stdout once it
    passes the signal on, and a rank still writing to it would never reach its save
    (cli/signals.py's _drop_terminal_stdout). Open MPI 5 (Debian 13) stops forwarding stderr too, so
    there the save is asserted and the one line is not."""
    if launcher and not shutil.which("mpirun"):
        pytest.skip("no mpirun")
    quiet_mpirun = bool(launcher) and _open_mpi_major() >= 5
    path = tmp_path / "b.json"
    path.write_text("{}")  # an earlier file: an interrupted branch goes beside it
    code, err = _interrupt(["branch", "--from", 0.95, "--to", 0.5, "--step", 1e-5,
                            "--cells", 32, "--method", method, "--max-points", "100000",
                            "--json", str(path), "--quiet"], launcher=launcher)
    assert code == (1 if launcher else 130), err
    if not (quiet_mpirun and err == []):
        assert len(err) == 1 and err[0].startswith("fenics-membrane: interrupted:"), err
    assert path.read_text() == "{}"
    d = json.loads((tmp_path / "b.not-converged.json").read_text())
    assert not d["completed"] and len(d["points"]) >= 2 and all(p["converged"] for p in d["points"])
    assert _leftovers(tmp_path) == []


def test_ctrl_c_in_the_stability_analysis_saves_the_branch(tmp_path):
    """SIGINT while branch --stability computes the second variations (the bulk of such a
    run) saves the converged points, as an interrupt of the continuation does, rather
    than losing them all (exit 130, nothing written)."""
    import json
    import os
    import signal
    path = tmp_path / "b.json"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env = {k: v for k, v in env.items() if not k.startswith(("OMPI_", "PMIX_"))}
    p = subprocess.Popen([sys.executable, "-m", "fenics_membrane", "branch", "--from", "0.9",
                          "--to", "0.7", "--step", "0.05", "--cells", "16", "--stability",
                          "--modes", "64", "--json", str(path)], cwd=ROOT, env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stdout:
        if line.startswith("branch completed"):
            break
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        raise
    lines = [e for e in err.splitlines() if e.startswith("fenics-membrane")]
    assert p.returncode == 130 and len(lines) == 1 and "interrupted" in lines[0], err
    d = json.loads(path.read_text())
    assert len(d["points"]) == 5 and all(q["converged"] for q in d["points"])
    assert d["points"][-1]["stability"] is None  # not reached
