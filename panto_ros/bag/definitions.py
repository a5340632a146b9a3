"""Message definition text for MCAP schemas, built exactly as rosbag2 builds it.

rosbag2 (``rosbag2_cpp/.../local_message_definition_source.cpp``, Jazzy and later) stores
for each type the *full* definition: the root ``.msg`` file verbatim (comments kept, no
header), then, for each dependency in sorted order, depth first, each type once::

    "\\n" + "=" * 80 + "\\n" + "MSG: <name as written, e.g. std_msgs/Header>\\n" + <its .msg>

followed by that dependency's own dependencies. Dependencies are the first token of each
line that matches the field regex below, primitives excluded, unqualified names taking
the package of the file they appear in. Files are looked up as
``<prefix>/share/<pkg>/msg/<Type>.msg`` for the first ament prefix (``AMENT_PREFIX_PATH``)
that has ``share/ament_index/resource_index/packages/<pkg>``. If any ``.msg`` is missing
the whole text is rebuilt from ``.idl`` files, the root headed by its own separator, and
the schema encoding is ``ros2idl``; if that fails too the encoding is ``''`` (no
definition), and a type name that cannot be parsed gives encoding ``unknown``.

The module also reads the RIHS01 type hash that ``rosidl_generator_type_description``
installs beside the ``.msg`` (``<Type>.json``), and tells whether a type starts with a
stamp (``std_msgs/Header`` or ``builtin_interfaces/Time``), which the recorder and the
player use to read the stamp straight from the CDR bytes.
"""

from __future__ import annotations

import json
import os
import re
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

from panto_ros.bag.errors import DefinitionNotFoundError

__all__ = [
    'ENCODING_IDL',
    'ENCODING_MSG',
    'ENCODING_NONE',
    'ENCODING_UNKNOWN',
    'PRIMITIVE_TYPES',
    'SEPARATOR',
    'MessageDefinition',
    'StampKind',
    'ament_prefixes',
    'full_definition',
    'leading_stamp',
    'normalize_type',
    'package_share',
    'parse_msg_dependencies',
    'split_type',
    'stamp_ns',
    'type_hash',
]

#: The line between two definitions in a full text (80 '=').
SEPARATOR = '=' * 80

ENCODING_MSG = 'ros2msg'
ENCODING_IDL = 'ros2idl'
#: rosbag2's encoding when no definition file was found (the data is then empty).
ENCODING_NONE = ''
#: rosbag2's encoding when the type name could not be parsed.
ENCODING_UNKNOWN = 'unknown'

#: Field types that are not messages (rosbag2's PRIMITIVE_TYPES).
PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string',
})  # fmt: skip

# rosbag2's MSG_FIELD_TYPE_REGEX and IDL_FIELD_TYPE_REGEX, verbatim. Without MULTILINE,
# '^' matches only at the start of the text in Python as in std::regex (ECMAScript).
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_FIELD_TYPE_RE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_ROS_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TYPE_RE = re.compile(rf'^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$')
_MAX_DEPTH = 50
# 'type[bound] name rest' of one .msg line, comments removed.
_FIELD_LINE_RE = re.compile(r'([a-zA-Z0-9_/]+)(\[[^\]]*\])?\s+[a-zA-Z0-9_]+\s*(.*)$')


class MessageDefinition(NamedTuple):
    """A schema as rosbag2 writes it.

    Attributes:
        type_name: The root type as given, e.g. ``panto_msgs/msg/PantographState``.
        encoding: ``ros2msg``, ``ros2idl``, ``''`` (not found) or ``unknown`` (bad name).
        text: The full definition text ('' when not found).
    """

    type_name: str
    encoding: str
    text: str


class StampKind(NamedTuple):
    """Whether a type's first field is a stamp that can be read at CDR offset 4.

    Attributes:
        header: The first field is a ``std_msgs/Header`` (its ``stamp`` comes first).
        time: The first field is a ``builtin_interfaces/Time`` (e.g. ``rosgraph_msgs/Clock``).
    """

    header: bool
    time: bool


def split_type(type_name: str) -> tuple[str, str, str]:
    """Split ``pkg/Type`` or ``pkg/ns/Type`` into package, namespace and name.

    Args:
        type_name: A ROS 2 interface name; a missing namespace means ``msg``.

    Returns:
        ``(package, namespace, name)``.

    Raises:
        ValueError: The name is not of either form.
    """
    match = _TYPE_RE.match(type_name)
    if match is None:
        raise ValueError(f'invalid message type name {type_name!r}')
    return match[1], match[2] or 'msg', match[3]


def normalize_type(type_name: str) -> str:
    """Return ``pkg/msg/Type`` for ``pkg/Type`` (and any valid name unchanged).

    Args:
        type_name: A ROS 2 interface name.

    Returns:
        The three-part name.

    Raises:
        ValueError: The name is not a valid interface name.
    """
    package, namespace, name = split_type(type_name)
    return f'{package}/{namespace}/{name}'


def ament_prefixes(prefixes: Sequence[str | Path] | None = None) -> tuple[Path, ...]:
    """The ament prefixes to search, in order.

    Args:
        prefixes: Explicit prefixes; ``None`` takes ``AMENT_PREFIX_PATH``.

    Returns:
        The prefixes as paths (empty entries dropped).
    """
    if prefixes is None:
        prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    return tuple(Path(p) for p in prefixes)


def package_share(package: str, prefixes: Sequence[str | Path] | None = None) -> Path:
    """The share directory of a package, as ``ament_index`` finds it.

    Args:
        package: The package name.
        prefixes: Prefixes to search; ``None`` takes ``AMENT_PREFIX_PATH``.

    Returns:
        ``<prefix>/share/<package>`` of the first prefix that registers the package.

    Raises:
        DefinitionNotFoundError: No prefix registers the package.
    """
    searched = ament_prefixes(prefixes)
    for prefix in searched:
        marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
        if marker.is_file():
            return prefix / 'share' / package
    where = ', '.join(str(p) for p in searched) or '(AMENT_PREFIX_PATH is empty)'
    raise DefinitionNotFoundError(f'package {package!r} not found in the ament index of {where}')


def parse_msg_dependencies(text: str, package: str) -> list[str]:
    """The message types a ``.msg`` text refers to, sorted, as rosbag2 finds them.

    Args:
        text: The ``.msg`` file content.
        package: The package the file belongs to (for unqualified names).

    Returns:
        Sorted unique names as written (``pkg/Type``), unqualified ones prefixed.
    """
    found: set[str] = set()
    for match in _MSG_FIELD_TYPE_RE.finditer(text):
        name = match[1]
        if name in PRIMITIVE_TYPES:
            continue
        found.add(name if '/' in name else f'{package}/{name}')
    return sorted(found)


def _parse_idl_dependencies(text: str) -> list[str]:
    return sorted({match[1] for match in _IDL_FIELD_TYPE_RE.finditer(text)})


class _Source:
    """Loads definition files once each for one full-text build."""

    def __init__(self, prefixes: Sequence[str | Path] | None, extension: str) -> None:
        self._prefixes = prefixes
        self._extension = extension
        self._cache: dict[str, tuple[str, list[str]]] = {}

    def load(self, type_name: str) -> tuple[str, list[str]]:
        if type_name in self._cache:
            return self._cache[type_name]
        package, namespace, name = split_type(type_name)
        path = package_share(package, self._prefixes) / namespace / f'{name}{self._extension}'
        try:
            text = path.read_text(encoding='utf-8')
        except OSError as exc:
            raise DefinitionNotFoundError(f'no definition of {type_name!r} at {path}') from exc
        if self._extension == '.msg':
            deps = parse_msg_dependencies(text, package)
        else:
            deps = _parse_idl_dependencies(text)
        self._cache[type_name] = (text, deps)
        return text, deps


def _delimiter(type_name: str, kind: str) -> str:
    return f'{SEPARATOR}\n{kind}: {type_name}\n'


def _full_text(root: str, source: _Source, kind: str) -> str:
    seen: set[str] = set()

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise DefinitionNotFoundError(f'maximum recursion depth resolving {root!r}')
        text, deps = source.load(type_name)
        parts = [text]
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                parts += ['\n', _delimiter(dep, kind), append(dep, depth - 1)]
        return ''.join(parts)

    return append(root, _MAX_DEPTH)


def full_definition(
    type_name: str, *, prefixes: Sequence[str | Path] | None = None
) -> MessageDefinition:
    """The full definition text of a type, exactly as rosbag2 writes it to an MCAP schema.

    Args:
        type_name: ``pkg/msg/Type`` (or ``pkg/Type``).
        prefixes: Ament prefixes to search; ``None`` takes ``AMENT_PREFIX_PATH``.

    Returns:
        The definition; its encoding says which form was found (``''`` if none).
    """
    try:
        split_type(type_name)
    except ValueError:
        return MessageDefinition(type_name, ENCODING_UNKNOWN, '')
    try:
        return MessageDefinition(
            type_name, ENCODING_MSG, _full_text(type_name, _Source(prefixes, '.msg'), 'MSG')
        )
    except DefinitionNotFoundError:
        pass
    try:
        body = _full_text(type_name, _Source(prefixes, '.idl'), 'IDL')
    except DefinitionNotFoundError:
        return MessageDefinition(type_name, ENCODING_NONE, '')
    return MessageDefinition(type_name, ENCODING_IDL, _delimiter(type_name, 'IDL') + body)


def type_hash(type_name: str, *, prefixes: Sequence[str | Path] | None = None) -> str:
    """The RIHS01 type hash installed with a type (``share/<pkg>/<ns>/<Type>.json``).

    Args:
        type_name: ``pkg/msg/Type`` (or ``pkg/Type``).
        prefixes: Ament prefixes to search; ``None`` takes ``AMENT_PREFIX_PATH``.

    Returns:
        ``RIHS01_<64 hex>``, or ``''`` when the type or its description file is not found
        (rosbag2 also writes ``''`` then).
    """
    try:
        package, namespace, name = split_type(type_name)
        path = package_share(package, prefixes) / namespace / f'{name}.json'
        data = json.loads(path.read_text(encoding='utf-8'))
    except (ValueError, OSError, DefinitionNotFoundError):
        return ''
    wanted = f'{package}/{namespace}/{name}'
    for entry in data.get('type_hashes', []):
        if isinstance(entry, dict) and entry.get('type_name') == wanted:
            return str(entry.get('hash_string', ''))
    return ''


def _first_field_type(text: str) -> str | None:
    """The type of the first field of a ``.msg`` text (constants and comments skipped)."""
    for raw in text.split('\n'):
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        match = _FIELD_LINE_RE.match(line)
        if match is None or match[3].startswith('='):
            continue  # a constant, e.g. 'uint8 A=1' or 'uint8 A = 1'
        return match[1]
    return None


def leading_stamp(definition: MessageDefinition) -> StampKind:
    """Tell whether a type begins with a stamp readable at CDR offset 4.

    Args:
        definition: The type's full definition (``ros2msg``; others give no stamp).

    Returns:
        Which kind of stamp is the first field, if any.
    """
    if definition.encoding != ENCODING_MSG:
        return StampKind(header=False, time=False)
    root = definition.text.split(f'\n{SEPARATOR}\n', 1)[0]
    first = _first_field_type(root)
    package = split_type(definition.type_name)[0]
    if first is not None and '/' not in first:
        first = f'{package}/{first}'
    return StampKind(
        header=first in ('std_msgs/Header', 'std_msgs/msg/Header'),
        time=first in ('builtin_interfaces/Time', 'builtin_interfaces/msg/Time'),
    )


_STAMP = {b'\x00\x01': struct.Struct('<iI'), b'\x00\x00': struct.Struct('>iI')}


def stamp_ns(data: bytes) -> int | None:
    """Read the leading stamp (``sec``, ``nanosec``) of a stamped message from its CDR bytes.

    Valid for types whose first field is a ``std_msgs/Header`` or a
    ``builtin_interfaces/Time`` (see :func:`panto_ros.bag.definitions.leading_stamp`):
    the stamp then sits right after the 4-byte encapsulation header.

    Args:
        data: CDR bytes with encapsulation header.

    Returns:
        The stamp [ns], or ``None`` when the bytes are too short, of an unknown
        encapsulation, or the stamp is negative.
    """
    layout = _STAMP.get(bytes(data[:2]))
    if layout is None or len(data) < 4 + layout.size:
        return None
    sec, nanosec = layout.unpack_from(data, 4)
    value = sec * 1_000_000_000 + nanosec
    return value if value >= 0 else None
