"""Output that is never half-written, and output errors that every rank sees.

Every file (JSON, CSV, figures, XDMF with its HDF5, VTX folders) is first written into
a hidden temporary folder next to its target and then renamed into place (os.replace,
atomic on one file system): an interrupt, a full disk or a crash leaves either the old
file or the new one, never a truncated one. Rank 0 writes; whatever goes wrong there is
broadcast, so that every rank raises the same OutputError and none waits in a barrier.
"""

import json
import math
import os
import shutil
import tempfile

from mpi4py import MPI

from ..core.scene import InputError


class OutputError(InputError):
    """A file cannot be written (missing or read-only folder, full disk): exit status 2."""


def _folder(path):
    return os.path.dirname(os.path.abspath(path)) or "."


def why_not_writable(path):
    """None if path can be written, else the reason (one line)."""
    folder = _folder(path)
    vtx = str(path).endswith(".bp")  # VTX output is a folder, replaced as a whole
    if os.path.isdir(path) and not vtx:
        return f"cannot write {path}: it is a folder"
    if not os.path.isdir(folder):
        return f"cannot write {path}: no folder {folder}"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"cannot write {path}: the folder {folder} is not writable"
    try:  # what staged does first (access() says yes to root on /proc, /sys and the like)
        os.rmdir(tempfile.mkdtemp(prefix=".fenics-membrane-", dir=folder))
    except OSError as e:
        return f"cannot write {path}: the folder {folder} is not writable ({e.strerror})"
    if os.path.exists(path) and not os.path.isfile(path) and not (vtx and os.path.isdir(path)):
        # a device (/dev/null), fifo or socket: renaming onto it would replace it
        return f"cannot write {path}: not a regular file"
    if os.path.exists(path) and not os.access(path, os.W_OK):
        return f"cannot write {path}: the file is read-only"
    return None


def check_writable(paths, comm=MPI.COMM_WORLD):
    """Refuse (on every rank) output paths that cannot be written, before any work."""
    paths = [p for p in paths if p]
    reason = None
    if comm.rank == 0:
        real = [os.path.realpath(p) for p in paths]
        same = [p for p, r in zip(paths, real) if real.count(r) > 1]
        if same:
            reason = f"two outputs write the same file {same[0]}"
        for p in paths:
            reason = reason or why_not_writable(p)
    reason = comm.bcast(reason, root=0)
    if reason:
        raise OutputError(reason)


def on_root(fn, comm=MPI.COMM_WORLD, what="output"):
    """fn() on rank 0; its result, or the same OutputError, on every rank."""
    out, reason = None, None
    if comm.rank == 0:
        try:
            out = fn()
        except OutputError as e:
            reason = str(e)
        except OSError as e:
            reason = f"cannot write {what}: {e.strerror or e}" + \
                (f" ({e.filename})" if getattr(e, "filename", None) else "")
        except (ValueError, TypeError, RuntimeError) as e:
            reason = f"cannot write {what}: {type(e).__name__}: {e}"
    out, reason = comm.bcast((out, reason), root=0)
    if reason:
        raise OutputError(reason)
    return out


def _replace(src, dst):
    """Move src onto dst; a folder (VTX .bp) replaces an old folder of that name."""
    if os.path.isdir(src) and os.path.isdir(dst):
        old = dst + ".old-" + os.path.basename(tempfile.mktemp())
        os.replace(dst, old)
        os.replace(src, dst)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(src, dst)


def staged(targets, produce):
    """Write files atomically (call on one rank).

    produce(names) gets, for each target path, the path to write instead (same base
    name, in a temporary folder beside the first target) and writes them; then each is
    renamed onto its target, in order. On any failure the temporary folder is removed
    and the targets are untouched.
    """
    targets = [os.path.realpath(t) for t in targets]  # through symbolic links
    for t in targets:
        reason = why_not_writable(t)
        if reason:
            raise OutputError(reason)
    tmp = tempfile.mkdtemp(prefix=".fenics-membrane-", dir=_folder(targets[0]))
    try:
        names = [os.path.join(tmp, os.path.basename(t)) for t in targets]
        produce(names)
        for name, t in zip(names, targets):
            if os.path.exists(name):
                _fsync(name)
                _replace(name, t)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _fsync(name):
    if os.path.isfile(name):
        with open(name, "rb") as f:
            os.fsync(f.fileno())


def finite_or_none(obj):
    """obj with NaN, inf and complex numbers replaced by None (JSON has none of them)."""
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    if isinstance(obj, complex):
        return None
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):  # numpy scalars
        return finite_or_none(obj.item())
    return obj


def write_text(path, text, comm=MPI.COMM_WORLD):
    """Write text (a str, or a function giving it, called on rank 0 only) to path
    atomically on rank 0; errors on every rank."""
    def write():
        body = text() if callable(text) else text

        def produce(names):
            with open(names[0], "w") as f:
                f.write(body)
        staged([path], produce)
    on_root(write, comm, path)


def write_json(path, data, comm=MPI.COMM_WORLD):
    """data as strict JSON (non-finite numbers become null), written atomically."""
    write_text(path, lambda: json.dumps(finite_or_none(data), allow_nan=False), comm)


def beside(path, tag="not-converged"):
    """X.json -> X.not-converged.json: where a failed result goes when X exists."""
    stem, ext = os.path.splitext(path)
    return f"{stem}.{tag}{ext}"
