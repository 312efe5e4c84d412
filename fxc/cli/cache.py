"""``fxc cache stats|clean``: the compile cache's size, or empty it.

Input:  ``action`` ('stats' or 'clean'), ``--cache-dir``.
Output: one line per figure on stdout; exit 0.
Invariants: ``stats`` changes nothing; ``clean`` removes only the files the cache names
        (``fxc.cache.EffectCache.clean``: entries, direct-mode records, leftover temp files).
"""
from __future__ import annotations

import pathlib
from typing import Any


def run(args: Any) -> int:
    from fxc.cache import EffectCache
    cache = EffectCache(pathlib.Path(args.cache_dir)) if args.cache_dir else EffectCache.default()
    if args.action == "clean":
        n = cache.clean()
        print(f"removed {n} file{'s' if n != 1 else ''} from {cache.root}")
        return 0
    st = cache.stats()
    print(f"cache folder: {st.root}")
    print(f"entries:      {st.entries}")
    print(f"direct mode:  {st.direct} record{'s' if st.direct != 1 else ''} (which entry a "
          "compile of unchanged files names, without preprocessing)")
    print(f"size:         {st.bytes} bytes ({st.bytes / 1e6:.1f} MB)")
    bound = f"{st.limit} bytes ({st.limit / 1e6:.1f} MB)" if st.limit else "none"
    print(f"limit:        {bound} ($FXC_CACHE_MAX_SIZE; the least recently used entries go "
          "first)" + (f"; {st.limit_note}, so the default" if st.limit_note else ""))
    print(f"temp files:   {st.temp_files} (left by interrupted writers; 'fxc cache clean' "
          "removes them)")
    return 0
