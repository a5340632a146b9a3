"""Bag reader: a rosbag2-layout directory or a bare ``.mcap`` file.

Opening rules (see ``docs/bags.md``):

- a directory with ``metadata.yaml``: the files it lists (plus any other ``.mcap`` in the
  directory, with a warning); counts, times, types and QoS are taken from the MCAP files
  themselves, and a disagreement with metadata.yaml is reported as a problem;
- a directory without ``metadata.yaml`` (or with an unreadable one): every ``*.mcap`` in
  it, in split order, with a :class:`~panto_ros.bag.errors.BagWarning` — the MCAP files
  carry everything needed (rosbag2 itself would refuse; ``ros2 bag reindex`` would
  rebuild the yaml);
- a bare ``.mcap`` file: read alone, from its summary, as rosbag2 does.

A file without summary and footer (writer killed with SIGKILL, power cut) is scanned up
to the last complete chunk; the bag is then *incomplete* (:attr:`BagReader.complete` is
false) and each problem is in :attr:`BagReader.problems` and issued as a ``BagWarning``.
A file that ends before its first record, or that is not MCAP at all, raises.

Messages are yielded in file order, which for this project's recorder is receive order.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple, Self

from panto_ros.bag._lifecycle import OpenClose
from panto_ros.bag._mcap import McapFile, RawRecord, ScanResult
from panto_ros.bag.definitions import MessageDefinition
from panto_ros.bag.errors import (
    BagError,
    BagMetadataError,
    BagNotFoundError,
    BagTopicError,
    BagWarning,
)
from panto_ros.bag.metadata import (
    METADATA_FILENAME,
    BagMetadata,
    QosProfile,
    load_metadata,
    load_qos_profiles,
)

if TYPE_CHECKING:
    import numpy as np

__all__ = ['BagReader', 'FileSummary', 'RawMessage', 'TopicInfo', 'open_bag', 'read_arrays']


class RawMessage(NamedTuple):
    """One stored message.

    Attributes:
        topic: Topic name.
        log_ns: Receive time [ns since the epoch].
        publish_ns: Publish time [ns]: the header stamp (simulation time) for stamped
            types recorded by this project, else the send time.
        data: CDR bytes, encapsulation header included.
    """

    topic: str
    log_ns: int
    publish_ns: int
    data: bytes


class TopicInfo(NamedTuple):
    """One topic of a bag.

    Attributes:
        name: Topic name.
        type: ``pkg/msg/Type`` (from the schema name; ``''`` if the channel has no schema).
        serialization_format: Message encoding, ``cdr``.
        message_count: Messages in the readable part of the bag.
        offered_qos_profiles: The publishers' QoS as recorded.
        type_description_hash: RIHS01 hash or ``''``.
        definition: The schema (encoding ``''`` = no definition in the bag).
    """

    name: str
    type: str
    serialization_format: str
    message_count: int
    offered_qos_profiles: tuple[QosProfile, ...]
    type_description_hash: str
    definition: MessageDefinition


class FileSummary(NamedTuple):
    """One storage file.

    Attributes:
        path: The file.
        size: Its size [bytes].
        message_count: Messages readable from it.
        start_ns: Earliest receive time [ns] (0 when empty).
        end_ns: Latest receive time [ns] (0 when empty).
        chunk_count: Complete chunks.
        compressions: Chunk compressions used (``'none'`` for uncompressed chunks).
        library: The writer's library string from the MCAP header.
        complete: The file has its summary and footer.
        problem: Why it is incomplete, or ``None``.
    """

    path: Path
    size: int
    message_count: int
    start_ns: int
    end_ns: int
    chunk_count: int
    compressions: tuple[str, ...]
    library: str
    complete: bool
    problem: str | None


_SPLIT_RE = re.compile(r'_(\d+)\.mcap$')


def _split_key(path: Path) -> tuple[str, int, str]:
    match = _SPLIT_RE.search(path.name)
    if match is None:
        return (path.name, -1, path.name)
    return (path.name[: match.start()], int(match[1]), path.name)


class BagReader(OpenClose):
    """Reads a bag. The constructor does no I/O; use ``with`` or :meth:`open`.

    Args:
        path: A bag directory or an ``.mcap`` file.
        warn: Issue each problem found at open as a :class:`BagWarning`.
    """

    def __init__(self, path: str | Path, *, warn: bool = True) -> None:
        self._path = Path(path)
        self._warn = warn
        self._opened = False
        self._metadata: BagMetadata | None = None
        self._files: list[tuple[McapFile, ScanResult]] = []
        self._topics: dict[str, TopicInfo] = {}
        self._problems: list[str] = []

    # -- lifecycle ---------------------------------------------------------------------

    def open(self) -> Self:
        """Locate the files, read metadata.yaml and each file's summary (or scan it).

        Returns:
            The reader.

        Raises:
            BagNotFoundError: No such path, or a directory with no MCAP file.
            BagFormatError: A file is not MCAP of the ros2 profile.
            BagTruncatedError: A file ends before anything can be read from it.
        """
        if self._opened:
            return self
        paths = self._locate()
        try:
            for path in paths:
                file = McapFile(path)
                file.open()
                try:
                    scan = file.scan()
                except BaseException:
                    file.close()
                    raise
                self._files.append((file, scan))
                if scan.problem is not None:
                    self._problems.append(scan.problem)
            self._build_topics()
            self._check_metadata()
        except BaseException:
            self.close()
            raise
        self._opened = True
        if self._warn:
            for problem in self._problems:
                warnings.warn(problem, BagWarning, stacklevel=2)
        return self

    def close(self) -> None:
        """Close the files."""
        for file, _ in self._files:
            file.close()
        self._files = []
        self._opened = False

    # -- what is in the bag ------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The path given."""
        return self._path

    @property
    def metadata(self) -> BagMetadata | None:
        """metadata.yaml as read, or ``None`` (bare file, or no/unreadable yaml)."""
        return self._metadata

    @property
    def files(self) -> tuple[FileSummary, ...]:
        """The storage files, in order."""
        out = []
        for file, scan in self._files:
            out.append(
                FileSummary(
                    path=file.path,
                    size=file.size,
                    message_count=sum(scan.counts.values()),
                    start_ns=scan.start_ns,
                    end_ns=scan.end_ns,
                    chunk_count=scan.chunk_count,
                    compressions=tuple(sorted(c or 'none' for c in scan.compressions)),
                    library=scan.header.library,
                    complete=scan.complete,
                    problem=scan.problem,
                )
            )
        return tuple(out)

    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topics by name, in order of first appearance."""
        return dict(self._topics)

    @property
    def message_count(self) -> int:
        """Messages readable."""
        return sum(t.message_count for t in self._topics.values())

    @property
    def start_ns(self) -> int:
        """Earliest receive time [ns since the epoch]; 0 for an empty bag."""
        starts = [s.start_ns for _, s in self._files if sum(s.counts.values())]
        return min(starts) if starts else 0

    @property
    def end_ns(self) -> int:
        """Latest receive time [ns since the epoch]; 0 for an empty bag."""
        ends = [s.end_ns for _, s in self._files if sum(s.counts.values())]
        return max(ends) if ends else 0

    @property
    def duration_ns(self) -> int:
        """``end_ns - start_ns`` [ns]."""
        return self.end_ns - self.start_ns

    @property
    def size(self) -> int:
        """Total size of the storage files [bytes]."""
        return sum(file.size for file, _ in self._files)

    @property
    def complete(self) -> bool:
        """True when every file has its summary and footer (the writer finished)."""
        return all(s.complete for _, s in self._files)

    @property
    def problems(self) -> tuple[str, ...]:
        """Human-readable descriptions of what is wrong (empty for a good bag)."""
        return tuple(self._problems)

    def topic(self, name: str) -> TopicInfo:
        """One topic.

        Raises:
            BagTopicError: The topic is not in the bag.
        """
        try:
            return self._topics[name]
        except KeyError:
            known = ', '.join(self._topics) or 'none'
            raise BagTopicError(
                f'{self._path}: topic {name!r} is not in the bag (topics: {known})'
            ) from None

    # -- messages ----------------------------------------------------------------------

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        """Iterate the stored messages in file order (receive order for our recorder).

        Args:
            topics: Only these topics; ``None`` = all.

        Yields:
            Raw messages.

        Raises:
            BagTopicError: A topic asked for is not in the bag.
            BagError: The reader is not open.
        """
        if not self._opened:
            raise BagError(f'{self._path}: reader is not open')
        wanted: set[str] | None = None
        if topics is not None:
            wanted = set(topics)
            for name in wanted:
                self.topic(name)
        for file, scan in self._files:
            channel_topics: dict[int, str] = {}
            for kind, item in file.messages():
                if kind == 'problem':
                    if scan.complete or item != scan.problem:
                        # Damage the summary did not show: say so, never stop silently.
                        problem = f'{item} (the summary promised more messages)'
                        if problem not in self._problems:
                            self._problems.append(problem)
                        warnings.warn(problem, BagWarning, stacklevel=2)
                elif kind == 'channel':
                    channel_topics[item.id] = item.topic  # type: ignore[attr-defined]
                elif kind == 'message':
                    record: RawRecord = item  # type: ignore[assignment]
                    name = channel_topics.get(record.channel_id)
                    if name is None or (wanted is not None and name not in wanted):
                        continue
                    yield RawMessage(name, record.log_ns, record.publish_ns, record.data)

    # -- internals ---------------------------------------------------------------------

    def _locate(self) -> list[Path]:
        path = self._path
        if not path.exists():
            raise BagNotFoundError(f'{path}: no such bag directory or file')
        if path.is_file():
            return [path]
        yaml_path = path / METADATA_FILENAME
        on_disk = sorted(path.glob('*.mcap'), key=_split_key)
        if yaml_path.exists():
            try:
                self._metadata = load_metadata(yaml_path)
            except BagMetadataError as exc:
                self._problems.append(f'{exc}; read from the .mcap files alone')
        else:
            self._problems.append(
                f'{path}: no {METADATA_FILENAME}; read from the .mcap files alone'
            )
        if self._metadata is None:
            if not on_disk:
                raise BagNotFoundError(
                    f'{path}: not a bag: no {METADATA_FILENAME} and no .mcap file'
                )
            return on_disk
        if self._metadata.storage_identifier != 'mcap':
            raise BagMetadataError(
                f'{yaml_path}: storage_identifier is '
                f'{self._metadata.storage_identifier!r}; only mcap is supported'
            )
        listed: list[Path] = []
        for name in self._metadata.relative_file_paths:
            candidate = path / Path(name).name
            if not candidate.is_file():
                raise BagNotFoundError(f'{yaml_path}: lists {name!r}, which is not in {path}')
            listed.append(candidate)
        extra = [p for p in on_disk if p not in listed]
        for p in extra:
            self._problems.append(f'{p}: not listed in {METADATA_FILENAME}; read as well')
        if not listed and not extra:
            raise BagNotFoundError(f'{path}: {METADATA_FILENAME} lists no file and no .mcap')
        return sorted(listed + extra, key=_split_key)

    def _build_topics(self) -> None:
        counts: dict[str, int] = {}
        infos: dict[str, TopicInfo] = {}
        yaml_topics = {}
        if self._metadata is not None:
            yaml_topics = {
                t.topic_metadata.name: t.topic_metadata
                for t in self._metadata.topics_with_message_count
            }
        for file, scan in self._files:
            for channel_id, channel in scan.channels.items():
                counts[channel.topic] = counts.get(channel.topic, 0) + scan.counts.get(
                    channel_id, 0
                )
                if channel.topic in infos:
                    continue
                schema = scan.schemas.get(channel.schema_id)
                fallback = yaml_topics.get(channel.topic)
                if schema is not None:
                    type_name = schema.name
                    definition = MessageDefinition(
                        schema.name, schema.encoding, schema.data.decode('utf-8', 'replace')
                    )
                else:
                    type_name = fallback.type if fallback is not None else ''
                    definition = MessageDefinition(type_name, '', '')
                try:
                    qos = load_qos_profiles(channel.metadata.get('offered_qos_profiles', ''))
                except ValueError as exc:
                    self._problems.append(
                        f'{file.path}: topic {channel.topic!r}: bad offered_qos_profiles ({exc})'
                    )
                    qos = ()
                if not qos and fallback is not None:
                    qos = fallback.offered_qos_profiles
                digest = channel.metadata.get('topic_type_hash', '')
                if not digest and fallback is not None:
                    digest = fallback.type_description_hash
                if definition.encoding not in ('ros2msg', 'ros2idl') or not definition.text:
                    self._problems.append(
                        f'{file.path}: topic {channel.topic!r} has type {type_name or "?"!r} '
                        f'with no definition in the bag (schema encoding '
                        f'{definition.encoding!r}); decoding needs the installed interfaces'
                    )
                infos[channel.topic] = TopicInfo(
                    name=channel.topic,
                    type=type_name,
                    serialization_format=channel.message_encoding,
                    message_count=0,
                    offered_qos_profiles=tuple(qos),
                    type_description_hash=digest,
                    definition=definition,
                )
        self._topics = {
            name: info._replace(message_count=counts[name]) for name, info in infos.items()
        }

    def _check_metadata(self) -> None:
        if self._metadata is None:
            return
        complete = all(s.complete for _, s in self._files)
        for entry in self._metadata.topics_with_message_count:
            name = entry.topic_metadata.name
            have = self._topics[name].message_count if name in self._topics else 0
            if have != entry.message_count:
                why = (
                    'metadata.yaml is provisional (the recording did not finish)'
                    if not complete
                    else 'metadata.yaml disagrees with the files'
                )
                self._problems.append(
                    f'{self._path}: {METADATA_FILENAME} counts {entry.message_count} messages '
                    f'on {name!r}, the files hold {have} ({why})'
                )


def open_bag(path: str | Path, *, warn: bool = True) -> BagReader:
    """Open a bag (directory or ``.mcap``); close it with ``close()`` or use ``with``.

    Args:
        path: The bag.
        warn: Issue problems found as :class:`BagWarning`.

    Returns:
        An open reader.
    """
    return BagReader(path, warn=warn).open()


def read_arrays(
    bag: str | Path | BagReader, topic: str, *, fields: Sequence[str] | None = None
) -> dict[str, np.ndarray]:
    """Turn the messages of one topic into numpy arrays, one per (flattened) field.

    Nested fields are flattened with ``'.'`` (``header.frame_id``,
    ``header.stamp.sec``); every ``builtin_interfaces/Time``/``Duration`` field also gives
    a float seconds array under its own name (``header.stamp`` [s]). ``log_time_ns`` and
    ``publish_time_ns`` [ns] are added. Numbers keep their ROS type (``float64`` ->
    ``float64``, ``uint64`` -> ``uint64``, ``bool`` -> ``bool``), strings become numpy
    string arrays, fixed-size numeric arrays become 2-D arrays, and other sequences
    become object arrays (one element per message).

    Decoding uses the ``rosbags`` type store built from the bag's own schemas (falling
    back to the installed ``.msg`` files when the bag has no definition).

    Args:
        bag: A bag path or an open reader.
        topic: The topic.
        fields: Keep only these keys (after flattening); ``None`` = all.

    Returns:
        Arrays of equal length (the message count).

    Raises:
        BagTopicError: The topic is not in the bag.
        BagTypeError: Its type cannot be decoded.
    """
    from panto_ros.bag.decode import topic_arrays

    if isinstance(bag, BagReader):
        return topic_arrays(bag, topic, fields=fields)
    with BagReader(bag) as reader:
        return topic_arrays(reader, topic, fields=fields)
