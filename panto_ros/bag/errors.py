"""Errors of the bag layer.

Every error names the path it is about. Low-level causes (``OSError``, YAML and MCAP
parse errors, CDR decoding errors) are chained with ``raise ... from``.
"""

from __future__ import annotations

__all__ = [
    'BagError',
    'BagFormatError',
    'BagMetadataError',
    'BagNotFoundError',
    'BagTopicError',
    'BagTruncatedError',
    'BagTypeError',
    'BagWarning',
    'BagWriterError',
    'DefinitionNotFoundError',
]


class BagError(Exception):
    """Base class of every error raised by :mod:`panto_ros.bag`."""


class BagNotFoundError(BagError):
    """The path is neither a bag directory nor an MCAP file."""


class BagFormatError(BagError):
    """A file is not MCAP, not in the ROS 2 profile, or its records cannot be parsed."""


class BagTruncatedError(BagFormatError):
    """A file ends before its first complete chunk: nothing can be recovered from it."""


class BagMetadataError(BagError):
    """``metadata.yaml`` is unreadable, of an unsupported version, or lacks a key."""


class BagTopicError(BagError):
    """A topic asked for is not in the bag."""


class BagTypeError(BagError):
    """Messages of a topic cannot be decoded: the type definition is missing or invalid."""


class BagWriterError(BagError):
    """The writer cannot create, write or finish a bag."""


class DefinitionNotFoundError(BagError):
    """No ``.msg``/``.idl`` file of a type is found in the ament index share directories."""


class BagWarning(UserWarning):
    """A bag is readable but not as it should be (incomplete file, no metadata.yaml, ...)."""
