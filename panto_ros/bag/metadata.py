"""``metadata.yaml`` (rosbag2 version 9) and the QoS profile YAML, read and written.

The writer emits the keys of ``rosbag2_bagfile_information`` in rosbag2's order
(``rosbag2_storage/yaml.hpp``): version, storage_identifier, duration, starting_time,
message_count, topics_with_message_count, compression_format, compression_mode,
relative_file_paths, files, custom_data, ros_distro. The reader accepts versions up to 9
and, like rosbag2's decoder, requires every key (older versions: the keys they had).

QoS profiles are in the v9 form: a list of maps with enum *strings* (``keep_last``,
``reliable``, ``transient_local``, ...) and durations as ``{sec, nsec}``; integers are
accepted on input, as rosbag2 does.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from panto_ros.bag.errors import BagMetadataError

__all__ = [
    'INFINITE_DURATION',
    'METADATA_FILENAME',
    'METADATA_VERSION',
    'BagMetadata',
    'FileInformation',
    'QosProfile',
    'TopicInformation',
    'TopicMetadata',
    'dump_metadata',
    'dump_qos_profiles',
    'dump_serialized_metadata',
    'load_metadata',
    'load_qos_profiles',
    'metadata_to_dict',
    'parse_metadata',
    'write_metadata',
]

METADATA_FILENAME = 'metadata.yaml'
METADATA_VERSION = 9
#: rmw's infinite duration as rosbag2 writes it: (sec, nsec).
INFINITE_DURATION = (9223372036, 854775807)

# Enum names by rmw value (rmw/types.h), for profiles given with integers.
_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_LIVELINESS = (
    'system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
    'best_available',
)  # fmt: skip


class QosProfile(NamedTuple):
    """One offered QoS profile, as rosbag2 stores it (durations as ``(sec, nsec)``).

    The defaults are those of a reliable, volatile, keep-last publisher with the rmw
    defaults for the timing policies (infinite), as ``rclpy`` offers them.
    """

    history: str = 'keep_last'
    depth: int = 10
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline: tuple[int, int] = INFINITE_DURATION
    lifespan: tuple[int, int] = INFINITE_DURATION
    liveliness: str = 'automatic'
    liveliness_lease_duration: tuple[int, int] = INFINITE_DURATION
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The profile as the v9 YAML map, keys in rosbag2's order."""
        return {
            'history': self.history,
            'depth': self.depth,
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': {'sec': self.deadline[0], 'nsec': self.deadline[1]},
            'lifespan': {'sec': self.lifespan[0], 'nsec': self.lifespan[1]},
            'liveliness': self.liveliness,
            'liveliness_lease_duration': {
                'sec': self.liveliness_lease_duration[0],
                'nsec': self.liveliness_lease_duration[1],
            },
            'avoid_ros_namespace_conventions': self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, item: Mapping[str, Any]) -> QosProfile:
        """Parse one v9 (or v4-8) map; enum integers are mapped to their names.

        Raises:
            ValueError: A value is of the wrong kind.
        """
        default = cls()

        def enum(key: str, names: tuple[str, ...]) -> str:
            value = item.get(key, getattr(default, key))
            if isinstance(value, bool):
                raise TypeError(f'{key}: {value!r} is not an enum')
            if isinstance(value, int):
                return names[value] if 0 <= value < len(names) else 'unknown'
            return str(value).lower()

        def duration(key: str) -> tuple[int, int]:
            value = item.get(key)
            if value is None:
                return getattr(default, key)  # type: ignore[no-any-return]
            if not isinstance(value, Mapping):
                raise TypeError(f'{key}: {value!r} is not a {{sec, nsec}} map')
            return int(value.get('sec', 0)), int(value.get('nsec', 0))

        return cls(
            history=enum('history', _HISTORY),
            depth=int(item.get('depth', default.depth)),
            reliability=enum('reliability', _RELIABILITY),
            durability=enum('durability', _DURABILITY),
            deadline=duration('deadline'),
            lifespan=duration('lifespan'),
            liveliness=enum('liveliness', _LIVELINESS),
            liveliness_lease_duration=duration('liveliness_lease_duration'),
            avoid_ros_namespace_conventions=bool(item.get('avoid_ros_namespace_conventions')),
        )


class TopicMetadata(NamedTuple):
    """What rosbag2 knows of one topic (``topic_metadata``)."""

    name: str
    type: str
    serialization_format: str = 'cdr'
    offered_qos_profiles: tuple[QosProfile, ...] = ()
    type_description_hash: str = ''


class TopicInformation(NamedTuple):
    """A topic and the number of its messages in the bag."""

    topic_metadata: TopicMetadata
    message_count: int


class FileInformation(NamedTuple):
    """One storage file of the bag; times in ns (receive time)."""

    path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int


class BagMetadata(NamedTuple):
    """The content of ``metadata.yaml``; times in ns since the epoch (receive time).

    ``compression_format``/``compression_mode`` are rosbag2's *file/message* compression,
    which this project never uses (MCAP chunk compression is a storage option, recorded
    in the MCAP chunks themselves), so they stay ``''`` as with rosbag2's storage presets.
    """

    version: int = METADATA_VERSION
    storage_identifier: str = 'mcap'
    duration_ns: int = 0
    starting_time_ns: int = 0
    message_count: int = 0
    topics_with_message_count: tuple[TopicInformation, ...] = ()
    compression_format: str = ''
    compression_mode: str = ''
    relative_file_paths: tuple[str, ...] = ()
    files: tuple[FileInformation, ...] = ()
    custom_data: Mapping[str, str] | None = None
    ros_distro: str = ''


class _Dumper(yaml.SafeDumper):
    """Indents sequences inside maps, as yaml-cpp (rosbag2) does."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        del indentless
        super().increase_indent(flow, False)


def _represent_none(dumper: yaml.SafeDumper, _: None) -> yaml.ScalarNode:
    return dumper.represent_scalar('tag:yaml.org,2002:null', '~')


_Dumper.add_representer(type(None), _represent_none)


def _dump(data: object) -> str:
    return yaml.dump(
        data, Dumper=_Dumper, default_flow_style=False, sort_keys=False, allow_unicode=True
    )


def dump_qos_profiles(profiles: Sequence[QosProfile]) -> str:
    """The ``offered_qos_profiles`` string of an MCAP channel (v9 YAML list).

    Args:
        profiles: The publishers' offered profiles.

    Returns:
        YAML text; ``'[]'`` when there are none.
    """
    if not profiles:
        return '[]'
    return _dump([p.to_dict() for p in profiles]).rstrip('\n')


def load_qos_profiles(data: str | Sequence[Mapping[str, Any]] | None) -> tuple[QosProfile, ...]:
    """Parse ``offered_qos_profiles`` from a channel string or a metadata.yaml sequence.

    Args:
        data: YAML text (v4-v9 channel form) or an already parsed list.

    Returns:
        The profiles.

    Raises:
        ValueError: The text is not a list of QoS maps.
    """
    if not data:
        return ()
    items = yaml.safe_load(data) if isinstance(data, str) else data
    if not items:
        return ()
    if not isinstance(items, list) or not all(isinstance(x, Mapping) for x in items):
        raise ValueError(f'offered_qos_profiles is not a list of maps: {items!r}')
    return tuple(QosProfile.from_dict(x) for x in items)


def metadata_to_dict(metadata: BagMetadata) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` map, keys in rosbag2's order."""
    return {
        'version': metadata.version,
        'storage_identifier': metadata.storage_identifier,
        'duration': {'nanoseconds': metadata.duration_ns},
        'starting_time': {'nanoseconds_since_epoch': metadata.starting_time_ns},
        'message_count': metadata.message_count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.topic_metadata.name,
                    'type': t.topic_metadata.type,
                    'serialization_format': t.topic_metadata.serialization_format,
                    'offered_qos_profiles': [
                        p.to_dict() for p in t.topic_metadata.offered_qos_profiles
                    ],
                    'type_description_hash': t.topic_metadata.type_description_hash,
                },
                'message_count': t.message_count,
            }
            for t in metadata.topics_with_message_count
        ],
        'compression_format': metadata.compression_format,
        'compression_mode': metadata.compression_mode,
        'relative_file_paths': list(metadata.relative_file_paths),
        'files': [
            {
                'path': f.path,
                'starting_time': {'nanoseconds_since_epoch': f.starting_time_ns},
                'duration': {'nanoseconds': f.duration_ns},
                'message_count': f.message_count,
            }
            for f in metadata.files
        ],
        'custom_data': dict(metadata.custom_data) if metadata.custom_data else None,
        'ros_distro': metadata.ros_distro,
    }


def dump_metadata(metadata: BagMetadata) -> str:
    """The text of ``metadata.yaml``."""
    return _dump({'rosbag2_bagfile_information': metadata_to_dict(metadata)})


def dump_serialized_metadata(metadata: BagMetadata) -> str:
    """The ``serialized_metadata`` value of the MCAP ``rosbag2`` record (no top key)."""
    return _dump(metadata_to_dict(metadata)).rstrip('\n')


def write_metadata(metadata: BagMetadata, bag_dir: str | Path) -> Path:
    """Write ``metadata.yaml`` atomically (temporary file in the same dir, then rename).

    Args:
        metadata: What to write.
        bag_dir: The bag directory.

    Returns:
        The path written.

    Raises:
        OSError: The file cannot be written.
    """
    target = Path(bag_dir) / METADATA_FILENAME
    fd, tmp = tempfile.mkstemp(prefix='.metadata.', suffix='.yaml.tmp', dir=target.parent)
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as stream:
            stream.write(dump_metadata(metadata))
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def _ns(node: Any, key: str, where: str) -> int:
    if not isinstance(node, Mapping) or key not in node:
        raise KeyError(f'{where}.{key}')
    return int(node[key])


def _require(node: Mapping[str, Any], key: str, where: str) -> Any:
    if key not in node:
        raise KeyError(f'{where}.{key}' if where else key)
    return node[key]


def parse_metadata(data: Any, *, source: str = 'metadata.yaml') -> BagMetadata:
    """Build :class:`BagMetadata` from the parsed YAML (with or without the top key).

    Args:
        data: The loaded YAML document.
        source: Where it came from, for error messages.

    Returns:
        The metadata.

    Raises:
        BagMetadataError: A key is missing, a value is of the wrong kind, or the version
            is newer than 9.
    """
    if isinstance(data, Mapping) and 'rosbag2_bagfile_information' in data:
        data = data['rosbag2_bagfile_information']
    if not isinstance(data, Mapping):
        raise BagMetadataError(f'{source}: no rosbag2_bagfile_information map')
    try:
        version = int(_require(data, 'version', ''))
        if version > METADATA_VERSION:
            raise BagMetadataError(
                f'{source}: metadata version {version} is newer than the supported '
                f'{METADATA_VERSION}'
            )
        topics = []
        for i, item in enumerate(_require(data, 'topics_with_message_count', '') or []):
            where = f'topics_with_message_count[{i}]'
            meta = _require(item, 'topic_metadata', where)
            qos = (
                _require(meta, 'offered_qos_profiles', f'{where}.topic_metadata')
                if version >= 4
                else ''
            )
            topics.append(
                TopicInformation(
                    TopicMetadata(
                        name=str(_require(meta, 'name', f'{where}.topic_metadata')),
                        type=str(_require(meta, 'type', f'{where}.topic_metadata')),
                        serialization_format=str(
                            _require(meta, 'serialization_format', f'{where}.topic_metadata')
                        ),
                        offered_qos_profiles=load_qos_profiles(qos),
                        type_description_hash=str(
                            _require(meta, 'type_description_hash', f'{where}.topic_metadata')
                            if version >= 7
                            else ''
                        ),
                    ),
                    int(_require(item, 'message_count', where)),
                )
            )
        files = []
        files_node = data.get('files') if version < 5 else _require(data, 'files', '')
        for i, item in enumerate(files_node or []):
            where = f'files[{i}]'
            files.append(
                FileInformation(
                    path=str(_require(item, 'path', where)),
                    starting_time_ns=_ns(
                        _require(item, 'starting_time', where), 'nanoseconds_since_epoch', where
                    ),
                    duration_ns=_ns(_require(item, 'duration', where), 'nanoseconds', where),
                    message_count=int(_require(item, 'message_count', where)),
                )
            )
        custom = data.get('custom_data') if version < 6 else _require(data, 'custom_data', '')
        return BagMetadata(
            version=version,
            storage_identifier=str(_require(data, 'storage_identifier', '')),
            duration_ns=_ns(_require(data, 'duration', ''), 'nanoseconds', 'duration'),
            starting_time_ns=_ns(
                _require(data, 'starting_time', ''), 'nanoseconds_since_epoch', 'starting_time'
            ),
            message_count=int(_require(data, 'message_count', '')),
            topics_with_message_count=tuple(topics),
            compression_format=str(
                _require(data, 'compression_format', '') if version >= 3 else ''
            ),
            compression_mode=str(_require(data, 'compression_mode', '') if version >= 3 else ''),
            relative_file_paths=tuple(
                str(p) for p in _require(data, 'relative_file_paths', '') or []
            ),
            files=tuple(files),
            custom_data={str(k): str(v) for k, v in custom.items()} if custom else None,
            ros_distro=str(_require(data, 'ros_distro', '') if version >= 8 else ''),
        )
    except KeyError as exc:
        raise BagMetadataError(f'{source}: missing key {exc.args[0]!r}') from exc
    except (TypeError, ValueError, AttributeError) as exc:
        raise BagMetadataError(f'{source}: malformed value: {exc}') from exc


def load_metadata(path: str | Path) -> BagMetadata:
    """Read ``metadata.yaml`` (a bag directory or the file itself).

    Args:
        path: The bag directory or the yaml file.

    Returns:
        The metadata.

    Raises:
        BagMetadataError: The file is missing, not YAML, or not valid v1-v9 metadata.
    """
    path = Path(path)
    if path.is_dir():
        path = path / METADATA_FILENAME
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as exc:
        raise BagMetadataError(f'{path}: cannot read: {exc.strerror or exc}') from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise BagMetadataError(f'{path}: not valid YAML: {exc}') from exc
    return parse_metadata(data, source=str(path))
