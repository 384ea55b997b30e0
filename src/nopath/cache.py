"""nopath's disk cache: JSON values keyed by what they depend on.

Kept in ``$NOPATH_CACHE_DIR``, else ``$XDG_CACHE_HOME/nopath``, else ``~/.cache/nopath``,
one folder per kind (the key of a scene's value: :func:`nopath.resolution.check.cache_key`;
of a mesh's: :func:`mesh_key`) (``delta``: delta* estimates, :mod:`nopath.resolution.check`;
``covers``: mesh sphere covers, :mod:`nopath.planning.sphere_cover`; ``balls``: the
witness balls inside robot meshes, :mod:`nopath.certify.distance`). An unreadable or
unwritable cache is skipped silently. This module imports only the standard library and
NumPy, so that a cold ``nopath solve`` can read a cover without importing the delta*
machinery.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["cached_balls", "cache_dir", "cached_json", "file_key", "mesh_key"]

log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """Folder of the cache (see the module docstring)."""
    if os.environ.get("NOPATH_CACHE_DIR"):
        return Path(os.environ["NOPATH_CACHE_DIR"])
    if os.environ.get("XDG_CACHE_HOME"):
        return Path(os.environ["XDG_CACHE_HOME"]) / "nopath"
    return Path.home() / ".cache" / "nopath"


def cached_json(kind: str, key: str | None, compute: Callable[[], dict[str, Any]]) -> tuple[dict[str, Any], bool]:
    """``compute()``'s dict, kept as ``<cache>/<kind>/<key>.json``: ``(value, from the cache?)``.

    ``key=None`` (nothing to key on) always computes; an unreadable or unwritable cache
    is skipped silently.
    """
    path = cache_dir() / kind / f"{key}.json" if key else None
    if path is not None and path.is_file():
        try:
            return json.loads(path.read_text(encoding="utf-8")), True
        except (OSError, ValueError):
            pass
    value = compute()
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(value), encoding="utf-8")
        except OSError as exc:
            log.debug("%s cache not written (%s)", kind, exc)
    return value, False


def cached_balls(kind: str, key: str | None,
                 compute: Callable[[], tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Balls ``(centres (k, 3), radii (k,))`` (m) from ``compute()``, kept with :func:`cached_json`
    (floats round-trip exactly through JSON); a damaged entry is computed afresh."""
    def encode() -> dict[str, Any]:
        centres, radii = compute()
        return {"centres": np.asarray(centres, dtype=float).tolist(), "radii": np.asarray(radii, dtype=float).tolist()}

    def decode(value: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
        centres = np.asarray(value["centres"], dtype=float).reshape(-1, 3)
        radii = np.asarray(value["radii"], dtype=float).reshape(-1)
        if len(centres) != len(radii):
            raise ValueError("centres and radii differ in number")
        return centres, radii

    value, _ = cached_json(kind, key, encode)
    try:
        return decode(value)
    except (KeyError, TypeError, ValueError):  # a damaged entry
        return decode(encode())


def mesh_key(obj: Any, parts: list[Any]) -> str | None:
    """:func:`file_key` of a value computed from a robot mesh (a Pinocchio geometry object):
    its file, scale, triangle count and vertices, and the method's ``parts``; ``None`` for
    a mesh from no file."""
    geometry = obj.geometry
    return file_key(getattr(obj, "meshPath", ""), [np.asarray(obj.meshScale).tolist(), int(geometry.num_tris), *parts],
                    np.ascontiguousarray(geometry.vertices(), dtype=float).tobytes())


def file_key(path: str | Path, parts: list[Any], data: bytes = b"") -> str | None:
    """Cache key of a value computed from a file: the file (resolved path, size, modification
    time), the JSON-able ``parts`` (the method's parameters) and ``data`` (the file's content
    as loaded, e.g. a mesh's vertices); ``None`` when ``path`` is not a file."""
    path = Path(str(path))
    try:
        if not path.is_file():
            return None
        st = path.stat()
    except OSError:
        return None
    h = hashlib.sha256()
    h.update(json.dumps([str(path.resolve()), st.st_size, st.st_mtime_ns, *parts]).encode())
    h.update(data)
    return h.hexdigest()[:32]
