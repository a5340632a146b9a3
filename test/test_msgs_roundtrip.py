"""Every panto_msgs message survives the middleware and CDR serialisation field by field.

The values are generated from an independent parse of the .msg files: every field gets a
distinct non-default value (extreme integers, exact non-round floats, True, nested stamps),
so a field dropped, swapped or truncated anywhere in the chain shows up.
"""

from __future__ import annotations

import importlib
import itertools
import math
from typing import Any

import pytest
from conftest import MsgSpec

MESSAGES = ('PantographState', 'ImpactEvent', 'SpeedCommand', 'ContactLossEvent',
            'ContactStatistics')

_INT_MAX = {'uint8': 2**8 - 1, 'uint16': 2**16 - 1, 'uint32': 2**32 - 1, 'uint64': 2**64 - 1}
_INT_MIN = {'int8': -2**7, 'int16': -2**15, 'int32': -2**31, 'int64': -2**63}


def _fill(spec: MsgSpec, msg: Any, counter: itertools.count) -> Any:
    """Give every field of ``msg`` a distinct non-default value, recursing into stamps."""
    from builtin_interfaces.msg import Time
    from std_msgs.msg import Header

    def stamp(k: int) -> Time:
        # sec near int32 max, nanosec near its max: both distinct per field
        return Time(sec=2**31 - 1 - k, nanosec=999_999_999 - k)

    for field in spec.fields:
        k = next(counter)
        kind = field.type
        if kind in _INT_MAX:
            value: Any = _INT_MAX[kind] - k
        elif kind in _INT_MIN:
            value = _INT_MIN[kind] + k
        elif kind == 'float64':
            # exact doubles that are not round numbers; signs alternate
            value = (-1) ** k * (k + 1) * math.pi * 10.0 ** (k % 9 - 4)
        elif kind == 'float32':
            value = float(k) + 0.5
        elif kind == 'bool':
            value = True
        elif kind == 'string':
            value = f'panto-{spec.name}-{k}'
        elif kind == 'builtin_interfaces/Time':
            value = stamp(k)
        elif kind == 'std_msgs/Header':
            value = Header(stamp=stamp(k), frame_id=f'panto/{spec.name}')
        else:
            raise AssertionError(f'{spec.name}.{field.name}: no test value for type {kind}')
        setattr(msg, field.name, value)
    return msg


def _sample(name: str, msg_specs: dict[str, MsgSpec]) -> Any:
    cls = getattr(importlib.import_module('panto_msgs.msg'), name)
    return _fill(msg_specs[name], cls(), itertools.count(1))


def _assert_same(spec: MsgSpec, got: Any, sent: Any) -> None:
    for field in spec.fields:
        assert getattr(got, field.name) == getattr(sent, field.name), f'{spec.name}.{field.name}'
    assert got == sent


@pytest.mark.parametrize('name', MESSAGES)
def test_sample_uses_non_default_values(name: str, msg_specs: dict[str, MsgSpec]) -> None:
    cls = getattr(importlib.import_module('panto_msgs.msg'), name)
    default, sample = cls(), _sample(name, msg_specs)
    for field in msg_specs[name].fields:
        assert getattr(sample, field.name) != getattr(default, field.name), field.name


@pytest.mark.parametrize('name', MESSAGES)
def test_serialization_roundtrip(name: str, msg_specs: dict[str, MsgSpec]) -> None:
    from rclpy.serialization import deserialize_message, serialize_message

    sent = _sample(name, msg_specs)
    data = serialize_message(sent)
    got = deserialize_message(data, type(sent))
    _assert_same(msg_specs[name], got, sent)
    assert serialize_message(got) == data


@pytest.mark.ros
def test_middleware_roundtrip_all_messages(make_node, ros_executor, spin_until, unique_name,
                                           msg_specs: dict[str, MsgSpec]) -> None:
    """Publisher node -> subscriber node over Fast DDS, reliable, one topic per type."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.serialization import deserialize_message, serialize_message

    # Reliable and keep-all: the test asserts delivery, not best effort.
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
    pub_node = make_node(f'{unique_name}_pub')
    sub_node = make_node(f'{unique_name}_sub')
    received: dict[str, list[Any]] = {name: [] for name in MESSAGES}
    raw: dict[str, list[bytes]] = {name: [] for name in MESSAGES}
    publishers = {}
    samples = {name: _sample(name, msg_specs) for name in MESSAGES}
    for name, sample in samples.items():
        topic = f'/{unique_name}/{name}'
        publishers[name] = pub_node.create_publisher(type(sample), topic, qos)
        sub_node.create_subscription(type(sample), topic, received[name].append, qos)
        # raw=True hands over the CDR bytes as received (what the recorder stores)
        sub_node.create_subscription(type(sample), topic, raw[name].append, qos, raw=True)

    assert spin_until(
        ros_executor,
        lambda: all(p.get_subscription_count() >= 2 for p in publishers.values()),
        timeout_s=10.0), 'subscriptions not matched within 10 s'
    for name, sample in samples.items():
        publishers[name].publish(sample)
    assert spin_until(
        ros_executor,
        lambda: all(received[n] and raw[n] for n in MESSAGES),
        timeout_s=10.0), {n: (len(received[n]), len(raw[n])) for n in MESSAGES}

    for name, sample in samples.items():
        assert len(received[name]) == 1 and len(raw[name]) == 1, name
        _assert_same(msg_specs[name], received[name][0], sample)
        # Same CDR stream up to padding: Fast CDR leaves alignment bytes unspecified, so
        # bytes are compared through deserialisation and by length.
        assert len(raw[name][0]) == len(serialize_message(sample)), name
        _assert_same(msg_specs[name], deserialize_message(raw[name][0], type(sample)), sample)
