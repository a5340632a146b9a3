"""Low-level MCAP file scanning that survives a writer killed mid-file.

The ``mcap`` library's readers need the summary (or raise on the first torn record), so
the bag reader walks the records itself: a file is read through its summary when it has
a valid footer, and otherwise by scanning the data section record by record, stopping at
the first record that does not fit in the file (the torn last chunk of a killed writer).
Record bodies are parsed with :mod:`mcap.records`; messages inside chunks are unpacked
here with :mod:`struct`, which is several times faster than building record objects.
"""

from __future__ import annotations

import mmap
import struct
import zlib
from collections.abc import Iterator
from io import BytesIO
from pathlib import Path
from typing import NamedTuple

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
)

from panto_ros.bag._lifecycle import OpenClose
from panto_ros.bag.errors import BagFormatError, BagTruncatedError

__all__ = ['MAGIC', 'McapFile', 'RawRecord', 'ScanResult']

MAGIC = b'\x89MCAP0\r\n'
_RECORD_HEAD = struct.Struct('<BQ')
_MESSAGE_HEAD = struct.Struct('<HIQQ')
_FOOTER_SIZE = 1 + 8 + 8 + 8 + 4


class RawRecord(NamedTuple):
    """One message as stored: channel id, times [ns], CDR bytes."""

    channel_id: int
    log_ns: int
    publish_ns: int
    data: bytes


class ScanResult(NamedTuple):
    """What a file holds, from its summary or from a scan.

    Attributes:
        header: The MCAP header (profile, library).
        schemas: By id.
        channels: By id.
        counts: Messages per channel id.
        start_ns: Earliest log time (0 if no message).
        end_ns: Latest log time (0 if no message).
        chunk_count: Complete chunks.
        compressions: Chunk compressions seen (``''`` = none).
        metadata: The last ``rosbag2`` metadata record's map, if any.
        complete: The file has its footer and summary.
        problem: Why it is incomplete (``None`` when complete).
        data_end: Offset where the readable data ends [bytes].
    """

    header: Header
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int
    end_ns: int
    chunk_count: int
    compressions: frozenset[str]
    metadata: dict[str, str] | None
    complete: bool
    problem: str | None
    data_end: int


def _stream(data: bytes | memoryview) -> ReadDataStream:
    return ReadDataStream(BytesIO(bytes(data)))


def _decompress(chunk: Chunk, where: str) -> bytes:
    if chunk.compression == '':
        data = chunk.data
    elif chunk.compression == 'zstd':
        import zstandard

        data = zstandard.ZstdDecompressor().decompress(
            chunk.data, max_output_size=chunk.uncompressed_size
        )
    elif chunk.compression == 'lz4':
        import lz4.frame

        data = lz4.frame.decompress(chunk.data)
    else:
        raise BagFormatError(f'{where}: unsupported chunk compression {chunk.compression!r}')
    if len(data) != chunk.uncompressed_size:
        raise BagFormatError(
            f'{where}: chunk decompresses to {len(data)} bytes, header says '
            f'{chunk.uncompressed_size}'
        )
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise BagFormatError(f'{where}: chunk CRC mismatch')
    return data


class McapFile(OpenClose):
    """One MCAP file, memory-mapped. Use as a context manager.

    Args:
        path: The ``.mcap`` file.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file: object | None = None
        self._map: mmap.mmap | None = None
        self._size = 0

    @property
    def size(self) -> int:
        """File size [bytes]."""
        return self._size

    def open(self) -> None:
        """Map the file and check its magic.

        Raises:
            BagTruncatedError: The file is shorter than the magic and header.
            BagFormatError: The magic is wrong or the file cannot be read.
        """
        try:
            stream = self.path.open('rb')
        except OSError as exc:
            raise BagFormatError(f'{self.path}: cannot open: {exc.strerror or exc}') from exc
        self._file = stream
        try:
            self._size = self.path.stat().st_size
            if self._size > 0:
                self._map = mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
        except (OSError, ValueError) as exc:
            self.close()
            raise BagFormatError(f'{self.path}: cannot read: {exc}') from exc
        head = self._bytes(0, min(self._size, len(MAGIC)))
        if head != MAGIC[: len(head)]:
            self.close()
            raise BagFormatError(
                f'{self.path}: not an MCAP file (starts with {head!r}, '
                f'expected the MCAP magic {MAGIC!r})'
            )
        if self._size < len(MAGIC) + _RECORD_HEAD.size:
            self.close()
            raise BagTruncatedError(
                f'{self.path}: truncated MCAP file: {self._size} bytes, ends before the header'
            )

    def close(self) -> None:
        """Unmap and close."""
        if self._map is not None:
            self._map.close()
            self._map = None
        if self._file is not None:
            self._file.close()  # type: ignore[attr-defined]
            self._file = None

    def _bytes(self, start: int, stop: int) -> bytes:
        if self._map is None:
            return b''
        return self._map[start:stop]

    def _records(self, start: int, stop: int) -> Iterator[tuple[int, int, int, int]]:
        """Yield ``(opcode, offset, body_start, body_end)``; stops at a torn record."""
        pos = start
        while pos < stop:
            if pos + _RECORD_HEAD.size > stop:
                raise _Torn(pos, 'record header')
            opcode, length = _RECORD_HEAD.unpack(self._bytes(pos, pos + _RECORD_HEAD.size))
            body = pos + _RECORD_HEAD.size
            if body + length > stop:
                raise _Torn(pos, _opcode_name(opcode))
            yield opcode, pos, body, body + length
            pos = body + length

    def _header(self) -> tuple[Header, int]:
        start = len(MAGIC)
        try:
            opcode, _, body, end = next(self._records(start, self._size))
        except _Torn as torn:
            raise BagTruncatedError(
                f'{self.path}: truncated MCAP file: ends inside the {torn.what} at byte '
                f'{torn.offset}'
            ) from None
        if opcode != Opcode.HEADER:
            raise BagFormatError(
                f'{self.path}: first record is {_opcode_name(opcode)}, not Header'
            )
        return Header.read(_stream(self._bytes(body, end))), end

    def _footer(self) -> Footer | None:
        if self._size < len(MAGIC) * 2 + _FOOTER_SIZE:
            return None
        if self._bytes(self._size - len(MAGIC), self._size) != MAGIC:
            return None
        pos = self._size - len(MAGIC) - _FOOTER_SIZE
        opcode, length = _RECORD_HEAD.unpack(self._bytes(pos, pos + _RECORD_HEAD.size))
        if opcode != Opcode.FOOTER or length != _FOOTER_SIZE - _RECORD_HEAD.size:
            return None
        return Footer.read(_stream(self._bytes(pos + _RECORD_HEAD.size, pos + _FOOTER_SIZE)))

    def scan(self) -> ScanResult:
        """Read the summary, or scan the data section when there is none.

        Returns:
            What the file holds.

        Raises:
            BagTruncatedError: The file ends before its header is complete.
            BagFormatError: The profile is not ``ros2`` or a record cannot be parsed.
        """
        header, data_start = self._header()
        if header.profile != 'ros2':
            raise BagFormatError(
                f'{self.path}: MCAP profile is {header.profile!r}, not ros2 (not a ROS 2 bag)'
            )
        footer = self._footer()
        if footer is not None and footer.summary_start:
            try:
                return self._from_summary(header, footer)
            except (McapError, struct.error, ValueError, _Torn):
                pass  # a damaged summary: scan the data instead
        return self._from_scan(header, data_start)

    def _from_summary(self, header: Header, footer: Footer) -> ScanResult:
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        stats: Statistics | None = None
        chunks: list[ChunkIndex] = []
        metadata_offsets: list[MetadataIndex] = []
        stop = self._size - len(MAGIC) - _FOOTER_SIZE
        for opcode, _, body, end in self._records(footer.summary_start, stop):
            if opcode == Opcode.SCHEMA:
                schema = Schema.read(_stream(self._bytes(body, end)))
                schemas[schema.id] = schema
            elif opcode == Opcode.CHANNEL:
                channel = Channel.read(_stream(self._bytes(body, end)))
                channels[channel.id] = channel
            elif opcode == Opcode.STATISTICS:
                stats = Statistics.read(_stream(self._bytes(body, end)))
            elif opcode == Opcode.CHUNK_INDEX:
                chunks.append(ChunkIndex.read(_stream(self._bytes(body, end))))
            elif opcode == Opcode.METADATA_INDEX:
                metadata_offsets.append(MetadataIndex.read(_stream(self._bytes(body, end))))
        if stats is None:
            raise ValueError('no statistics in summary')
        metadata = None
        for index in metadata_offsets:
            if index.name == 'rosbag2':
                start = index.offset + _RECORD_HEAD.size
                record = Metadata.read(_stream(self._bytes(start, index.offset + index.length)))
                metadata = dict(record.metadata)
        return ScanResult(
            header=header,
            schemas=schemas,
            channels=channels,
            counts=dict(stats.channel_message_counts),
            start_ns=stats.message_start_time,
            end_ns=stats.message_end_time,
            chunk_count=stats.chunk_count,
            compressions=frozenset(c.compression for c in chunks),
            metadata=metadata,
            complete=True,
            problem=None,
            data_end=footer.summary_start,
        )

    def _from_scan(self, header: Header, data_start: int) -> ScanResult:
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        counts: dict[int, int] = {}
        start_ns = end_ns = 0
        first = True
        chunk_count = 0
        compressions: set[str] = set()
        metadata: dict[str, str] | None = None
        problem: str | None = None
        data_end = data_start
        for kind, item in self._data_items(data_start):
            if kind == 'end':
                problem, data_end = item  # type: ignore[misc]
                break
            if kind == 'chunk':
                chunk_count += 1
                compressions.add(item)  # type: ignore[arg-type]
            elif kind == 'schema':
                schemas[item.id] = item  # type: ignore[union-attr]
            elif kind == 'channel':
                channels[item.id] = item  # type: ignore[union-attr]
            elif kind == 'metadata':
                if item.name == 'rosbag2':  # type: ignore[union-attr]
                    metadata = dict(item.metadata)  # type: ignore[union-attr]
            elif kind == 'message':
                record: RawRecord = item  # type: ignore[assignment]
                counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
                if first:
                    start_ns = end_ns = record.log_ns
                    first = False
                else:
                    start_ns = min(start_ns, record.log_ns)
                    end_ns = max(end_ns, record.log_ns)
        return ScanResult(
            header=header,
            schemas=schemas,
            channels=channels,
            counts=counts,
            start_ns=start_ns,
            end_ns=end_ns,
            chunk_count=chunk_count,
            compressions=frozenset(compressions),
            metadata=metadata,
            complete=False,
            problem=problem
            or f'{self.path}: no valid summary or footer (the writer did not finish); read '
            'up to the end of the data section',
            data_end=data_end,
        )

    def _data_items(self, data_start: int) -> Iterator[tuple[str, object]]:
        """Walk the data section: ('chunk', compression), ('schema'|'channel'|'metadata'|
        'message', record) and finally ('end', (problem or None, offset))."""
        pos = data_start
        try:
            for opcode, offset, body, end in self._records(data_start, self._size):
                pos = offset
                if opcode == Opcode.CHUNK:
                    chunk = Chunk.read(_stream(self._bytes(body, end)))
                    try:
                        data = _decompress(chunk, f'{self.path} at byte {offset}')
                    except BagFormatError as exc:
                        yield 'end', (f'{exc}; data after it ignored', offset)
                        return
                    except Exception as exc:  # noqa: BLE001 - any codec error = damaged chunk
                        yield (
                            'end',
                            (
                                f'{self.path}: chunk at byte {offset} cannot be decompressed '
                                f'({exc}); data after it ignored',
                                offset,
                            ),
                        )
                        return
                    try:
                        items = list(_chunk_items(data))
                    except (BagFormatError, McapError, struct.error) as exc:
                        yield (
                            'end',
                            (
                                f'{self.path}: chunk at byte {offset} is damaged ({exc}); data '
                                'after it ignored',
                                offset,
                            ),
                        )
                        return
                    yield 'chunk', chunk.compression
                    yield from items
                elif opcode == Opcode.MESSAGE:
                    yield 'message', _message(self._bytes(body, end))
                elif opcode == Opcode.SCHEMA:
                    yield 'schema', Schema.read(_stream(self._bytes(body, end)))
                elif opcode == Opcode.CHANNEL:
                    yield 'channel', Channel.read(_stream(self._bytes(body, end)))
                elif opcode == Opcode.METADATA:
                    yield 'metadata', Metadata.read(_stream(self._bytes(body, end)))
                elif opcode in (Opcode.DATA_END, Opcode.FOOTER):
                    yield (
                        'end',
                        (
                            None if opcode == Opcode.DATA_END else 'no data end record',
                            offset,
                        ),
                    )
                    return
                pos = end
        except _Torn as torn:
            yield (
                'end',
                (
                    f'{self.path}: file ends inside a {torn.what} at byte {torn.offset} of '
                    f'{self._size} (no summary or footer: the writer did not finish); '
                    f'read up to the last complete chunk',
                    torn.offset,
                ),
            )
            return
        yield (
            'end',
            (
                f'{self.path}: no summary or footer (the writer did not finish)',
                pos,
            ),
        )

    def messages(self) -> Iterator[tuple[str, object]]:
        """Walk the data section in file order, yielding schemas, channels and messages.

        Yields:
            ``('schema', Schema)``, ``('channel', Channel)``, ``('message', RawRecord)``,
            and last ``('problem', str)`` if the walk ended early on damaged data.
        """
        _, data_start = self._header()
        for kind, item in self._data_items(data_start):
            if kind in ('schema', 'channel', 'message'):
                yield kind, item
            elif kind == 'end':
                problem = item[0]  # type: ignore[index]
                if problem is not None:
                    yield 'problem', problem


def _message(body: bytes) -> RawRecord:
    channel_id, _, log_ns, publish_ns = _MESSAGE_HEAD.unpack_from(body)
    return RawRecord(channel_id, log_ns, publish_ns, body[_MESSAGE_HEAD.size :])


def _chunk_items(data: bytes) -> Iterator[tuple[str, object]]:
    pos = 0
    size = len(data)
    head = _RECORD_HEAD.size
    mhead = _MESSAGE_HEAD.size
    unpack_head = _RECORD_HEAD.unpack_from
    unpack_message = _MESSAGE_HEAD.unpack_from
    while pos + head <= size:
        opcode, length = unpack_head(data, pos)
        body = pos + head
        end = body + length
        if end > size:
            raise BagFormatError(f'record overruns its chunk at byte {pos} of the chunk')
        if opcode == Opcode.MESSAGE:
            channel_id, _, log_ns, publish_ns = unpack_message(data, body)
            yield 'message', RawRecord(channel_id, log_ns, publish_ns, data[body + mhead : end])
        elif opcode == Opcode.SCHEMA:
            yield 'schema', Schema.read(_stream(data[body:end]))
        elif opcode == Opcode.CHANNEL:
            yield 'channel', Channel.read(_stream(data[body:end]))
        pos = end


def _opcode_name(opcode: int) -> str:
    try:
        return f'{Opcode(opcode).name.title().replace("_", "")} record'
    except ValueError:
        return f'record of unknown opcode {opcode:#04x}'


class _Torn(Exception):  # noqa: N818 - internal control flow, not an error to users
    """A record runs past the end of the file."""

    def __init__(self, offset: int, what: str) -> None:
        super().__init__(offset, what)
        self.offset = offset
        self.what = what
