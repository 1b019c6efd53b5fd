"""plot: figures (PNG and PDF) of a saved solve or branch: its profiles, the surface of its
last converged point and, for a branch, its diagram."""

import numpy as np

from ..io import plotting, results
from ..io.output import on_root
from .common import _saved, _wrote


def run(args, comm):
    """The figures of args.file, drawn on rank 0; exit status 0."""
    obj, points, converged, stem = _saved(args)

    def figures():
        out = []
        plt = plotting._pyplot()
        pick = converged if len(converged) <= 8 else \
            [converged[i] for i in np.linspace(0, len(converged) - 1, 8).round().astype(int)]
        x = {"reduced-volume": "reduced_volume", "w": "w", None: None}[args.x] or \
            (obj.parameter if isinstance(obj, results.Branch) else "reduced_volume")
        label = x if isinstance(obj, results.Branch) else "reduced_volume"
        try:
            ax = plotting.plot_profiles(pick, label=label)
            ax.set_title(_title(converged[-1], x))
            out += plotting.save(ax.figure, f"{stem}_profiles")
            ax = plotting.plot_surface(converged[-1])
            ax.set_title(_title(converged[-1], None))
            out += plotting.save(ax.figure, f"{stem}_surface")
            if isinstance(obj, results.Branch):
                axes = plotting.plot_branch(converged, x=x)
                axes[0].figure.suptitle(_title(converged[-1], x))
                out += plotting.save(axes[0].figure, f"{stem}_branch")
        finally:
            plt.close("all")
        return out
    return _wrote(args, comm, on_root(figures, comm, f"{stem}_*.png"))


def _title(res, varying):
    parts = [("reduced_volume", r"$\hat V$ = %.3g"), ("w", "w = %.3g"), ("c_kappa", r"$c_\kappa$ = %g")]
    return ", ".join(fmt % getattr(res, k) for k, fmt in parts if k != varying)

