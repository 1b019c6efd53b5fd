"""The stability demo (demos/demo_stability.py --quick, the w = 0 branches) runs, quick enough
for every pass, and finds the answer docs/stability.md gives."""


def test_demo_stability(tmp_path):
    """demos/demo_stability.py --quick (the w = 0 branches) runs and finds the answer the
    docs gives: oblates stable only in the middle, prolates everywhere, stomatocytes past
    their fold."""
    import subprocess
    import sys
    from conftest import ROOT
    p = subprocess.run([sys.executable, str(ROOT / "demos/demo_stability.py"), "--quick",
                        "--cells", "20", "--step", "0.1", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    blocks = p.stdout.split("\nw = 0 ")
    summary = {b.split(" (")[0]: [l for l in b.splitlines() if "fixed J: stable" in l][0]
               for b in blocks[1:]}
    assert "Vhat 0.550 to 0.650" in summary["oblate/biconcave"]
    assert "Vhat 0.400 to 0.950" in summary["prolate/dumbbell"]
    assert "no point" not in summary["stomatocyte"]
    assert (tmp_path / "stability_branches.png").stat().st_size > 10_000
