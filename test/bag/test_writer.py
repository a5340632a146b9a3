"""The writer's MCAP is what rosbag2 writes, and independent readers open it."""

from __future__ import annotations

from pathlib import Path

import pytest

from panto_ros.bag import BagWriter, BagWriterError, Compression
from panto_ros.bag.definitions import full_definition, type_hash

from .helpers import SampleBag, write_sample_bag


def _mcap_summary(path: Path):  # noqa: ANN202 - mcap's Summary type
    from mcap.reader import make_reader

    with path.open('rb') as stream:
        reader = make_reader(stream)
        return reader.get_header(), reader.get_summary()


@pytest.mark.parametrize('compression', list(Compression))
def test_independent_readers_decode_everything(tmp_path: Path, compression: Compression) -> None:
    bag = write_sample_bag(tmp_path / 'bag', chunk_size=4096, compression=compression)
    from rosbags.highlevel import AnyReader

    decoded: dict[str, int] = {}
    with AnyReader([bag.path]) as reader:  # types from the bag's own schemas only
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            decoded[connection.topic] = decoded.get(connection.topic, 0) + 1
    assert decoded == bag.counts

    from mcap.reader import make_reader

    mcap_path = bag.path / 'bag_0.mcap'
    with mcap_path.open('rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        by_topic = {c.id: c.topic for c in summary.channels.values()}
        counts = {by_topic[k]: v for k, v in summary.statistics.channel_message_counts.items()}
        assert counts == bag.counts
        assert summary.statistics.chunk_count > 1
        expected = '' if compression is Compression.NONE else compression.value
        assert {c.compression for c in summary.chunk_indexes} == {expected}
        seen = sum(1 for _ in reader.iter_messages(log_time_order=True))
    assert seen == sum(bag.counts.values())


def test_records_are_rosbag2s(sample_bag: SampleBag) -> None:
    header, summary = _mcap_summary(sample_bag.path / 'sample_0.mcap')
    assert header.profile == 'ros2'
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {
        'panto_msgs/msg/PantographState',
        'panto_msgs/msg/ImpactEvent',
        'std_msgs/msg/String',
    }
    for name, schema in schemas.items():
        assert schema.encoding == 'ros2msg'
        assert schema.data.decode() == full_definition(name).text
    for channel in summary.channels.values():
        assert channel.message_encoding == 'cdr'
        assert set(channel.metadata) == {'offered_qos_profiles', 'topic_type_hash'}
        schema = summary.schemas[channel.schema_id]
        assert channel.metadata['topic_type_hash'] == type_hash(schema.name)
    state = next(c for c in summary.channels.values() if c.topic == '/panto/state')
    assert state.metadata['offered_qos_profiles'].startswith('- history: keep_last\n  depth: 1000')
    chatter = next(c for c in summary.channels.values() if c.topic == '/chatter')
    assert chatter.metadata['offered_qos_profiles'] == '[]'
    # Both ends of every chunk are indexed (rosbags returns nothing without message indexes).
    assert all(c.message_index_offsets for c in summary.chunk_indexes)


def test_message_times_and_bytes_kept(sample_bag: SampleBag) -> None:
    from mcap.reader import make_reader

    with (sample_bag.path / 'sample_0.mcap').open('rb') as stream:
        messages = [m for _, c, m in make_reader(stream).iter_messages(topics=['/panto/state'])]
    assert [m.log_time for m in messages] == sample_bag.log_ns
    assert [m.publish_time for m in messages] == sample_bag.state_stamps_ns
    assert all(m.sequence == 0 for m in messages)
    assert [m.data for m in messages] == sample_bag.state_data


def test_rosbag2_metadata_record_is_final(sample_bag: SampleBag) -> None:
    import yaml
    from mcap.reader import make_reader

    with (sample_bag.path / 'sample_0.mcap').open('rb') as stream:
        records = [m for m in make_reader(stream).iter_metadata() if m.name == 'rosbag2']
    assert len(records) == 2  # at open (placeholder) and at close (final)
    assert set(records[-1].metadata) == {'serialized_metadata'}
    final = yaml.safe_load(records[-1].metadata['serialized_metadata'])
    on_disk = yaml.safe_load((sample_bag.path / 'metadata.yaml').read_text())
    assert final == on_disk['rosbag2_bagfile_information']
    assert yaml.safe_load(records[0].metadata['serialized_metadata'])['message_count'] == 0


def test_constructor_does_no_io(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'later')
    assert not (tmp_path / 'later').exists()
    assert not writer.is_open
    writer.close()  # closing a writer never opened is harmless
    assert not (tmp_path / 'later').exists()


def test_provisional_metadata_at_open(tmp_path: Path) -> None:
    from panto_ros.bag.metadata import load_metadata

    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/chatter', 'std_msgs/msg/String')
        provisional = load_metadata(tmp_path / 'b')
        assert provisional.message_count == 0
        assert provisional.relative_file_paths == ('b_0.mcap',)


def test_existing_output_refused(tmp_path: Path) -> None:
    (tmp_path / 'b').mkdir()
    (tmp_path / 'b' / 'x').write_text('keep me')
    with pytest.raises(BagWriterError, match='output already exists'):
        BagWriter(tmp_path / 'b').open()


def test_keyword_only_options_and_validation(tmp_path: Path) -> None:
    with pytest.raises(TypeError):
        BagWriter(tmp_path / 'b', 'zstd')  # type: ignore[misc]
    with pytest.raises(ValueError, match='unknown compression'):
        BagWriter(tmp_path / 'b', compression='brotli')


def test_topic_type_conflict(tmp_path: Path) -> None:
    with BagWriter(tmp_path / 'b') as writer:
        writer.add_topic('/x', 'std_msgs/msg/String')
        with pytest.raises(BagWriterError, match="already has type 'std_msgs/msg/String'"):
            writer.add_topic('/x', 'std_msgs/msg/Bool')


def test_split_by_size(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    from panto_ros.bag import open_bag

    bag = write_sample_bag(
        tmp_path / 'split', states=3000, chunk_size=16 * 1024, max_bag_size_bytes=60_000
    )
    files = sorted(p.name for p in bag.path.glob('*.mcap'))
    assert len(files) >= 3
    assert files[:2] == ['split_0.mcap', 'split_1.mcap']
    with open_bag(bag.path) as reader:
        assert reader.complete and not reader.problems
        assert {t.name: t.message_count for t in reader.topics.values()} == bag.counts
        assert len(reader.files) == len(files)
        assert reader.metadata is not None
        assert sum(f.message_count for f in reader.metadata.files) == sum(bag.counts.values())
    with AnyReader([bag.path]) as reader:
        assert sum(1 for _ in reader.messages()) == sum(bag.counts.values())


def test_split_by_duration(tmp_path: Path) -> None:
    from panto_ros.bag import open_bag

    # sample receive times are 20 us apart: 3000 states span 60 ms
    bag = write_sample_bag(
        tmp_path / 'dur', states=3000, chunk_size=4096, max_bag_duration_ns=25_000_000
    )
    assert len(list(bag.path.glob('*.mcap'))) == 3
    with open_bag(bag.path) as reader:
        spans = [f.end_ns - f.start_ns for f in reader.files]
        assert max(spans) < 25_000_000
        assert reader.message_count == sum(bag.counts.values())
