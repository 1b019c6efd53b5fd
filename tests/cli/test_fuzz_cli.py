"""Seeded random command lines through the CLI: every command (diagram and phase too)
with the flags of stability, branch points, adaptivity, c0 and the BC and ADE models,
and the form cache's variable.

Every run must end with exit status 0, 1 or 2 (or 130, below), never a traceback or an
internal error; exit 2 is exactly one line on stderr and nothing on stdout; and no file
is left half-written (no temporary files behind, every JSON file strict JSON).

The first test's runs are in-process and do not solve: ShapeSolver and the figure and
ParaView writers are replaced by stubs that raise KeyboardInterrupt, so a command line
that passes validation ends there with exit 130, through the same path as Ctrl-C (a
branch then saves its converged points, here none, which exercises the writers). The
second solves, on small meshes, and checks what the files say: every solution listed
converged, and every converged result's area and reduced volume (where given) to 1e-9.
"""

import json
import math
import os
import random

import pytest
from mpi4py import MPI

from fenics_membrane import Scene, cli, solve
from fenics_membrane.io import results


NUM = ["0", "-1", "1", "0.5", "0.8", "0.95", "1e308", "-1e308", "inf", "-inf", "nan",
       "1e-300", "1e300", "abc", "", "4", "-0.2", "12.566", "0.59"]

INT = ["0", "-1", "1", "2", "3", "16", "1000000000", "x", "1.5", "-5"]

HARM = ["2:-0.2,3:0.2", "2:inf", "2:1e300", "0:1", "x", "", "2:", "65:0.1", "2:nan", "3:0.1"]

LISTS = ["0,2", "0.9,0.8", "", "nan", "1e308", "0.9,1.5", "a,b", "1", "0.95"]

# valid values, drawn half of the time so that runs get past the first check
GOOD = {"--reduced-volume": "0.8", "--w": "1", "--rho": "1", "--c-kappa": "1", "--area": "12.566",
        "--cells": "16", "--degree": "2", "--from": "0.9", "--to": "0.8", "--step": "0.05",
        "--w-values": "0,1", "--reduced-volumes": "0.9,0.8", "--guess-amplitude": "0.1",
        "--grading": "0.5", "--max-points": "10", "--n-theta": "8", "--point": "0",
        "--max-solutions": "2", "--per-start": "1", "--guess-harmonics": "2:-0.2,3:0.2"}

PETSC = [["-snes_type", "nonsense"], ["-snes_rtol", "abc"], ["-snes_max_it", "-5"],
         ["-snes_max_it", "2"], ["-ksp_type", "foo"], ["-snes_atol", "-inf"],
         ["-snes_linesearch_type", "l2"]]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    res = solve(Scene(reduced_volume=0.8, cells=16), comm=MPI.COMM_SELF)
    results.save_json(res, str(d / "good.json"), MPI.COMM_SELF)
    results.save_json(results.Branch("reduced_volume", True, [res, res]), str(d / "branch.json"),
                  MPI.COMM_SELF)
    bad = dict(res.as_dict(), p0=None)
    bad["profile"] = dict(bad["profile"], s=bad["profile"]["s"][::-1])
    (d / "bad.json").write_text(json.dumps(bad))
    (d / "empty.json").write_text("")
    (d / "trunc.json").write_text((d / "good.json").read_text()[:100])
    out = d / "out"
    out.mkdir()
    return d, out


def _flags(d, out):
    inputs = [str(d / n) for n in ("good.json", "branch.json", "bad.json", "empty.json",
                                   "trunc.json", "missing.json")] + [str(d)]
    outputs = [str(out / "o.json"), str(out / "o.csv"), "/nonexistent/o.json", str(out),
               str(out / "p")]
    physics = {"--reduced-volume": NUM, "--p-ext": NUM, "--angular-momentum": NUM, "--w": NUM,
               "--rho": NUM, "--c-kappa": NUM, "--area": NUM,
               "--guess": ["oblate", "prolate", "sphere-s2", "bogus"], "--guess-amplitude": NUM,
               "--guess-harmonics": HARM, "--start": inputs, "--cells": INT, "--degree": INT,
               "--grading": NUM, "--json": outputs, "--check": None, "--quiet": None,
               "--bogus": NUM, "--c0": NUM, "--area-difference": NUM, "--alpha": NUM}
    stability = {"--stability": None, "--modes": INT}
    return {
        "solve": dict(physics, **stability, **{"--adapt": NUM, "--max-cells": INT}),
        "branch": dict(physics, **stability, **{
            "--parameter": ["reduced-volume", "w", "c0", "x"], "--from": NUM, "--to": NUM,
            "--step": NUM, "--csv": outputs, "--method": ["natural", "arclength", "x"],
            "--max-points": INT, "--branch-points": None, "--adapt": NUM}),
        "diagram": dict(physics, **stability, **{
            "--parameter": ["reduced-volume", "w", "x"], "--from": NUM, "--to": NUM,
            "--step": NUM, "--per-start": INT, "--max-branches": INT, "--adapt": NUM,
            "--generic": None, "--plot": outputs}),
        "phase": {k: v for k, v in dict(physics, **{
            "--w-values": LISTS, "--angular-momenta": LISTS, "--reduced-volumes": LISTS,
            "--modes": INT, "--csv": outputs, "--plot": outputs}).items()
            if k not in ("--reduced-volume", "--w", "--start", "--guess", "--guess-amplitude",
                         "--guess-harmonics", "--check", "--p-ext", "--angular-momentum")},
        "discover": dict(physics, **{"--max-solutions": INT, "--per-start": INT,
                                     "--adapt": NUM, "--max-cells": INT}),
        "warm": {"--degrees": LISTS, "--no-stability": None, "--quiet": None},
        "sweep": dict(physics, **{"--w-values": LISTS, "--reduced-volumes": LISTS,
                                  "--csv": outputs}),
        "plot": {"FILE": inputs, "--out": outputs, "--x": ["w", "reduced-volume", "y"],
                 "--quiet": None},
        "export": {"FILE": inputs, "--out": outputs, "--point": INT, "--n-theta": INT,
                   "--quiet": None},
    }


def _argv(rng, flags):
    cmd = rng.choice(sorted(flags))
    argv = [cmd]
    table = flags[cmd]
    if "FILE" in table and rng.random() < 0.9:
        argv.append(rng.choice(table["FILE"]))
    required = {"branch": ("--from", "--to", "--step"), "solve": ("--reduced-volume",),
                "discover": ("--reduced-volume",), "diagram": ("--from", "--to", "--step"),
                "sweep": ("--w-values", "--reduced-volumes"),
                "phase": ("--w-values", "--reduced-volumes")}.get(cmd, ())
    names = [n for n in table if n != "FILE"]
    chosen = [n for n in required if rng.random() < 0.95] + \
        rng.sample(names, rng.randint(0, min(3, len(names))))
    for name in dict.fromkeys(chosen):
        argv.append(name)
        if table[name] is not None:
            good = name in GOOD and rng.random() < 0.5
            argv.append(GOOD[name] if good else rng.choice(table[name]))
    if rng.random() < 0.15:
        argv += rng.choice(PETSC)
    return argv


def _run(argv, capsys, seen, label):
    """cli.main(argv) under the rules every run keeps: a documented exit status, no
    traceback or internal error, and exit 2 exactly one line on stderr and nothing on
    stdout. Returns (exit status, what to say of the run when a later check fails)."""
    code = cli.main(argv)
    stdout, stderr = capsys.readouterr()
    err = stderr.splitlines()
    seen[code] = seen.get(code, 0) + 1
    where = f"{label}: {argv} -> {code}: {err[-3:]}"
    assert code in (0, 1, 2, 130), where
    assert "Traceback" not in stderr and "internal error" not in stderr, where
    if code == 2:
        assert len(err) == 1 and stdout == "", where
    return code, where


def _strict(path):
    """The file as strict JSON (no NaN or Infinity)."""
    with open(path) as f:
        return json.load(f, parse_constant=lambda c: pytest.fail(f"{c} in {path}"))


def test_random_command_lines_end_in_a_documented_status(files, monkeypatch, capsys):
    d, out = files
    good = (d / "good.json").read_bytes()

    def stop(*args, **kwargs):
        raise KeyboardInterrupt

    from fenics_membrane.io import paraview, plotting
    from fenics_membrane.core import solver
    monkeypatch.setattr(solver.ShapeSolver, "__init__", stop)
    monkeypatch.setattr(paraview, "write_surface", stop)
    monkeypatch.setattr(plotting, "plot_profiles", stop)
    rng = random.Random(12)
    flags = _flags(d, out)
    seen = {}
    caches = [None, None, None, str(d / "good.json"), "/nonexistent/cache", str(out / "cache")]
    for i in range(500):
        argv = _argv(rng, flags)
        cache = rng.choice(caches)
        if cache is None:
            monkeypatch.delenv("FENICS_MEMBRANE_CACHE", raising=False)
        else:
            monkeypatch.setenv("FENICS_MEMBRANE_CACHE", cache)
        code, where = _run(argv, capsys, seen, f"run {i} (cache {cache})")
        left = [n for n in os.listdir(out) if n.startswith(".")]
        assert not left, where
        for name in os.listdir(out):
            if name.endswith(".json"):
                _strict(out / name)
    assert (d / "good.json").read_bytes() == good
    # the runs reach both ends: refused input, and validation passed (the stub)
    assert seen.get(2, 0) > 100 and seen.get(130, 0) > 20, seen


# The solving runs: valid scenes on small meshes, with random models, flags and options.
SOLVING = {
    "solve": ["--reduced-volume", ["0.95", "0.8", "0.7", "1"]],
    "branch": ["--from", ["0.9"], "--to", ["0.82", "0.86"], "--step", ["0.04"]],
    "discover": ["--reduced-volume", ["0.85", "0.8"], "--passes", ["none"],
                 "--max-solutions", ["3"]],
    "diagram": ["--from", ["0.85"], "--to", ["0.8"], "--step", ["0.05"], "--max-branches",
                ["3"]],
    "phase": ["--w-values", ["0", "0,1"], "--reduced-volumes", ["0.85"], "--modes", ["1"]],
}
EXTRA = [[], [], ["--c0", "0.5"], ["--c0", "-1"], ["--area-difference", "1.02"],
         ["--area-difference", "1.02", "--alpha", "5"], ["--area-difference", "1.02",
                                                          "--alpha", "1e20"],
         ["--w", "1"], ["--area", "50"], ["--stability", "--modes", "1"], ["--branch-points"],
         ["--adapt", "1e-6", "--max-cells", "64"]]


def _listed(kind, d):
    """(results the file lists as solutions, results it holds) of a result file."""
    if kind == "solve":
        return [], [d]
    if kind == "branch":
        return [], d["points"]
    if kind == "solutions":
        return d["solutions"], d["solutions"] + d.get("not_converged", [])
    if kind == "diagram":
        points = [p for b in d["branches"] for p in b["points"]]
        return [], points
    return [], []


@pytest.mark.heavy
def test_random_solving_command_lines_keep_the_rules(tmp_path, capsys):
    rng = random.Random(7)
    seen = {}
    for i in range(40):
        cmd = rng.choice(sorted(SOLVING))
        argv = [cmd]
        spec = SOLVING[cmd]
        for name, values in zip(spec[::2], spec[1::2]):
            argv += [name, rng.choice(values)]
        argv += ["--cells", rng.choice(["8", "16"]), "--degree", rng.choice(["2", "4"])]
        extra = rng.choice(EXTRA)
        if cmd == "phase":
            extra = [e for e in extra if e not in ("--stability", "--branch-points")]
            extra = [] if "--modes" in extra or "--adapt" in extra else extra
        argv += extra
        out = tmp_path / f"r{i}.json"
        argv += ["--json", str(out)]
        code, where = _run(argv, capsys, seen, f"run {i}")
        if code == 2:
            continue
        if not out.exists():
            continue
        d = _strict(out)
        listed, held = _listed(d.get("kind"), d)
        assert all(r["converged"] for r in listed), where
        area = float(argv[argv.index("--area") + 1]) if "--area" in argv else 4 * math.pi
        for r in held:
            # (the sphere at Vhat = 1 is the exact sphere; its P_k interpolant's area and
            # volume differ from it by the interpolation error)
            if r["converged"] and r["reason"] != "SPHERE_AT_VHAT_1":
                assert abs(r["area"] / area - 1) <= 1e-9, where
                if cmd == "solve":
                    vhat = float(argv[argv.index("--reduced-volume") + 1])
                    assert abs(r["reduced_volume"] - vhat) <= 1e-9, where
    assert seen.get(0, 0) > 10, seen
