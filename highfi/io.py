"""The one place that writes files atomically (temp file in the same folder + rename), and
the one policy for where an output may go.

What the user owns is never deleted: an output path that is a symbolic link is written
*through* the link (the link stays a link, its target gets the new content), a link that
loops or a folder in the way is a :class:`OutputPathError` (one line at the command line),
and nothing else is removed than the temporary file of a write that failed.
"""
from __future__ import annotations

import errno
import os
import sys
import tempfile
from pathlib import Path
from typing import Callable

from .params import ParameterError


class OutputPathError(ParameterError):
    """An output path cannot be written without harming what is there (a file where a
    folder is needed, a folder where a file is, a symbolic-link loop)."""


def output_target(path: str | Path) -> Path:
    """Where a write to ``path`` lands: ``path`` itself, or the file a symbolic link at
    ``path`` points to (so the link survives the write).

    Raises
    ------
    OutputPathError
        ``path`` (or a folder above it) is a symbolic-link loop, or a folder above it is a
        regular file.
    """
    p = Path(path)
    try:
        os.stat(p)
    except FileNotFoundError:
        pass  # a new file, or a link to a file yet to be made
    except NotADirectoryError:
        raise OutputPathError(f"{p}: a folder on this path is a file, not a folder") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputPathError(f"{p}: the path is a symbolic-link loop") from None
        raise
    if os.path.islink(p):
        return Path(os.path.realpath(p))
    return p


def file_in_the_way(path: str | Path) -> Path | None:
    """The nearest existing entry at or above ``path``'s parent that is not a folder (a
    file where a folder is needed), or None."""
    p = Path(path)
    for q in [p.parent, *p.parent.parents]:
        if os.path.lexists(q):
            return None if q.is_dir() else q
    return None


def ensure_folder(folder: str | Path, what: str = "output folder") -> Path:
    """Create ``folder`` (and its parents) unless it exists; a file or a link loop in the
    way is an :class:`OutputPathError`, not a traceback."""
    d = Path(folder)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        blocker = d if os.path.lexists(d) and not d.is_dir() else file_in_the_way(d)
        raise OutputPathError(f"{what} {d}: {blocker or d} is a file, not a folder") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputPathError(f"{what} {d}: the path is a symbolic-link loop") from None
        raise
    return d


def sha256_file(path: str | Path) -> str:
    """SHA-256 (hex) of a file's bytes, read in 1 MiB chunks."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def temp_prefix(target: Path) -> str:
    """Name prefix of a temporary beside ``target``: ``.NAME.tmp-PID-`` (the PID lets
    :func:`clean_stale_temporaries` tell a live write from one a kill left behind)."""
    return f".{Path(target).name}.tmp-{os.getpid()}-"


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (POSIX ``kill(pid, 0)``; on Windows, where signal 0
    is CTRL_C_EVENT, every pid is taken as alive: nothing is cleaned there)."""
    if sys.platform == "win32":  # pragma: no cover
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    return True


def clean_stale_temporaries(target: str | Path) -> list[Path]:
    """Remove the temporaries that a write of ``target`` killed midway left beside it:
    only the names fitadvisor's writers make (``.NAME.tmp-PID-…`` here and in
    :mod:`surrogate.persist`, ``.NAME.old-PID`` of a model promotion), only when that
    process is gone — and never an ``.old-PID`` folder while ``target`` is missing: that is
    a stranded previous model, which ``surrogate.persist.recover`` puts back. Returns what
    was removed."""
    import shutil

    t = Path(target)
    removed: list[Path] = []
    if not t.parent.is_dir():
        return removed
    for q in t.parent.glob(f".{t.name}.*"):
        kind, _, rest = q.name[len(t.name) + 2:].partition("-")
        pid = rest.split("-", 1)[0].split(".", 1)[0]
        if kind not in ("tmp", "old") or not pid.isdigit() or q.is_symlink() or pid_alive(int(pid)):
            continue
        if kind == "old" and not os.path.lexists(t):
            continue
        if q.is_dir():
            shutil.rmtree(q, ignore_errors=True)
        else:
            q.unlink(missing_ok=True)
        removed.append(q)
    return removed


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temporary file onto ``path``.

    A reader never sees a half-written file: the rename is atomic on POSIX file systems,
    and a crash leaves at most a stray ``.tmp`` file beside the target. A symbolic link at
    ``path`` is written through (see :func:`output_target`); the path returned is ``path``.
    """
    target = output_target(path)
    if target.is_dir():
        raise OutputPathError(f"{path} is a folder; give a file name")
    ensure_folder(target.parent)
    fd, tmp = tempfile.mkstemp(prefix=temp_prefix(target), suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp_path, 0o666 & ~umask)  # mkstemp makes 0600; give the file normal permissions
    try:
        write(tmp_path)
        with open(tmp_path, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp_path, target)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    return Path(path)


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))


def atomic_copy(src: str | Path, dst: str | Path) -> Path:
    """Copy ``src`` to ``dst`` atomically: a kill leaves the old ``dst`` or the whole copy,
    never a partial file (the temporary is cleaned by :func:`clean_stale_temporaries`)."""
    import shutil

    return atomic_write(dst, lambda p: shutil.copyfile(src, p))


#: The hidden file in which a command that fills a folder with fixed-name files (simulate
#: --out, sweep --out, the map beside modes --plot) records what it wrote and their hashes.
MANIFEST = ".fitadvisor-outputs.json"


def _manifest(folder: Path) -> dict:
    import json

    try:
        data = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return {}
    return data if isinstance(data, dict) else {}


def check_output_files(folder: str | Path, names, option: str, inputs=()) -> None:
    """Before fixed-name files ``names`` are written into ``folder``: none of them may be
    one of the command's ``inputs``, and none that exists may be replaced unless fitadvisor
    wrote it — listed in the folder's :data:`MANIFEST` with the hash it still has. Raises
    :class:`OutputPathError` (one line) otherwise; nothing is written."""
    d = Path(folder)
    known = _manifest(d)
    for name in names:
        p = d / name
        for src in inputs:
            if src is not None and os.path.exists(src) and os.path.lexists(p):
                try:
                    same = os.path.samefile(p, src)
                except OSError:
                    same = False
                if same:
                    raise OutputPathError(f"{option} {d}: {name} there is the input file {src}: refusing to overwrite it")
        if os.path.lexists(p) and not _recorded(p, known):
            raise OutputPathError(f"{option} {d}: {name} exists and was not written by fitadvisor: refusing to replace "
                                  "it (move it, or give another folder)")


def _recorded(p: Path, known: dict) -> bool:
    return p.is_file() and known.get(p.name) == sha256_file(p)


def recorded_state(path: str | Path) -> str:
    """What the folder's :data:`MANIFEST` says of ``path``: ``"recorded"`` (fitadvisor wrote
    it and it still has the hash it was written with), ``"changed"`` (listed, but changed
    since) or ``"unknown"`` (not listed)."""
    p = Path(path)
    known = _manifest(p.parent)
    if p.name not in known:
        return "unknown"
    return "recorded" if _recorded(p, known) else "changed"


def record_outputs(folder: str | Path, paths) -> None:
    """Add ``paths`` (files just written into ``folder``) with their hashes to its manifest."""
    import json

    d = Path(folder)
    known = _manifest(d)
    for p in paths:
        p = Path(p)
        if p.is_file():
            known[p.name] = sha256_file(p)
    atomic_write_text(d / MANIFEST, json.dumps(known, indent=1, sort_keys=True))
