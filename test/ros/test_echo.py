"""panto echo: discovers the type, prints YAML documents separated by ---."""

from __future__ import annotations

import threading

import pytest
import yaml

pytestmark = pytest.mark.ros


def test_echo_prints_messages_of_a_discovered_topic(ros_context, capsys, unique_name):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    from panto_msgs.msg import SpeedCommand
    from panto_ros.commands.echo import main
    from panto_ros.ros import messages, qos

    topic = f'/{unique_name}/cmd'
    node = Node(f'{unique_name}_pub', context=ros_context)
    pub = node.create_publisher(SpeedCommand, topic, qos.COMMANDS)
    k = [0]

    def tick() -> None:
        pub.publish(messages.speed_command(0.0, float(k[0]), 1.0))
        k[0] += 1

    node.create_timer(0.05, tick)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        assert main([topic, '--count', '3', '--timeout', '10']) == 0
    finally:
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
    docs = [d for d in capsys.readouterr().out.split('---\n') if d.strip()]
    assert len(docs) == 3
    first = yaml.safe_load(docs[0])
    assert list(first) == ['header', 'target_speed_mps', 'apply_at', 'ramp_rate_mps2']
    assert first['apply_at'] == {'sec': 1, 'nanosec': 0}
    speeds = [yaml.safe_load(d)['target_speed_mps'] for d in docs]
    assert speeds == sorted(speeds)


def test_echo_times_out_on_a_missing_topic(capsys, unique_name):
    from panto_ros.commands.echo import main

    assert main([f'/{unique_name}/nothing', '--timeout', '0.5']) == 1
    assert 'did not appear' in capsys.readouterr().err
