"""A ``ros2 bag info``-like summary of a bag."""

from __future__ import annotations

import datetime

from panto_ros.bag.reader import BagReader

__all__ = ['format_info', 'format_size', 'format_stamp']


def format_size(size: int) -> str:
    """Bytes in rosbag2's style: ``512 B``, ``16.5 KiB``, ``1.2 MiB`` ..."""
    value = float(size)
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if value < 1024 or unit == 'GiB':
            return f'{size} B' if unit == 'B' else f'{value:.1f} {unit}'
        value /= 1024
    return f'{value:.1f} TiB'  # pragma: no cover - loop always returns


def format_stamp(ns: int) -> str:
    """A time [ns since the epoch] as ``Dec 12 2026 07:51:29.123456789 (1797061889.123456789)``
    (local time, as ``ros2 bag info``)."""
    sec, nsec = divmod(ns, 1_000_000_000)
    when = datetime.datetime.fromtimestamp(sec)
    return f'{when:%b %d %Y %H:%M:%S}.{nsec:09d} ({sec}.{nsec:09d})'


def format_info(reader: BagReader) -> str:
    """The summary of an open bag.

    Lists the files, total size, storage, distro, duration, start and end (receive time),
    the message count, and per topic its type, count and serialization format; plus the
    MCAP chunk compression and, for a bag whose writer did not finish, an ``Incomplete``
    line and the reason.

    Args:
        reader: An open reader.

    Returns:
        Multi-line text (no trailing newline).
    """
    metadata = reader.metadata
    files = reader.files
    label = 19
    lines = [f'{"Files:":<{label}}' + (files[0].path.name if files else '')]
    lines += [' ' * label + f.path.name for f in files[1:]]
    lines.append(f'{"Bag size:":<{label}}{format_size(reader.size)}')
    lines.append(f'{"Storage id:":<{label}}mcap')
    distro = metadata.ros_distro if metadata is not None else ''
    lines.append(f'{"ROS Distro:":<{label}}{distro or "(unknown: no metadata.yaml)"}')
    duration = reader.duration_ns
    lines.append(f'{"Duration:":<{label}}{duration // 10**9}.{duration % 10**9:09d}s')
    if reader.message_count:
        lines.append(f'{"Start:":<{label}}{format_stamp(reader.start_ns)}')
        lines.append(f'{"End:":<{label}}{format_stamp(reader.end_ns)}')
    else:
        lines.append(f'{"Start:":<{label}}(no message)')
        lines.append(f'{"End:":<{label}}(no message)')
    lines.append(f'{"Messages:":<{label}}{reader.message_count}')
    compressions = sorted({c for f in files for c in f.compressions})
    lines.append(f'{"Chunk compression:":<{label}}{", ".join(compressions) or "(no chunk)"}')
    topics = list(reader.topics.values())
    width_name = max((len(t.name) for t in topics), default=0)
    width_type = max((len(t.type or '?') for t in topics), default=0)
    width_count = max((len(str(t.message_count)) for t in topics), default=0)
    header = 'Topic information:'
    for i, topic in enumerate(topics):
        lead = f'{header:<{label}}' if i == 0 else ' ' * label
        lines.append(
            f'{lead}Topic: {topic.name:<{width_name}} | Type: {topic.type or "?":<{width_type}} '
            f'| Count: {topic.message_count:>{width_count}} | Serialization Format: '
            f'{topic.serialization_format}'
        )
    if not topics:
        lines.append(header)
    if not reader.complete:
        lines.append(
            f'{"Incomplete:":<{label}}yes - the writer did not finish; read up to the last '
            'complete chunk'
        )
    for problem in reader.problems:
        lines.append(f'{"Problem:":<{label}}{problem}')
    return '\n'.join(lines)
