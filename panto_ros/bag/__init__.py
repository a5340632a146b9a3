"""Bags in the rosbag2 layout: MCAP files plus ``metadata.yaml``.

- :mod:`~panto_ros.bag.writer`: :class:`BagWriter` (what the recorder uses);
- :mod:`~panto_ros.bag.reader`: :class:`BagReader`, :func:`open_bag`, :func:`read_arrays`;
- :mod:`~panto_ros.bag.definitions`: schema text exactly as rosbag2 builds it;
- :mod:`~panto_ros.bag.metadata`: ``metadata.yaml`` v9 and QoS profiles;
- :mod:`~panto_ros.bag.info`: the ``ros2 bag info``-like summary;
- :mod:`~panto_ros.bag.play`: republishing a bag (needs rclpy);
- :mod:`~panto_ros.bag.errors`: :class:`BagError` and its subclasses.

Nothing here imports rclpy except :mod:`~panto_ros.bag.play`.
"""

from panto_ros.bag.errors import (
    BagError,
    BagFormatError,
    BagMetadataError,
    BagNotFoundError,
    BagTopicError,
    BagTruncatedError,
    BagTypeError,
    BagWarning,
    BagWriterError,
    DefinitionNotFoundError,
)
from panto_ros.bag.metadata import BagMetadata, QosProfile
from panto_ros.bag.reader import BagReader, RawMessage, TopicInfo, open_bag, read_arrays
from panto_ros.bag.writer import BagWriter, Compression, TopicHandle

__all__ = [
    'BagError',
    'BagFormatError',
    'BagMetadata',
    'BagMetadataError',
    'BagNotFoundError',
    'BagReader',
    'BagTopicError',
    'BagTruncatedError',
    'BagTypeError',
    'BagWarning',
    'BagWriter',
    'BagWriterError',
    'Compression',
    'DefinitionNotFoundError',
    'QosProfile',
    'RawMessage',
    'TopicHandle',
    'TopicInfo',
    'open_bag',
    'read_arrays',
]
