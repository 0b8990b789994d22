"""Keep numba's on-disk cache consistent with the package's sources.

numba invalidates a cached function when *its own* file changes, not when a compiled function
it calls from another module changes; after editing, say, ``gaits/reference.py``, the cached
simulator loop would still run the old reference code. At import we hash every source file
of the package; when the hash differs from the one recorded beside the cache, every cache
entry of the package is deleted and numba recompiles once. Installed, unchanging sources pay
one hash of ~100 kB per import (about a millisecond).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent
STAMP = ROOT / "__pycache__" / "numba-sources.sha256"


def source_digest(root: Path = ROOT) -> str:
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def ensure_fresh(root: Path = ROOT) -> bool:
    """Delete stale cache entries if the sources changed; True if anything was deleted."""
    digest = source_digest(root)
    try:
        if STAMP.read_text().strip() == digest:
            return False
    except OSError:
        pass
    removed = False
    for pattern in ("*.nbi", "*.nbc"):
        for f in root.rglob(pattern):
            try:
                f.unlink()
                removed = True
            except OSError:
                pass
    try:
        STAMP.parent.mkdir(exist_ok=True)
        tmp = STAMP.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(digest)
        tmp.replace(STAMP)
    except OSError:  # a read-only installation: its sources do not change either
        pass
    return removed
