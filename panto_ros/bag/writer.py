"""MCAP bag writer in the rosbag2 layout.

A bag is a directory ``NAME/`` holding ``metadata.yaml`` and ``NAME_0.mcap`` (then
``NAME_1.mcap``, ... when split). Each MCAP file is what ``rosbag2_storage_mcap`` writes:

- header profile ``ros2``;
- one schema per type, named ``pkg/msg/Type``, encoding ``ros2msg`` with the full
  definition text (:mod:`panto_ros.bag.definitions`);
- one channel per topic, message encoding ``cdr``, metadata ``offered_qos_profiles``
  (v9 YAML) and ``topic_type_hash`` (RIHS01 or ``''``);
- messages with sequence 0, ``log_time`` = receive time and ``publish_time`` as given,
  in ns; the CDR bytes are stored as received (with their encapsulation header);
- a ``rosbag2`` metadata record (key ``serialized_metadata``) at open and at close;
- chunked (768 KiB, rosbag2's size), with message indexes, chunk indexes, statistics,
  repeated schemas/channels and summary offsets.

Chunks are compressed with zstd by default (``compression='lz4'`` and ``'none'`` are
offered; rosbag2's own default is none). Every standard reader (rosbag2's mcap storage,
Foxglove, ``mcap``, ``rosbags``) reads all three. The choice and its measurements are in
``docs/bags.md``.

Robustness: a finished chunk is handed to the OS at once (the file is unbuffered), so a
writer killed with SIGKILL leaves every complete chunk on disk; only the chunk being
filled is lost. ``metadata.yaml`` is written at open and rewritten (atomically, by
rename) whenever chunks have been flushed, at most once per ``metadata_interval_s``, and
at close; the MCAP summary and footer are written at close.
"""

from __future__ import annotations

import enum
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple, Self

from mcap.writer import CompressionType, IndexType
from mcap.writer import Writer as McapWriter

from panto_ros.bag._lifecycle import OpenClose
from panto_ros.bag.definitions import MessageDefinition, full_definition, type_hash
from panto_ros.bag.errors import BagWriterError
from panto_ros.bag.metadata import (
    BagMetadata,
    FileInformation,
    QosProfile,
    TopicInformation,
    TopicMetadata,
    dump_qos_profiles,
    dump_serialized_metadata,
    write_metadata,
)

__all__ = ['DEFAULT_CHUNK_SIZE', 'BagWriter', 'Compression', 'TopicHandle']

#: rosbag2_storage_mcap's chunk size [bytes].
DEFAULT_CHUNK_SIZE = 768 * 1024
#: Library string of the MCAP header.
LIBRARY = 'panto_ros bag writer (mcap-python)'
#: Per-message overhead of a Message record inside a chunk [bytes] (opcode, length,
#: channel id, sequence, two times) plus its message-index entry; for size splitting.
_MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8 + 16


class Compression(enum.Enum):
    """MCAP chunk compression."""

    NONE = 'none'
    LZ4 = 'lz4'
    ZSTD = 'zstd'


_MCAP_COMPRESSION = {
    Compression.NONE: CompressionType.NONE,
    Compression.LZ4: CompressionType.LZ4,
    Compression.ZSTD: CompressionType.ZSTD,
}


class TopicHandle(NamedTuple):
    """A topic added to the writer; pass it to :meth:`BagWriter.write`."""

    index: int
    name: str
    type: str


class _Topic(NamedTuple):
    metadata: TopicMetadata
    definition: MessageDefinition


class _UnbufferedFile:
    """A write-only file whose every ``write`` reaches the OS at once.

    ``mcap.writer.Writer`` wraps ``RawIOBase`` objects in a ``BufferedWriter``; this class
    is deliberately not one. The MCAP writer writes whole chunks and records, so there are
    few large writes.
    """

    def __init__(self, path: Path) -> None:
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            written = os.write(self._fd, view)
            view = view[written:]
        self._pos += len(data)
        return len(data)

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered."""

    def close(self, *, sync: bool) -> None:
        if self._fd < 0:
            return
        try:
            if sync:
                os.fsync(self._fd)
        finally:
            os.close(self._fd)
            self._fd = -1


class _OpenFile(NamedTuple):
    path: Path
    stream: _UnbufferedFile
    mcap: McapWriter
    channel_ids: dict[int, int]


def _parse_compression(value: Compression | str) -> Compression:
    if isinstance(value, Compression):
        return value
    try:
        return Compression(str(value).lower() or 'none')
    except ValueError as exc:
        choices = ', '.join(c.value for c in Compression)
        raise ValueError(f'unknown compression {value!r}; choose one of {choices}') from exc


class BagWriter(OpenClose):
    """Writes a rosbag2-layout MCAP bag.

    Use as a context manager, or call :meth:`open` and :meth:`close`::

        with BagWriter('out/run1', compression='zstd') as bag:
            state = bag.add_topic('/panto/state', 'panto_msgs/msg/PantographState')
            bag.write(state, cdr_bytes, log_ns=receive_ns, publish_ns=stamp_ns)

    The constructor only stores options; the directory is created by :meth:`open`.

    Args:
        path: The bag directory to create; it must not exist (or be an empty directory).
        compression: ``'zstd'`` (default), ``'lz4'`` or ``'none'``: MCAP chunk compression.
        chunk_size: Uncompressed chunk size at which a chunk is written [bytes].
        max_bag_size_bytes: Split to a new file when the current one reaches this size
            [bytes]; 0 = never.
        max_bag_duration_ns: Split when the current file spans this much receive time
            [ns]; 0 = never.
        metadata_interval_s: Least wall time between provisional rewrites of
            ``metadata.yaml`` while recording [s].
        custom_data: ``custom_data`` of metadata.yaml (string to string).
        ros_distro: ``ros_distro`` of metadata.yaml; default ``$ROS_DISTRO`` or ``kilted``.
        ament_prefixes: Where to look for ``.msg`` files; default ``AMENT_PREFIX_PATH``.
        sync: ``fsync`` the files at close.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        compression: Compression | str = Compression.ZSTD,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        max_bag_size_bytes: int = 0,
        max_bag_duration_ns: int = 0,
        metadata_interval_s: float = 1.0,
        custom_data: Mapping[str, str] | None = None,
        ros_distro: str | None = None,
        ament_prefixes: Sequence[str | Path] | None = None,
        sync: bool = True,
    ) -> None:
        self._path = Path(path)
        self._compression = _parse_compression(compression)
        if chunk_size <= 0:
            raise ValueError(f'chunk_size must be > 0 bytes, got {chunk_size}')
        if max_bag_size_bytes < 0 or max_bag_duration_ns < 0:
            raise ValueError('max_bag_size_bytes and max_bag_duration_ns must be >= 0')
        self._chunk_size = chunk_size
        self._max_size = max_bag_size_bytes
        self._max_duration = max_bag_duration_ns
        self._metadata_interval_s = metadata_interval_s
        self._custom_data = dict(custom_data) if custom_data else None
        self._ros_distro = ros_distro or os.environ.get('ROS_DISTRO') or 'kilted'
        self._prefixes = ament_prefixes
        self._sync = sync
        self._topics: list[_Topic] = []
        self._by_name: dict[str, int] = {}
        self._counts: list[int] = []
        self._files: list[FileInformation] = []
        self._file: _OpenFile | None = None
        self._file_count = 0
        self._file_start = 0
        self._file_end = 0
        self._file_pending = 0
        self._file_last_tell = 0
        self._start = 0
        self._end = 0
        self._total = 0
        self._closed = False
        self._last_metadata = 0.0
        self._provisional: BagMetadata | None = None

    # -- properties --------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The bag directory."""
        return self._path

    @property
    def is_open(self) -> bool:
        """True between :meth:`open` and :meth:`close`."""
        return self._file is not None

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._total

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return {t.metadata.name: n for t, n in zip(self._topics, self._counts, strict=True)}

    @property
    def files(self) -> tuple[Path, ...]:
        """The MCAP files created so far."""
        return tuple(self._path / f.path for f in self._files) + (
            (self._file.path,) if self._file is not None else ()
        )

    # -- lifecycle ---------------------------------------------------------------------

    def open(self) -> Self:
        """Create the directory, the first MCAP file and a provisional metadata.yaml.

        Returns:
            The writer.

        Raises:
            BagWriterError: The directory exists and is not empty, or cannot be created.
        """
        if self._file is not None or self._closed:
            raise BagWriterError(f'{self._path}: writer already opened')
        try:
            if self._path.exists() and (not self._path.is_dir() or any(self._path.iterdir())):
                raise BagWriterError(f'{self._path}: output already exists')
            self._path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagWriterError(f'{self._path}: cannot create bag directory: {exc}') from exc
        self._open_file()
        self._write_metadata()
        return self

    def close(self) -> None:
        """Finish the current MCAP file (summary, indexes, footer) and metadata.yaml.

        Safe to call more than once; the second call does nothing.

        Raises:
            BagWriterError: A file cannot be finished or metadata.yaml cannot be written.
        """
        if self._file is None:
            self._closed = True
            return
        try:
            self._close_file()
        finally:
            self._closed = True
            self._write_metadata()

    # -- topics and messages -----------------------------------------------------------

    def add_topic(
        self,
        name: str,
        type_name: str,
        *,
        offered_qos_profiles: Sequence[QosProfile] = (),
        type_description_hash: str | None = None,
        definition: MessageDefinition | None = None,
        serialization_format: str = 'cdr',
    ) -> TopicHandle:
        """Declare a topic (its schema and channel are written at once).

        Args:
            name: The topic name, e.g. ``/panto/state``.
            type_name: ``pkg/msg/Type``.
            offered_qos_profiles: The publishers' QoS, for metadata and playback.
            type_description_hash: RIHS01 hash; ``None`` reads the installed one.
            definition: The schema; ``None`` builds it from the installed ``.msg`` files.
            serialization_format: Message encoding; rosbag2 uses ``cdr``.

        Returns:
            A handle for :meth:`write`.

        Raises:
            BagWriterError: The writer is not open, or the topic exists with another type.
        """
        if self._file is None:
            raise BagWriterError(f'{self._path}: add_topic on a writer that is not open')
        if name in self._by_name:
            index = self._by_name[name]
            known = self._topics[index].metadata
            if known.type != type_name:
                raise BagWriterError(
                    f'{self._path}: topic {name!r} already has type {known.type!r}, '
                    f'not {type_name!r}'
                )
            return TopicHandle(index, name, type_name)
        if definition is None:
            definition = full_definition(type_name, prefixes=self._prefixes)
        if type_description_hash is None:
            type_description_hash = type_hash(type_name, prefixes=self._prefixes)
        metadata = TopicMetadata(
            name=name,
            type=type_name,
            serialization_format=serialization_format,
            offered_qos_profiles=tuple(offered_qos_profiles),
            type_description_hash=type_description_hash,
        )
        index = len(self._topics)
        self._topics.append(_Topic(metadata, definition))
        self._by_name[name] = index
        self._counts.append(0)
        self._register(self._file, index)
        return TopicHandle(index, name, type_name)

    def topic(self, name: str) -> TopicHandle | None:
        """The handle of a topic already added, or ``None``."""
        index = self._by_name.get(name)
        if index is None:
            return None
        return TopicHandle(index, name, self._topics[index].metadata.type)

    def write(
        self, topic: TopicHandle, data: bytes, *, log_ns: int, publish_ns: int | None = None
    ) -> None:
        """Append one serialized message.

        Args:
            topic: From :meth:`add_topic`.
            data: The CDR bytes as received (encapsulation header included).
            log_ns: Receive time [ns since the epoch].
            publish_ns: Publish time [ns]; ``None`` = ``log_ns``.

        Raises:
            BagWriterError: The writer is not open or the file cannot be written.
        """
        if self._file is None:
            raise BagWriterError(f'{self._path}: write on a writer that is not open')
        if self._needs_split(log_ns):
            self._close_file()
            self._open_file()
        file = self._file
        try:
            file.mcap.add_message(
                file.channel_ids[topic.index],
                log_time=log_ns,
                data=data,
                publish_time=log_ns if publish_ns is None else publish_ns,
                sequence=0,
            )
        except OSError as exc:
            raise BagWriterError(f'{file.path}: cannot write: {exc}') from exc
        if self._total == 0:
            self._start = self._end = log_ns
        else:
            self._start = min(self._start, log_ns)
            self._end = max(self._end, log_ns)
        if self._file_count == 0:
            self._file_start = self._file_end = log_ns
        else:
            self._file_start = min(self._file_start, log_ns)
            self._file_end = max(self._file_end, log_ns)
        self._counts[topic.index] += 1
        self._total += 1
        self._file_count += 1
        self._file_pending += len(data) + _MESSAGE_OVERHEAD
        tell = file.stream.tell()
        if tell != self._file_last_tell:
            # A chunk (holding every message so far) reached the OS: what a reader would
            # find after a crash now is exactly the current state.
            self._file_last_tell = tell
            self._file_pending = 0
            self._provisional = self._metadata()
            if time.monotonic() - self._last_metadata >= self._metadata_interval_s:
                self._write_metadata(self._provisional)

    # -- internals ---------------------------------------------------------------------

    def _needs_split(self, log_ns: int) -> bool:
        if self._file_count == 0:
            return False
        size = self._file_last_tell + self._file_pending
        if self._max_size and size >= self._max_size:
            return True
        return bool(self._max_duration and log_ns - self._file_start >= self._max_duration)

    def _open_file(self) -> None:
        number = len(self._files)
        path = self._path / f'{self._path.name}_{number}.mcap'
        try:
            stream = _UnbufferedFile(path)
        except OSError as exc:
            raise BagWriterError(f'{path}: cannot create: {exc}') from exc
        mcap = McapWriter(
            stream,  # type: ignore[arg-type]
            chunk_size=self._chunk_size,
            compression=_MCAP_COMPRESSION[self._compression],
            index_types=IndexType.ALL,
            repeat_channels=True,
            repeat_schemas=True,
            use_chunking=True,
            use_statistics=True,
            use_summary_offsets=True,
        )
        file = _OpenFile(path, stream, mcap, {})
        try:
            mcap.start(profile='ros2', library=LIBRARY)
            for index in range(len(self._topics)):
                self._register(file, index)
            mcap.add_metadata(
                'rosbag2', {'serialized_metadata': dump_serialized_metadata(self._metadata())}
            )
        except OSError as exc:
            stream.close(sync=False)
            raise BagWriterError(f'{path}: cannot write: {exc}') from exc
        self._file = file
        self._file_count = 0
        self._file_pending = 0
        self._file_last_tell = stream.tell()
        self._file_start = self._file_end = 0

    def _register(self, file: _OpenFile, index: int) -> None:
        topic = self._topics[index]
        schema_id = file.mcap.register_schema(
            name=topic.definition.type_name,
            encoding=topic.definition.encoding,
            data=topic.definition.text.encode('utf-8'),
        )
        file.channel_ids[index] = file.mcap.register_channel(
            topic=topic.metadata.name,
            message_encoding=topic.metadata.serialization_format,
            schema_id=schema_id,
            metadata={
                'offered_qos_profiles': dump_qos_profiles(topic.metadata.offered_qos_profiles),
                'topic_type_hash': topic.metadata.type_description_hash,
            },
        )

    def _close_file(self) -> None:
        file = self._file
        if file is None:
            return
        self._file = None
        self._files.append(self._file_information(file))
        try:
            file.mcap.add_metadata(
                'rosbag2', {'serialized_metadata': dump_serialized_metadata(self._metadata())}
            )
            file.mcap.finish()
        except OSError as exc:
            raise BagWriterError(f'{file.path}: cannot finish: {exc}') from exc
        finally:
            file.stream.close(sync=self._sync)

    def _file_information(self, file: _OpenFile) -> FileInformation:
        """metadata.yaml's entry of ``file``, the current one (finished or not)."""
        return FileInformation(
            path=file.path.name,
            starting_time_ns=self._file_start,
            duration_ns=self._file_end - self._file_start,
            message_count=self._file_count,
        )

    def _metadata(self) -> BagMetadata:
        files = list(self._files)
        if self._file is not None:
            files.append(self._file_information(self._file))
        return BagMetadata(
            duration_ns=self._end - self._start,
            starting_time_ns=self._start,
            message_count=self._total,
            topics_with_message_count=tuple(
                TopicInformation(t.metadata, n)
                for t, n in zip(self._topics, self._counts, strict=True)
            ),
            relative_file_paths=tuple(f.path for f in files),
            files=tuple(files),
            custom_data=self._custom_data,
            ros_distro=self._ros_distro,
        )

    def _write_metadata(self, metadata: BagMetadata | None = None) -> None:
        try:
            write_metadata(self._metadata() if metadata is None else metadata, self._path)
        except OSError as exc:
            raise BagWriterError(f'{self._path}: cannot write metadata.yaml: {exc}') from exc
        self._last_metadata = time.monotonic()
