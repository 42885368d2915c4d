"""Cyclone DDS Python types built at import time from the repo's ``.msg`` files.

The ``.msg`` files under ``msg/`` are the single source of truth for the wire format:
``msg/msg/*.msg`` is our package ``ride_msgs``; ``msg/deps/<pkg>/msg/*.msg`` are copies of the
public ROS 2 definitions we use (std_msgs, builtin_interfaces, diagnostic_msgs, rcl_interfaces,
type_description_interfaces, ...).
They are parsed here with rosbags' parser (``rosbags.typesys.get_types_from_msg``), which is
independent of the crate's own parser (build/msgdef.rs), so a test that passes through both
checks one against the other.

For every message ``pkg/msg/T`` this module provides:

* a Cyclone DDS ``IdlStruct`` dataclass with DDS type name ``pkg::msg::dds_::T_`` (ROS 2's
  mangling), fields in ``.msg`` order, with defaults (0, 0.0, False, "", [] and nested default
  messages) so ``RideComfort()`` or ``RideComfort(speed=12.0)`` works; the ``.msg`` constants are
  class attributes (``RideComfort.FAIRLY_UNCOMFORTABLE == 2``);
* the class under its short name as a module attribute (``ros_types.RideComfort``) and under its
  full name in :data:`TYPES` (``TYPES["ride_msgs/msg/RideComfort"]``); a short name two
  packages share (``KeyValue`` of diagnostic_msgs and type_description_interfaces) is neither's:
  those are reached by their full names only.

Helpers: :func:`to_plain` (message -> JSON-like dicts/lists, also for rosbags' messages),
:func:`from_plain` (the reverse), :func:`typestore` (a rosbags Typestore holding the same
definitions, for CDR decoding/encoding), :data:`MSG_FILES`, :data:`DEFINITIONS`.

Type mapping (ROS 2 IDL): bool->bool, byte->uint8 (octet), char->uint8, int8..uint64 and
float32/float64 -> the cyclonedds.idl.types of the same name, string->str, string<=N->bounded_str,
T[]->sequence[T], T[<=N]->sequence[T, N], T[N]->array[T, N], nested -> the generated class.
"""

from __future__ import annotations

import dataclasses
import keyword
import types as pytypes
from typing import Any

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from msg_defs import DEFINITIONS, MSG_FILES, Nodetype, dds_typename

_BASE = {
    "bool": bool,
    "byte": t.uint8,
    "char": t.uint8,
    "int8": t.int8,
    "uint8": t.uint8,
    "int16": t.int16,
    "uint16": t.uint16,
    "int32": t.int32,
    "uint32": t.uint32,
    "int64": t.int64,
    "uint64": t.uint64,
    "float32": t.float32,
    "float64": t.float64,
}

_BASE_DEFAULT = {"bool": False, "float32": 0.0, "float64": 0.0}

TYPES: dict[str, type] = {}


def _annotation(kind: Nodetype, desc: Any) -> tuple[Any, Any]:
    """(cyclonedds annotation, default factory) of one rosbags field description."""
    if kind == Nodetype.BASE:
        base, bound = desc
        if base == "string":
            return (t.bounded_str[bound] if bound else str), str
        if base == "wstring":
            raise NotImplementedError("wstring is not supported")
        default = _BASE_DEFAULT.get(base, 0)
        return _BASE[base], (lambda d=default: d)
    if kind == Nodetype.NAME:
        cls = TYPES[desc]
        return cls, cls
    if kind == Nodetype.ARRAY:
        (sk, sd), n = desc
        sub, sub_default = _annotation(sk, sd)
        return t.array[sub, n], (lambda: [sub_default() for _ in range(n)])
    if kind == Nodetype.SEQUENCE:
        (sk, sd), bound = desc
        sub, _ = _annotation(sk, sd)
        return (t.sequence[sub, bound] if bound else t.sequence[sub]), list
    raise NotImplementedError(f"rosbags node type {kind}")


def _make_class(ros_name: str, consts: list, fields: list) -> type:
    short = ros_name.rsplit("/", 1)[1]
    annotations: dict[str, Any] = {}
    dc_fields = []
    for fname, (kind, desc) in fields:
        if keyword.iskeyword(fname):
            raise NotImplementedError(f"{ros_name}: field name {fname!r} is a Python keyword")
        ann, factory = _annotation(kind, desc)
        annotations[fname] = ann
        dc_fields.append((fname, ann, dataclasses.field(default_factory=factory)))

    def body(ns: dict) -> None:
        ns["__module__"] = __name__
        ns["__qualname__"] = short
        ns["__annotations__"] = annotations
        for fname, _, f in dc_fields:
            ns[fname] = f
        for cname, _ctype, value in consts:
            ns[cname] = value
        ns["__rosname__"] = ros_name

    cls = pytypes.new_class(short, (IdlStruct,), {"typename": dds_typename(ros_name)}, body)
    return dataclasses.dataclass(cls)


for _name, (_consts, _fields) in DEFINITIONS.items():  # dependency order
    TYPES[_name] = _make_class(_name, _consts, _fields)

_shorts: dict[str, str] = {}
_shared: set[str] = set()
for _name in TYPES:
    _short = _name.rsplit("/", 1)[1]
    if _short in _shorts or _short in _shared:
        _shorts.pop(_short, None)
        _shared.add(_short)
    else:
        _shorts[_short] = _name
for _short, _name in _shorts.items():
    globals()[_short] = TYPES[_name]
del _name, _short, _consts, _fields


def get(name: str) -> type:
    """Class by full ROS name (``pkg/msg/T`` or ``pkg/T``) or short name (``RideComfort``)."""
    if name in TYPES:
        return TYPES[name]
    parts = name.split("/")
    if len(parts) == 2:
        return TYPES[f"{parts[0]}/msg/{parts[1]}"]
    if len(parts) == 1 and name in _shorts:
        return TYPES[_shorts[name]]
    raise KeyError(f"unknown message type {name!r}; known: {sorted(TYPES)}")


def to_plain(msg: Any) -> Any:
    """Dataclass message (ours or rosbags') -> nested dicts/lists/scalars (JSON-like)."""
    if dataclasses.is_dataclass(msg) and not isinstance(msg, type):
        # Only the .msg fields: rosbags' classes also carry the constants and __msgtype__.
        ros_name = getattr(msg, "__rosname__", None) or getattr(msg, "__msgtype__", None)
        if ros_name in DEFINITIONS:
            names = [f for f, _ in DEFINITIONS[ros_name][1]]
        else:
            names = [f.name for f in dataclasses.fields(msg) if not f.name.startswith("__")]
        return {n: to_plain(getattr(msg, n)) for n in names}
    if hasattr(msg, "tolist"):  # numpy arrays (rosbags' numeric sequences) and numpy scalars
        return msg.tolist()
    if isinstance(msg, (list, tuple)):
        return [to_plain(x) for x in msg]
    if isinstance(msg, (bytes, bytearray)):
        return list(msg)
    return msg


def _octets(kind: Nodetype, desc: Any) -> bool:
    """Whether an element type is one octet wide (uint8, byte, char): Cyclone's Python binding
    reads a fixed array of those back as ``bytes``."""
    return kind == Nodetype.BASE and desc[0] in ("uint8", "byte", "char")


def from_plain(cls: type | str, data: dict) -> Any:
    """Nested dicts/lists (as :func:`to_plain` gives) -> an instance of ``cls``; missing
    fields keep their defaults."""
    if isinstance(cls, str):
        cls = get(cls)
    _consts, fields = DEFINITIONS[cls.__rosname__]
    kw = {}
    for fname, (kind, desc) in fields:
        if fname not in data:
            continue
        v = data[fname]
        if kind == Nodetype.NAME:
            v = from_plain(TYPES[desc], v)
        elif kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and desc[0][0] == Nodetype.NAME:
            v = [from_plain(TYPES[desc[0][1]], x) for x in v]
        elif kind == Nodetype.ARRAY and _octets(*desc[0]):
            v = bytes(v)
        kw[fname] = v
    unknown = set(data) - {f for f, _ in fields}
    if unknown:
        raise KeyError(f"{cls.__rosname__} has no fields {sorted(unknown)}")
    return cls(**kw)


def typestore():
    """A rosbags Typestore holding exactly the definitions parsed from msg/ (nothing else)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.EMPTY)
    store.register(DEFINITIONS)
    return store


__all__ = [
    "DEFINITIONS",
    "MSG_FILES",
    "TYPES",
    "dds_typename",
    "from_plain",
    "get",
    "to_plain",
    "typestore",
    *sorted(_shorts),
]


def example(cls: type | str, seed: int = 1) -> Any:
    """A deterministic instance of ``cls`` with every field set to a non-default value.

    Different seeds give different values; strings contain quotes, a backslash and non-ASCII
    text (to exercise escaping), sequences hold two elements, floats are not exactly
    representable in decimal.
    """
    if isinstance(cls, str):
        cls = get(cls)
    _consts, fields = DEFINITIONS[cls.__rosname__]

    def value(kind: Nodetype, desc: Any, k: int) -> Any:
        if kind == Nodetype.NAME:
            return example(TYPES[desc], k)
        if kind == Nodetype.ARRAY:
            (sk, sd), n = desc
            items = [value(sk, sd, k + i) for i in range(n)]
            return bytes(items) if _octets(sk, sd) else items
        if kind == Nodetype.SEQUENCE:
            (sk, sd), bound = desc
            return [value(sk, sd, k + i) for i in range(min(2, bound) if bound else 2)]
        base, bound = desc
        if base == "string":
            s = f'{cls.__name__}-{k} "q" \\ é→'
            return s[:bound] if bound else s
        if base == "bool":
            return k % 2 == 1
        if base in ("float32", "float64"):
            return (k * 0.1 + 1 / 3) if base == "float64" else float(k) + 0.5
        if base in ("int8", "int16", "int32", "int64"):
            return -(k % 100) - 1
        return k % 200 + 1  # unsigned, byte, char

    return cls(**{f: value(kind, desc, seed + i) for i, (f, (kind, desc)) in enumerate(fields)})
