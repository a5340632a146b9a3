"""The ``main()`` of a one-node executable: init, construct, spin, exit code.

It is the ros2/examples pattern (``with rclpy.init(args=args):``, construct, spin, catch
``KeyboardInterrupt`` and ``ExternalShutdownException``) plus an exit code: a refused
configuration is printed on stderr, prefixed with the executable's name, and gives 1.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TypeVar

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

N = TypeVar('N', bound=Node)


def run_node(
    prog: str,
    make_node: Callable[[], N],
    args: list[str] | None,
    *,
    errors: tuple[type[BaseException], ...],
    spin: Callable[[N], object] | None = None,
) -> int:
    """Run one node until it is done or shut down.

    Args:
        prog: Executable name, the prefix of an error message on stderr.
        make_node: Builds the node, once rclpy is initialised.
        args: Command-line arguments for ``rclpy.init`` (None: ``sys.argv``).
        errors: Exceptions that mean a refused configuration (printed; exit code 1).
        spin: Spins the node until it is done; None: ``rclpy.spin``.

    Returns:
        0 after a normal end or a shutdown (Ctrl-C, external), 1 after one of ``errors``.
    """
    try:
        with rclpy.init(args=args):
            node = make_node()
            if spin is None:
                rclpy.spin(node)
            else:
                spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except errors as err:
        print(f'{prog}: {err}', file=sys.stderr)
        return 1
    return 0
