"""``panto echo TOPIC``: print the messages of a topic as YAML, like ``ros2 topic echo``.

The type is discovered from the graph; the subscription QoS follows the publishers
(reliable unless one is best effort, transient local when all are, so the latched
``/panto/speed_cmd`` is shown too). Each message is printed as a YAML document followed
by ``---``. Exit status: 0 after at least one message, 1 when the topic or its messages
did not show up within ``--timeout``, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import yaml

#: wall period of the graph polling while waiting for the topic [s]
DISCOVERY_PERIOD_S = 0.1


def _qos(publishers: list[Any]) -> Any:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                      for p in publishers)
    latched = bool(publishers) and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=1,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='panto echo', description=__doc__.split('\n\n')[0])
    parser.add_argument('topic', help='topic name, e.g. /panto/state')
    parser.add_argument('--count', type=int, default=0,
                        help='stop after this many messages (default: run until Ctrl-C)')
    parser.add_argument('--timeout', type=float, default=0.0,
                        help='give up after this many seconds without a message [s] '
                        '(default: wait forever)')
    parser.add_argument('--type', default=None,
                        help='message type (pkg/msg/Name) instead of discovering it')
    return parser


def main(argv: list[str]) -> int:
    """Run ``panto echo``; returns the exit status."""
    opts = _parser().parse_args(argv)
    if opts.count < 0 or opts.timeout < 0:
        print('panto echo: --count and --timeout must be >= 0', file=sys.stderr)
        return 2
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    from panto_ros.ros.convert import message_class, to_plain

    topic = opts.topic if opts.topic.startswith('/') else f'/{opts.topic}'
    deadline = time.monotonic() + opts.timeout if opts.timeout > 0 else None
    received = 0
    try:
        with rclpy.init(args=['panto_echo']):
            node = rclpy.create_node('panto_echo')
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            type_name = opts.type
            while type_name is None:
                types = dict(node.get_topic_names_and_types()).get(topic)
                if types:
                    type_name = types[0]
                    break
                if deadline is not None and time.monotonic() > deadline:
                    print(f'panto echo: topic {topic} did not appear within {opts.timeout:g} s',
                          file=sys.stderr)
                    return 1
                executor.spin_once(timeout_sec=DISCOVERY_PERIOD_S)
            try:
                msg_type = message_class(type_name)
            except ValueError as err:
                print(f'panto echo: {err}', file=sys.stderr)
                return 1

            def show(msg: Any) -> None:
                nonlocal received
                received += 1
                sys.stdout.write(yaml.safe_dump(to_plain(msg), sort_keys=False,
                                                default_flow_style=False))
                sys.stdout.write('---\n')
                sys.stdout.flush()

            node.create_subscription(msg_type, topic, show,
                                     _qos(node.get_publishers_info_by_topic(topic)))
            last = time.monotonic()
            while opts.count == 0 or received < opts.count:
                before = received
                executor.spin_once(timeout_sec=0.1)
                if received != before:
                    last = time.monotonic()
                elif opts.timeout > 0 and time.monotonic() - last > opts.timeout:
                    break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    if received == 0 and opts.timeout > 0:
        print(f'panto echo: no message on {topic} within {opts.timeout:g} s', file=sys.stderr)
        return 1
    return 0
