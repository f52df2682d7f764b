"""The one place that writes files atomically (temp file in the same folder + rename), and
the one policy for where an output may go.

What the user owns is never deleted: an output path that is a symbolic link is written
*through* the link (the link stays a link, its target gets the new content), a link that
loops or a folder in the way is a :class:`OutputPathError` (one line at the command line),
and nothing else is removed than the temporary file of a write that failed.
"""
from __future__ import annotations

import errno
import hashlib
import os
import re
import sys
import tempfile
from collections import Counter
from contextlib import contextmanager
from pathlib import Path
from typing import Callable

from highfi.validation import ParameterError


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


def check_writable(path: str | Path, what: str = "output folder") -> Path:
    """That a file can be created in the folder ``path`` — or, where it does not exist yet,
    in its nearest existing ancestor (where it will be created) — by creating and removing
    a probe file there: permissions, a read-only file system and ACLs all answer, as they
    will for the real write. An :class:`OutputPathError` (one line) before any work, instead
    of a traceback after it (issue #35: ``train --out`` failed only after a 15 s fit)."""
    d = Path(path)
    probe_in = d
    while not probe_in.is_dir():
        if probe_in.parent == probe_in:
            break
        probe_in = probe_in.parent
    try:
        fd, name = tempfile.mkstemp(prefix=".fitadvisor-probe-", dir=probe_in)
    except OSError as exc:
        raise OutputPathError(f"{what} {d}: cannot write in {probe_in} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(name)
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
    import glob

    for q in t.parent.glob(f".{glob.escape(t.name)}.*"):   # escaped: a '?' in a name must not match another's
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
    if _is_named(Path(path), target):
        with _manifest_lock(target.parent):
            if not replaceable(target):
                raise OutputPathError(f"{path} {NOT_OURS}")
            _write_through_temp(target, write, _NamedRecord(target))
    else:
        _write_through_temp(target, write, None)
    return Path(path)


def _write_through_temp(target: Path, write: Callable[[Path], None], record: "_NamedRecord | None") -> None:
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
        if record is not None:
            record.before(sha256_file(tmp_path))
        os.replace(tmp_path, target)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise
    if record is not None:
        record.after()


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
    """The folder's :data:`MANIFEST` ({name: hash, or [hashes] while a write is under way});
    {} when there is none. An unreadable one is an :class:`OutputPathError`: without it
    fitadvisor cannot tell its files from the user's, so it neither guesses nor overwrites it."""
    import json

    path = Path(folder) / MANIFEST
    if not os.path.lexists(path):
        return {}
    if path.is_symlink() or not path.is_file():   # a link would make fitadvisor write into its target; a FIFO hang
        raise OutputPathError(f"{path} is not a regular file (a link, a folder or a pipe): fitadvisor's manifest is "
                              "its own file — move it away")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise OutputPathError(f"{path} is unreadable ({str(exc)[:80]}): fitadvisor cannot tell the files it wrote "
                              "there from yours — move it away (the files it listed then count as yours)") from None
    if not isinstance(data, dict) or not all(isinstance(v, (str, list)) for v in data.values()):
        raise OutputPathError(f"{path} is not a fitadvisor manifest: move it away")
    return data


def _write_manifest(folder: Path, known: dict) -> None:
    import json

    try:
        atomic_write_text(Path(folder) / MANIFEST, json.dumps(known, indent=1, sort_keys=True))
    except OSError as exc:
        raise OutputPathError(f"cannot record the output in {Path(folder) / MANIFEST} ({exc.strerror or exc}): "
                              "nothing was replaced") from None


@contextmanager
def _manifest_lock(folder: Path):
    """Hold an exclusive lock on the folder (POSIX ``flock`` on the folder itself, so no
    lock file is left behind) for a read-modify-write of its manifest: two commands writing
    into one folder at once would otherwise lose each other's entries. No lock where
    ``fcntl`` does not exist."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover  (Windows)
        yield
        return
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError as exc:
        raise OutputPathError(f"cannot lock {folder} ({exc.strerror or exc}): nothing was written") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)   # closing releases the lock


def _hashes(entry) -> list:
    return [entry] if isinstance(entry, str) else list(entry or [])


class _NamedRecord:
    """The manifest side of one named-output write (:func:`named_output`): before the
    rename, both the file's current hash (if it was ours) and the new one are listed; after
    it, the new one alone — so a kill at any instant leaves whatever the file then holds
    recognised as fitadvisor's."""

    def __init__(self, target: Path):
        self.target = target
        self.known = _manifest(target.parent)
        current = sha256_file(target) if target.is_file() else None
        self.keep = [h for h in _hashes(self.known.get(target.name)) if h == current]
        self.new = None

    def before(self, new_hash: str) -> None:
        self.new = new_hash
        _write_manifest(self.target.parent, {**self.known, self.target.name: self.keep + [new_hash]})

    def after(self) -> None:
        _write_manifest(self.target.parent, {**self.known, self.target.name: self.new})


#: The signature an HTML report ends with: the SHA-256 of every byte before it. A report
#: the manifest does not list (one copied elsewhere, or from a folder whose manifest was
#: lost) is the tool's only when it ends with a signature its bytes still match: a title is
#: no proof of authorship (issue #35: a user's file with the report's title, and a report
#: the user had annotated, were replaced). A report from before signatures is refused.
REPORT_SIGNATURE = "<!-- fitadvisor report sha256:{} -->\n"
_SIGNATURE_RE = re.compile(rb"<!-- fitadvisor report sha256:([0-9a-f]{64}) -->\n\Z")


def signed_report(html: str) -> str:
    """``html`` with its :data:`REPORT_SIGNATURE` appended (the hash of its UTF-8 bytes)."""
    body = html if html.endswith("\n") else html + "\n"
    return body + REPORT_SIGNATURE.format(hashlib.sha256(body.encode("utf-8")).hexdigest())


def is_signed_report(data: bytes) -> bool:
    """Whether ``data`` (a whole file) ends with a :data:`REPORT_SIGNATURE` that its bytes
    before it still match: a report fitadvisor wrote, unchanged since."""
    m = _SIGNATURE_RE.search(data[-128:])
    if m is None:
        return False
    body = data[:len(data) - len(m.group(0))]
    return hashlib.sha256(body).hexdigest() == m.group(1).decode()


#: Why a named output is refused (:func:`replaceable` said no), after the path or option.
NOT_OURS = ("exists and is not a file fitadvisor wrote (or it was changed since): refusing to replace it — move it, "
            "or give another name")

#: Targets (absolute paths) whose writes follow the named-output protocol now (:func:`named_output`).
_NAMED_TARGETS: Counter = Counter()
#: Folders (absolute paths) every file written directly into follows it now
#: (:func:`named_folder`), with the number of blocks open on each.
_NAMED_FOLDERS: Counter = Counter()


@contextmanager
def _registered(counter: Counter, key: str):
    """``key`` in ``counter`` for the block (counted, so nested blocks on one key keep it
    until the outermost ends)."""
    counter[key] += 1
    try:
        yield
    finally:
        counter[key] -= 1
        if counter[key] <= 0:
            del counter[key]


def _is_named(given: Path, target: Path) -> bool:
    """Whether a write of ``given`` (landing on ``target``, a link followed) follows the
    named-output protocol: its target is named (:func:`named_output`), or the folder it is
    written into — as given or as reached — is (:func:`named_folder`). The manifest itself
    never is (its write is the protocol's own)."""
    if MANIFEST in (given.name, target.name):
        return False
    return (os.path.abspath(target) in _NAMED_TARGETS or os.path.abspath(given.parent) in _NAMED_FOLDERS
            or os.path.abspath(target.parent) in _NAMED_FOLDERS)


#: The most of a legacy folder's marker file read to recognise it (bytes): all of any the
#: commands write (a refine.json of 600 runs is ≈ 80 kB).
LEGACY_MARKER_BYTES = 64 * 2 ** 20


def _adopt_legacy(folder: Path, names, rule) -> None:
    """Record, once, the files a command left in ``folder`` before its outputs were
    recorded: with ``rule`` = (marker file name, recognise(opening bytes) → bool), a folder
    without a :data:`MANIFEST` whose marker (a regular file) the command recognises as its
    own gets a manifest listing those of its own ``names`` that are regular files there, as
    they are now. Persisted (under the folder's lock) so a kill or a later run finds them
    recorded."""
    d = Path(folder)
    if rule is None:
        return
    name, recognise = rule
    with _manifest_lock(d):
        if os.path.lexists(d / MANIFEST):
            return
        marker = d / name
        if marker.is_symlink() or not marker.is_file():
            return
        try:
            with marker.open("rb") as fh:
                head = fh.read(LEGACY_MARKER_BYTES)
        except OSError:
            return
        if not recognise(head):
            return
        known = {n: sha256_file(d / n) for n in names if (d / n).is_file() and not (d / n).is_symlink()}
        if known:
            _write_manifest(d, known)


def json_object_with(keys, **values) -> Callable[[bytes], bool]:
    """A recogniser for :func:`named_folder`'s legacy rule: the bytes are a JSON object that
    has every one of ``keys``, and for each ``values`` item a value among the ones given."""
    import json

    def recognise(head: bytes) -> bool:
        try:
            data = json.loads(head.decode("utf-8"))
        except (ValueError, UnicodeDecodeError, RecursionError):
            return False
        return (isinstance(data, dict) and set(keys) <= set(data)
                and all(data.get(k) in allowed for k, allowed in values.items()))

    return recognise


def replaceable(path: str | Path) -> bool:
    """Whether a command may write ``path`` (a file the user named): it does not exist, or
    the folder's :data:`MANIFEST` lists it with a hash it still has; a report the manifest
    does not list only by its intact signature (:func:`is_signed_report`). A symbolic link
    is judged by the file it points to (:func:`output_target`)."""
    p = output_target(path)
    if not os.path.lexists(p):
        return True
    state = recorded_state(p)
    if state != "unknown":
        return state == "recorded"
    if p.suffix.lower() in (".html", ".htm") and p.is_file():
        try:
            if p.stat().st_size > REPORT_MAX_BYTES:
                return False
            return is_signed_report(p.read_bytes())
        except OSError:
            return False
    return False


#: The largest file judged as a report by its signature (bytes): a report is ≈ 0.3–2 MB
#: with its embedded figures.
REPORT_MAX_BYTES = 64 * 2 ** 20


@contextmanager
def named_output(path: str | Path):
    """Within the block, a write of ``path`` (through :func:`atomic_write`; a link at
    ``path`` is followed) replaces only what :func:`replaceable` allows — checked again
    under the manifest's lock, right before the write, however long the computation before
    it took — and is recorded in its folder's :data:`MANIFEST` before and after the rename
    (:class:`_NamedRecord`), so the next run may replace it. Library calls outside such a
    block write where they are told."""
    with _registered(_NAMED_TARGETS, os.path.abspath(output_target(path))):
        yield Path(path)


@contextmanager
def named_outputs(folder: str | Path, names):
    """:func:`named_output` for each fixed-name file ``names`` a command writes into
    ``folder`` (``simulate --out``, ``sweep --out``): each write is checked again and
    recorded across its rename, so a kill between two of them leaves every file written so
    far recognised."""
    from contextlib import ExitStack

    with ExitStack() as stack:
        for name in names:
            stack.enter_context(named_output(Path(folder) / name))
        yield Path(folder)


@contextmanager
def named_folder(folder: str | Path, adopt=(), legacy=None):
    """Within the block, every file written straight into ``folder`` (through
    :func:`atomic_write`, whatever its name; through a link too, judged and recorded at its
    target) follows the protocol of :func:`named_output`. ``legacy`` = (marker file name,
    recognise(bytes) → bool): a folder the command filled before outputs were recorded has
    its files among ``adopt`` recorded first (:func:`_adopt_legacy`). Blocks may nest."""
    d = Path(folder)
    _adopt_legacy(d, adopt, legacy)
    with _registered(_NAMED_FOLDERS, os.path.abspath(d)):
        yield d


@contextmanager
def work_folder(folder: str | Path, option: str, names, legacy=None, inputs=()):
    """A command's own folder (``replicate --out``, ``pipeline --work-dir``, ``refine
    --work-dir``) with the files of ``names`` in it: created if need be, the stale
    temporaries of dead writers beside its files removed, under :func:`named_folder`, and
    every name checked before any work — a symbolic link there (the folder holds the
    command's own files), one of the command's ``inputs``, or a file fitadvisor did not write
    is an :class:`OutputPathError`. Nothing is written before a refusal but, in a folder
    from before the manifest, the record of the command's own files found there."""
    d = ensure_folder(folder, option)
    _manifest(d)                       # an unreadable manifest is said now, not at the first write
    for name in (*names, MANIFEST):
        clean_stale_temporaries(d / name)
    for name in names:                 # what needs no manifest: refused before anything is written
        _refuse_link_or_input(d / name, f"{option} {d}: {name} there", inputs)
    with named_folder(d, adopt=names, legacy=legacy):
        for name in names:
            p = d / name
            if not replaceable(p):
                if recorded_state(p) == "changed":   # ours once: edited since, or restored (git checkout)
                    raise OutputPathError(f"{option} {d}: {name} there was written by fitadvisor and has changed "
                                          "since (edited, or restored from version control): refusing to replace "
                                          "it — move it away, or delete it if it may be made again")
                raise OutputPathError(f"{option} {d}: {name} there {NOT_OURS}")
        yield d


def in_work_folder(tag: str, folder: str | Path, names, legacy, work: Callable[[Path], int]) -> int:
    """A script's run into its own ``--out`` folder (the ``docs/*.py`` studies): ``work(folder)``
    inside :func:`work_folder`, so a file of the user's at one of ``names`` is refused before
    the work; a refusal is one line on stderr, ``tag: …``, and exit status 2."""
    try:
        with work_folder(folder, "--out", names, legacy) as out:
            return work(out)
    except OutputPathError as exc:
        print(f"{tag}: {exc}", file=sys.stderr)
        return 2


def _refuse_link_or_input(p: Path, where: str, inputs=(), links: bool = False) -> None:
    """An :class:`OutputPathError` if ``p`` is one of ``inputs`` (links followed) or, unless
    ``links``, a symbolic link."""
    if not links and p.is_symlink():
        raise OutputPathError(f"{where} is a symbolic link; the folder holds the command's own files — remove the "
                              "link, or give another folder")
    for src in inputs:
        if src is not None and os.path.lexists(p) and is_same_file(p, Path(src)):
            raise OutputPathError(f"{where} is the input file {src}: refusing to overwrite it")


def check_apart_from(path: str | Path, option: str, folder: str | Path, names) -> None:
    """An output folder of its own (a ``--model-out``) must not be a command's work folder
    ``folder`` nor one of its files ``names``: the one would fill the other. An
    :class:`OutputPathError` before any work."""
    p, d = os.path.realpath(path), os.path.realpath(folder)   # a link to the folder is the folder
    if p == d or (os.path.dirname(p) == d and os.path.basename(p) in names):
        raise OutputPathError(f"{option} {path} is the work folder {folder} or one of its files: give another path")


def is_same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` are one existing file (hard or symbolic links included)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_output_files(folder: str | Path, names, option: str, inputs=()) -> None:
    """Before fixed-name files ``names`` are written into ``folder``: none of them may be
    one of the command's ``inputs``, and none that exists may be replaced unless fitadvisor
    wrote it — listed in the folder's :data:`MANIFEST` with the hash it still has. Raises
    :class:`OutputPathError` (one line) otherwise; nothing is written."""
    d = Path(folder)
    known = _manifest(d)
    for name in names:
        p = d / name
        _refuse_link_or_input(p, f"{option} {d}: {name} there", inputs, links=True)
        if os.path.lexists(p) and not _recorded(p, known):
            raise OutputPathError(f"{option} {d}: {name} exists and was not written by fitadvisor: refusing to replace "
                                  "it (move it, or give another folder)")


def _recorded(p: Path, known: dict) -> bool:
    return p.is_file() and p.name in known and sha256_file(p) in _hashes(known[p.name])


def recorded_state(path: str | Path) -> str:
    """What the folder's :data:`MANIFEST` says of ``path``: ``"recorded"`` (fitadvisor wrote
    it and it still has the hash it was written with), ``"changed"`` (listed, but changed
    since) or ``"unknown"`` (not listed)."""
    p = Path(path)
    known = _manifest(p.parent)
    if p.name not in known:
        return "unknown"
    return "recorded" if _recorded(p, known) else "changed"
