"""The bundled scenes (the paper's S1-S8, their feasible variants and the stress scenes)."""

from __future__ import annotations

from pathlib import Path

from nopath.exceptions import SceneError

__all__ = ["bundled_scene", "scenes_dir"]


def scenes_dir() -> Path:
    """The folder of the bundled scene files.

    They ship inside the package (``nopath/scenes``, a link to the repository's
    ``data/scenes`` in a checkout), so this works after a plain ``pip install`` too.
    """
    return Path(__file__).resolve().parent.parent / "scenes"


def bundled_scene(name: str) -> Path:
    """The file of bundled scene ``name`` (``"s2"`` or ``"s2.yaml"``).

    Raises:
        SceneError: No bundled scene has that name; the message lists those that do.
    """
    stem = name[:-5] if name.endswith(".yaml") else name
    path = scenes_dir() / f"{stem}.yaml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in scenes_dir().glob("*.yaml")))
        raise SceneError(f"no bundled scene '{name}'; bundled: {known}")
    return path
