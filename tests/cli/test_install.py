"""`pip install .` into a fresh venv; the CLI, the API and a demo then run from another folder.

The venv sees Debian's dolfinx (--system-site-packages) and the package is installed
without dependencies or build isolation, so no network is needed. About 20 s.
"""

import json
import os
import shutil
import subprocess

import pytest

from conftest import ROOT, TABLES, matches_printed


PYTHON = "/usr/bin/python3"

COPIED = ("pyproject.toml", "README.md", "fenics_membrane", "forms")


def run(args, cwd, timeout=120):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # not the checkout
    return subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """A venv with the package installed from a copy of the sources (the checkout stays clean)."""
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    src.mkdir()
    for name in COPIED:
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(ROOT / name, src / name)
    made = run([PYTHON, "-m", "venv", "--system-site-packages", str(tmp / "venv")], tmp)
    if made.returncode != 0 and "ensurepip" in made.stdout + made.stderr:
        pytest.skip("python3-venv is missing (apt-get install python3-venv)")
    assert made.returncode == 0, made.stderr
    pip = run([str(tmp / "venv/bin/python"), "-m", "pip", "install", "-q", "--no-deps",
               "--no-build-isolation", "--no-index", str(src)], tmp)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    work = tmp / "work"
    work.mkdir()
    return tmp / "venv/bin", work


def test_installed_layout(venv):
    bin_, work = venv
    p = run([str(bin_ / "python"), "-c", "import fenics_membrane, fenics_membrane.forms as f, "
             "fenics_membrane.forms.second_variation as sv; print(f.__file__); print(sv.__file__); "
             "print(len(fenics_membrane.paper_tables()))"], work)
    assert p.returncode == 0, p.stderr
    site = str(bin_.parent / "lib")
    forms_file, sv_file, n_tables = p.stdout.split()
    assert forms_file.startswith(site) and sv_file.startswith(site)
    assert forms_file.endswith(os.path.join("fenics_membrane", "forms", "__init__.py"))
    assert int(n_tables) == len(TABLES)
    # forms/ is not installed as a top-level package of its own.
    p = run([str(bin_ / "python"), "-c", "import forms"], work)
    assert p.returncode != 0 and "No module named 'forms'" in p.stderr


def test_installed_cli(venv):
    bin_, work = venv
    p = run([str(bin_ / "fenics-membrane"), "solve", "--reduced-volume", "0.75", "--cells", "16",
             "--json", "out.json"], work)
    assert p.returncode == 0, p.stderr
    printed = float(p.stdout.split("p0=")[1].split()[0])
    saved = json.loads((work / "out.json").read_text())
    t = TABLES["table1_elastic_oblate"]
    assert saved["converged"] and abs(saved["p0"] - printed) < 1e-7
    assert matches_printed(printed, t["p0"][t["Vhat"].index(0.75)])


def test_installed_demo(venv):
    bin_, work = venv
    p = run([str(bin_ / "python"), str(ROOT / "demos/demo_weak_form.py"), "--cells", "16"], work)
    assert p.returncode == 0, p.stderr
    row = next(line.split() for line in p.stdout.splitlines() if line.startswith("p0 "))
    t = TABLES["table1_elastic_oblate"]
    assert float(row[3]) == t["p0"][t["Vhat"].index(0.75)]
    assert matches_printed(float(row[1]), float(row[3])) and abs(float(row[1]) - float(row[2])) < 1e-7
