"""``nopath import moveit SCENE.yaml [REQUEST.yaml] --urdf URDF [--srdf SRDF] --out OUT.yaml``.

Writes a nopath scene (``data/scenes/README.md``) from a MoveIt ``PlanningScene`` and
``MotionPlanRequest`` saved as YAML (:mod:`nopath.model.moveit` holds the field mapping).
The scene is built once before it is written, so a file that is written loads. Paths to
the URDF and SRDF are written as given: an absolute path stays absolute, a relative one
(from the current folder) is rewritten relative to the output file's folder.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import yaml

from nopath.cli.common import EXIT_DECIDED
from nopath.exceptions import SceneError
from nopath.model.moveit import load_moveit_yaml, moveit_scene_spec, urdf_kinematics
from nopath.model.scene import scene_from_dict

__all__ = ["FORMATS", "add_arguments", "run"]

#: Formats ``nopath import`` reads.
FORMATS = ("moveit",)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.description = ("Write a nopath scene from another tool's files. moveit: a PlanningScene YAML (collision "
                     "objects: box, sphere, cylinder, cone, mesh) and a MotionPlanRequest YAML (start state, "
                     "joint-space goal; its joints become the active ones, the others are locked at the start).")
    p.add_argument("format", choices=FORMATS, help="what the files are")
    p.add_argument("scene", type=Path, help="the moveit_msgs/PlanningScene YAML")
    p.add_argument("request", type=Path, nargs="?",
                   help="the moveit_msgs/MotionPlanRequest YAML (without it: every joint active, goal = start)")
    p.add_argument("--urdf", type=Path, required=True, help="the robot's URDF (package:// meshes are looked for in "
                                                            "its folder and the folders above it)")
    p.add_argument("--srdf", type=Path, help="the robot's SRDF (its disabled self-collision pairs)")
    p.add_argument("--out", type=Path, required=True, help="the nopath scene YAML to write")
    p.add_argument("--name", help="the scene's name (default: the output file's stem)")


def _as_written(path: Path, out_dir: Path) -> str:
    """``path`` as the output file names it: absolute as given, else relative to ``out_dir``."""
    if path.is_absolute():
        return str(path)
    return os.path.relpath(path.absolute(), out_dir.absolute())


def run(args: argparse.Namespace) -> int:
    for label, path in (("--urdf", args.urdf), ("--srdf", args.srdf)):
        if path is not None and not path.is_file():
            raise SceneError(f"{label}: {'is a folder' if path.is_dir() else 'file does not exist'}; give the "
                             f"robot's {label[2:].upper()} file", source=str(path))
    out: Path = args.out
    if out.is_dir():
        raise SceneError("--out: is a folder; give the scene YAML file to write", source=str(out))
    if not out.parent.is_dir():
        raise SceneError(f"--out: folder '{out.parent}' does not exist", source=str(out))
    scene_msg = load_moveit_yaml(args.scene)
    request_msg = load_moveit_yaml(args.request) if args.request is not None else None
    out_dir = out.parent
    spec = moveit_scene_spec(
        scene_msg, request_msg,
        _as_written(args.urdf, out_dir),
        _as_written(args.srdf, out_dir) if args.srdf is not None else None,
        model=urdf_kinematics(args.urdf),
        scene_source=str(args.scene),
        request_source=str(args.request),
        base=args.scene.parent,
        name=args.name if args.name is not None else out.stem,
    )
    scene = scene_from_dict(spec, source=str(out), base=out_dir)  # what is written must load
    header = (f"# Imported by `nopath import moveit {args.scene}{' ' + str(args.request) if args.request else ''} "
              f"--urdf {args.urdf}{' --srdf ' + str(args.srdf) if args.srdf else ''} --out {out}`.\n")
    text = header + yaml.safe_dump(spec, sort_keys=False, default_flow_style=None, width=120)
    try:
        out.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise SceneError(f"--out: could not write: {exc}", source=str(out)) from None
    joints = scene.robot.joint_names
    print(f"wrote {out}: {len(scene.obstacles)} obstacles, {len(joints)} active joints ({', '.join(joints)})")
    if request_msg is None:
        print(f"no request was given: the goal is the start; edit 'goal' in {out}")
    return EXIT_DECIDED
