"""Files fxc writes for itself and trusts only when whole: a magic line, a checksum, a payload.

Input:  ``seal(magic, payload)`` (the bytes to write), ``unseal(magic, blob)`` (what was read),
        ``write_atomic(path, data)`` (``make_temp``); ``blake2b()`` / ``digest(data)`` for
        other keys, ``sha256()`` for the compile cache's and the compile server's.
Output: the sealed bytes ``magic + CRC-32(payload) + payload``; the payload back, or None
        for a blob that is torn, corrupt or another format's (wrong magic); a file replaced in
        one rename.
Invariants:
- One layout for every such file: the dataclass code cache (fxc/codecache.py) and the
  parser's table (fxc/front/lalr.py) both seal with it, so a check written once cannot
  drift between them.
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
