"""Fixtures of the bag tests (helpers are in ``helpers.py``)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from .helpers import CliResult, SampleBag, run_panto, write_sample_bag


@pytest.fixture
def sample_bag(tmp_path: Path) -> SampleBag:
    """A finished sample bag (zstd, small chunks so that it has several)."""
    return write_sample_bag(tmp_path / 'sample', chunk_size=8 * 1024)


@pytest.fixture(name='run_panto')
def run_panto_fixture() -> Callable[..., CliResult]:
    """:func:`run_panto` as a fixture."""
    return run_panto
