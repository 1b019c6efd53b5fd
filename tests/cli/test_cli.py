"""The command-line contract, a subprocess each: names, JSON keys, exit status and one-line
errors; plot and export of a saved branch; an arclength branch that turns at a fold says why
it ended; PETSc options pass through; warm fills the cache a later solve reads."""

import csv
import json
import subprocess
import sys

import pytest
from conftest import ROOT
from mpi4py import MPI

from fenics_membrane import Scene, branch, save_json


SOLVE_KEYS = {"converged", "reason", "newton_iterations", "p0", "p_ext", "length",
              "reduced_volume", "area", "volume", "w", "rho", "c_kappa", "bending_energy",
              "closure_residual", "cells", "degree", "ranks", "solve_seconds", "profile"}


def run(*args):
    return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_solve_writes_the_contract(tmp_path):
    out = tmp_path / "s.json"
    p = run("solve", "--reduced-volume", "0.75", "--cells", "64", "--json", str(out))
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("\n") == 1 and p.stdout.startswith("converged")
    d = json.loads(out.read_text())
    assert SOLVE_KEYS <= d.keys()
    assert d["converged"] and d["reason"].startswith("CONVERGED") and d["ranks"] == 1
    assert abs(d["p0"] - 5.5495) < 1e-3 and (d["cells"], d["degree"]) == (64, 2)
    assert {"s", "r", "z", "psi", "kappa"} <= d["profile"].keys()
    assert len(d["profile"]["r"]) == 2 * 64 + 1


def test_branch_then_start_from_it(tmp_path):
    out = tmp_path / "b.json"
    p = run("branch", "--from", "0.95", "--to", "0.8", "--step", "0.07", "--cells", "64",
            "--json", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["parameter"] == "reduced_volume" and d["completed"]
    vhat = [pt["reduced_volume"] for pt in d["points"]]
    assert vhat == pytest.approx([0.95, 0.88, 0.81, 0.8], abs=1e-10)
    # --start takes the branch's last converged point, here on another mesh and degree
    q = run("solve", "--reduced-volume", "0.78", "--start", str(out), "--cells", "32",
            "--degree", "3", "--json", str(tmp_path / "s.json"))
    assert q.returncode == 0, q.stderr
    assert json.loads((tmp_path / "s.json").read_text())["newton_iterations"] <= 5


def test_not_converged_exits_1_and_says_so(tmp_path):
    out = tmp_path / "s.json"
    p = run("solve", "--reduced-volume", "0.75", "--cells", "32", "--json", str(out),
            "-snes_max_it", "1")
    assert p.returncode == 1
    assert p.stdout.startswith("NOT CONVERGED")
    d = json.loads(out.read_text())
    assert not d["converged"] and d["reason"] == "DIVERGED_MAX_IT"


@pytest.mark.parametrize("args, words", [
    (["solve", "--reduced-volume", "1.2"], "reduced-volume"),
    (["solve", "--reduced-volume", "0"], "reduced-volume"),
    (["solve", "--reduced-volume", "nan"], "reduced-volume"),
    (["solve", "--reduced-volume", "0.7", "--area", "-1"], "area"),
    (["solve", "--reduced-volume", "0.7", "--c-kappa", "-1"], "c-kappa"),
    (["solve", "--reduced-volume", "0.7", "--cells", "0"], "cells"),
    (["solve", "--reduced-volume", "0.7", "--degree", "0"], "degree"),
    (["solve", "--reduced-volume", "0.7", "--start", "/nonexistent.json"], "start"),
    (["solve", "--reduced-volume", "zero"], "reduced-volume"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "-0.1"], "step"),
    (["branch", "--from", "0.9", "--to", "1.5", "--step", "0.1"], "reduced-volume"),
    (["solve"], "reduced-volume"),
    (["branch", "--from", "0.9", "--to", "0.8", "--step", "0.1", "--p-ext", "3"], "p-ext"),
    (["branch", "--parameter", "w", "--from", "0", "--to", "4", "--step", "1"], "reduced-volume"),
    (["discover", "--reduced-volume", "0.7", "--passes", "fold,rests"], "passes"),
    (["diagram", "--from", "0.7", "--to", "0.6", "--step", "0.05", "--passes", "fold"], "generic"),
    (["diagram", "--from", "0.7", "--to", "0.6", "--step", "0.05", "--generic", "--passes",
      "rotations"], "passes"),
    (["warm", "--degrees", "0"], "degrees"),
    (["warm", "--degrees", "2.5"], "degrees"),
])
def test_bad_input_is_one_line_and_exit_2(args, words):
    p = run(*args)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr
    assert words in p.stderr and p.stdout == ""


def test_petsc_options_pass_through():
    p = run("solve", "--reduced-volume", "0.75", "--cells", "16", "-snes_monitor")
    assert p.returncode == 0
    assert "SNES Function norm" in p.stdout


def test_variants_in_the_cli(tmp_path):
    ref = tmp_path / "w.json"
    assert run("solve", "--reduced-volume", "0.75", "--w", "4", "--cells", "64",
               "--json", str(ref)).returncode == 0
    d = json.loads(ref.read_text())
    assert {"angular_momentum", "moment_of_inertia", "w"} <= d.keys()
    out = tmp_path / "j.json"
    p = run("solve", "--reduced-volume", "0.75", "--angular-momentum", str(d["angular_momentum"]),
            "--w", "3", "--cells", "64", "--json", str(out))
    assert p.returncode == 0, p.stderr
    j = json.loads(out.read_text())
    assert abs(j["w"] - 4) < 1e-9 and j["fixed"][-1] == "angular_momentum"
    p = run("solve", "--p-ext", str(d["p_ext"]), "--w", "4", "--cells", "64", "--json", str(out))
    assert p.returncode == 0, p.stderr
    assert abs(json.loads(out.read_text())["reduced_volume"] - 0.75) < 1e-9


def test_plot_export_and_csv_from_the_cli(tmp_path):
    br = branch(Scene(cells=48), "reduced_volume", 0.95, 0.75, 0.1, guess="oblate")
    save_json(br, str(tmp_path / "b.json"), comm=MPI.COMM_SELF)
    p = run("plot", str(tmp_path / "b.json"))
    assert p.returncode == 0, p.stderr
    for kind in ("profiles", "surface", "branch"):
        for ext in ("png", "pdf"):
            assert (tmp_path / f"b_{kind}.{ext}").stat().st_size > 5000
    p = run("export", str(tmp_path / "b.json"), "--out", str(tmp_path / "e"))
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(open(tmp_path / "e.csv")))
    assert len(rows) == len(br.points) == 3
    assert float(rows[-1]["p0"]) == br.points[-1].p0 and rows[-1]["converged"] == "True"
    assert (tmp_path / "e_surface.xdmf").exists() and (tmp_path / "e_profile.xdmf").exists()
    assert run("plot", str(tmp_path / "missing.json")).returncode == 2


def test_arclength_says_why_it_stopped_past_a_fold(tmp_path):
    """An arclength branch that turns at a fold and runs back out of [--from, --to] ends
    NOT completed (exit 1), and stderr says why."""
    start = tmp_path / "stoma.json"
    p = run("solve", "--reduced-volume", "0.59", "--guess-harmonics", "2:-0.2,3:0.2",
            "--cells", "32", "--degree", "4", "--json", str(start))
    assert p.returncode == 0, p.stderr
    p = run("branch", "--method", "arclength", "--from", "0.64", "--to", "0.68", "--step",
            "0.01", "--cells", "32", "--degree", "4", "--start", str(start))
    assert p.returncode == 1 and "NOT completed" in p.stdout, p.stdout + p.stderr
    assert "fold: the branch turns at reduced_volume = 0.6608" in p.stdout, p.stdout
    assert "left" in p.stderr and "--to" in p.stderr, p.stderr


@pytest.mark.heavy
def test_warm_fills_the_cache_that_solve_then_reads(tmp_path):
    """`warm` compiles what a later solve, stability included, needs: in a fresh cache
    (HOME) after `warm --degrees 1` a rotating P1 solve with spontaneous curvature and its
    stability adds no compiled form to the cache."""
    import os
    env = dict(os.environ, HOME=str(tmp_path))
    cache = tmp_path / ".cache" / "fenics"

    def go(*args):
        return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=600, env=env)

    p = go("warm", "--degrees", "1", "--quiet")
    assert p.returncode == 0 and p.stdout == "", p.stderr
    before = sorted(f.name for f in cache.rglob("*.so"))
    assert before
    p = go("solve", "--reduced-volume", "0.8", "--w", "1", "--c0", "0.5", "--degree", "1",
           "--cells", "64", "--stability", "--quiet")
    assert p.returncode == 0, p.stderr
    assert sorted(f.name for f in cache.rglob("*.so")) == before
