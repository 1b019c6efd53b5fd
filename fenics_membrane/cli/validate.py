"""Input checked before any work, each message naming its flag: the arguments as parsed
(_validate), lists of numbers and harmonics, and the scene and start of the commands that
solve (checked before their modules, which import dolfinx, are imported)."""

import math
import sys

from ..core.scene import InputError, Scene, discover_passes, values_of, why_no_stability
from .common import _loaded, api_kind
from .parser import LIMITS, _refuse_unused


def _finite(args, dest, flag=None):
    v = getattr(args, dest, None)
    if v is not None and not math.isfinite(v):
        raise InputError(f"{flag or '--' + dest.replace('_', '-')} must be a finite number, "
                         f"got {v!r}")


def _stability(args):
    """--stability and --modes (solve, branch, diagram), and phase, which computes the
    stability of its states: the modes in range (4 by default), c-kappa > 0."""
    if args.command == "phase":
        why = why_no_stability(args.c_kappa)
        if why:
            raise InputError(f"phase computes the stability of its states and {why}")
    if not hasattr(args, "stability"):
        return
    if getattr(args, "modes", None) is not None:
        if not args.stability:
            raise InputError("--modes needs --stability")
        if not 0 <= args.modes <= LIMITS["modes"]:
            raise InputError(f"--modes must be an integer in [0, {LIMITS['modes']}], "
                             f"got {args.modes}")
    elif args.stability:
        args.modes = 4
    why = why_no_stability(args.c_kappa) if args.stability else None
    if why:
        raise InputError(f"--stability {why.replace('c-kappa', '--c-kappa', 1)}")


def _validate(args, comm):
    """What can be checked before any solve, with the flag's own name in the message."""
    _refuse_unused(args)
    _stability(args)
    for dest in ("json", "csv", "out", "plot", "start", "file"):
        if getattr(args, dest, None) == "":  # an unset shell variable: not "no output"
            raise InputError(f"--{dest} wants a file name, got ''" if dest != "file"
                             else "FILE wants a file name, got ''")
    for dest in ("guess_amplitude", "step", "start_value", "stop_value"):
        flag = {"start_value": "--from", "stop_value": "--to"}.get(dest)
        _finite(args, dest, flag)
    a = getattr(args, "guess_amplitude", None)
    if a is not None and not abs(a) <= LIMITS["amplitude"]:
        raise InputError(f"--guess-amplitude must lie in [-{LIMITS['amplitude']:g}, "
                         f"{LIMITS['amplitude']:g}], got {a!r}")
    if args.command in ("solve", "branch", "sweep"):
        if a is not None and args.guess != "sphere-s2":
            raise InputError("--guess-amplitude is used only with --guess sphere-s2")
        starts = [f for f, dest in (("--guess", "guess"), ("--start", "start"),
                                    ("--guess-harmonics", "guess_harmonics"))
                  if getattr(args, dest, None)]
        if len(starts) > 1:
            raise InputError(f"{' and '.join(starts)} are two starts: give one")
        args.guess = args.guess or "oblate"
        args.guess_amplitude = 0.1 if a is None else a
    if getattr(args, "cells", None) is not None and 1 <= args.cells < comm.size:
        raise InputError(f"--cells {args.cells} on {comm.size} ranks: every rank needs a cell "
                         f"(take --cells >= {comm.size})")
    mp = getattr(args, "max_points", None)
    if mp is not None and not 2 <= mp <= LIMITS["max_points"]:
        raise InputError(f"--max-points must lie in [2, {LIMITS['max_points']}], got {mp}")
    for dest in ("max_solutions", "per_start"):
        v = getattr(args, dest, None)
        if v is not None and not 1 <= v <= LIMITS["max_solutions"]:
            raise InputError(f"--{dest.replace('_', '-')} must lie in [1, "
                             f"{LIMITS['max_solutions']}], got {v}")
    if getattr(args, "passes", None) is not None:
        try:
            args.passes = discover_passes(args.passes)
        except ValueError as e:
            raise InputError(f"--passes: {e}") from None
    nt = getattr(args, "n_theta", None)
    if nt is not None and not 3 <= nt <= LIMITS["n_theta"]:
        raise InputError(f"--n-theta must lie in [3, {LIMITS['n_theta']}], got {nt}")
    if args.command == "export":
        _surface_format(args)
    if args.command in ("plot", "export"):
        _loaded(args)  # the file read and checked, once, after the flags, before any work
    if args.command == "export" and args.point != -1 and api_kind(args) == "solve":
        raise InputError(f"--point is for a branch; {args.file} holds one solve")
    if args.command == "plot" and args.x is not None and api_kind(args) == "solve":
        raise InputError(f"--x is for a branch diagram; {args.file} holds one solve")
    if args.command not in ("plot", "export"):  # the commands that compile forms
        _cache(comm)


def _surface_format(args):
    """export --format (the parser's choices): stl and ply need meshio, fe takes at most
    EVOLVER_MAX_THETA angles."""
    from ..io import surfaces
    if args.format == "fe" and args.n_theta > surfaces.EVOLVER_MAX_THETA:
        raise InputError(f"--format fe takes --n-theta up to {surfaces.EVOLVER_MAX_THETA} (Surface "
                         f"Evolver's limit of neighbours at the poles), got {args.n_theta}")
    if args.format in ("stl", "ply"):
        surfaces.require_meshio()


def _cache(comm):
    """The form cache ($FENICS_MEMBRANE_CACHE) a folder, or one that can be made: checked
    on rank 0 (compat.cache_dir), the same InputError on every rank."""
    from ..core import compat  # (dolfinx; console has imported it already)
    why = None
    if comm.rank == 0:
        try:
            compat.cache_dir(check=True)
        except InputError as e:
            why = str(e)
    why = comm.bcast(why, root=0)
    if why:
        raise InputError(why)


def _harmonics(text, area):
    from ..geometry import guesses
    try:
        pairs = [(int(k), float(v)) for k, v in (item.split(":") for item in text.split(","))]
    except ValueError:
        raise InputError(f"--guess-harmonics wants L:A,... got {text!r}") from None
    amps = dict(pairs)
    if len(amps) < len(pairs):  # one amplitude would silently replace the other
        raise InputError(f"--guess-harmonics gives a degree L twice: {text!r}")
    if not amps or any(not 1 <= l <= LIMITS["harmonic"] for l in amps) or \
            not all(math.isfinite(a) and abs(a) <= LIMITS["amplitude"] for a in amps.values()):
        raise InputError(f"--guess-harmonics: degrees L in [1, {LIMITS['harmonic']}] and "
                         f"amplitudes in [-{LIMITS['amplitude']:g}, {LIMITS['amplitude']:g}], "
                         f"got {text!r}")
    return guesses.sphere_harmonics(amps, area)


def _floats(text, name):
    """The comma-separated numbers of a list flag: every item a number (an empty one, as in
    0,,1 or 0,1, is refused), finite, each value once (scene.values_of, the rule the
    Python API keeps too)."""
    items = text.split(",")
    if any(not x.strip() for x in items):
        raise InputError(f"{name} wants comma-separated numbers, got {text!r} (an empty item)")
    try:
        vals = [float(x) for x in items]
    except ValueError:
        raise InputError(f"{name} wants comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise InputError(f"{name} wants finite numbers, got {text!r}")
    return values_of(vals, name)


def _inputs(args, comm):
    """What a command runs on beside args and comm: () for plot, export, warm, sweep and
    phase; (scene,) for discover and diagram; (scene, start) for solve and branch."""
    if args.command not in ("solve", "branch", "discover", "diagram"):
        return ()
    scene = _scene(args)
    if args.command in ("discover", "diagram"):
        return (scene,)
    return scene, _start(args, scene, comm)


def _scene(args):
    """The scene of solve, branch, discover or diagram, from the physics flags (branch,
    diagram: at the parameter's first value)."""
    if args.command == "discover" and args.reduced_volume is None:
        raise InputError("discover needs --reduced-volume")
    vhat, w = args.reduced_volume, args.w
    if args.command == "solve" and vhat is None:
        if args.p_ext is None:
            raise InputError("solve needs --reduced-volume (or --p-ext)")
        vhat = 0.9
    if args.p_ext is not None and vhat == 1:
        raise InputError("with --p-ext, --reduced-volume picks the starting shape: take it "
                         "below 1 (at 1 the sphere is the only shape)")
    if args.command in ("branch", "diagram") and args.parameter == "w" and vhat == 1:
        raise InputError("branch --parameter w at --reduced-volume 1: a rotating sphere is "
                         "no equilibrium (take Vhat < 1)")
    physics = {k: getattr(args, k) for k in ("rho", "c_kappa", "c0", "area", "p_ext",
                                             "angular_momentum", "alpha")}
    physics["reduced_area_difference"] = args.area_difference
    if args.command in ("branch", "diagram"):
        if args.parameter == "w" and args.angular_momentum is not None:
            raise InputError("branch --parameter w cannot take --angular-momentum (w is then an unknown)")
        if args.parameter == "reduced-volume" and args.p_ext is not None:
            raise InputError("branch --parameter reduced-volume cannot take --p-ext (it fixes the volume)")
        if args.parameter == "reduced-volume":
            if vhat is not None:
                raise InputError("branch --parameter reduced-volume takes --from, not --reduced-volume")
            vhat = args.start_value
        else:
            name = args.parameter.replace("-", "_")
            if vhat is None:
                raise InputError(f"branch --parameter {args.parameter} needs --reduced-volume"
                                 + (" (the starting shape's)" if name == "p_ext" else ""))
            given = w if name == "w" else physics[name]
            if given is not None and given != Scene.__dataclass_fields__[name].default:
                flag = "area-difference" if name == "reduced_area_difference" else args.parameter
                raise InputError(f"branch --parameter {args.parameter} takes --from, not "
                                 f"--{flag}")
            if name == "w":
                w = args.start_value
            else:
                physics[name] = args.start_value
    try:
        scene = Scene(reduced_volume=vhat, w=w, cells=args.cells, degree=args.degree,
                      grading=args.grading, **physics)
    except InputError as e:
        raise InputError(f"--from: {e}" if args.command == "branch" and
                         str(e).startswith(args.parameter) else str(e)) from None
    return scene


def _start(args, scene, comm):
    """solve and branch: --modes, --stability and --branch-points checked; the start
    (--start, --guess-harmonics or --guess)."""
    quiet = args.quiet or comm.rank != 0
    if getattr(args, "branch_points", False) and (
            args.c_kappa == 0 or scene.p_ext is not None or scene.angular_momentum is not None):
        # SC (any c0), BC and ADE: the m = 0 second variation at fixed w has the model's
        # constraint dM = 0 (BC) or rank-one term k (dM)^2 (ADE): tests/test_ade_stability_fd.py
        raise InputError("--branch-points works at given Vhat and w with --c-kappa > 0 (it "
                         "uses the m = 0 second variation at fixed w)")
    from ..io import results
    guess = results.load_start(args.start) if args.start else args.guess
    if args.guess_harmonics:
        guess = _harmonics(args.guess_harmonics, scene.area)
    # 1e-9: a converged start's area holds to its own checks' tolerance, not to 1e-12
    if args.start and abs(guess.area / scene.area - 1) > 1e-9 and comm.rank == 0 and not quiet:
        print(f"fenics-membrane: note: --start {args.start} has area {guess.area:.6g}: "
              f"rescaled to {scene.area:.6g} (the scaling remark, docs/formulation.md)", file=sys.stderr)
    return guess
