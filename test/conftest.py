"""Shared pytest set-up of panto_ros: DDS isolation, ROS contexts and helpers.

Isolation happens at import time, before any test module can import rclpy: DDS discovery
stays on the loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) and the session gets a
``ROS_DOMAIN_ID`` of its own, random in 1..101, so that parallel runs (other checkouts, CI,
a developer's shell) never see each other. ``PANTO_TEST_DOMAIN_ID`` pins the id instead.
Subprocesses started by tests inherit both variables.

Fixtures for ROS tests (rclpy is imported lazily, so core tests never load it):

* ``ros_context``: an initialised ``rclpy.Context`` of its own, shut down afterwards.
* ``ros_executor``: a ``SingleThreadedExecutor`` on that context.
* ``make_node``: ``make_node(name, **kwargs)`` creates a node on that context, adds it to
  the executor and destroys it afterwards.
* ``spin_until``: the helper below, as a fixture.
* ``unique_name``: a name prefix unique to the test, for topics and nodes.
* ``msg_specs``: the panto_msgs definitions parsed from ``msg_defs/msg/*.msg``.

Helpers (importable as ``from conftest import spin_until, parse_msg_file``):

* ``spin_until(executor, predicate, timeout_s)`` spins until ``predicate()`` is true;
  returns the final value of ``predicate()``.
* ``executor_nodes(executor)``: a context manager giving ``add(node)``; the nodes added
  are removed from the executor and destroyed on exit.
* ``parse_msg_file(path)`` parses a .msg file without rosidl (fields and constants).

Markers: ``ros`` (uses the middleware), ``slow`` (takes more than a few seconds).
"""

from __future__ import annotations

import os
import random
import re
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
MSG_DIR = ROOT / 'msg_defs' / 'msg'


def _isolate_dds() -> str:
    domain = os.environ.get('PANTO_TEST_DOMAIN_ID', '').strip()
    if not domain:
        # never the domain the calling shell uses (tools/env.sh derives one per checkout):
        # a developer's running nodes there would join the tests' graph
        taken = os.environ.get('ROS_DOMAIN_ID', '').strip()
        domain = str(random.SystemRandom().choice(
            [d for d in range(1, 102) if str(d) != taken]))
    elif not domain.isdigit() or not 0 <= int(domain) <= 232:
        raise pytest.UsageError(f'PANTO_TEST_DOMAIN_ID={domain!r} is not a domain id 0..232')
    os.environ['ROS_DOMAIN_ID'] = domain
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    return domain


TEST_DOMAIN_ID = _isolate_dds()


def pytest_configure(config: pytest.Config) -> None:
    """Register the markers used in this test suite."""
    config.addinivalue_line('markers', 'ros: the test uses rclpy and the middleware')
    config.addinivalue_line('markers', 'slow: the test takes more than a few seconds')


def pytest_report_header(config: pytest.Config) -> str:
    """Show the DDS isolation in pytest's header."""
    return (f'ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]} '
            f'ROS_AUTOMATIC_DISCOVERY_RANGE={os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"]}')


# --- helpers ---------------------------------------------------------------------------

def spin_until(executor: Any, predicate: Callable[[], bool], timeout_s: float,
               step_s: float = 0.02) -> bool:
    """Spin ``executor`` until ``predicate()`` is true or ``timeout_s`` [s] of wall time pass.

    Returns the last value of ``predicate()``, so ``assert spin_until(...)`` reads well.
    """
    deadline = time.monotonic() + timeout_s
    while not predicate():
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return bool(predicate())
        executor.spin_once(timeout_sec=min(step_s, remaining))
    return True


@contextmanager
def executor_nodes(executor: Any) -> Iterator[Callable[[Any], Any]]:
    """``with executor_nodes(executor) as add:`` -- ``add(node)`` puts a node in ``executor``
    and returns it; on exit each added node is removed and destroyed, the last one first."""
    nodes: list[Any] = []

    def add(node: Any) -> Any:
        executor.add_node(node)
        nodes.append(node)
        return node

    try:
        yield add
    finally:
        for node in reversed(nodes):
            executor.remove_node(node)
            node.destroy_node()


@dataclass(frozen=True)
class MsgField:
    """One field of a .msg file: ``type`` as written (``float64``, ``std_msgs/Header``)."""

    type: str
    name: str
    default: str | None = None


@dataclass(frozen=True)
class MsgConstant:
    """One constant of a .msg file."""

    type: str
    name: str
    value: str


@dataclass(frozen=True)
class MsgSpec:
    """A message definition parsed from its .msg file."""

    name: str
    fields: tuple[MsgField, ...]
    constants: tuple[MsgConstant, ...]


_CONSTANT_RE = re.compile(r'^(\S+)\s+([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$')
_FIELD_RE = re.compile(r'^(\S+)\s+([a-z][a-z0-9_]*)(?:\s+(.*))?$')


def parse_msg_file(path: Path) -> MsgSpec:
    """Parse a ROS 2 .msg file (no string constants with '#', which panto_msgs has none of)."""
    fields: list[MsgField] = []
    constants: list[MsgConstant] = []
    for number, raw in enumerate(path.read_text(encoding='utf-8').splitlines(), start=1):
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        if match := _CONSTANT_RE.match(line):
            constants.append(MsgConstant(match[1], match[2], match[3].strip()))
        elif match := _FIELD_RE.match(line):
            fields.append(MsgField(match[1], match[2], match[3]))
        else:
            raise ValueError(f'{path}:{number}: cannot parse {raw!r}')
    return MsgSpec(path.stem, tuple(fields), tuple(constants))


# --- fixtures --------------------------------------------------------------------------

@pytest.fixture(scope='session')
def msg_specs() -> dict[str, MsgSpec]:
    """The panto_msgs definitions of the source tree, by message name."""
    return {path.stem: parse_msg_file(path) for path in sorted(MSG_DIR.glob('*.msg'))}


@pytest.fixture
def ros_context() -> Iterator[Any]:
    """An initialised rclpy context of the test's own; shut down afterwards."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        if context.ok():
            rclpy.shutdown(context=context)


@pytest.fixture
def ros_executor(ros_context: Any) -> Iterator[Any]:
    """A SingleThreadedExecutor on ``ros_context``."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=ros_context)
    try:
        yield executor
    finally:
        executor.shutdown(timeout_sec=1.0)


@pytest.fixture
def make_node(ros_context: Any, ros_executor: Any) -> Iterator[Callable[..., Any]]:
    """Factory ``make_node(name, **kwargs)``: a node on ``ros_context``, in ``ros_executor``."""
    from rclpy.node import Node

    with executor_nodes(ros_executor) as add:
        yield lambda name, **kwargs: add(Node(name, context=ros_context, **kwargs))


@pytest.fixture(name='spin_until')
def spin_until_fixture() -> Callable[..., bool]:
    """The ``spin_until`` helper as a fixture."""
    return spin_until


@pytest.fixture
def unique_name() -> str:
    """A name prefix unique to this test (valid as a node name and a topic token)."""
    return f'panto_test_{uuid.uuid4().hex[:12]}'
