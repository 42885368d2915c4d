"""A received message as ``ros2 topic echo`` prints it: YAML, fields in definition order.

``ros2 topic echo`` prints ``rosidl_runtime_py.convert.message_to_yaml(msg)`` and a ``---``
line. Neither ros2cli nor rosidl_runtime_py is published as a wheel (the PyPI ROS 2 wheels stop
at rclpy), so this module states the same rules, from the generated class's own introspection
(``__slots__``/``SLOT_TYPES``, ``get_fields_and_field_types``), with the same PyYAML call:

* a message is a mapping of its fields in definition order (the slot names without their
  leading ``_``); a nested message is a nested mapping;
* sequences and arrays (Python lists, ``array.array``, numpy arrays) are YAML lists of their
  converted elements; ``bytes`` stay bytes; strings, numbers and booleans are themselves;
* ``yaml.dump(..., allow_unicode=True, width=sys.maxsize, default_flow_style=False)`` with an
  order-keeping representer for the mappings, so floats are written with ``repr`` (they parse
  back to the same double).

The test parses that text back with ``yaml.safe_load`` and checks it against the message and
the library's numbers; what it proves is that the generated types hold the node's values under
the definition's field names, in the definition's order, in the form a ROS 2 user reads.
"""

from __future__ import annotations

import array
import sys
from collections import OrderedDict
from typing import Any

import numpy
import yaml


class _Dumper(yaml.SafeDumper):
    """SafeDumper that writes an OrderedDict as a plain mapping in its order."""


_Dumper.add_representer(
    OrderedDict, lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map",
                                                               data.items()))


def _convert(value: Any) -> Any:
    if hasattr(value, "get_fields_and_field_types"):
        return message_to_ordereddict(value)
    if isinstance(value, (array.array, numpy.ndarray)):
        return [_convert(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_convert(v) for v in value]
    if isinstance(value, numpy.generic):
        return value.item()
    return value


def message_to_ordereddict(msg: Any) -> OrderedDict:
    """The fields of a generated message, in definition order, converted as above."""
    fields = msg.get_fields_and_field_types()
    out: OrderedDict = OrderedDict()
    for slot in msg.__slots__:
        name = slot[1:] if slot.startswith("_") else slot
        if name not in fields:  # e.g. the generated classes' _check_fields
            continue
        out[name] = _convert(getattr(msg, name))
    return out


def message_to_yaml(msg: Any) -> str:
    """``msg`` as ``ros2 topic echo`` prints it (without the closing ``---``)."""
    return yaml.dump(message_to_ordereddict(msg), Dumper=_Dumper, allow_unicode=True,
                     width=sys.maxsize, default_flow_style=False, sort_keys=False)
