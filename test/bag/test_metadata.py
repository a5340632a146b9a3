"""metadata.yaml version 9: keys and order, round trip, QoS forms, acceptance by rosbags."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from panto_ros.bag.errors import BagMetadataError
from panto_ros.bag.metadata import (
    INFINITE_DURATION,
    BagMetadata,
    FileInformation,
    QosProfile,
    TopicInformation,
    TopicMetadata,
    dump_metadata,
    dump_qos_profiles,
    load_metadata,
    load_qos_profiles,
    parse_metadata,
    write_metadata,
)

from .helpers import SampleBag

#: rosbag2_storage/yaml.hpp, convert<BagMetadata>::encode, in order.
V9_KEYS = [
    'version',
    'storage_identifier',
    'duration',
    'starting_time',
    'message_count',
    'topics_with_message_count',
    'compression_format',
    'compression_mode',
    'relative_file_paths',
    'files',
    'custom_data',
    'ros_distro',
]
QOS_KEYS = [
    'history',
    'depth',
    'reliability',
    'durability',
    'deadline',
    'lifespan',
    'liveliness',
    'liveliness_lease_duration',
    'avoid_ros_namespace_conventions',
]


def _metadata() -> BagMetadata:
    topic = TopicMetadata(
        name='/panto/speed_cmd',
        type='panto_msgs/msg/SpeedCommand',
        offered_qos_profiles=(
            QosProfile(history='keep_last', depth=1, durability='transient_local'),
        ),
        type_description_hash='RIHS01_' + '0' * 64,
    )
    return BagMetadata(
        duration_ns=5,
        starting_time_ns=1_700_000_000_000_000_000,
        message_count=3,
        topics_with_message_count=(TopicInformation(topic, 3),),
        relative_file_paths=('run_0.mcap',),
        files=(FileInformation('run_0.mcap', 1_700_000_000_000_000_000, 5, 3),),
        custom_data={'scenario': '40 km/h'},
        ros_distro='kilted',
    )


def test_every_v9_key_in_rosbag2_order(sample_bag: SampleBag) -> None:
    data = yaml.safe_load((sample_bag.path / 'metadata.yaml').read_text())
    info = data['rosbag2_bagfile_information']
    assert list(data) == ['rosbag2_bagfile_information']
    assert list(info) == V9_KEYS
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['compression_format'] == '' and info['compression_mode'] == ''
    assert info['relative_file_paths'] == ['sample_0.mcap']
    assert info['custom_data'] is None
    for entry in info['topics_with_message_count']:
        assert list(entry) == ['topic_metadata', 'message_count']
        assert list(entry['topic_metadata']) == [
            'name',
            'type',
            'serialization_format',
            'offered_qos_profiles',
            'type_description_hash',
        ]
        for qos in entry['topic_metadata']['offered_qos_profiles']:
            assert list(qos) == QOS_KEYS
    counts = {
        e['topic_metadata']['name']: e['message_count'] for e in info['topics_with_message_count']
    }
    assert counts == sample_bag.counts
    assert info['message_count'] == sum(sample_bag.counts.values())
    assert info['starting_time']['nanoseconds_since_epoch'] == min(sample_bag.log_ns)
    assert list(info['files'][0]) == ['path', 'starting_time', 'duration', 'message_count']


def test_rosbags_reader_accepts_the_directory(sample_bag: SampleBag) -> None:
    from rosbags.rosbag2 import Reader

    with Reader(sample_bag.path) as reader:
        assert reader.message_count == sum(sample_bag.counts.values())
        got = {c.topic: c.msgcount for c in reader.connections}
        assert got == sample_bag.counts
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types['/panto/state'] == 'panto_msgs/msg/PantographState'
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert qos['/panto/state'][0].depth == 1000


def test_round_trip(tmp_path: Path) -> None:
    metadata = _metadata()
    write_metadata(metadata, tmp_path)
    assert load_metadata(tmp_path) == metadata
    assert not list(tmp_path.glob('*.tmp'))


def test_text_looks_like_yaml_cpp() -> None:
    text = dump_metadata(_metadata()._replace(custom_data=None))
    assert '  custom_data: ~\n' in text
    assert '  topics_with_message_count:\n    - topic_metadata:\n' in text


def test_qos_channel_string_round_trip() -> None:
    profiles = (QosProfile(), QosProfile(reliability='best_effort', depth=5))
    text = dump_qos_profiles(profiles)
    assert text.startswith('- history: keep_last\n  depth: 10\n')
    assert load_qos_profiles(text) == profiles
    assert dump_qos_profiles(()) == '[]'
    assert load_qos_profiles('[]') == ()
    assert QosProfile().deadline == INFINITE_DURATION


def test_qos_integer_enums_v8_form() -> None:
    text = (
        '- history: 1\n  depth: 7\n  reliability: 2\n  durability: 1\n'
        '  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n'
        '  liveliness_lease_duration: {sec: 0, nsec: 0}\n'
        '  avoid_ros_namespace_conventions: false\n'
    )
    (profile,) = load_qos_profiles(text)
    assert profile.history == 'keep_last'
    assert profile.reliability == 'best_effort'
    assert profile.durability == 'transient_local'
    assert profile.deadline == (0, 0)


def test_missing_key_is_named(tmp_path: Path) -> None:
    write_metadata(_metadata(), tmp_path)
    path = tmp_path / 'metadata.yaml'
    data = yaml.safe_load(path.read_text())
    del data['rosbag2_bagfile_information']['ros_distro']
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(BagMetadataError, match=r"metadata\.yaml: missing key 'ros_distro'"):
        load_metadata(tmp_path)


def test_newer_version_refused() -> None:
    with pytest.raises(BagMetadataError, match='version 10 is newer than the supported 9'):
        parse_metadata({'rosbag2_bagfile_information': {'version': 10}})


def test_not_yaml(tmp_path: Path) -> None:
    (tmp_path / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    with pytest.raises(BagMetadataError, match='not valid YAML'):
        load_metadata(tmp_path)
