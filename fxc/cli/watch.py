"""A compile server's watch on fxc's own source files (Linux inotify), so that a client need not
stat every one of them to know that the server's build is still the one on disk.

Input:  the fxc package folder (``SourceWatch.open``), by ``fxc server start`` before the
        server imports the compiler.
Output: a ``SourceWatch`` whose ``changed()`` names the first file below the package created,
        written, touched, removed or renamed since it was opened (None: none was), and whose
        ``fileno()`` a selector can wait on; or None from ``open`` where no watch can be
        trusted, and the server's key then lists every source file as before
        (fxc/cli/handover.py's ``key_parts``).

Why it is safe: inotify queues an event inside the system call that changed the file (the
``write``, ``utimensat``, ``rename``, ...), before that call returns. A client started after
an edit finished therefore finds the event already queued when the server reads the watch,
which it does for every request before it answers (fxc/cli/zygote.py): an edited source is
never served. This holds for changes made through this kernel, so ``open`` watches only a
package on a local filesystem (``LOCAL_FS``); on a network or FUSE filesystem (NFS, 9p,
virtiofs, a container's shared folder) a change made elsewhere raises no event, and there,
or with ``FXC_SERVER_WATCH=0``, or when inotify is out of watches, or where the package holds
a symbolic link (its target's edits raise no event on the link), there is no watch.

Invariants:
- Every folder below the package is watched but ``__pycache__`` (compiled caches, as in the
  key); events on ``.pyc``/``.pyo`` names or on a ``__pycache__`` entry are not changes. A
  lost event (the queue overflowed) or a watch that went away (its folder was removed) is a
  change.
- A change stays a change: once ``changed()`` returned a name it returns it every time.
"""
from __future__ import annotations

import os
import struct

from fxc.cli.handover import WATCH_ENV

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any

# Filesystems where every change to a file is made through this kernel (so inotify sees it).
LOCAL_FS = frozenset({"ext2", "ext3", "ext4", "xfs", "btrfs", "tmpfs", "ramfs", "overlay",
                      "zfs", "f2fs", "jfs", "reiserfs", "bcachefs", "nilfs2"})

# <sys/inotify.h>
_IN_MODIFY, _IN_ATTRIB, _IN_CLOSE_WRITE = 0x2, 0x4, 0x8
_IN_MOVED_FROM, _IN_MOVED_TO, _IN_CREATE, _IN_DELETE = 0x40, 0x80, 0x100, 0x200
_IN_DELETE_SELF, _IN_MOVE_SELF = 0x400, 0x800
_IN_Q_OVERFLOW, _IN_IGNORED, _IN_ONLYDIR = 0x4000, 0x8000, 0x01000000
_MASK = (_IN_MODIFY | _IN_ATTRIB | _IN_CLOSE_WRITE | _IN_MOVED_FROM | _IN_MOVED_TO | _IN_CREATE
         | _IN_DELETE | _IN_DELETE_SELF | _IN_MOVE_SELF | _IN_ONLYDIR)
_IN_NONBLOCK, _IN_CLOEXEC = os.O_NONBLOCK, os.O_CLOEXEC
_EVENT = struct.Struct("iIII")      # wd, mask, cookie, len; then len bytes of name


def filesystem_of(path: str) -> str | None:
    """The type of the filesystem ``path`` is on (/proc/self/mountinfo: the longest mount
    point above it), or None when it cannot be told."""
    real = os.path.realpath(path)
    best, kind = "", None
    try:
        with open("/proc/self/mountinfo", encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    except OSError:
        return None
    for line in lines:
        fields = line.split(" ")
        if "-" not in fields[6:]:
            continue
        point = _unescaped(fields[4])
        sep = fields.index("-", 6)
        if sep + 1 >= len(fields):
            continue
        inside = real == point or real.startswith(point.rstrip("/") + "/")
        if inside and len(point) >= len(best):
            best, kind = point, fields[sep + 1]
    return kind


def _unescaped(field: str) -> str:
    # mountinfo writes a space, tab, newline or backslash in a path as an octal escape
    for code, char in (("\\040", " "), ("\\011", "\t"), ("\\012", "\n"), ("\\134", "\\")):
        field = field.replace(code, char)
    return field


class SourceWatch:
    """An inotify instance watching every folder below the package (see the module
    docstring)."""

    def __init__(self, fd: int, package: str, folders: dict[int, str]) -> None:
        self.fd = fd
        self.package = package
        self.folders = folders          # watch descriptor -> folder, relative to the package
        self.change: str | None = None

    @classmethod
    def open(cls, package: str) -> SourceWatch | None:
        """A watch on ``package``, or None where one cannot be trusted (the module
        docstring)."""
        if os.environ.get(WATCH_ENV, "1") == "0" or filesystem_of(package) not in LOCAL_FS:
            return None
        try:
            import ctypes
            libc: Any = ctypes.CDLL(None, use_errno=True)
            fd = int(libc.inotify_init1(_IN_NONBLOCK | _IN_CLOEXEC))
        except (OSError, AttributeError):
            return None
        if fd < 0:
            return None
        folders: dict[int, str] = {}
        pending = [(package, "")]
        while pending:
            folder, rel = pending.pop()
            # the watch before the listing: a folder made between the two is an event
            wd = int(libc.inotify_add_watch(fd, os.fsencode(folder), _MASK))
            try:
                if wd < 0:              # out of watches (ENOSPC), a folder gone meanwhile
                    raise OSError
                with os.scandir(folder) as it:
                    entries = list(it)
                # an edit of a link's target raises no event here (the key's stats follow it)
                if any(e.is_symlink() for e in entries):
                    raise OSError
            except OSError:
                os.close(fd)
                return None
            folders[wd] = rel
            pending += [(e.path, f"{rel}{e.name}/") for e in entries
                        if e.name != "__pycache__" and e.is_dir(follow_symlinks=False)]
        return cls(fd, package, folders)

    def fileno(self) -> int:
        return self.fd

    def changed(self) -> str | None:
        """The first change since the watch was opened, as ``rel/path`` below the package
        (or why a change must be assumed); None when there was none. Reads every event
        queued, without blocking, after a change too: an event left unread keeps the fd
        readable, and a server waiting on it for its last children would spin."""
        while True:
            try:
                data = os.read(self.fd, 1 << 16)
            except BlockingIOError:
                break
            except OSError as e:
                if self.change is None:
                    self.change = f"(the watch failed: {e.strerror})"
                break
            if not data:
                break
            if self.change is None:
                self.change = self._first_change(data)
        return self.change

    def _first_change(self, data: bytes) -> str | None:
        at = 0
        while at + _EVENT.size <= len(data):
            wd, mask, _, n = _EVENT.unpack_from(data, at)
            name = data[at + _EVENT.size:at + _EVENT.size + n].rstrip(b"\0").decode(
                "utf-8", "surrogateescape")
            at += _EVENT.size + n
            if mask & _IN_Q_OVERFLOW:
                return "(events were lost)"
            folder = self.folders.get(wd, "?/")
            if mask & (_IN_IGNORED | _IN_DELETE_SELF | _IN_MOVE_SELF):
                return folder or "(the package folder)"
            if name == "__pycache__" or name.endswith((".pyc", ".pyo")):
                continue
            return (folder + name) or "(the package folder)"    # e.g. the folder touched
        return None

    def close(self) -> None:
        if self.fd >= 0:
            try:
                os.close(self.fd)
            except OSError:
                pass
            self.fd = -1
