"""The project's reader: topics, raw iteration, numpy arrays per field."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from panto_ros.bag import BagError, BagReader, BagTopicError, BagTypeError, open_bag, read_arrays
from panto_ros.bag.info import format_info

from .helpers import T0_NS, SampleBag


def test_topics_counts_and_times(sample_bag: SampleBag) -> None:
    with open_bag(sample_bag.path) as reader:
        assert reader.complete and reader.problems == ()
        topics = reader.topics
        assert list(topics) == ['/panto/state', '/panto/impact', '/chatter']
        assert {n: t.message_count for n, t in topics.items()} == sample_bag.counts
        assert topics['/panto/state'].type == 'panto_msgs/msg/PantographState'
        assert topics['/panto/state'].serialization_format == 'cdr'
        assert topics['/panto/state'].offered_qos_profiles[0].depth == 1000
        assert topics['/panto/state'].type_description_hash.startswith('RIHS01_')
        assert reader.start_ns == T0_NS
        assert reader.end_ns == max(sample_bag.log_ns)  # the last message is a state
        assert reader.message_count == sum(sample_bag.counts.values())
        assert reader.files[0].compressions == ('zstd',)


def test_raw_iteration_keeps_bytes_and_times(sample_bag: SampleBag) -> None:
    with open_bag(sample_bag.path) as reader:
        states = list(reader.messages(['/panto/state']))
        everything = list(reader.messages())
    assert len(states) == sample_bag.counts['/panto/state']
    assert [m.log_ns for m in states] == sample_bag.log_ns
    assert [m.publish_ns for m in states] == sample_bag.state_stamps_ns
    assert [m.data for m in states] == sample_bag.state_data
    assert len(everything) == sum(sample_bag.counts.values())
    log_times = [m.log_ns for m in everything]
    assert log_times == sorted(log_times)  # file order is receive order here


def test_read_arrays_flattens_fields(sample_bag: SampleBag) -> None:
    arrays = read_arrays(sample_bag.path, '/panto/state')
    n = sample_bag.counts['/panto/state']
    assert all(len(a) == n for a in arrays.values())
    assert arrays['sequence'].dtype == np.uint64
    np.testing.assert_array_equal(arrays['sequence'], np.arange(n, dtype=np.uint64))
    stamps = np.array(sample_bag.state_stamps_ns)
    assert arrays['header.stamp'].dtype == np.float64
    np.testing.assert_allclose(arrays['header.stamp'], stamps * 1e-9, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(arrays['header.stamp.sec'], stamps // 10**9)
    np.testing.assert_array_equal(arrays['header.stamp.nanosec'], stamps % 10**9)
    assert arrays['header.frame_id'][0] == 'panto'
    assert arrays['in_contact'].dtype == np.bool_
    np.testing.assert_array_equal(arrays['in_contact'], np.arange(n) % 7 == 0)
    np.testing.assert_allclose(arrays['contact_force_n'], 120.0 - np.arange(n) * 0.01)
    np.testing.assert_array_equal(arrays['log_time_ns'], sample_bag.log_ns)
    np.testing.assert_array_equal(arrays['publish_time_ns'], stamps)


def test_read_arrays_selected_fields_and_strings(sample_bag: SampleBag) -> None:
    with BagReader(sample_bag.path) as reader:
        chatter = read_arrays(reader, '/chatter')
        some = read_arrays(reader, '/panto/impact', fields=['impact_index', 'header.stamp'])
    assert chatter['data'][3] == 'hello 3'
    assert set(some) == {'impact_index', 'header.stamp'}
    with pytest.raises(BagTypeError, match='has no field\\(s\\) nope'):
        read_arrays(sample_bag.path, '/panto/impact', fields=['nope'])


def test_bare_mcap_file(sample_bag: SampleBag, tmp_path: Path) -> None:
    bare = tmp_path / 'copy.mcap'
    shutil.copy(sample_bag.path / 'sample_0.mcap', bare)
    with open_bag(bare) as reader:
        assert reader.metadata is None
        assert reader.complete and reader.problems == ()
        assert {n: t.message_count for n, t in reader.topics.items()} == sample_bag.counts


def test_unknown_topic(sample_bag: SampleBag) -> None:
    with open_bag(sample_bag.path) as reader:
        with pytest.raises(BagTopicError, match="topic '/nope' is not in the bag \\(topics: "):
            list(reader.messages(['/nope']))
    with pytest.raises(BagTopicError, match="'/nope'"):
        read_arrays(sample_bag.path, '/nope')


def test_constructor_does_no_io_and_closed_reader(tmp_path: Path) -> None:
    reader = BagReader(tmp_path / 'does-not-exist')
    with pytest.raises(BagError, match='not open'):
        list(reader.messages())


def test_info_text(sample_bag: SampleBag) -> None:
    with open_bag(sample_bag.path) as reader:
        text = format_info(reader)
    assert 'Files:             sample_0.mcap' in text
    assert 'Storage id:        mcap' in text
    assert f'Messages:          {sum(sample_bag.counts.values())}' in text
    assert (
        'Topic: /panto/state  | Type: panto_msgs/msg/PantographState | Count: 500 | '
        'Serialization Format: cdr'
    ) in text
    assert 'Incomplete' not in text


def test_cli_info(sample_bag: SampleBag, run_panto) -> None:  # noqa: ANN001
    result = run_panto('bag', 'info', str(sample_bag.path))
    assert result.returncode == 0, result.stderr
    assert 'Topic information: Topic: /panto/state' in result.stdout
    assert 'Duration:          0.009980000s' in result.stdout
    assert result.stderr == ''
