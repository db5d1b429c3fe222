"""Large batches in blocks that stay in the processor's cache.

The generated code (:func:`course_kin.numeric.codegen.fill_source`) makes one pass over the
batch per arithmetic step. On a million poses every temporary is 8 MB, far more than the cache
holds, so each pass waits for memory; on blocks of :data:`BLOCK` poses the temporaries stay in
cache and the same steps run two to three times faster (:mod:`course_kin.numeric.sincos`
depends on it). :func:`fill_in_blocks` calls a generated ``fill`` block by block on slices of
the same buffers: the results are those of one call.

>>> import numpy as np
>>> def fill(out, x, y):
...     np.multiply(x, y, out=out[0, ...])
>>> x = np.arange(10000.0)
>>> out = np.empty((1, 10000))
>>> fill_in_blocks(fill, out, [x, 2.0], block=4096)
>>> bool((out[0] == 2 * x).all())
True
"""

from __future__ import annotations

#: Poses per block: a block's temporaries (64 KB each) stay in a core's L2 cache (measured: 4096 and
#: 32768 are slower on 1 MB of L2 for two cores, 1024 much slower).
BLOCK = 8192


def fill_in_blocks(fill, out, columns, added=None, block: int = BLOCK) -> None:
    """Call ``fill(out, *columns)`` block by block along the last axis of ``out`` (the batch):
    every column that is an array of the batch is sliced with it, numbers are passed whole.
    ``added`` (as long as ``columns``; None entries for none) is added to the columns block by
    block (the errors ``dq``, ``dl``: no whole-batch sum is made). A batch of at most
    ``2 * block`` rows (or a single pose) is one call.

    >>> import numpy as np
    >>> out = np.empty((1, 3))
    >>> fill_in_blocks(lambda out, x: np.negative(x, out=out[0, ...]), out, [1.0],
    ...                added=[np.arange(3.0)])
    >>> out.tolist()
    [[-1.0, -2.0, -3.0]]
    """
    added = [None] * len(columns) if added is None else added
    rows = out.shape[-1] if out.ndim > 0 else 0
    if rows <= 2 * block or not all(_rank(c) <= 1 for c in list(columns) + list(added)):
        fill(out, *_sums(columns, added, slice(None)))
        return
    for start in range(0, rows, block):
        part = slice(start, start + block)
        fill(out[..., part], *_sums(columns, added, part))


def _rank(c) -> int:
    return getattr(c, "ndim", 0)


def _sums(columns, added, part: slice) -> list:
    """The block ``part`` of every column, plus its part of ``added`` where there is one."""
    sums = []
    for c, a in zip(columns, added, strict=True):
        c = c[part] if _rank(c) == 1 else c
        if a is not None:
            c = c + (a[part] if _rank(a) == 1 else a)
        sums.append(c)
    return sums
