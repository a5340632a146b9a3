"""Fixtures of the node tests: panto nodes in the test's executor, and a listener node."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pytest
from conftest import executor_nodes

from nodes.helpers import Listener


@pytest.fixture
def add_node(ros_executor: Any) -> Iterator[Callable[[Any], Any]]:
    """``add_node(node)``: put a node (built on the test's context) in the executor."""
    with executor_nodes(ros_executor) as add:
        yield add


@pytest.fixture
def listener(make_node: Callable[..., Any], unique_name: str) -> Listener:
    """A Listener on a node of its own."""
    return Listener(make_node(f'{unique_name}_listener'))
