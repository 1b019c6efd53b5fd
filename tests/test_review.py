"""Adversarial review of the stability, robustness and packaging features (serial).

Each test pins one defect found by trying the new features as a user would; the commit that
adds it fixes it.
"""

import subprocess
import sys

from conftest import ROOT


def cli(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "fenics_membrane", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_stability_at_the_sphere_is_not_a_failed_solve():
    """solve --reduced-volume 1 --stability: the sphere (Vhat of the discrete sphere
    0.999996 on 16 cells) is skipped as the sphere, not re-solved until DIVERGED_MAX_IT
    and reported as a solve that did not converge."""
    from fenics_membrane import Scene, solve
    from fenics_membrane.stability import attach
    res = solve(Scene(reduced_volume=1.0, cells=16, degree=2))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1"
    attach(res, modes=1)
    assert res.stability is None
    text = " ".join(res.notes)
    assert "did not converge" not in text, text
    assert "stability" in text and "sphere" in text, text


def test_sphere_on_a_coarse_mesh_is_not_a_spurious_solution():
    """solve --reduced-volume 1 --cells 8: the sphere is exact (no Newton step); its
    interpolation's closure residual, 1.6e-5 on P2/8, is not 'Newton converged to a
    spurious discrete solution' (which made it NOT CONVERGED, CLOSURE_FAILED, exit 1)."""
    from fenics_membrane import Scene, solve
    res = solve(Scene(reduced_volume=1.0, cells=8, degree=2))
    assert res.converged and res.reason == "SPHERE_AT_VHAT_1", res.summary()
    assert not any("spurious" in n for n in res.notes), res.notes


def test_stability_of_the_pure_fluid_is_refused():
    """c_kappa = 0 (the pure fluid): without bending the discrete second variation has a
    spurious mesh-dependent eigenvalue (m = 0 at Vhat = 0.75, w = 1: 6.0, 2.6, 0.85, -0.19
    on P2 with 16, 64, 256, 1024 cells; -2.4 on P1/128), so the index depends on the mesh.
    --stability refuses it as bad input, before any solve; the API leaves it None, with a
    note."""
    p = cli("solve", "--reduced-volume", "0.75", "--c-kappa", "0", "--w", "1", "--cells", "16",
            "--stability")
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "--stability" in p.stderr and "c-kappa" in p.stderr and not p.stdout, p.stderr
    from fenics_membrane import Scene, solve
    from fenics_membrane.stability import attach
    res = solve(Scene(reduced_volume=0.75, c_kappa=0.0, w=1.0, cells=16))
    assert res.converged
    attach(res, modes=0)
    assert res.stability is None and any("c_kappa = 0" in n for n in res.notes), res.notes


def test_stability_scales_with_c_kappa():
    """The shape at (c_kappa, w) = (4, 2) is that of (1, 1), with p0 and p_ext times 4; so
    is its second variation: eigenvalues times 4, the same indices. The stability read p0
    and p_ext in the scene's units but c_kappa at the unit scale (1): at c_kappa = 4 the
    oblate's m = 0 eigenvalue was -111 for 4 x 62.6, index 1 for 0."""
    from fenics_membrane import Scene, solve
    from fenics_membrane.stability import attach
    out = []
    for ck, w in ((1.0, 1.0), (4.0, 2.0)):
        res = solve(Scene(reduced_volume=0.75, c_kappa=ck, w=w, cells=16))
        assert res.converged
        out.append(attach(res, modes=2).stability)
    a, b = out
    for fixed in ("fixed_w", "fixed_J"):
        for m in ("0", "1", "2"):
            assert b[fixed][m]["index"] == a[fixed][m]["index"], (fixed, m)
            for x, y in zip(a[fixed][m]["eigenvalues"], b[fixed][m]["eigenvalues"]):
                assert abs(y - 4 * x) < 1e-6 * abs(4 * x), (fixed, m, x, y)


def test_arclength_says_why_it_stopped_past_a_fold(tmp_path):
    """An arclength branch that turns at a fold and runs back out of [--from, --to] ends
    NOT completed (exit 1): stderr says why (it printed no reason at all)."""
    start = tmp_path / "stoma.json"
    p = cli("solve", "--reduced-volume", "0.59", "--guess-harmonics", "2:-0.2,3:0.2",
            "--cells", "32", "--degree", "4", "--json", str(start))
    assert p.returncode == 0, p.stderr
    p = cli("branch", "--method", "arclength", "--from", "0.64", "--to", "0.68", "--step",
            "0.01", "--cells", "32", "--degree", "4", "--start", str(start))
    assert p.returncode == 1 and "NOT completed" in p.stdout, p.stdout + p.stderr
    assert "fold: the branch turns at reduced_volume = 0.6608" in p.stdout, p.stdout
    assert "left" in p.stderr and "--to" in p.stderr, p.stderr


def test_stability_under_a_given_pressure_says_its_constraint():
    """solve --p-ext P --stability: the second variation binds the volume (fixed A and V,
    as the issue's contract has it), not the given pressure; the result says so rather
    than passing the fixed-volume index off as the pressure-controlled one."""
    from fenics_membrane import Scene, solve
    from fenics_membrane.stability import attach
    res = solve(Scene(reduced_volume=0.75, p_ext=-14.0, cells=16))
    assert res.converged and "p_ext" in res.fixed
    attach(res, modes=0)
    assert res.stability is not None
    assert any("fixed area and volume" in n and "p_ext" in n for n in res.notes), res.notes


def test_ctrl_c_in_the_stability_analysis_saves_the_branch(tmp_path):
    """SIGINT while branch --stability computes the second variations (the bulk of such a
    run) saves the converged points, as an interrupt of the continuation does; it lost
    them all (exit 130, nothing written)."""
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


def test_stability_on_a_mesh_too_small_for_its_constraints(tmp_path):
    """P1 on 3 cells: four nodes, and m = 0 has three constraints (A, V, the axial
    translation), m = 1 two (translation, tilt) on its two inner nodes; the shift-and-invert
    factorisation is singular. It was an internal error with a PETSc stack, exit 1, and
    the converged solve's --json was never written. Now: the result is saved, its
    stability None, and a note says why."""
    import json
    out = tmp_path / "r.json"
    p = cli("solve", "--reduced-volume", "0.75", "--cells", "3", "--degree", "1", "--stability",
            "--modes", "1", "--json", str(out))
    assert "internal error" not in p.stderr and "[0]" not in p.stderr, p.stderr
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["converged"] and d["stability"] is None
    assert any(n.startswith("stability: not computed") for n in d["notes"]), d["notes"]


def test_export_twice_replaces_the_vtx_folders(tmp_path):
    """A VTX output (name.bp, Debian 13) is a folder: exporting again replaces it (it was
    refused as 'it is a folder', exit 2, on the second export)."""
    from fenics_membrane import output
    bp = tmp_path / "x_surface.bp"
    bp.mkdir()
    assert output.why_not_writable(str(bp)) is None
    assert "folder" in output.why_not_writable(str(tmp_path))
