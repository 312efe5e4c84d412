"""The pages a compile writes in a process forked from the compile server: found once, written
ahead in each spare child (fxc/cli/spare.py), so a request's compile finds them copied.

Input:  this process's memory maps (``/proc/self/maps``) and page map (``/proc/self/pagemap``).
Output: ``private_writable``: the ranges of the private writable mappings; ``written``: the
        runs of pages in given ranges that this process has written since it was forked
        (present and mapped by it alone), to be asked in a child (``from_child``);
        ``write_ahead``: those runs written now, each page copied as a write would copy it,
        no byte changed.

Why: a child forked from the server shares the server's pages copy-on-write, and a compile's
first write to each of them (reference counts of code and objects, the interpreter's inline
caches, the allocator's free lists: ~2,000 pages for the smallest sample) is a page fault
that copies it, ~3.5 us each on the samples' machine: ~7 ms of a 15 ms request. A spare
child takes those faults before any request waits for them. The pages are found by a probe
(a child that compiles the server's warm-up effect, ``spare.Spares.find_written``), not by
compiling again in every spare: that would cost a whole compile per request where writing
the pages costs only their copies.

Invariants:
- Nothing is changed that a process could see: the kernel copies a page
  (MADV_POPULATE_WRITE, Linux 5.14, "as if manually writing to each page"); no byte is read
  or written from here (a byte written back could be one of the live frames under the call,
  on the stack). On a kernel without it nothing is written ahead: the request takes its
  faults, as without a spare.
- A run that is no longer mapped (the server's heap moved since the probe) is skipped; the
  request then takes those faults itself, as without a spare.
- Linux only (``/proc``); elsewhere ``private_writable`` is empty and so is everything else.
"""
from __future__ import annotations

import os
import struct

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any, Callable

PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096
MADV_POPULATE_WRITE = 23        # linux/mman.h, since 5.14
_PRESENT = 1 << 63              # pagemap entry bits (Documentation/admin-guide/mm/pagemap.rst)
_EXCLUSIVE = 1 << 56            # "page exclusively mapped" (4.2): not shared with the server


def private_writable() -> list[tuple[int, int]]:
    """(start, end) of every private writable mapping of this process (heap, arenas, the
    interpreter's and libraries' data, stack)."""
    try:
        with open("/proc/self/maps", encoding="ascii") as f:
            lines = f.read().splitlines()
    except OSError:
        return []
    ranges = []
    for line in lines:
        fields = line.split(None, 2)
        if len(fields) >= 2 and fields[1].startswith("rw") and fields[1][3:4] == "p":
            start, end = fields[0].split("-")
            ranges.append((int(start, 16), int(end, 16)))
    return ranges


def written(ranges: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """(address, length) runs of the pages in ``ranges`` that are present and mapped by this
    process alone: in a child forked from the server, the ones it wrote (or first touched)."""
    runs: list[tuple[int, int]] = []
    try:
        pagemap = open("/proc/self/pagemap", "rb", buffering=0)
    except OSError:
        return runs
    with pagemap:
        for start, end in ranges:
            n = (end - start) // PAGE
            try:
                pagemap.seek(start // PAGE * 8)
                data = pagemap.read(n * 8)
            except OSError:
                continue
            first = -1
            entries = struct.unpack(f"{len(data) // 8}Q", data)
            for i, entry in enumerate(entries):
                mine = entry & _PRESENT and entry & _EXCLUSIVE
                if mine and first < 0:
                    first = i
                elif not mine and first >= 0:
                    runs.append((start + first * PAGE, (i - first) * PAGE))
                    first = -1
            if first >= 0:
                runs.append((start + first * PAGE, (len(entries) - first) * PAGE))
    return runs


def from_child(body: Callable[[], Any]) -> Any:
    """``body()``'s result (plain data: marshal), computed in a forked child, so that what it
    writes (the pages ``written`` finds) is the child's alone; None when the child failed
    (its traceback on stderr)."""
    import marshal
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        code = 3
        try:
            os.close(r)
            data = marshal.dumps(body())
            while data:
                data = data[os.write(w, data):]
            code = 0
        except BaseException:
            import traceback
            traceback.print_exc()
        finally:
            os._exit(code)
    os.close(w)
    chunks = []
    while chunk := os.read(r, 1 << 16):
        chunks.append(chunk)
    os.close(r)
    if os.waitpid(pid, 0)[1] != 0:
        return None
    try:
        return marshal.loads(b"".join(chunks))
    except (EOFError, ValueError, TypeError):
        return None


def write_ahead(runs: list[tuple[int, int]]) -> int:
    """Have the kernel copy the pages of ``runs`` into this process; the number of runs
    copied (0 on a kernel without MADV_POPULATE_WRITE)."""
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    madvise = libc.madvise
    madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    mapped = {start: end for start, end in private_writable()}
    starts = sorted(mapped)
    done = 0
    for address, length in runs:
        if not _inside(address, length, starts, mapped):
            continue                # the heap moved since the probe: not this page's now
        if madvise(address, length, MADV_POPULATE_WRITE) == 0:
            done += 1
        elif ctypes.get_errno() == 22:          # EINVAL: a kernel before 5.14
            break
    return done


def _inside(address: int, length: int, starts: list[int], mapped: dict[int, int]) -> bool:
    """Whether [address, address + length) lies inside one private writable mapping."""
    import bisect
    i = bisect.bisect_right(starts, address) - 1
    return i >= 0 and address + length <= mapped[starts[i]]
