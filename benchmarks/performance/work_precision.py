"""Error against run time: the FEM solver beside the paper's FD scheme and shooting.

    /usr/bin/python3 benchmarks/performance/work_precision.py [--quick] [--out results/benchmarks]

Writes work_precision.csv and .json (one row per method, scene and resolution),
work_precision.png/.pdf (error of p0 against solve time, one panel per scene),
cost.csv (time per Newton iteration and memory against cells, 1 and 2 ranks) and
prints every number, the observed orders per degree, the start-up costs and the
cost of a 60-point branch. Times are wall times of the solve alone: FEM forms are
compiled before the clock starts, and every method starts from the same shape.

References (relative error below 1e-11): FEM P5 on 128 cells, checked against P4 on
128 cells; the printed check column is their difference.
"""

import argparse
import csv
import json
import math
import os
import pathlib
import subprocess
import sys
import time

T_IMPORT = time.perf_counter()
ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

from fenics_membrane import Scene, ShapeSolver, branch, guesses, solve  # noqa: E402

T_IMPORT = time.perf_counter() - T_IMPORT

from fenics_membrane.references.baselines import PaperFD, Shooting  # noqa: E402

COMM = MPI.COMM_SELF


def scenes():
    """name: (scene, how to reach it at w = 0 first, the start for all methods)."""
    return {
        "oblate 0.75": dict(scene=Scene(reduced_volume=0.75), path=None, guess="oblate"),
        "biconcave 0.55": dict(scene=Scene(reduced_volume=0.55), path="vhat", guess="oblate"),
        "dumbbell w=4 0.48": dict(scene=Scene(reduced_volume=0.48, w=4.0), path="vhat+w",
                                  guess="prolate"),
        "pure fluid 0.67": dict(scene=Scene(reduced_volume=0.67, w=1.0, c_kappa=0.0),
                                path="vhat", guess="oblate"),
        "disc w=64 0.51": dict(scene=Scene(reduced_volume=0.51, w=64.0), path="vhat+w",
                               guess="oblate"),
    }


def reach(spec, cells=64, degree=2):
    """A converged solution of the scene on a coarse mesh, by continuation."""
    sc = spec["scene"]
    # at rest, but the pure fluid (c_kappa = 0, which needs a rotation) at its own w
    base = Scene(w=0.0 if sc.c_kappa else sc.w, c_kappa=sc.c_kappa, cells=cells, degree=degree)
    if spec["path"] is None:
        return solve(base.with_(reduced_volume=sc.reduced_volume, w=sc.w), spec["guess"], comm=COMM)
    step = 0.01 if spec["guess"] == "prolate" else 0.04
    first = base.with_(w=sc.w) if sc.c_kappa == 0 else base
    rest = branch(first, "reduced_volume", 0.95, sc.reduced_volume, step, guess=spec["guess"],
                  comm=COMM)
    if "w" not in spec["path"]:
        return rest.points[-1]
    spun = branch(first.with_(reduced_volume=sc.reduced_volume), "w", 0, sc.w,
                  min(0.5, sc.w / 8), guess=rest.points[-1], comm=COMM)
    return spun.points[-1]


def fem_runs(spec, start, ref, plan):
    rows = []
    for k, cells in plan.items():
        for n in cells:
            sc = spec["scene"].with_(cells=n, degree=k)
            solver = ShapeSolver(sc, COMM)           # forms compiled here, off the clock
            res = solve(sc, start, comm=COMM, solver=solver)
            rows.append(dict(method=f"FEM P{k}", resolution=n, converged=res.converged,
                             seconds=res.solve_seconds, iterations=res.newton_iterations,
                             err_p0=abs(res.p0 / ref.p0 - 1), err_p_ext=abs(res.p_ext / ref.p_ext - 1)))
    return rows


def fd_runs(spec, start, ref, Ns, label="paper FD"):
    sc, rows = spec["scene"], []
    for N in Ns:
        fd = PaperFD(N, sc.reduced_volume, sc.w, sc.rho, sc.c_kappa, sc.area)
        x0 = fd.initial(start)
        if "p0" in start:
            x0[-2], x0[-1] = start["p0"], start["p_ext"]
        x, ok, its, sec = fd.solve(x0)
        _, _, _, p0, pe = fd.split(x)
        rows.append(dict(method=label, resolution=N, converged=ok, seconds=sec,
                         iterations=its, err_p0=abs(p0 / ref.p0 - 1), err_p_ext=abs(pe / ref.p_ext - 1)))
    return rows


def shooting_runs(spec, start, ref, tols):
    sc, rows = spec["scene"], []
    if sc.c_kappa == 0:
        return rows  # the shooting system divides by c_kappa: no pure fluid
    p0 = start.get("p0", 6 * sc.c_kappa / sc.radius**2)
    pe = start.get("p_ext", -2 * p0 * sc.area / (3 * sc.volume))
    for tol in tols:
        sh = Shooting(sc.reduced_volume, sc.w, sc.rho, sc.c_kappa, sc.area, rtol=tol)
        q, ok, nfev, sec = sh.solve([start["kappa"][0], p0, pe])
        rows.append(dict(method="shooting", resolution=tol, converged=ok, seconds=sec,
                         iterations=nfev, err_p0=abs(q[1] / ref.p0 - 1),
                         err_p_ext=abs(q[2] / ref.p_ext - 1)))
    return rows


def orders(rows):
    out = {}
    for k in (1, 2, 3, 4):
        r = [x for x in rows if x["method"] == f"FEM P{k}" and x["converged"]]
        pairs = [(a, b) for a, b in zip(r, r[1:]) if b["err_p0"] > 1e-11]
        if pairs:
            a, b = pairs[-1]
            out[k] = math.log(a["err_p0"] / b["err_p0"]) / math.log(b["resolution"] / a["resolution"])
    return out


def startup():
    """Import time, and the form compilation cold (empty cache) and warm."""
    import tempfile
    sc = Scene(reduced_volume=0.75, cells=64)
    with tempfile.TemporaryDirectory() as cache:
        t0 = time.perf_counter()
        ShapeSolver(sc, COMM, jit={"cache_dir": cache})
        cold = time.perf_counter() - t0
        t0 = time.perf_counter()
        ShapeSolver(sc, COMM, jit={"cache_dir": cache})
        warm = time.perf_counter() - t0
    return {"import_seconds": T_IMPORT, "compile_cold_seconds": cold, "setup_warm_seconds": warm}


COST_SCRIPT = """
import sys, time, resource, json
sys.path.insert(0, {root!r})
from mpi4py import MPI
from fenics_membrane import Scene, ShapeSolver, solve
out = []
for n in {cells}:
    sc = Scene(reduced_volume=0.75, cells=n)
    s = ShapeSolver(sc, MPI.COMM_WORLD)
    start = solve(sc.with_(cells=256), "oblate", comm=MPI.COMM_SELF) if n else None
    r = solve(sc, start, solver=s)
    mem = MPI.COMM_WORLD.allreduce(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024
    out.append(dict(cells=n, ranks=MPI.COMM_WORLD.size, seconds=r.solve_seconds,
                    iterations=r.newton_iterations, converged=r.converged,
                    per_iteration=r.solve_seconds / max(1, r.newton_iterations), max_rss_mb=mem))
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps(out))
"""


def cost_growth(cells):
    rows = []
    for ranks in (1, 2):
        # (two ranks stopped at 64000 cells while the whole bordered matrix was factored:
        # at 100000 MUMPS's analysis crashed with signal 11; Keller's bordering factors
        # the field block redundantly, benchmarks/performance/cost.py)
        these = cells
        cmd = [sys.executable, "-c", COST_SCRIPT.format(root=str(ROOT), cells=these)]
        if ranks > 1:
            cmd = ["mpirun", "-n", str(ranks), "--allow-run-as-root", "--oversubscribe"] + cmd
        env = dict(os.environ, OMPI_MCA_btl=os.environ.get("OMPI_MCA_btl", "self,vader"))
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
        if p.returncode != 0:
            print(f"cost growth on {ranks} rank(s) failed: {p.stderr.strip().splitlines()[-1:]}")
            continue
        rows += json.loads(p.stdout.strip().splitlines()[-1])
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer resolutions (a smoke run)")
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks"))
    ap.add_argument("--figure-only", action="store_true",
                    help="redraw the figure from an earlier run's work_precision.json")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.figure_only:
        figure(json.loads((out / "work_precision.json").read_text())["rows"], out)
        return
    q = args.quick

    plan = {1: [32, 64, 128, 256, 512] if not q else [32, 64],
            2: [16, 32, 64, 128, 256, 512] if not q else [16, 32],
            3: [8, 16, 32, 64, 128] if not q else [8, 16],
            4: [8, 16, 32, 64] if not q else [8, 16]}
    Ns = [40, 80, 160, 320] if not q else [40, 80]
    tols = [1e-6, 1e-8, 1e-10, 1e-12] if not q else [1e-6, 1e-8]
    chosen = scenes() if not q else {k: v for k, v in scenes().items() if k == "oblate 0.75"}

    print(f"machine: {os.uname().machine}, {os.cpu_count()} cores, Python {sys.version.split()[0]}")
    su = startup()
    print(f"start-up: import {su['import_seconds']:.2f} s, form compilation cold "
          f"{su['compile_cold_seconds']:.2f} s, set-up warm {su['setup_warm_seconds']:.3f} s")

    rows, summary = [], {}
    for name, spec in chosen.items():
        sc = spec["scene"]
        if spec["path"] is None:
            start = guesses.make(spec["guess"], sc)           # the spheroid, for every method
            start_name = f"the {spec['guess']} spheroid"
        else:
            start = reach(spec, 24, 3).guess()                # P3/24 by continuation
            start_name = "P3/24 by continuation"
        ref = solve(sc.with_(cells=128, degree=5), reach(spec, 64, 4) if spec["path"] else
                    spec["guess"], comm=COMM)
        check = solve(sc.with_(cells=128, degree=4), ref, comm=COMM)
        ref_check = abs(check.p0 / ref.p0 - 1)
        print(f"\n{name}: reference p0 = {ref.p0:.14g}, p_ext = {ref.p_ext:.14g} "
              f"(P5/128; |P4/128 - P5/128| / p0 = {ref_check:.1e}); start: {start_name}")
        these = fem_runs(spec, start, ref, plan) + fd_runs(spec, start, ref, Ns) \
            + shooting_runs(spec, start, ref, tols)
        if spec["path"] is None:
            # from the spheroid the paper's scheme converges to other discrete solutions;
            # started from a converged shape it shows its discretisation error
            these += fd_runs(spec, reach(spec, 24, 3).guess(), ref, Ns, "paper FD (from P3/24)")
        for r in these:
            r["scene"] = name
            print(f"  {r['method']:9} {r['resolution']:>8g}  {'ok ' if r['converged'] else 'NOT'} "
                  f"{r['seconds']:8.4f} s  its {r['iterations']:3d}  err p0 {r['err_p0']:.2e}  "
                  f"err p_ext {r['err_p_ext']:.2e}")
        o = orders(these)
        print("  observed orders of p0 (last pair): " + ", ".join(f"P{k}: {v:.2f}" for k, v in o.items()))
        summary[name] = {"reference_p0": ref.p0, "reference_p_ext": ref.p_ext,
                         "reference_check": ref_check, "orders": o, "start": start_name}
        rows += these

    # The acceptance scene: time to 1e-10 in p0, FEM against shooting.
    def first_time(method_prefix, level, scene="oblate 0.75"):
        ts = [r["seconds"] for r in rows if r["scene"] == scene and r["converged"]
              and r["method"].startswith(method_prefix) and r["err_p0"] <= level]
        return min(ts) if ts else float("inf")
    fem_t, sh_t = first_time("FEM", 1e-10), first_time("shooting", 1e-10)
    print(f"\noblate 0.75, time to reach 1e-10 in p0: FEM {fem_t:.4f} s, shooting {sh_t:.4f} s "
          f"(ratio {fem_t / sh_t:.2f}); FEM reaches 1e-12: {first_time('FEM', 1e-12) < math.inf}")
    summary["time_to_1e-10"] = {"fem": fem_t, "shooting": sh_t}

    t0 = time.perf_counter()
    br = branch(Scene(cells=256), "reduced_volume", 0.95, 0.36, 0.01, guess="oblate", comm=COMM)
    t_branch = time.perf_counter() - t0
    br = branch(Scene(cells=256), "reduced_volume", 0.95, 0.36, 0.01, guess="oblate", comm=COMM)
    t_warm = sum(p.solve_seconds for p in br.points)
    print(f"60-point branch (P2/256, oblate, Vhat 0.95 to 0.36): {len(br.points)} points, "
          f"{t_branch:.2f} s wall (first run, with set-up), solves {t_warm:.2f} s warm")
    summary["branch_60"] = {"points": len(br.points), "wall_seconds": t_branch,
                            "solve_seconds_warm": t_warm}

    cells = [1000, 4000, 16000, 64000] if not q else [1000, 4000]
    if not q:
        cells.append(100000)
    cost = cost_growth(cells)
    for ranks in (1, 2):
        c = [r for r in cost if r["ranks"] == ranks]
        if len(c) >= 2:
            slope = np.polyfit(np.log([r["cells"] for r in c]),
                               np.log([r["per_iteration"] for r in c]), 1)[0]
            print(f"cost on {ranks} rank(s): " + ", ".join(
                f"{r['cells']}: {1e3 * r['per_iteration']:.1f} ms/it, {r['max_rss_mb']:.0f} MB"
                for r in c) + f"; time per iteration grows as cells^{slope:.2f}")
            summary[f"cost_exponent_{ranks}_ranks"] = slope
    summary["startup"] = su

    with open(out / "work_precision.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(out / "cost.csv", "w", newline="") as f:
        if cost:
            w = csv.DictWriter(f, fieldnames=list(cost[0]))
            w.writeheader()
            w.writerows(cost)
    (out / "work_precision.json").write_text(json.dumps({"rows": rows, "cost": cost,
                                                         "summary": summary}, indent=1))
    figure(rows, out)
    print(f"wrote {out}/work_precision.csv, .json, .png, .pdf and cost.csv")


def figure(rows, out):
    from fenics_membrane import plotting
    plt = plotting._pyplot()
    names = list(dict.fromkeys(r["scene"] for r in rows))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    colors = dict(zip(methods, plt.rcParams["axes.prop_cycle"].by_key()["color"] * 2))
    fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names) + 1.8, 3.6), squeeze=False)
    for ax, name in zip(axes[0], names):
        for method in methods:
            r = [x for x in rows if x["scene"] == name and x["method"] == method and x["converged"]]
            if r:
                ax.loglog([x["seconds"] for x in r], [max(x["err_p0"], 1e-16) for x in r],
                          "o-" if method.startswith("FEM") else "s--", ms=4, label=method,
                          color=colors[method])
        ax.set_title(name, fontsize="medium")
        ax.set_xlabel("solve time [s]")
        ax.grid(alpha=0.3, which="major")
    axes[0][0].set_ylabel(r"relative error of $p_0$")
    handles = [plt.Line2D([], [], color=colors[m], marker="o" if m.startswith("FEM") else "s",
                          ls="-" if m.startswith("FEM") else "--") for m in methods]
    fig.legend(handles, methods, loc="center right", fontsize="small")
    fig.tight_layout(rect=(0, 0, 1 - 1.8 / (3.6 * len(names) + 1.8), 1))
    for ext in ("png", "pdf"):
        fig.savefig(out / f"work_precision.{ext}", dpi=150)


if __name__ == "__main__":
    main()
