"""Every demo runs (coarse mesh, quick) and prints its table beside the paper's, or the answer
docs/stability.md gives (demos/demo_stability.py: tests/demos/test_demo_stability.py)."""

import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, TABLES, matches_printed


pytestmark = pytest.mark.heavy


def test_demo_table1(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_table1.py"), "--cells", "48",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines() if line.startswith(("oblate", "prolate"))]
    paper = TABLES["table1_elastic_oblate"]["p0"] + TABLES["table1_elastic_prolate"]["p0"]
    assert len(rows) == len(paper)
    for row, p0 in zip(rows, paper):
        assert abs(float(row[2]) - p0) < 0.01 * abs(p0)  # coarse mesh: 1%
        assert float(row[3]) == p0
    assert (tmp_path / "table1_profiles.png").stat().st_size > 10_000


def test_demo_fig4_rotation(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_fig4_rotation.py"), "--cells", "24",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = {float(r.split()[0]): r.split() for r in p.stdout.splitlines()[2:] if r[:5].strip().isdigit()}
    t = TABLES["fig4_disc_w_sweep"]
    assert sorted(rows) == sorted(t["w"])
    assert abs(float(rows[128][1]) - t["p0"][-1]) < 0.01 * abs(t["p0"][-1])
    assert (tmp_path / "fig4_profiles.png").stat().st_size > 10_000


def test_demo_pure_fluid():
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_pure_fluid.py"), "--cells", "32"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "bending" not in p.stdout.splitlines()[0]
    rows = [line.split() for line in p.stdout.splitlines() if line.startswith(("oblate", "prolate"))]
    paper = TABLES["table1_fluid_oblate"]["p0"] + TABLES["table1_fluid_prolate"]["p0"]
    assert [float(r[3]) for r in rows] == paper
    assert all(matches_printed(float(r[2]), p0) for r, p0 in zip(rows, paper))


def test_demo_fig5_dumbbell(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_fig5_dumbbell.py"), "--cells", "64",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines()[2:] if line[:6].strip()[:1] == "0"]
    t = TABLES["fig5_dumbbell_I"]
    assert [float(r[2]) for r in rows] == t["p0"]
    assert all(matches_printed(float(r[1]), p0) for r, p0 in zip(rows, t["p0"]))
    assert (tmp_path / "fig5_profiles.pdf").stat().st_size > 5000


def test_demo_convergence(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_convergence.py"), "--max-cells", "32",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    orders = {}
    for line in p.stdout.splitlines()[2:]:
        f = line.split()
        if len(f) == 8 and f[4] != "nan":
            orders[int(f[0])] = float(f[4])  # the last order per degree
    assert abs(orders[1] - 2) < 0.1 and abs(orders[2] - 4) < 0.1
    assert abs(orders[3] - 6) < 0.2 and abs(orders[4] - 8) < 0.2


def test_demo_energy_crossings(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_energy_crossings.py"), "--cells", "32",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    got = [float(line.split("Vhat = ")[1].split()[0]) for line in p.stdout.splitlines()
           if "cross at" in line]
    assert len(got) == 2 and abs(got[0] - 0.652) < 0.003 and abs(got[1] - 0.592) < 0.003
    assert "fold" in p.stdout and (tmp_path / "energy_crossings.png").exists()


def test_demo_sc_phase(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_sc_phase.py"),
                        "--c0=-0.1,0,0.1", "--pear-c0", "4", "--cells", "32", "--out",
                        str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    line = next(x for x in p.stdout.splitlines() if x.startswith("at c0 = 0"))
    obl_pro, sto_obl = (float(x.split()[0]) for x in line.split("/prolate ")[1:] +
                        line.split("stomatocyte/oblate ")[1:])
    assert abs(obl_pro - 0.652) < 0.002 and abs(sto_obl - 0.592) < 0.002  # Seifert et al.
    (pear,) = [float(x.split("v = ")[1]) for x in p.stdout.splitlines() if "pear pitchfork" in x]
    assert obl_pro < pear < 1  # the pears branch off the prolate shapes
    assert (tmp_path / "sc_phase.png").exists()


def test_demo_ade_phase(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_ade_phase.py"),
                        "--area-differences", "0.98,1.02", "--cells", "32", "--out",
                        str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    v = {float(x.split()[0]): float(x.split()[-4].rstrip(":")) for x in p.stdout.splitlines()
         if x.strip()[:1].isdigit() and "oblate / prolate" in x}
    assert set(v) == {0.98, 1.02} and v[1.02] < v[0.98]  # prolate gains with Delta a0
    assert (tmp_path / "ade_phase.png").exists()


def test_demo_budding(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_budding.py"), "--cells", "96",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = [[float(x) for x in line.split()[:6]] for line in p.stdout.splitlines()
            if line[:9].strip().startswith("0.")]
    neck, res, rival = (np.array([r[k] for r in rows]) for k in (1, 4, 5))
    assert len(rows) >= 3 and np.all(np.diff(neck) < 0) and np.all(np.diff(res) < 0)
    assert np.allclose(rival - res, 1.5)  # the c0/2 form, c0 = 3
    closed = float(p.stdout.split("extrapolated to a closed neck: ")[1].split()[0])
    assert abs(closed) < 0.05 < res[-1]
    assert (tmp_path / "budding.png").stat().st_size > 10_000


def test_demo_w4_discover(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_w4_discover.py"), "--cells", "64",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "distinct solutions at w = 4" in p.stdout and "sand watch" in p.stdout
    rows = [line.split() for line in p.stdout.splitlines() if line.startswith(" 0.7")]
    assert len(rows) == 3  # 0.712 and 0.758 (Fig. 7), 0.75 (Fig. 8)
    assert all(matches_printed(float(r[1]), float(r[2])) for r in rows)
    assert (tmp_path / "w4_branches.pdf").exists()


def test_demo_fig3_oblate_w4(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_fig3_oblate_w4.py"), "--cells", "48",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = [line.split() for line in p.stdout.splitlines() if line[:6].strip()[:2] == "0."]
    kinds = [r[5] for r in rows]
    # oblate from the sphere, then biconcave, then self-intersecting below about 0.41
    assert kinds == sorted(kinds, key=["oblate", "biconcave", "self-intersecting"].index)
    crossing = float(next(r for r in rows if r[5] == "self-intersecting")[0])
    assert 0.39 <= crossing <= 0.41
    assert (tmp_path / "fig3_surface.png").stat().st_size > 10_000


def test_demo_weak_form():
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_weak_form.py"), "--cells", "32"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    norms = [float(line.split("=")[1]) for line in p.stdout.splitlines() if "|F| =" in line]
    assert norms[-1] < 1e-10 and len(norms) <= 8  # Newton converged,
    assert norms[-2] < norms[-3] ** 2  # quadratically (the last step is at round-off)
    rows = {line.split()[0]: line.split()[1:] for line in p.stdout.splitlines()
            if line.startswith(("p0 ", "p_ext "))}
    t = TABLES["table1_elastic_oblate"]
    i = t["Vhat"].index(0.75)
    for key in ("p0", "p_ext"):
        ours, package, paper = (float(x) for x in rows[key])
        assert paper == t[key][i] and matches_printed(ours, paper)
        assert abs(ours - package) < 1e-8 * abs(paper)  # the same forms as ShapeSolver


def test_demo_branch_switching(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_branch_switching.py"), "--to", "0.6",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "pitchfork at Vhat = 0.61844" in p.stdout
    (line,) = [r for r in p.stdout.splitlines() if r.startswith("Vhat = 0.60: asymmetric")]
    assert abs(float(line.split("p0 = ")[1].split()[0]) - 11.8036) < 1e-4  # independently 11.80
    assert (tmp_path / "branch_switching.png").stat().st_size > 10_000


def test_demo_rotating_phase(tmp_path):
    """The resting line is Seifert et al.'s (prolate above the 0.6511 crossing, oblate down
    to 0.5912, stomatocyte below); at J = 5 the oblate at 0.8 is unstable in m = 2 (the
    bar mode) and the stomatocyte at 0.5 stays stable; E_J of one state rises with J
    (dE_J/dJ = w > 0)."""
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_rotating_phase.py"),
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    rows = {(float(r.split()[0]), float(r.split()[1])): r.split()
            for r in p.stdout.splitlines()[1:] if r.split() and r.split()[0][0].isdigit()}
    vs = (0.8, 0.7, 0.6, 0.5)
    assert [rows[0, v][2] for v in vs] == ["prolate", "prolate", "oblate", "stomatocyte"]
    assert all(rows[0, v][3] == "True" for v in vs)
    assert rows[5, 0.8][2:4] == ["oblate", "False"] and rows[5, 0.8][5] == "m=2"
    assert rows[5, 0.5][2:4] == ["stomatocyte", "True"]
    oblate = [float(rows[j, 0.6][4]) for j in (0, 5, 10)]
    assert all(rows[j, 0.6][2] == "oblate" for j in (0, 5, 10)) and oblate == sorted(oblate)
    assert (tmp_path / "rotating_phase.png").stat().st_size > 10_000
