"""Cost per Newton iteration against cells: Keller's bordering beside the full LU.

    /usr/bin/python3 benchmarks/performance/cost.py            # about 9 minutes on 2 quiet cores
    /usr/bin/python3 benchmarks/performance/cost.py --quick    # up to 16000 cells, 1 minute
    /usr/bin/python3 benchmarks/performance/cost.py --ranks-only [--rounds 5]  # 1 against 2 ranks, 2 minutes

Prints (and writes results/benchmarks/cost_table.json):
  - CPU seconds per Newton iteration (time.process_time of the SNES solve over its
    iterations, on 2 ranks the larger of the two; the smaller of two solves on one
    ShapeSolver, so that the one-time symbolic analysis of the LU is not counted, for
    the former default as for the new one) for P2 and P4, 1 and 2 ranks, to
    250000 P2 cells (P4 to the same number of unknowns), with the exponent fitted from
    16000 to 250000 P2 cells;
  - at 1e5 P2 cells, in the same run: the new default (-membrane_bordering keller),
    the full LU (-membrane_bordering full: QAMD, structural border only) and the
    former default (full LU, AMD ordering, every border entry stored:
    -membrane_bordering full -mat_mumps_icntl_7 0 -membrane_dense_border), their p0;
  - the wall time of a whole solve at small meshes on 1 and 2 ranks (median of
    repeats, each a new ShapeSolver from the oblate spheroid, as the CLI does), where
    two ranks start to pay.
The other solves start from the same converged 64-cell P2 solution (Vhat = 0.75).
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent.parent
MODES = {"keller": {"membrane_bordering": "keller"},
         "full": {"membrane_bordering": "full"},
         "former": {"membrane_bordering": "full", "mat_mumps_icntl_7": 0,
                    "membrane_dense_border": 1},
         # on several ranks, distributed at every size (no serial solve below the
         # crossover, fenics_membrane.core.ranks.SERIAL_BELOW)
         "distributed": {"membrane_bordering": "keller", "membrane_serial_below": 0}}


def worker(args):
    sys.path.insert(0, str(ROOT))
    from mpi4py import MPI
    from petsc4py import PETSc
    from fenics_membrane import Scene, ShapeSolver, solve
    from fenics_membrane.studies.drivers import initial_guess
    comm = MPI.COMM_WORLD
    coarse = solve(Scene(reduced_volume=0.75, cells=64), "oblate", comm=MPI.COMM_SELF)
    rows = []
    for job in json.loads(args.worker):
        opts = PETSc.Options()
        for k, v in MODES[job["mode"]].items():
            opts[k] = v
        sc = Scene(reduced_volume=0.75, cells=job["cells"], degree=job["degree"])
        walls, cpus, setups = [], [], []
        for _ in range(job.get("repeats", 1)):
            t_setup = time.perf_counter()
            if job.get("small") or not walls:  # a new solver (as the CLI), or the same
                s = ShapeSolver(sc, comm)
            s.set_guess(initial_guess(sc, "oblate") if job.get("small") else coarse.guess())
            t_setup = comm.allreduce(time.perf_counter() - t_setup, op=MPI.MAX)
            setups.append(t_setup)
            cpu = time.process_time()
            ok, reason, its, wall = s.solve()
            cpu = comm.allreduce(time.process_time() - cpu, op=MPI.MAX)
            walls.append(wall)
            cpus.append(cpu / max(its, 1))
        for k in MODES[job["mode"]]:
            opts.delValue(k)
        keller = getattr(s, "_keller", None)
        rows.append(dict(job, ranks=comm.size, converged=ok, reason=reason, iterations=its,
                         cpu_per_iteration=min(cpus), cpu_per_iteration_first=cpus[0], wall=min(walls),
                         wall_median=statistics.median(walls), setup_wall=t_setup,
                         setup_median=statistics.median(setups),
                         p0=s.reals["p0"], p_ext=s.reals["p_ext"], unknowns=s.n_global,
                         serial=s.serial,
                         fallbacks=keller.fallbacks if keller else None,
                         field_lu_level=keller.level if keller else None))
        if comm.rank == 0:
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    if comm.rank == 0:
        print(json.dumps(rows))


def run(jobs, ranks):
    cmd = [sys.executable, __file__, "--worker", json.dumps(jobs)]
    if ranks > 1:
        cmd = ["mpirun", "-n", str(ranks), "--allow-run-as-root", "--oversubscribe"] + cmd
    env = dict(os.environ, OMPI_MCA_btl=os.environ.get("OMPI_MCA_btl", "self,vader"))
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=3000)
    if p.returncode != 0:
        print(f"{ranks} rank(s) failed: {p.stderr.strip().splitlines()[-3:]}")
        return []
    return json.loads(p.stdout.strip().splitlines()[-1])


def slope(rows, lo, hi):
    import numpy as np
    pts = [(r["cells"], r["cpu_per_iteration"]) for r in rows if lo <= r["cells"] <= hi]
    if len(pts) < 2:
        return float("nan")
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def ranks_only(rounds, small=(256, 512, 1024, 4096)):
    """1 against 2 ranks at small meshes: the median of 9 whole solves per run, runs
    alternating 1 and 2 ranks over the rounds; on 2 ranks the default (serial below
    the crossover) and distributed at every size. Prints every round and the medians of
    the rounds' ratios."""
    modes = ("keller", "distributed")
    jobs = [dict(mode=m, degree=2, cells=n, repeats=9, small=True) for m in modes for n in small]
    per = {(n, q, m): [] for n in small for q in (1, 2) for m in modes}
    for i in range(rounds):
        for ranks in (1, 2):
            for x in run(jobs if ranks > 1 else jobs[:len(small)], ranks):
                per[x["cells"], ranks, x["mode"]].append(x)
        print(f"round {i + 1}: " + "; ".join(
            f"{n} cells {per[n, 1, 'keller'][-1]['wall_median'] * 1e3:.1f} / "
            f"{per[n, 2, 'keller'][-1]['wall_median'] * 1e3:.1f} / "
            f"{per[n, 2, 'distributed'][-1]['wall_median'] * 1e3:.1f} ms" for n in small),
            flush=True)
    for key, what in (("wall_median", "median"), ("wall", "minimum")):
        print(f"\nwhole solve, wall ms ({what} over repeats, then the median over rounds): "
              "1 rank, 2 ranks (the default), 2 ranks distributed:")
        print(f"{'cells':>6} {'unknowns':>8} {'1 rank':>8} {'2 ranks':>8} {'ratio':>6} "
              f"{'2 dist.':>8} {'ratio':>6} {'set-up 1':>9} {'set-up 2':>9}  2 ranks serial")
        for n in small:
            one, two, dist = per[n, 1, "keller"], per[n, 2, "keller"], per[n, 2, "distributed"]
            med = lambda xs, k=key: statistics.median(x[k] for x in xs)  # noqa: E731
            ratio = lambda xs, one=one, k=key: statistics.median(  # noqa: E731
                b[k] / a[k] for a, b in zip(one, xs))
            print(f"{n:>6} {one[0]['unknowns']:>8} {med(one) * 1e3:8.2f} {med(two) * 1e3:8.2f} "
                  f"{ratio(two):6.3f} {med(dist) * 1e3:8.2f} {ratio(dist):6.3f} "
                  f"{med(one, 'setup_median') * 1e3:9.2f} {med(two, 'setup_median') * 1e3:9.2f}  "
                  f"{two[0]['serial']}")
    print("(ratio: over 1 rank, the median of the rounds' ratios; set-up: a new ShapeSolver "
          "and its guess, the median over repeats; the minimum is the least disturbed by a "
          "loaded host)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks"))
    ap.add_argument("--ranks-only", action="store_true")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    if args.worker:
        return worker(args)
    if args.ranks_only:
        return ranks_only(args.rounds)
    p2 = [1000, 4000, 16000] if args.quick else [1000, 4000, 16000, 64000, 100000, 250000]
    p4 = [500, 2000] if args.quick else [500, 2000, 8000, 32000, 62500]
    side = 16000 if args.quick else 100000
    small = [256, 1024, 4096, 16000]
    table = []
    for ranks in (1, 2):
        jobs = [dict(mode="keller", degree=2, cells=n, repeats=2) for n in p2]
        jobs += [dict(mode="keller", degree=4, cells=n, repeats=2) for n in p4]
        if ranks == 1:
            jobs += [dict(mode=m, degree=2, cells=side, repeats=2) for m in ("full", "former")]
        jobs += [dict(mode="keller", degree=2, cells=n, repeats=7, small=True) for n in small]
        table += run(jobs, ranks)

    print("\nCPU seconds per Newton iteration (Keller's bordering), Vhat = 0.75")
    print(f"{'degree':>6} {'cells':>7} {'unknowns':>9} {'1 rank':>9} {'2 ranks':>9} {'its':>4}")
    for k, cells in [(2, n) for n in p2] + [(4, n) for n in p4]:
        r = {x["ranks"]: x for x in table if x["mode"] == "keller" and x["degree"] == k
             and x["cells"] == cells and not x.get("small")}
        c = lambda q, r=r: f"{r[q]['cpu_per_iteration']:9.4f}" if q in r else f"{'-':>9}"  # noqa: E731
        u = r.get(1, r.get(2, {})).get("unknowns", 0)
        print(f"{k:>6} {cells:>7} {u:>9} {c(1)} {c(2)} {r.get(1, {}).get('iterations', '-'):>4}")
    summary = {}
    for ranks in (1, 2):
        rows = [x for x in table if x["mode"] == "keller" and x["degree"] == 2 and x["ranks"] == ranks
                and not x.get("small")]
        summary[f"exponent_p2_{ranks}_ranks_16000_250000"] = slope(rows, 16000, 250000)
        print(f"exponent of the P2 cost from 16000 to 250000 cells, {ranks} rank(s): "
              f"{summary[f'exponent_p2_{ranks}_ranks_16000_250000']:.3f}")
    print(f"\nat {side} P2 cells, one rank, the same start:")
    side_rows = {x["mode"]: x for x in table if x["cells"] == side and x["degree"] == 2
                 and x["ranks"] == 1 and not x.get("small")}
    for m in ("keller", "full", "former"):
        if m in side_rows:
            x = side_rows[m]
            print(f"  {m:7s} {x['cpu_per_iteration_first']:8.3f} s/iteration on a new solver "
                  f"(its first solve: with the LU's analysis), {x['cpu_per_iteration']:7.3f} on "
                  f"the second, {x['iterations']} iterations, p0 = {x['p0']!r}, {x['reason']}")
    if {"keller", "full", "former"} <= set(side_rows):
        k, f, o = (side_rows[m] for m in ("keller", "full", "former"))
        summary["speedup_vs_former"] = o["cpu_per_iteration"] / k["cpu_per_iteration"]
        summary["speedup_vs_former_first_solve"] = (o["cpu_per_iteration_first"]
                                                    / k["cpu_per_iteration_first"])
        summary["p0_keller_minus_full"] = k["p0"] - f["p0"]
        summary["p0_keller_minus_former"] = k["p0"] - o["p0"]
        print(f"  keller is {summary['speedup_vs_former_first_solve']:.1f}x faster than the "
              f"former default on a new solver, {summary['speedup_vs_former']:.1f}x on the second "
              f"solve; "
              f"p0 keller - full = {summary['p0_keller_minus_full']:.1e}, "
              f"keller - former = {summary['p0_keller_minus_former']:.1e}")
    print("\nwall seconds of a whole solve (median of 7), 1 and 2 ranks:")
    for n in small:
        r = {x["ranks"]: x for x in table if x.get("small") and x["cells"] == n}
        if 1 in r and 2 in r:
            print(f"  {n:6d} cells P2: 1 rank {r[1]['wall_median']:.4f}, 2 ranks "
                  f"{r[2]['wall_median']:.4f} ({r[1]['iterations']} iterations)")
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "cost_table.json").write_text(json.dumps({"rows": table, "summary": summary}, indent=1))
    print(f"wrote {out}/cost_table.json")


if __name__ == "__main__":
    main()
