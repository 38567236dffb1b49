"""The output folder of ``wlgen generate``: what it holds against what generate produces, and bringing it there.

The generator is a pure function to ``{relative path: text}`` (``emit_c.outputs``); this module
compares such a mapping with a folder on disk and, for ``generate`` only, updates the folder:

* a file is written only when its contents change (an unchanged file keeps its mtime, so builds
  do not recompile it), each one atomically: a temporary file in the same folder, fsync, then
  ``os.replace`` (an interrupted run leaves every file either old or new, never half written);
* the folder's manifest (``MANIFEST``, ``sha256sum`` format: ``<sha256>  <path>`` per line)
  lists what generate wrote; a file listed there that is no longer produced is removed, unless it
  was edited since (then it is kept, stays listed and is named by every run and check until it is
  removed by hand); a file generate did not write is never removed;
* the manifest is written twice: before any file (listing the old and the new files, so a run
  killed half way still owns everything it may have written) and after the last one.

``problems`` is the one freshness check: ``wlgen generate --check`` and ``wlgen verify --generated``
both use it.
"""

from __future__ import annotations

import hashlib
import os
import secrets
from dataclasses import dataclass, field

MANIFEST = ".wlgen-manifest"
#: Temporary files are named ".<file>.wlgen-tmp-<random>" beside their destination.
TMP_MARK = ".wlgen-tmp-"
#: Files in a folder generate writes that the C build would pick up (cbuild.sources globs *.c).
_BUILD_SUFFIXES = (".c", ".h")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def manifest_text(entries) -> str:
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
    return bool(rel) and not rel.startswith("/") and all(p and p not in (".", "..") for p in parts) \
        and "\\" not in rel and "\0" not in rel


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
    old_manifest: dict = field(default_factory=dict)

    root: str = ""

    def problems(self) -> list:
        """One line per file that differs from what generate writes (empty: the folder is fresh)."""
        out = []
        for rel in self.write:
            note = " (generate's list of the files it wrote)" if rel == MANIFEST else ""
            if os.path.lexists(os.path.join(self.root, *rel.split("/"))):
                out.append(f"stale: {rel}{note or ' (differs from what this wlgen generates; run wlgen generate)'}")
            else:
                out.append(f"missing: {rel}{note}")
        out += [f"left over: {rel} (generate no longer writes it; wlgen generate removes it)" for rel in self.remove]
        out += [f"left over: {rel} (written by wlgen, edited since; generate no longer writes it: remove it by hand)"
                for rel in self.edited]
        out += [f"left over: {rel} (not written by wlgen, but the C build compiles every file of this folder: "
                f"remove it)" for rel in self.foreign]
        out += [f"left over: {rel} (a temporary file of an interrupted wlgen generate; wlgen generate removes it)"
                for rel in self.temporary]
        return out


def plan(files: dict, root: str) -> Plan:
    """Compare {rel: text} (what generate produces) with the folder root; reads, never writes."""
    produced = {rel: text.encode("utf-8") for rel, text in files.items()}
    p = Plan(files=produced, root=root, old_manifest=read_manifest(root))
    for rel, hashes in sorted(p.old_manifest.items()):
        if rel in produced or rel == MANIFEST:
            continue
        cur = _read(os.path.join(root, *rel.split("/")))
        if cur is None:
            continue  # already gone
        (p.remove if sha256(cur) in hashes else p.edited).append(rel)
    # The manifest: every file produced, and those wlgen wrote, no longer produces and keeps because they
    # were edited (so they stay named until they are removed by hand).
    entries = [(rel, sha256(b)) for rel, b in produced.items()]
    entries += [(rel, h) for rel in p.edited for h in p.old_manifest[rel]]
    produced[MANIFEST] = manifest_text(entries).encode("utf-8")
    for rel, data in produced.items():
        (p.unchanged if _read(os.path.join(root, *rel.split("/"))) == data else p.write).append(rel)
    # The top folder too: the manifest's own temporary file lives there.
    folders = sorted({rel.rsplit("/", 1)[0] if "/" in rel else "" for rel in produced} | {""})
    for sub in folders:
        d = os.path.join(root, *sub.split("/")) if sub else root
        try:
            names = sorted(os.listdir(d))
        except OSError:
            continue
        for name in names:
            rel = f"{sub}/{name}" if sub else name
            if TMP_MARK in name and name.startswith("."):
                p.temporary.append(rel)
            elif (sub and name.endswith(_BUILD_SUFFIXES) and rel not in produced and rel not in p.old_manifest
                  and os.path.isfile(os.path.join(d, name))):
                p.foreign.append(rel)
    return p


def problems(files: dict, root: str) -> list:
    """The freshness check: what differs between root and what generate writes for files (one line each)."""
    return plan(files, root).problems()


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
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def apply(p: Plan, root: str, report=lambda kind, path: None) -> None:
    """Bring root to what p says generate writes. report(kind, path): kind is "wrote", "removed", "kept-edited" or "kept-foreign"."""
    os.makedirs(root, exist_ok=True)
    for rel in p.temporary:
        try:
            os.unlink(os.path.join(root, *rel.split("/")))
        except OSError:
            pass
    content = [rel for rel in p.write if rel != MANIFEST]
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
        os.unlink(path)
        dirs.add(os.path.dirname(path))
        report("removed", path)
        parent = os.path.dirname(path)
        if os.path.abspath(parent) != os.path.abspath(root):
            try:
                os.rmdir(parent)  # only if empty: a folder of a vehicle no longer generated
            except OSError:
                pass
    for rel in p.edited:
        report("kept-edited", os.path.join(root, *rel.split("/")))
    for rel in p.foreign:
        report("kept-foreign", os.path.join(root, *rel.split("/")))
    for d in sorted(dirs):
        _fsync_dir(d)
    if MANIFEST in p.write or content or p.remove:
        write_atomic(os.path.join(root, MANIFEST), p.files[MANIFEST])
        _fsync_dir(root)
        if MANIFEST in p.write:
            report("wrote", os.path.join(root, MANIFEST))
