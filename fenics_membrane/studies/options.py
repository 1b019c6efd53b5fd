"""The tuning of the searches, as option objects passed in (as BifurcationKit's
ContinuationPar): DiscoverOptions for discover (its generic starts, the deflated search
from each, its passes) and for diagram's search at its first value; PhaseOptions for the
phase diagram's rows. The defaults are the measured choices the docs give
(docs/discover.md, docs/diagrams.md); change one with dataclasses.replace or by keyword:

    DiscoverOptions(ripples=(), fold_window=0.1)
    PhaseOptions(row_step=0.05)

A scene's discover passes are still named by `passes` (discover --passes): which passes
run, not how.
"""

from dataclasses import dataclass, field
from typing import Optional


@dataclass(frozen=True)
class DiscoverOptions:
    # The generic starts (default_guesses with generic): bead chains of n bulbs at each
    # stretch, waves k of the tangent angle of both signs, each at these tensions p0
    # (None: the guess's own; in units c_kappa / R^2).
    chain_bulbs: tuple = (2, 3, 4, 5, 6)
    chain_stretch: tuple = (0.0, 0.3, 0.6)
    waves: tuple = (1, 2, 3, 4)
    tensions: tuple = (None, 15.0, 30.0)
    # sand watches: prolates with a wave k = 2 of psi of these amplitudes (the waist),
    # alone or with one more wave, at these tensions
    sand_watch: tuple = (-0.6, -0.8, -1.0, -1.2)
    sand_watch_extra: tuple = field(default_factory=lambda: (
        {}, {3: 0.25}, {3: -0.25}, {4: 0.3}, {4: -0.3}))
    sand_watch_tensions: tuple = (None, 15.0, 30.0, 45.0)
    # rippled prolates (guesses.random_ripples), each with the tension of its wave
    # number: (draws, modes 2 .. K, amplitudes up to, seed) for each set
    ripples: tuple = ((100, 8, 0.4, 0), (100, 10, 0.5, 1))

    # The search from each start: plain (undeflated) Newton first, then deflated.
    plain_first: bool = True
    # The plain solve is first the problem's own Newton (SNES), then the deflation
    # engine's damped Newton where that fails; False: only the latter.
    plain_snes: bool = True
    # Newton iterations of the plain solve from each start (most generic starts lead
    # nowhere, and a failed solve costs its iterations with their backtracking)
    plain_max_it: int = 30

    # The eigenmode pass: each solution displaced by these multiples of R along each of
    # its `eigenmodes` lowest unstable m = 0 modes (max |u| = 1), at most `rounds` times.
    eigenmode_eps: tuple = (0.1, -0.1)
    eigenmodes: int = 1
    rounds: int = 3
    # The fold pass: each embedded solution followed by pseudo-arclength in Vhat within
    # this window about the scene's (0: no fold pass), in fold_steps steps to its edge.
    fold_window: float = 0.05
    fold_steps: int = 8
    fold_max_points: int = 60
    # the passes follow the self-intersecting solutions too (not only the embedded ones)
    pass_self_intersecting: bool = False
    # The rotation pass (w > 0 given): the search at each of these multiples of w, each
    # embedded solution found there followed in w (steps rotation_ds times that w, within
    # [w / 2, rotation_reach times that w]) back to the scene's w. (): no rotation pass.
    rotation_factors: tuple = (2.0,)
    rotation_reach: float = 2.0
    rotation_ds: float = 0.025
    rotation_max_points: int = 80
    # The rest pass (w > 0 given): the named starts at rest followed in w up to the
    # scene's, at most this many points.
    rest_max_points: int = 400


@dataclass(frozen=True)
class PhaseOptions:
    # Each row's diagram: its search from the named guesses (per_start deflated solves
    # from each, a search at every search_every-th value, eigenmode rounds (None:
    # DiscoverOptions.rounds), max_it deflated Newton iterations).
    per_start: int = 3
    search_every: int = 2
    rounds: Optional[int] = None
    max_it: int = 20
    # Each row's diagram steps at most row_step in Vhat: between grid values further
    # apart it adds values, so that a coarse grid does not lose the states the search
    # finds between.
    row_step: float = 0.1
    # The carry: each row's states carried to the next row's w (or J) in carry_steps
    # natural steps, at most carry_sweeps times (None: one less than the rows).
    carry_steps: int = 4
    carry_sweeps: Optional[int] = None


DEFAULT_DISCOVER = DiscoverOptions()
DEFAULT_PHASE = PhaseOptions()
