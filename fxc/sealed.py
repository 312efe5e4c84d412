"""Files fxc writes for itself and trusts only when whole: a magic line, a checksum, a payload.

Input:  ``seal(magic, payload)`` (the bytes to write), ``unseal(magic, blob)`` (what was read),
        ``seal_parts(magic, parts)`` / ``open_parts(path, magic)`` (a file of named parts, each
        read and checked only when asked for), ``write_atomic(path, data)`` (``make_temp``);
        ``blake2b()`` / ``digest(data)`` for other keys, ``sha256()`` for the compile cache's
        and the compile server's.
Output: the sealed bytes ``magic + CRC-32(payload) + payload``; the payload back, or None
        for a blob that is torn, corrupt or another format's (wrong magic); ``Parts``, whose
        ``get(name)`` is a part or None where that part is torn or corrupt; a file replaced
        in one rename.
Invariants:
- One check for every such file, written here once: the parser's table (fxc/front/lalr.py)
  is one sealed payload; the dataclass code cache (fxc/codecache.py) is sealed parts, a
  sealed index (each part's offset, length and check) then the parts, because a process
  needs only the parts of the modules it imports (~40 % of the file's bytes for a compile):
  reading, checking and copying the whole ~1 MB file was 2 to 6 ms of every cold compile
  (page faults for three copies of it), the parts it uses ~0.3 ms. A part is used only when
  its own check holds: a torn file gives the parts before the tear, a flipped bit loses the
  part it is in, and nothing damaged is ever returned.
- The check is a CRC-32 (``binascii``'s, zlib's where CPython has it; 4 bytes, big-endian):
  a seal tells a torn or corrupted file (a crash mid-write, a flipped bit) from a whole one,
  which a CRC finds (every error burst up to 32 bits, all but 2**-32 of the rest); no
  digest without a key would stop someone who can write the user's cache folder. It costs
  ~4 instructions a byte where BLAKE2b-256 (the check before) took ~14: the two files,
  ~600 KB, were ~8.5 M instructions of a cold compile (callgrind).
- BLAKE2b (``digest``, ``blake2b``) is for keys, where a collision would be a wrong answer:
  CPython's own ``_blake2``, as ``hashlib`` would load OpenSSL, about 7 ms of a cold
  compile's start-up where nothing else needs it (``hashlib`` only where ``_blake2`` is
  missing). The digest is 32 bytes.
- Imports nothing of fxc and nothing heavy: fxc/codecache.py imports it before any dataclass
  is declared, on a cache hit too.
- ``write_atomic`` is fxc's one atomic write (these files, the compile cache's entries,
  fxc/build/outputs.py's outputs, the compile server's info file): a temporary file beside
  the target, made with O_EXCL (``make_temp``: no two writers, threads or processes, share
  one), renamed over the target; on any failure the temporary is removed and the error
  propagates (the cache writers treat theirs as best effort).
"""
from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from typing import Any

DIGEST_SIZE = 32


def blake2b(data: bytes = b"") -> Any:
    """A BLAKE2b-256 hash object (``update``, ``digest``, ``hexdigest``)."""
    try:
        from _blake2 import blake2b as make
    except ImportError:
        from hashlib import blake2b as make
    return make(data, digest_size=DIGEST_SIZE)


def sha256(data: bytes = b"") -> Any:
    """A SHA-256 hash object, from CPython's own module where it has one (``_sha2`` from
    3.12, ``_sha256`` before): ``hashlib`` loads OpenSSL's libcrypto, about 11 M instructions
    of a cache hit's ~135 M (callgrind), to hash a few kilobytes (the compile cache's entries
    and keys, the compile server's key). The same digests; 6x slower per byte than OpenSSL,
    which is why the large files (the parser table, the dataclass code) are sealed with
    BLAKE2b instead."""
    try:
        if sys.version_info >= (3, 12):
            from _sha2 import sha256 as make
        else:
            from _sha256 import sha256 as make
    except ImportError:
        from hashlib import sha256 as make
    return make(data)


def digest(data: bytes) -> bytes:
    """BLAKE2b-256 of ``data`` (32 bytes)."""
    out: bytes = blake2b(data).digest()
    return out


CHECK_SIZE = 4


def _check(payload: bytes) -> bytes:
    """The payload's CRC-32 as a seal writes it."""
    from binascii import crc32
    return crc32(payload).to_bytes(CHECK_SIZE, "big")


def seal(magic: bytes, payload: bytes) -> bytes:
    """What to write: ``magic``, the payload's check, the payload."""
    return magic + _check(payload) + payload


def unseal(magic: bytes, blob: bytes) -> bytes | None:
    """The payload of a sealed ``blob``, or None unless it starts with ``magic`` and its
    check matches (a torn write, a flipped byte, another format's file)."""
    start = len(magic) + CHECK_SIZE
    if not blob.startswith(magic) or len(blob) < start:
        return None
    payload = blob[start:]
    return payload if _check(payload) == blob[len(magic):start] else None


# Sealed parts: magic, the check of (index length + index), the index length (4 bytes,
# big-endian), the index (marshal: name -> (offset after the index, length, check)), the parts.
_LENGTH = 4
_HEAD_READ = 1 << 16        # what open_parts reads first: the index of a few hundred parts


def seal_parts(magic: bytes, parts: dict[str, bytes]) -> bytes:
    """What to write for ``parts`` (name -> bytes), read back one at a time by ``open_parts``."""
    import marshal
    index: dict[str, tuple[int, int, bytes]] = {}
    offset = 0
    for name, data in parts.items():
        index[name] = (offset, len(data), _check(data))
        offset += len(data)
    head = marshal.dumps(index)
    return seal(magic, len(head).to_bytes(_LENGTH, "big") + head) + b"".join(parts.values())


class Parts:
    """A file ``seal_parts`` wrote, held open: its parts' names, and each part read (``pread``)
    and checked when asked for. The open file is the one that was opened, even after another
    process replaces the path (``write_atomic``): every part comes from the same file. Where
    there is no ``os.pread`` (Windows) the file was read whole and closed (``fd`` -1)."""

    def __init__(self, fd: int, base: int, index: dict[str, tuple[int, int, bytes]],
                 whole: bytes | None) -> None:
        self._fd = fd
        self._base = base           # where the first part starts
        self._index = index
        self._whole = whole         # the file's bytes, where there is no os.pread

    def names(self) -> list[str]:
        return list(self._index)

    def get(self, name: str) -> bytes | None:
        """The part ``name``, or None when there is none or it is not whole (torn, corrupt)."""
        entry = self._index.get(name)
        if entry is None:
            return None
        offset, length, check = entry
        data = _read_at(self._fd, self._whole, self._base + offset, length)
        if data is None or len(data) != length or _check(data) != check:
            return None
        return data

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __del__(self) -> None:
        try:
            self.close()
        except (OSError, TypeError):     # TypeError: os already torn down at the exit
            pass


def _read_at(fd: int, whole: bytes | None, offset: int, length: int) -> bytes | None:
    if whole is not None:
        return whole[offset:offset + length]
    try:
        return os.pread(fd, length, offset)
    except OSError:
        return None


def open_parts(path: str, magic: bytes) -> Parts | None:
    """The sealed parts at ``path``, or None for a missing file or one whose index is torn,
    corrupt or another format's."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_BINARY", 0))
    except OSError:
        return None
    try:
        whole = None
        if hasattr(os, "pread"):
            head = os.pread(fd, _HEAD_READ, 0)
        else:
            # (Windows) the whole file, once, and no descriptor kept: an open file there
            # cannot be replaced, so no process could save the cache while one held it
            f, fd = os.fdopen(fd, "rb"), -1
            with f:
                head = whole = f.read()
        at = len(magic) + CHECK_SIZE
        if not head.startswith(magic) or len(head) < at + _LENGTH:
            raise ValueError
        size = int.from_bytes(head[at:at + _LENGTH], "big")
        end = at + _LENGTH + size
        # the length is not yet checked: a damaged one must not ask for more than the file
        # holds (a read of 4 GiB is a MemoryError before it is a short read)
        if whole is None and end > os.fstat(fd).st_size:
            raise ValueError
        if len(head) < end and whole is None:
            head = os.pread(fd, end, 0)
        payload = unseal(magic, head[:end])
        if payload is None:
            raise ValueError
        import marshal
        index = marshal.loads(payload[_LENGTH:])
        if not isinstance(index, dict) or not all(
                isinstance(k, str) and type(v) is tuple and len(v) == 3
                and type(v[0]) is int and type(v[1]) is int and type(v[2]) is bytes
                for k, v in index.items()):
            raise ValueError
    except (OSError, ValueError, EOFError, TypeError, MemoryError):
        if fd >= 0:
            os.close(fd)
        return None
    return Parts(fd, end, index, whole)


def make_temp(folder: str, prefix: str, suffix: str, create_mode: int = 0o600
              ) -> tuple[int, str]:
    """``tempfile.mkstemp(dir=folder, prefix=prefix, suffix=suffix)``: a new file (mode 0600,
    opened O_EXCL, so no two writers share one) named by the process id and a counter;
    without tempfile, whose import (random, shutil with bz2 and lzma) a compile pays for.
    ``create_mode``: the mode asked of open(2) instead of 0600 (the kernel takes the umask
    off it, as for any file a program creates)."""
    n = 0
    while True:
        tmp = os.path.join(folder, f"{prefix}{os.getpid()}-{n}{suffix}")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, create_mode), tmp
        except FileExistsError:   # another thread's, or a killed process's with our pid
            n += 1


def write_atomic(path: str, data: bytes, *, mode: int | None = None, prefix: str = ".fxc-",
                 suffix: str = ".tmp", create_mode: int = 0o600) -> None:
    """Replace ``path`` by ``data`` in one rename: a new temporary file beside it
    (``make_temp``, created with ``create_mode`` less the umask: 0600 unless asked), given
    ``mode`` when one is asked for, then ``os.replace``; the folder is made if missing.
    The data goes out by ``os.write`` on the descriptor (no file object: a compile's
    outputs are a few small files each, where the object's making was a tenth of a
    write)."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = make_temp(folder, prefix, suffix, create_mode)
    except FileNotFoundError:
        # the folder is missing: made then, instead of looked at (a stat, a failed mkdir, a
        # stat) before every file of a folder that is there
        os.makedirs(folder, exist_ok=True)
        fd, tmp = make_temp(folder, prefix, suffix, create_mode)
    try:
        try:
            view = memoryview(data).cast("B")     # os.write answers in bytes
            while view:                 # a regular file takes it all at once; a short
                view = view[os.write(fd, view):]    # write (a signal, a full disk) goes on
        finally:
            os.close(fd)
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
