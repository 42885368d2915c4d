"""The repo's .msg definitions parsed by rosbags' parser (independent of build/msgdef.rs).

Pure rosbags, no DDS: used by :mod:`ros_types` (Cyclone DDS classes) and by
``fastdds/msg2idl.py`` (IDL and C++ JSON printers for the Fast DDS peer).

``msg/msg/*.msg`` is our package ``ride_msgs``; ``msg/deps/<pkg>/msg/*.msg`` are copies of the
public ROS 2 definitions we use.
"""

from __future__ import annotations

from pathlib import Path

from rosbags.interfaces import Nodetype
from rosbags.typesys import get_types_from_msg

REPO_ROOT = Path(__file__).resolve().parents[3]
MSG_DIR = REPO_ROOT / "msg"
OUR_PACKAGE = "ride_msgs"


def find_msg_files(msg_dir: Path = MSG_DIR) -> dict[str, Path]:
    """ROS type name ``pkg/msg/T`` -> .msg file, for every .msg under ``msg_dir``."""
    files: dict[str, Path] = {}
    for p in sorted((msg_dir / "msg").glob("*.msg")):
        files[f"{OUR_PACKAGE}/msg/{p.stem}"] = p
    for p in sorted((msg_dir / "deps").glob("*/msg/*.msg")):
        files[f"{p.parent.parent.name}/msg/{p.stem}"] = p
    if f"{OUR_PACKAGE}/msg/RideComfort" not in files:
        raise RuntimeError(f"no {OUR_PACKAGE} .msg files under {msg_dir}")
    return files


def parse(files: dict[str, Path]) -> dict[str, tuple[list, list]]:
    """rosbags' parse of each file: name -> (constants, fields), in dependency order
    (every type after the types its fields use)."""
    raw: dict[str, tuple[list, list]] = {}
    for name, path in files.items():
        parsed = get_types_from_msg(path.read_text(encoding="utf-8"), name)
        if set(parsed) != {name}:
            raise RuntimeError(f"{path}: rosbags parsed {sorted(parsed)}, expected only {name}")
        raw.update(parsed)
    ordered: dict[str, tuple[list, list]] = {}

    def visit(name: str, stack: tuple[str, ...]) -> None:
        if name in ordered:
            return
        if name in stack:
            raise RuntimeError(f"recursive message definition: {' -> '.join(stack + (name,))}")
        if name not in raw:
            raise RuntimeError(f"{stack[-1]} uses {name}, which has no .msg file")
        for dep in dependencies(raw[name][1]):
            visit(dep, stack + (name,))
        ordered[name] = raw[name]

    for name in raw:
        visit(name, ())
    return ordered


def dependencies(fields: list) -> list[str]:
    """Message types used by the fields (nested, or as array/sequence elements)."""
    deps = []
    for _, (kind, desc) in fields:
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            kind, desc = desc[0]
        if kind == Nodetype.NAME:
            deps.append(desc)
    return deps


def dds_typename(ros_name: str) -> str:
    """``pkg/msg/T`` -> ``pkg::msg::dds_::T_`` (ROS 2's DDS type-name mangling)."""
    pkg, kind, name = ros_name.split("/")
    return f"{pkg}::{kind}::dds_::{name}_"


#: ROS type name ``pkg/msg/T`` -> its .msg file.
MSG_FILES: dict[str, Path] = find_msg_files()

#: ROS type name -> (constants, fields) exactly as rosbags' parser returns them, in dependency
#: order: constants ``[(NAME, base_type, value)]``, fields ``[(name, (Nodetype, desc))]``.
DEFINITIONS: dict[str, tuple[list, list]] = parse(MSG_FILES)

__all__ = ["DEFINITIONS", "MSG_FILES", "Nodetype", "dds_typename", "dependencies",
           "find_msg_files", "parse"]
