"""The ``with`` protocol shared by the bag classes: open on enter, close on exit."""

from __future__ import annotations

from types import TracebackType
from typing import Self


class OpenClose:
    """Mixin: ``with obj:`` calls ``obj.open()`` and, on the way out, ``obj.close()``.

    The class using it defines ``open`` (its return value is not used) and ``close``.
    """

    def open(self) -> object:
        """Acquire the resources (defined by the class using the mixin)."""
        raise NotImplementedError

    def close(self) -> None:
        """Release the resources (defined by the class using the mixin)."""
        raise NotImplementedError

    def __enter__(self) -> Self:
        self.open()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
