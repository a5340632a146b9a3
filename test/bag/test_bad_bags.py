"""Bad bags give one clear message (library and ``panto bag info``), never a traceback."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest

from panto_ros.bag import (
    BagFormatError,
    BagNotFoundError,
    BagTruncatedError,
    BagTypeError,
    BagWarning,
    BagWriter,
    open_bag,
    read_arrays,
)

from .helpers import SampleBag, write_sample_bag


def _assert_clean_failure(result, *needles: str) -> None:  # noqa: ANN001
    assert result.returncode != 0
    assert 'Traceback' not in result.stderr
    for needle in needles:
        assert needle in result.stderr, result.stderr


def _truncated_copy(bag: SampleBag, tmp_path: Path, size: int, *, keep_yaml: bool) -> Path:
    out = tmp_path / 'cut'
    out.mkdir()
    data = (bag.path / 'sample_0.mcap').read_bytes()
    (out / 'sample_0.mcap').write_bytes(data[:size])
    if keep_yaml:
        shutil.copy(bag.path / 'metadata.yaml', out / 'metadata.yaml')
    return out


def test_truncated_before_any_record(sample_bag: SampleBag, tmp_path: Path, run_panto) -> None:  # noqa: ANN001
    bag = _truncated_copy(sample_bag, tmp_path, 20, keep_yaml=True)
    with pytest.raises(BagTruncatedError, match=r'truncated MCAP file: ends inside the Header'):
        open_bag(bag)
    result = run_panto('bag', 'info', str(bag))
    _assert_clean_failure(result, 'panto bag info: error:', 'truncated MCAP file')
    assert result.stderr.count('\n') == 1  # one line
    assert result.stdout == ''


def test_truncated_mid_file_reads_complete_chunks(
    sample_bag: SampleBag,
    tmp_path: Path,
    run_panto,  # noqa: ANN001
) -> None:
    size = (sample_bag.path / 'sample_0.mcap').stat().st_size
    bag = _truncated_copy(sample_bag, tmp_path, size // 2, keep_yaml=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        reader = open_bag(bag)
    assert all(w.category is BagWarning for w in caught)
    assert any('file ends inside a Chunk record' in str(w.message) for w in caught)
    with reader:
        assert not reader.complete
        total = reader.message_count
        assert 0 < total < sum(sample_bag.counts.values())
        assert sum(1 for _ in reader.messages()) == total
        states = reader.topics['/panto/state'].message_count
        arrays = read_arrays(reader, '/panto/state')
    # what was read is a prefix of what was written, nothing invented
    assert list(arrays['sequence']) == list(range(states))
    assert any('metadata.yaml is provisional' in str(w.message) for w in caught)
    result = run_panto('bag', 'info', str(bag))
    _assert_clean_failure(result, 'warning:', 'file ends inside a Chunk record')
    assert 'Incomplete:        yes' in result.stdout
    assert f'Messages:          {total}' in result.stdout


def test_wrong_magic(tmp_path: Path, run_panto) -> None:  # noqa: ANN001
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'bag_0.mcap').write_bytes(b'SQLite format 3\x00' + bytes(100))
    with pytest.raises(BagFormatError, match=r'bag_0\.mcap: not an MCAP file \(starts with'):
        open_bag(bag / 'bag_0.mcap')
    result = run_panto('bag', 'info', str(bag / 'bag_0.mcap'))
    _assert_clean_failure(result, 'not an MCAP file')


def test_missing_metadata_yaml_falls_back(sample_bag: SampleBag, run_panto) -> None:  # noqa: ANN001
    (sample_bag.path / 'metadata.yaml').unlink()
    with pytest.warns(BagWarning, match=r'no metadata\.yaml; read from the \.mcap files alone'):
        reader = open_bag(sample_bag.path)
    with reader:
        assert reader.complete  # the MCAP itself is whole
        assert reader.metadata is None
        assert {n: t.message_count for n, t in reader.topics.items()} == sample_bag.counts
    result = run_panto('bag', 'info', str(sample_bag.path))
    _assert_clean_failure(result, 'no metadata.yaml; read from the .mcap files alone')
    assert 'Topic information: Topic: /panto/state' in result.stdout


def test_unknown_type(tmp_path: Path, run_panto) -> None:  # noqa: ANN001
    with BagWriter(tmp_path / 'ghost') as writer:
        ghost = writer.add_topic('/ghost', 'ghost_msgs/msg/Ghost')
        writer.write(ghost, b'\x00\x01\x00\x00' + bytes(8), log_ns=1)
    with pytest.warns(BagWarning, match="'ghost_msgs/msg/Ghost' with no definition in the bag"):
        reader = open_bag(tmp_path / 'ghost')
    with reader:
        assert reader.topics['/ghost'].message_count == 1
        assert len(list(reader.messages())) == 1  # raw access still works
        with pytest.raises(
            BagTypeError,
            match=r"topic '/ghost': unknown type 'ghost_msgs/msg/Ghost': no definition in the "
            r"bag \(schema encoding ''\) nor installed",
        ):
            read_arrays(reader, '/ghost')
    result = run_panto('bag', 'info', str(tmp_path / 'ghost'))
    _assert_clean_failure(result, 'ghost_msgs/msg/Ghost')
    assert 'Type: ghost_msgs/msg/Ghost' in result.stdout


def test_not_a_bag(tmp_path: Path, run_panto) -> None:  # noqa: ANN001
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagNotFoundError, match='not a bag: no metadata.yaml and no .mcap file'):
        open_bag(tmp_path / 'empty')
    with pytest.raises(BagNotFoundError, match='no such bag directory or file'):
        open_bag(tmp_path / 'nowhere')
    _assert_clean_failure(run_panto('bag', 'info', str(tmp_path / 'nowhere')), 'no such bag')
    usage = run_panto('bag', 'info')
    assert usage.returncode == 2 and 'Traceback' not in usage.stderr


def test_listed_file_missing(sample_bag: SampleBag) -> None:
    (sample_bag.path / 'sample_0.mcap').rename(sample_bag.path / 'other.bin')
    with pytest.raises(BagNotFoundError, match="lists 'sample_0.mcap', which is not in"):
        open_bag(sample_bag.path)


def test_not_ros2_profile(tmp_path: Path) -> None:
    from mcap.writer import Writer

    path = tmp_path / 'plain.mcap'
    with path.open('wb') as stream:
        writer = Writer(stream)
        writer.start(profile='', library='test')
        writer.finish()
    with pytest.raises(BagFormatError, match="MCAP profile is '', not ros2"):
        open_bag(path)


def test_corrupted_chunk_stops_there(tmp_path: Path) -> None:
    bag = write_sample_bag(tmp_path / 'c', chunk_size=4096, compression='none')
    path = bag.path / 'c_0.mcap'
    from mcap.reader import make_reader

    with path.open('rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    chunk = chunks[len(chunks) // 2]
    data = bytearray(path.read_bytes())
    middle = chunk.chunk_start_offset + chunk.chunk_length // 2
    data[middle : middle + 16] = b'\xff' * 16  # inside a chunk's records: CRC mismatch
    path.write_bytes(bytes(data))
    # The summary is intact, so opening sees nothing; reading meets the damage and says so.
    with open_bag(path) as reader:
        with pytest.warns(BagWarning, match='CRC mismatch') as caught:
            count = sum(1 for _ in reader.messages())
        assert 0 < count < sum(bag.counts.values())
        assert 'summary promised more messages' in str(caught[0].message)
        assert any('CRC mismatch' in p for p in reader.problems)
