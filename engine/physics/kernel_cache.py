"""Whether numba's on-disk cache holds a compiled kernel: where it does not, the first
step that calls it compiles it (20 s to six minutes for the joints' and the direct
contact solve's kernels), long enough that a user should be told why the scene has not
started."""

from __future__ import annotations

from pathlib import Path


def cached(kernel) -> bool:
    """Whether `kernel` (a numba dispatcher with cache=True) has an index file in numba's
    cache; True where numba does not say where its cache is (no message rather than a
    wrong one)."""
    where = getattr(getattr(kernel, "_cache", None), "_cache_path", None)   # numba's own record of it
    fn = getattr(kernel, "py_func", None)
    if where is None or fn is None:
        return True
    stem = f"{Path(fn.__code__.co_filename).stem}.{fn.__name__}"
    return any(Path(where).glob(f"{stem}-*.nbi"))
