"""The output folder of ``wlgen generate``: what it holds against what generate produces, and bringing it there.

The generator is a pure function to ``{relative path: text}`` (``emit_c.outputs``); this module
compares such a mapping with a folder on disk and, for ``generate`` only, updates the folder:

* a file is written only when its contents change (an unchanged file keeps its mtime, so builds
  do not recompile it), each one atomically: a temporary file in the same folder, fsync, then
  ``os.replace`` (an interrupted run leaves every file either old or new, never half written);
* the folder's manifest (``MANIFEST``, ``sha256sum`` format: ``<sha256>  <path>`` per line)
  lists what generate wrote; a file generate did not write is never removed;
* a run touches only what it was asked about (like protoc and nanopb, which never delete a file
  they were not asked for): the folders of the vehicles it names and the library folder
  (``wl/``). A file listed in the manifest under one of those folders that is no longer produced
  is removed, unless it was edited since (then it is kept, stays listed and is named by every run
  and check until it is removed by hand). The library's own left-overs (a file a newer wlgen no
  longer writes into ``wl/``) go only when the manifest lists no other vehicle, which could still
  include them (otherwise they are kept, listed and warned about). Other vehicles' folders are not
  touched, and their manifest lines are kept as they are, so a later run naming them, or one with
  ``prune=True``, can still remove their files. ``prune=True``: every listed file no longer
  produced is removed (edited ones excepted), whichever folder it is in;
* the manifest is written twice: before any file (listing the old and the new files, so a run
  killed half way still owns everything it may have written) and after the last one;
* a run holds an exclusive lock on the folder from reading it to its last write (``locked``), so
  runs into one folder at once take turns, and a run removes only temporary files of a run that
  was interrupted, never those of one in progress; a check takes a shared lock.

``problems`` is the one freshness check: ``wlgen generate --check`` and ``wlgen verify --generated``
both use it.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import os
import secrets
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

from wlgen.codegen.cbuild import LIBRARY_FOLDER

fcntl: Any
msvcrt: Any
try:
    import fcntl
except ImportError:  # Windows
    fcntl = None
try:
    import msvcrt
except ImportError:  # POSIX
    msvcrt = None

MANIFEST = ".wlgen-manifest"
#: Temporary files are named ".<file>.wlgen-tmp-<random>" beside their destination.
TMP_MARK = ".wlgen-tmp-"
#: The lock file, only where the folder itself cannot be locked (NFS, Windows): never listed, never left over.
LOCK = ".wlgen-lock"
#: Files in a folder generate writes that the C build would pick up (cbuild.sources globs *.c).
_BUILD_SUFFIXES = (".c", ".h")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def manifest_text(entries: Iterable[tuple[str, str]]) -> str:
    """entries: iterable of (relative path, sha256); sorted, one ``<hash>  <path>`` line each."""
    return "".join(f"{h}  {rel}\n" for rel, h in sorted(set(entries)))


def read_manifest(root: str) -> dict:
    """{relative path: {sha256, ...}} of root's manifest ({} when there is none or it is unreadable)."""
    out: dict = {}
    try:
        with open(os.path.join(root, MANIFEST), "rb") as fh:
            data = fh.read(4 << 20).decode("utf-8", errors="replace")
    except OSError:
        return out
    for line in data.splitlines():
        h, sep, rel = line.partition("  ")
        if not sep or len(h) != 64 or not _safe_rel(rel):
            continue  # a line this wlgen did not write: ignored, never acted on
        out.setdefault(rel, set()).add(h)
    return out


def _safe_rel(rel: str) -> bool:
    """A manifest path generate could have written: relative, no "." or ".." or empty parts, no backslash."""
    parts = rel.split("/")
    return (
        bool(rel)
        and not rel.startswith("/")
        and all(p and p not in (".", "..") for p in parts)
        and "\\" not in rel
        and "\0" not in rel
    )


def top(rel: str) -> str:
    """The top folder of a relative path ("" for a file directly in the output folder)."""
    return rel.split("/", 1)[0] if "/" in rel else ""


def _parent(rel: str) -> str:
    return rel.rsplit("/", 1)[0] if "/" in rel else ""


def _read(path: str):
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except (FileNotFoundError, NotADirectoryError, IsADirectoryError):
        return None


@dataclass
class Plan:
    """What generate would do to a folder, and what --check reports."""

    files: dict  # {rel: bytes} everything produced, the manifest last
    write: list = field(default_factory=list)  # rel: missing or different
    unchanged: list = field(default_factory=list)
    remove: list = field(default_factory=list)  # written by wlgen (manifest, same hash), no longer produced
    edited: list = field(default_factory=list)  # written by wlgen, no longer produced, edited since: kept
    foreign: list = field(default_factory=list)  # .c/.h in a folder generate writes, not generate's: kept
    temporary: list = field(default_factory=list)  # temporary files of an interrupted run
    held: list = field(default_factory=list)  # library files no longer produced, kept for other vehicles
    others: list = field(default_factory=list)  # top folders the manifest lists that this run does not name
    old_manifest: dict = field(default_factory=dict)
    prune: bool = False

    root: str = ""

    def problem_items(self) -> list:
        """(rel, line) per file that differs from what generate writes (empty: the folder is fresh)."""
        out = []
        for rel in self.write:
            note = " (generate's list of the files it wrote)" if rel == MANIFEST else ""
            if os.path.lexists(os.path.join(self.root, *rel.split("/"))):
                why = note or " (differs from what this wlgen generates; run wlgen generate)"
                out.append((rel, f"stale: {rel}{why}"))
            else:
                out.append((rel, f"missing: {rel}{note}"))
        how = "wlgen generate --prune" if self.prune else "wlgen generate"
        out += [(rel, f"left over: {rel} (generate no longer writes it; {how} removes it)") for rel in self.remove]
        out += [
            (rel, f"left over: {rel} (written by wlgen, edited since; generate no longer writes it: remove it by hand)")
            for rel in self.edited
        ]
        out += [
            (
                rel,
                f"left over: {rel} (not written by wlgen, but the C build compiles every file of this "
                f"folder: remove it)",
            )
            for rel in self.foreign
        ]
        out += [
            (rel, f"left over: {rel} (a temporary file of an interrupted wlgen generate; wlgen generate removes it)")
            for rel in self.temporary
        ]
        return out

    def problems(self) -> list:
        """One line per file that differs from what generate writes (empty: the folder is fresh)."""
        return [line for _, line in self.problem_items()]

    def by_hand(self) -> list:
        """The problems generate leaves alone (edited left-overs, foreign C): rel each."""
        return self.edited + self.foreign


def plan(files: dict, root: str, *, prune: bool = False) -> Plan:
    """Compare {rel: text} (what generate produces) with the folder root; reads, never writes.

    Only the folders of files (the vehicles named and the library) are in scope, unless prune."""
    produced = {rel: text.encode("utf-8") for rel, text in files.items()}
    p = Plan(files=produced, root=root, old_manifest=read_manifest(root), prune=prune)
    named = {top(rel) for rel in produced}
    listed = {top(rel) for rel in p.old_manifest if rel != MANIFEST}
    p.others = sorted(listed - named)
    kept = []  # manifest entries out of this run's scope: untouched, listed again as they were
    for rel, hashes in sorted(p.old_manifest.items()):
        if rel in produced or rel == MANIFEST:
            continue
        t = top(rel)
        if not prune and t not in named:
            kept.append(rel)  # another vehicle's: not this run's business
            continue
        if not prune and t == LIBRARY_FOLDER and p.others:
            if os.path.lexists(os.path.join(root, *rel.split("/"))):
                kept.append(rel)  # the library's, and another vehicle could still include it
                p.held.append(rel)
            continue
        cur = _read(os.path.join(root, *rel.split("/")))
        if cur is None:
            continue  # already gone
        (p.remove if sha256(cur) in hashes else p.edited).append(rel)
    # The manifest: every file produced, those wlgen wrote, no longer produces and keeps because they were
    # edited (so they stay named until they are removed by hand), and the out-of-scope ones as they were.
    entries = [(rel, sha256(b)) for rel, b in produced.items()]
    entries += [(rel, h) for rel in p.edited + kept for h in p.old_manifest[rel]]
    produced[MANIFEST] = manifest_text(entries).encode("utf-8")
    for rel, data in produced.items():
        (p.unchanged if _read(os.path.join(root, *rel.split("/"))) == data else p.write).append(rel)
    # The top folder too: the manifest's own temporary file lives there. With prune, the folders it empties.
    writes = {_parent(rel) for rel in produced}
    scanned = writes | {""} | ({_parent(rel) for rel in p.remove + p.edited} if prune else set())
    for sub in sorted(scanned):
        d = os.path.join(root, *sub.split("/")) if sub else root
        try:
            names = sorted(os.listdir(d))
        except OSError:
            continue
        for name in names:
            rel = f"{sub}/{name}" if sub else name
            if TMP_MARK in name and name.startswith("."):
                p.temporary.append(rel)
            elif (
                sub
                and sub in writes
                and name.endswith(_BUILD_SUFFIXES)
                and rel not in produced
                and rel not in p.old_manifest
                and os.path.isfile(os.path.join(d, name))
            ):
                p.foreign.append(rel)
    return p


def problems(files: dict, root: str, *, prune: bool = False) -> list:
    """The freshness check: what differs between root and what generate writes for files (one line each)."""
    return plan(files, root, prune=prune).problems()


# ---------------------------------------------------------------------------
# Paths a user names (generate -o, simulate --trace, plot -o, verify --junit): one-line problems
# ---------------------------------------------------------------------------

#: errno of a path the user can fix by naming another one: bad input (exit status 2).
PATH_ERRNOS = frozenset(
    {
        errno.EEXIST,
        errno.ENOTDIR,
        errno.EISDIR,
        errno.ENOENT,
        errno.EACCES,
        errno.EPERM,
        errno.EROFS,
        errno.ENAMETOOLONG,
        errno.ELOOP,
    }
)


class PathError(Exception):
    """A path that cannot be used: str() is ``PATH: what is wrong; what to do`` (one line); status the exit status."""

    def __init__(self, text: str, status: int = 2):
        super().__init__(text)
        self.status = status


def _not_a_folder(path: str) -> str | None:
    """The first of path's parents (or path itself) that exists but is not a folder, or None."""
    parts = os.path.normpath(path).split(os.sep)
    for i in range(1, len(parts) + 1):
        p = os.sep.join(parts[:i]) or os.sep
        if os.path.lexists(p) and not os.path.isdir(p):
            return p
    return None


def _nearest(path: str) -> str:
    """The nearest existing folder at or above path ("." for a relative path none of whose parents exist)."""
    p = os.path.normpath(path)
    while p and not os.path.isdir(p):
        up = os.path.dirname(p)
        if up == p:
            break
        p = up
    return p or "."


def _read_only(folder: str) -> bool:
    try:
        return bool(os.statvfs(folder).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # AttributeError: no statvfs (Windows)
        return False


def path_problem(
    path: str, err: int, *, folder: bool, what: str, example: str = "NAME", inside: bool = False
) -> PathError:
    """The one-line problem of path for errno err: ``PATH: what is wrong; what to do``.  folder: a folder was
    wanted there (else a file); what: how the user gave it (``-o``, ``--trace``; "" unknown), named in the advice;
    example: a file name the advice suggests; inside: path is one generate writes inside its output folder
    (the advice is then to clear the way)."""
    kind = "folder" if folder else "file"
    to = f" {what}" if what else ""
    blocker = _not_a_folder(path) if err in (errno.EEXIST, errno.ENOTDIR, errno.ENOENT) else None
    if blocker is not None:
        same = os.path.normpath(blocker) == os.path.normpath(path)
        wrong = "is a file, not a folder" if same else f"{blocker} is a file, not a folder"
        if inside:
            todo = f"move {blocker} away (generate writes a folder there) or give{to} another folder"
        elif same and folder:
            todo = f"give{to} a folder, or remove the file"
        else:
            todo = f"give{to} a path inside a folder"
        return PathError(f"{path}: {wrong}; {todo}")
    if err == errno.EISDIR or (err == errno.EEXIST and os.path.isdir(path) and not folder):
        if inside:
            return PathError(f"{path}: is a folder, not a file; move it away (generate writes a file there)")
        return PathError(f"{path}: is a folder, not a file; give{to} a file name (such as {path}/{example})")
    if err == errno.ENOENT:
        parent = os.path.dirname(os.path.normpath(path)) or "."
        if os.path.isdir(parent):
            return PathError(f"{path}: no such file or folder; check the path")
        return PathError(
            f"{path}: the folder {parent} does not exist; create it first (mkdir -p {parent}) or give{to} a "
            f"path in a folder that exists"
        )
    if err == errno.EROFS:
        return PathError(f"{path}: the file system is read-only; give{to} a {kind} on a writable one")
    if err in (errno.EACCES, errno.EPERM):
        return PathError(f"{path}: permission denied; give{to} a {kind} you may write to, or change its permissions")
    if err == errno.ENAMETOOLONG:
        return PathError(f"{path}: a name in it is too long for the file system; give{to} a shorter path")
    if err == errno.ELOOP:
        return PathError(f"{path}: too many levels of symbolic links; give{to} another path")
    if err in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)):
        return PathError(f"{path}: no space left on the device; free some, or give{to} a {kind} on another device", 1)
    reason = os.strerror(err).lower() if err else "an unknown error"
    return PathError(f"{path}: cannot be used ({reason}); give{to} another {kind}, or try again", 1)


def os_error(exc: OSError, *, what: str = "", folder: bool | None = None, **kw: Any) -> PathError:
    """An OSError met on a path, as the PathError naming it (for a failed rename, its destination).  folder
    None: as the errno says (a folder wanted for EEXIST and ENOTDIR, else a file); kw: path_problem's."""
    name = exc.filename2 if exc.filename2 is not None else exc.filename
    if name is None:
        return PathError(f"{exc.strerror or exc}; try again", 1)
    path = os.fsdecode(name)
    if folder is None:
        folder = exc.errno in (errno.EEXIST, errno.ENOTDIR)
    return path_problem(path, exc.errno or 0, folder=folder, what=what, **kw)


def _too_long(path: str) -> bool:
    """A name in path longer than the file system takes (its NAME_MAX, 255 where it cannot be asked)."""
    try:
        most = os.pathconf(_nearest(path), "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):  # AttributeError: no pathconf (Windows)
        most = 255
    return any(len(os.fsencode(part)) > most for part in os.path.normpath(path).split(os.sep))


def check_output_folder(path: str, what: str, *, write: bool = True) -> None:
    """Raise PathError unless path can be the output folder (it and its parents may be missing: they are
    created); write False: only that it is not a file (a check that writes nothing).  Before anything is
    written; the writes themselves raise OSError, which os_error names."""
    if not path:
        raise PathError(f"{what}: the path is empty; give {what} a folder")
    if _not_a_folder(path):
        raise path_problem(path, errno.ENOTDIR, folder=True, what=what)
    if _too_long(path):
        raise path_problem(path, errno.ENAMETOOLONG, folder=True, what=what)
    if write:
        _check_writable(path, _nearest(path), folder=True, what=what)


def check_output_file(path: str, what: str, example: str = "NAME") -> None:
    """Raise PathError unless path can be written as a file: not a folder, in a folder that exists and that
    (or, when it exists, the file itself) may be written.  example: a file name the advice suggests."""
    if not path:
        raise PathError(f"{what}: the path is empty; give {what} a file name (such as {example})")
    if os.path.isdir(path):
        raise path_problem(path, errno.EISDIR, folder=False, what=what, example=example)
    if _not_a_folder(os.path.dirname(os.path.normpath(path)) or "."):
        raise path_problem(path, errno.ENOTDIR, folder=False, what=what)
    if _too_long(path):
        raise path_problem(path, errno.ENAMETOOLONG, folder=False, what=what)
    parent = os.path.dirname(os.path.normpath(path)) or "."
    if not os.path.isdir(parent):
        raise path_problem(path, errno.ENOENT, folder=False, what=what)
    _check_writable(path, path if os.path.exists(path) else parent, folder=False, what=what)


def _check_writable(path: str, target: str, *, folder: bool, what: str) -> None:
    if os.access(target, os.W_OK):
        return
    err = errno.EROFS if _read_only(target) else errno.EACCES
    raise path_problem(path, err, folder=folder, what=what)


# ---------------------------------------------------------------------------
# The lock: one generate at a time per folder
# ---------------------------------------------------------------------------

#: flock's errors where the file system has no locks (NFS emulates flock with byte-range locks, which
#: a folder opened read-only cannot take): then a lock file, or no lock.
_NO_LOCKS = (errno.ENOLCK, errno.EOPNOTSUPP, errno.EINVAL, errno.EBADF)


def _flock(fd: int, shared: bool, wait) -> None:
    op = fcntl.LOCK_SH if shared else fcntl.LOCK_EX
    try:
        fcntl.flock(fd, op | fcntl.LOCK_NB)
    except BlockingIOError:
        wait()
        fcntl.flock(fd, op)


def _lock_folder(root: str, shared: bool, wait):
    """flock on the folder itself (no file left in it): its descriptor, or None where that cannot lock."""
    fd = os.open(root, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        _flock(fd, shared, wait)
    except OSError as exc:
        os.close(fd)
        if exc.errno in _NO_LOCKS:
            return None
        raise
    return fd


def _lock_file(root: str, shared: bool, wait):
    """The fallback: the file LOCK inside root (generate creates it, a check uses it only when it is
    there; on Windows it takes the lock exclusively). Its descriptor, or None: no lock (a file system
    without locks, a platform with neither fcntl nor msvcrt)."""
    path = os.path.join(root, LOCK)
    if (fcntl is None and msvcrt is None) or (shared and not os.path.exists(path)):
        return None
    if shared:
        flags = os.O_RDONLY if fcntl is not None else os.O_RDWR
    else:
        flags = os.O_RDWR | os.O_CREAT
    fd = os.open(path, flags, 0o666)
    try:
        if fcntl is not None:
            _flock(fd, shared, wait)
        elif msvcrt is not None:
            try:
                msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            except OSError:
                wait()
                while True:
                    try:
                        msvcrt.locking(fd, msvcrt.LK_LOCK, 1)  # tries for about 10 s, then raises
                        break
                    except OSError as exc:
                        if exc.errno not in (errno.EACCES, errno.EDEADLK):
                            raise
    except OSError as exc:
        os.close(fd)
        if exc.errno in _NO_LOCKS:
            return None
        raise
    return fd


def _unlock(fd: int) -> None:
    if fcntl is None and msvcrt is not None:
        try:
            os.lseek(fd, 0, os.SEEK_SET)
            msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
        except OSError:
            pass
    os.close(fd)  # releases a flock


@contextlib.contextmanager
def locked(root: str, *, shared: bool = False, wait: Callable[[], None] = lambda: None) -> Iterator[None]:
    """Hold root's lock for the block: exclusive (generate: root is created first) or shared (a check:
    creates nothing; a folder that is not there has nothing to wait for). wait() is called once, when
    another run holds the lock, before waiting for it.

    POSIX: flock on the folder itself; where its file system cannot lock a folder (NFS), and on
    Windows, on the file LOCK inside it."""
    if not shared:
        os.makedirs(root, exist_ok=True)
    elif not os.path.isdir(root):
        yield
        return
    fd = _lock_folder(root, shared, wait) if fcntl is not None else None
    if fd is None:
        fd = _lock_file(root, shared, wait)
    try:
        yield
    finally:
        if fd is not None:
            _unlock(fd)


# ---------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------


def _fsync_dir(d: str) -> None:
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some file systems cannot sync a directory; the rename is still atomic
    finally:
        os.close(fd)


def write_atomic(path: str, data: bytes) -> None:
    """Replace path by data: a temporary file beside it, written in full and fsynced, then renamed over it."""
    d = os.path.dirname(path) or "."
    tmp = os.path.join(d, f".{os.path.basename(path)}{TMP_MARK}{secrets.token_hex(4)}")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    except OSError as exc:  # named as the file being written, not its temporary
        raise OSError(exc.errno, exc.strerror, path) from None
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError) and exc.filename in (None, tmp):  # a write, or the rename onto a folder
            raise OSError(exc.errno, exc.strerror, path) from None
        raise


def apply(p: Plan, root: str, report: Callable[[str, str], None] = lambda kind, path: None) -> None:
    """Bring root to what p says generate writes; call it holding ``locked(root)``, with p planned under
    that same lock (p.temporary must be an interrupted run's, not a running one's).

    report(kind, path): kind is "wrote", "removed", "kept-edited", "kept-foreign" or "kept-library"."""
    os.makedirs(root, exist_ok=True)
    for rel in p.temporary:
        try:
            os.unlink(os.path.join(root, *rel.split("/")))
        except OSError:
            pass
    content = [rel for rel in p.write if rel != MANIFEST]
    for rel in p.write:  # before anything is written: nothing in the way of a file it writes
        path = os.path.join(root, *rel.split("/"))
        blocker = _not_a_folder(os.path.dirname(path))
        if blocker is not None:  # a file where a folder of the output goes
            raise OSError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), blocker)
        if os.path.isdir(path):  # a folder where a file goes
            raise OSError(errno.EISDIR, os.strerror(errno.EISDIR), path)
    if content or p.remove:
        # The journal: before touching anything, the manifest owns both the old and the new files.
        journal = [(rel, h) for rel, hs in p.old_manifest.items() for h in hs if _safe_rel(rel) and rel != MANIFEST]
        journal += [(rel, sha256(data)) for rel, data in p.files.items() if rel != MANIFEST]
        write_atomic(os.path.join(root, MANIFEST), manifest_text(journal).encode("utf-8"))
    dirs = set()
    for rel in content:
        path = os.path.join(root, *rel.split("/"))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write_atomic(path, p.files[rel])
        dirs.add(os.path.dirname(path))
        report("wrote", path)
    for rel in p.remove:
        path = os.path.join(root, *rel.split("/"))
        try:
            os.unlink(path)
        except FileNotFoundError:
            continue  # removed by hand meanwhile
        dirs.add(os.path.dirname(path))
        report("removed", path)
        parent = os.path.dirname(path)
        if os.path.abspath(parent) != os.path.abspath(root):
            try:
                os.rmdir(parent)  # only if empty: a folder of a vehicle no longer generated
                dirs.discard(parent)
                dirs.add(os.path.dirname(parent))
            except OSError:
                pass
    for rel in p.edited:
        report("kept-edited", os.path.join(root, *rel.split("/")))
    for rel in p.foreign:
        report("kept-foreign", os.path.join(root, *rel.split("/")))
    for rel in p.held:
        report("kept-library", os.path.join(root, *rel.split("/")))
    for d in sorted(dirs):
        _fsync_dir(d)
    if MANIFEST in p.write or content or p.remove:
        write_atomic(os.path.join(root, MANIFEST), p.files[MANIFEST])
        _fsync_dir(root)
        if MANIFEST in p.write:
            report("wrote", os.path.join(root, MANIFEST))
