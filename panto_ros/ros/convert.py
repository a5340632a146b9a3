"""Any ROS message -> plain Python data (dicts, lists, numbers, strings), for YAML output.

Works from the message's own introspection (``get_fields_and_field_types``), so it
handles every type, like ``ros2 topic echo`` (which needs rosidl_runtime_py, not here).
"""

from __future__ import annotations

import array
import importlib
from typing import Any

import numpy as np


def to_plain(value: Any) -> Any:
    """A message (or field value) as plain data; field order as in the definition."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {name: to_plain(getattr(value, name))
                for name in value.get_fields_and_field_types()}
    if isinstance(value, bytes):
        return list(value) if len(value) != 1 else value[0]
    if isinstance(value, (list, tuple, array.array)):
        return [to_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def message_class(type_name: str) -> type:
    """The Python class of ``pkg/msg/Name`` (also ``pkg/Name``).

    Raises:
        ValueError: The name is malformed or the package is not installed here.
    """
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f'{type_name!r} is not a message type name like pkg/msg/Name')
    package, namespace, name = parts
    try:
        return getattr(importlib.import_module(f'{package}.{namespace}'), name)
    except (ImportError, AttributeError) as err:
        raise ValueError(f'message type {type_name!r} is not installed here ({err})') from err
