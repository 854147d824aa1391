"""Keep freed memory in the learner's process instead of handing it back to the kernel.

glibc serves each allocation over its mmap threshold (128 KiB, rising to the largest block freed so far) with
a fresh mmap, and trims the heap's free top once it exceeds twice that threshold. An update at batch 256 frees
and re-allocates its megabytes of activations, which would come back as thousands of page faults per update
(docs/TRAINING.md).
`retain_freed_memory` fixes both thresholds from inside the process, as the MALLOC_MMAP_THRESHOLD_ /
MALLOC_TRIM_THRESHOLD_ environment variables would. The price is that the process keeps its peak heap, which the
next update needs anyway.
"""

from __future__ import annotations

import ctypes
import platform

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 << 20  # glibc's ceiling on 64-bit: larger blocks (the replay memmaps) stay mmapped
TRIM_THRESHOLD = (1 << 31) - 1  # mallopt takes an int


def retain_freed_memory() -> bool:
    """Set glibc's mmap and trim thresholds for this process; False where there is no glibc (macOS, musl)."""
    if platform.libc_ver()[0] != "glibc":
        return False
    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mmap_set = mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)
    return bool(mmap_set and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
