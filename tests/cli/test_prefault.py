"""fxc/cli/prefault.py on a mapping of the test's own: the pages a forked child wrote are
found, and written ahead in another child they become that child's copies, bytes unchanged,
the pages nobody wrote left shared."""
from __future__ import annotations

import mmap

from fxc.cli import prefault

PAGES = 32


def _in_child(body) -> object:
    got = prefault.from_child(body)
    assert got is not None, "the child failed"
    return got


def _pages_in(runs, base: int) -> set[int]:
    """The page numbers of the mapping at ``base`` that ``runs`` cover."""
    got = set()
    for address, length in runs:
        for page in range(address, address + length, prefault.PAGE):
            if base <= page < base + PAGES * prefault.PAGE:
                got.add((page - base) // prefault.PAGE)
    return got


def test_the_pages_a_child_writes_are_found_and_written_ahead_unchanged():
    m = mmap.mmap(-1, PAGES * prefault.PAGE, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    for i in range(PAGES):
        m[i * prefault.PAGE] = i + 1                # every page present, shared after fork
    view = memoryview(m)
    import ctypes
    base = ctypes.addressof(ctypes.c_char.from_buffer(view))
    ranges = [r for r in prefault.private_writable() if r[0] <= base < r[1]]
    assert ranges, "the mapping is private and writable"
    wrote = {3, 4, 5, 17}

    def probe():
        for i in wrote:
            m[i * prefault.PAGE + 7] = 0xAB
        return prefault.written(ranges)

    runs = _in_child(probe)
    assert _pages_in(runs, base) == wrote        # the others are still the parent's

    def spare():
        before = _pages_in(prefault.written(ranges), base)
        done = prefault.write_ahead(runs)
        after = _pages_in(prefault.written(ranges), base)
        return before, after, done, bytes(m[i * prefault.PAGE] for i in range(PAGES)), \
            bytes(m[i * prefault.PAGE + 7] for i in range(PAGES))

    before, after, done, firsts, sevenths = _in_child(spare)
    assert before == set() and after == wrote and done == len(runs)
    assert firsts == bytes(range(1, PAGES + 1)) and sevenths == bytes(PAGES)   # no byte moved
    view.release()
    m.close()


def test_a_run_no_longer_mapped_is_skipped():
    assert prefault.write_ahead([(prefault.PAGE, prefault.PAGE)]) == 0     # page 1: unmapped
