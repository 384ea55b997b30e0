"""MotionBenchMaker's problems (Chamzas et al., "MotionBenchMaker: A Tool to Generate and
Benchmark Motion Planning Datasets", RA-L 2022), read straight out of their archives.

The data folder (``../shared/motionbenchmaker`` beside the repository, or ``$NOPATH_MBM_DATA``)
holds, per robot, ``ROBOT/ROBOT.urdf``, ``ROBOT/ROBOT.srdf``, ``ROBOT/meshes/`` and
``ROBOT/problems.tar.bz2``: 7 families x 100 problems, each a MoveIt PlanningScene
(``sceneNNNN.yaml``) and MotionPlanRequest (``requestNNNN.yaml``).
:func:`iter_mbm_problems` yields them parsed, for
:func:`~nopath.model.moveit.moveit_scene_spec` or :func:`~nopath.model.moveit.scene_from_moveit`::

    robot = mbm_robot("panda")
    for p in iter_mbm_problems("panda", families=["cage"], indices=[1, 2, 3]):
        scene = scene_from_moveit(p.scene, p.request, robot.urdf, robot.srdf, scene_source=p.scene_source)
"""

from __future__ import annotations

import os
import re
import tarfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

from nopath.exceptions import SceneError
from nopath.model.moveit import parse_moveit_yaml

__all__ = [
    "MBM_DATA_ENV",
    "MBM_FAMILIES",
    "MBM_ROBOTS",
    "MbmProblem",
    "MbmRobot",
    "default_mbm_data_dir",
    "iter_mbm_problems",
    "mbm_robot",
]

#: Environment variable that names the MotionBenchMaker data folder.
MBM_DATA_ENV = "NOPATH_MBM_DATA"
#: The robots and problem families of the MotionBenchMaker data.
MBM_ROBOTS = ("panda", "ur5")
MBM_FAMILIES = ("bookshelf_small", "bookshelf_tall", "bookshelf_thin", "box", "cage", "table_pick",
                "table_under_pick")
_MEMBER = re.compile(r"(?:.*/)?(?P<folder>[A-Za-z0-9_]+)/(?P<kind>scene|request)(?P<index>\d+)\.yaml$")


def _without_top_level_key(text: bytes, key: bytes) -> bytes:
    """YAML ``text`` without the block of top-level ``key``: its line and every line after it
    up to the next top-level key (a line that starts with neither a space, a tab, ``-`` nor ``#``)."""
    out, skipping = [], False
    for line in text.split(b"\n"):
        if line[:1] not in (b" ", b"\t", b"-", b"#", b""):
            skipping = line.startswith(key + b":")
        if not skipping:
            out.append(line)
    return b"\n".join(out)



def default_mbm_data_dir() -> Path:
    """The MotionBenchMaker data folder: ``$NOPATH_MBM_DATA`` if set, else
    ``../shared/motionbenchmaker`` beside this source checkout (relative to the repository root)."""
    env = os.environ.get(MBM_DATA_ENV)
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[3].parent / "shared" / "motionbenchmaker"


@dataclass(frozen=True)
class MbmRobot:
    """One robot of the MotionBenchMaker data.

    Attributes:
        name: ``panda`` or ``ur5``.
        folder: Its folder (``package://`` mesh URIs of its URDF start there).
        urdf: Its URDF.
        srdf: Its SRDF (the disabled self-collision pairs MoveIt used).
        archive: Its ``problems.tar.bz2``.
    """

    name: str
    folder: Path
    urdf: Path
    srdf: Path
    archive: Path


def mbm_robot(robot: str, data: str | Path | None = None) -> MbmRobot:
    """The files of ``robot`` in the MotionBenchMaker data folder ``data`` (default:
    :func:`default_mbm_data_dir`).

    Raises:
        SceneError: An unknown robot, or a file of it that does not exist.
    """
    if robot not in MBM_ROBOTS:
        raise SceneError(f"unknown MotionBenchMaker robot {robot!r}; valid: {', '.join(MBM_ROBOTS)}")
    folder = Path(data) if data is not None else default_mbm_data_dir()
    folder = folder / robot
    out = MbmRobot(robot, folder, folder / f"{robot}.urdf", folder / f"{robot}.srdf", folder / "problems.tar.bz2")
    for path in (out.urdf, out.srdf, out.archive):
        if not path.is_file():
            raise SceneError(f"file does not exist (the MotionBenchMaker data folder is set by ${MBM_DATA_ENV}, "
                             f"default ../shared/motionbenchmaker)", source=str(path))
    return out


@dataclass(frozen=True)
class MbmProblem:
    """One MotionBenchMaker problem, straight out of its archive.

    Attributes:
        robot: ``panda`` or ``ur5``.
        family: One of :data:`MBM_FAMILIES` (``cage``, ``box``, ...).
        index: Its number in the family (1-100).
        scene: The parsed ``moveit_msgs/PlanningScene``.
        request: The parsed ``moveit_msgs/MotionPlanRequest``.
        scene_source: Where the scene came from, for messages (``archive:member``).
        request_source: Where the request came from.
    """

    robot: str
    family: str
    index: int
    scene: Mapping[str, Any]
    request: Mapping[str, Any]
    scene_source: str
    request_source: str

    @property
    def name(self) -> str:
        """``ROBOT_FAMILY_NNNN``, e.g. ``panda_cage_0001``."""
        return f"{self.robot}_{self.family}_{self.index:04d}"


def iter_mbm_problems(
    robot: str,
    *,
    data: str | Path | None = None,
    families: Sequence[str] | None = None,
    indices: Sequence[int] | None = None,
    keep_acm: bool = False,
) -> Iterator[MbmProblem]:
    """The problems of ``robot`` in its ``problems.tar.bz2``, by family (in :data:`MBM_FAMILIES`
    order) and index, read from the archive without extracting it.

    Args:
        robot: ``panda`` or ``ur5``.
        data: The data folder (default: :func:`default_mbm_data_dir`).
        families: Only these families (default: all).
        indices: Only these problem numbers (1-100) of each family (default: all).
        keep_acm: Keep each scene's ``allowed_collision_matrix``. By default it is cut from
            the text before parsing: it is most of a scene (and of its reading time), and the
            robot's SRDF disables the same pairs (the data's README).

    Raises:
        SceneError: An unknown robot or family, a missing file, a member that is not valid
            YAML, or a scene without its request.
    """
    files = mbm_robot(robot, data)
    wanted = tuple(MBM_FAMILIES if families is None else families)
    unknown = [f for f in wanted if f not in MBM_FAMILIES]
    if unknown:
        raise SceneError(f"unknown MotionBenchMaker family {unknown[0]!r}; valid: {', '.join(MBM_FAMILIES)}")
    keep = None if indices is None else set(indices)
    raw: dict[tuple[str, int], dict[str, tuple[str, bytes]]] = {}
    try:
        with tarfile.open(files.archive, "r:bz2") as tar:
            for member in tar:
                m = _MEMBER.match(member.name) if member.isfile() else None
                if m is None:
                    continue
                family, _, suffix = m["folder"].rpartition("_")
                index = int(m["index"])
                if suffix != robot or family not in wanted or (keep is not None and index not in keep):
                    continue
                handle = tar.extractfile(member)
                if handle is not None:
                    raw.setdefault((family, index), {})[m["kind"]] = (member.name, handle.read())
    except (tarfile.TarError, OSError, EOFError) as exc:
        raise SceneError(f"could not read the archive: {exc}", source=str(files.archive)) from None
    for family, index in sorted(raw, key=lambda k: (MBM_FAMILIES.index(k[0]), k[1])):
        parts = raw[(family, index)]
        if set(parts) != {"scene", "request"}:
            have = next(iter(parts.values()))[0]
            raise SceneError(f"member '{have}' has no {'request' if 'scene' in parts else 'scene'} beside it",
                             source=str(files.archive))
        loaded = {}
        for kind, (member_name, text) in parts.items():
            source = f"{files.archive}:{member_name}"
            if kind == "scene" and not keep_acm:
                text = _without_top_level_key(text, b"allowed_collision_matrix")
            loaded[kind] = (source, parse_moveit_yaml(text, source))
        yield MbmProblem(robot, family, index, loaded["scene"][1], loaded["request"][1], loaded["scene"][0],
                         loaded["request"][0])
