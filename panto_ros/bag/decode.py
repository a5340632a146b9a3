"""CDR decoding of bag messages: the one place where message bytes become values.

Decoding uses the ``rosbags`` type store built from the definitions *stored in the bag*
(MCAP schemas), so analysis needs neither rclpy nor the workspace, and a bag stays
readable after its message definitions change. When a bag lacks a definition, the
installed ``.msg`` files (ament index) are used instead.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from operator import attrgetter
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from panto_ros.bag.definitions import (
    ENCODING_IDL,
    ENCODING_MSG,
    SEPARATOR,
    MessageDefinition,
    full_definition,
    normalize_type,
)
from panto_ros.bag.errors import BagTypeError

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

    from panto_ros.bag.reader import BagReader, TopicInfo

__all__ = ['Decoder', 'topic_arrays']

_DTYPES = {
    'bool': np.bool_,
    'byte': np.uint8,
    'char': np.uint8,
    'int8': np.int8,
    'uint8': np.uint8,
    'int16': np.int16,
    'uint16': np.uint16,
    'int32': np.int32,
    'uint32': np.uint32,
    'int64': np.int64,
    'uint64': np.uint64,
    'float32': np.float32,
    'float64': np.float64,
}
_TIME_TYPES = frozenset({'builtin_interfaces/msg/Time', 'builtin_interfaces/msg/Duration'})


def _types_from_definition(definition: MessageDefinition) -> dict[str, Any]:
    from rosbags.typesys import get_types_from_idl, get_types_from_msg

    if definition.encoding == ENCODING_MSG:
        return dict(get_types_from_msg(definition.text, normalize_type(definition.type_name)))
    if definition.encoding == ENCODING_IDL:
        sep = SEPARATOR + '\n'
        types: dict[str, Any] = {}
        parts = definition.text.split(sep)
        bodies = (
            [p.split('\n', 1)[1] for p in parts[1:]]
            if definition.text.startswith(sep)
            else [definition.text]
        )
        for body in bodies:
            types.update(get_types_from_idl(body))
        return types
    raise ValueError(f'no definition (schema encoding {definition.encoding!r})')


class Decoder:
    """Decodes the CDR messages of a bag with the bag's own type definitions.

    Args:
        reader: An open reader.
    """

    def __init__(self, reader: BagReader) -> None:
        from rosbags.typesys import Stores, get_typestore

        self._reader = reader
        self._store: Typestore = get_typestore(Stores.EMPTY)
        self._ready: dict[str, str] = {}

    @property
    def typestore(self) -> Typestore:
        """The ``rosbags`` type store (types of the topics prepared so far)."""
        return self._store

    def prepare(self, topic: TopicInfo) -> str:
        """Register the type of a topic; return its normalized name.

        Raises:
            BagTypeError: Neither the bag nor the installed files define it validly.
        """
        if topic.name in self._ready:
            return self._ready[topic.name]
        where = f'{self._reader.path}: topic {topic.name!r}'
        if not topic.type:
            raise BagTypeError(f'{where}: unknown type (the channel has no schema)')
        try:
            type_name = normalize_type(topic.type)
        except ValueError as exc:
            raise BagTypeError(f'{where}: unknown type {topic.type!r} ({exc})') from exc
        definition = topic.definition
        source = 'the bag'
        if definition.encoding not in (ENCODING_MSG, ENCODING_IDL) or not definition.text:
            definition = full_definition(type_name)
            source = 'the installed interfaces'
        try:
            types = _types_from_definition(definition)
        except ValueError as exc:
            raise BagTypeError(
                f'{where}: unknown type {topic.type!r}: no definition in the bag (schema '
                f'encoding {topic.definition.encoding!r}) nor installed '
                '(AMENT_PREFIX_PATH); cannot decode'
            ) from exc
        except Exception as exc:  # rosbags raises its own parse errors
            raise BagTypeError(
                f'{where}: definition of {topic.type!r} from {source} does not parse: {exc}'
            ) from exc
        try:
            self._store.register(types)
        except Exception as exc:  # noqa: BLE001 - a conflicting redefinition
            raise BagTypeError(f'{where}: cannot register type {topic.type!r}: {exc}') from exc
        if type_name not in self._store.fielddefs:
            raise BagTypeError(f'{where}: definition from {source} does not define {type_name}')
        self._ready[topic.name] = type_name
        return type_name

    def decode(self, topic: str, data: bytes) -> object:
        """Deserialize one message of a topic.

        Raises:
            BagTypeError: The type is unknown or the bytes do not match it.
        """
        type_name = self.prepare(self._reader.topic(topic))
        try:
            return self._store.deserialize_cdr(data, type_name)
        except Exception as exc:
            raise BagTypeError(
                f'{self._reader.path}: topic {topic!r}: message does not decode as '
                f'{type_name}: {exc}'
            ) from exc


class _Column(NamedTuple):
    key: str
    get: Callable[[object], Any]
    kind: str  # 'scalar', 'string', 'time', 'fixed', 'object'
    dtype: Any


def _plan(store: Typestore, type_name: str, prefix: str = '') -> list[_Column]:
    from rosbags.interfaces import Nodetype

    columns: list[_Column] = []
    _, fields = store.fielddefs[type_name]
    for name, (node, detail) in fields:
        key = f'{prefix}{name}'
        if node == Nodetype.BASE:
            base = detail[0]
            if base in _DTYPES:
                columns.append(_Column(key, attrgetter(key), 'scalar', _DTYPES[base]))
            else:  # string, wstring
                columns.append(_Column(key, attrgetter(key), 'string', None))
        elif node == Nodetype.NAME:
            if detail in _TIME_TYPES:
                columns.append(_Column(key, attrgetter(key), 'time', np.float64))
            columns += _plan(store, detail, f'{key}.')
        elif node == Nodetype.ARRAY:
            (sub_node, sub), _length = detail
            if sub_node == Nodetype.BASE and sub[0] in _DTYPES:
                columns.append(_Column(key, attrgetter(key), 'fixed', _DTYPES[sub[0]]))
            else:
                columns.append(_Column(key, attrgetter(key), 'object', object))
        else:  # SEQUENCE
            columns.append(_Column(key, attrgetter(key), 'object', object))
    return columns


def _column_array(column: _Column, messages: Sequence[object]) -> np.ndarray:
    get = column.get
    if column.kind == 'scalar':
        return np.fromiter((get(m) for m in messages), dtype=column.dtype, count=len(messages))
    if column.kind == 'time':
        return np.fromiter(
            ((t.sec + t.nanosec * 1e-9) for t in (get(m) for m in messages)),
            dtype=np.float64,
            count=len(messages),
        )
    if column.kind == 'string':
        return np.array([get(m) for m in messages], dtype=str)
    if column.kind == 'fixed':
        if not messages:
            return np.empty((0, 0), dtype=column.dtype)
        return np.stack([np.asarray(get(m), dtype=column.dtype) for m in messages])
    out = np.empty(len(messages), dtype=object)
    for i, m in enumerate(messages):
        out[i] = get(m)
    return out


def topic_arrays(
    reader: BagReader, topic: str, *, fields: Sequence[str] | None = None
) -> dict[str, np.ndarray]:
    """See :func:`panto_ros.bag.reader.read_arrays`."""
    info = reader.topic(topic)
    decoder = Decoder(reader)
    type_name = decoder.prepare(info)
    messages: list[object] = []
    log_ns: list[int] = []
    publish_ns: list[int] = []
    for raw in reader.messages([topic]):
        messages.append(decoder.decode(topic, raw.data))
        log_ns.append(raw.log_ns)
        publish_ns.append(raw.publish_ns)
    columns = _plan(decoder.typestore, type_name)
    wanted = set(fields) if fields is not None else None
    out: dict[str, np.ndarray] = {}
    for column in columns:
        if wanted is None or column.key in wanted:
            out[column.key] = _column_array(column, messages)
    for key, values in (('log_time_ns', log_ns), ('publish_time_ns', publish_ns)):
        if (wanted is None or key in wanted) and key not in out:
            out[key] = np.array(values, dtype=np.int64)
    if wanted is not None:
        missing = sorted(wanted - set(out))
        if missing:
            known = ', '.join(c.key for c in columns)
            raise BagTypeError(
                f'{reader.path}: topic {topic!r} ({type_name}) has no field(s) '
                f'{", ".join(missing)}; fields: {known}'
            )
    return out
