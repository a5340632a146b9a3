"""Schema text as rosbag2 builds it, type hashes, and stamps read from CDR bytes.

The expected texts are written out here from the .msg files and rosbag2's documented
rule (root verbatim; then per dependency, sorted, depth first, once each:
"\\n" + 80 '=' + "\\n" + "MSG: pkg/Type\\n" + file text), independently of the code.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from panto_ros.bag.definitions import (
    ENCODING_IDL,
    ENCODING_MSG,
    ENCODING_NONE,
    ENCODING_UNKNOWN,
    SEPARATOR,
    full_definition,
    leading_stamp,
    normalize_type,
    parse_msg_dependencies,
    stamp_ns,
    type_hash,
)

from .helpers import ROOT, impact_msg, serialize, state_msg

MSG_DIR = ROOT / 'msg_defs' / 'msg'


def _share(package: str) -> Path:
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory(package))


def _msg(package: str, name: str) -> str:
    if package == 'panto_msgs':
        return (MSG_DIR / f'{name}.msg').read_text(encoding='utf-8')
    return (_share(package) / 'msg' / f'{name}.msg').read_text(encoding='utf-8')


def _block(name: str, text: str) -> str:
    return '\n' + '=' * 80 + '\n' + f'MSG: {name}\n' + text


def test_pantograph_state_text_is_rosbag2s() -> None:
    expected = (
        _msg('panto_msgs', 'PantographState')
        + _block('std_msgs/Header', _msg('std_msgs', 'Header'))
        + _block('builtin_interfaces/Time', _msg('builtin_interfaces', 'Time'))
    )
    definition = full_definition('panto_msgs/msg/PantographState')
    assert definition.encoding == ENCODING_MSG
    assert definition.text == expected


def test_each_dependency_once_in_sorted_order() -> None:
    # ContactLossEvent uses builtin_interfaces/Time directly *and* through std_msgs/Header:
    # sorted, Time comes first, and Header's own Time is not repeated.
    expected = (
        _msg('panto_msgs', 'ContactLossEvent')
        + _block('builtin_interfaces/Time', _msg('builtin_interfaces', 'Time'))
        + _block('std_msgs/Header', _msg('std_msgs', 'Header'))
    )
    assert full_definition('panto_msgs/msg/ContactLossEvent').text == expected


def test_depth_first_and_unqualified_names() -> None:
    # DiagnosticArray -> DiagnosticStatus (unqualified, same package) -> KeyValue, then
    # std_msgs/Header -> builtin_interfaces/Time: depth first.
    expected = (
        _msg('diagnostic_msgs', 'DiagnosticArray')
        + _block('diagnostic_msgs/DiagnosticStatus', _msg('diagnostic_msgs', 'DiagnosticStatus'))
        + _block('diagnostic_msgs/KeyValue', _msg('diagnostic_msgs', 'KeyValue'))
        + _block('std_msgs/Header', _msg('std_msgs', 'Header'))
        + _block('builtin_interfaces/Time', _msg('builtin_interfaces', 'Time'))
    )
    assert full_definition('diagnostic_msgs/msg/DiagnosticArray').text == expected


@pytest.mark.parametrize('name', sorted(p.stem for p in MSG_DIR.glob('*.msg')))
def test_every_panto_msg_parses_and_hashes_like_ros(name: str) -> None:
    """rosbags parses the text, and its RIHS01 of the parsed types equals ROS's own hash."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    type_name = f'panto_msgs/msg/{name}'
    definition = full_definition(type_name)
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(definition.text, type_name))
    installed = type_hash(type_name)
    assert installed.startswith('RIHS01_') and len(installed) == 7 + 64
    assert store.hash_rihs01(type_name) == installed


def test_dependency_regex_matches_rosbag2() -> None:
    text = (
        '# comment std_msgs/NotADep x\n'
        'uint8 A=1\n'
        'Header header\n'
        'geometry_msgs/Point[] points\n'
        'int32[3] fixed\n'
        'string<=5 bounded\n'
        'Other[<=4] bounded_seq\n'
    )
    assert parse_msg_dependencies(text, 'pkg') == [
        'geometry_msgs/Point',
        'pkg/Header',
        'pkg/Other',
    ]


def test_idl_fallback_and_missing(tmp_path: Path) -> None:
    prefix = tmp_path / 'prefix'
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
    marker.mkdir(parents=True)
    (marker / 'demo_msgs').write_text('')
    (prefix / 'share' / 'demo_msgs' / 'msg').mkdir(parents=True)
    idl = 'module demo_msgs { module msg { struct Only { double x; }; }; };\n'
    (prefix / 'share' / 'demo_msgs' / 'msg' / 'Only.idl').write_text(idl)
    only = full_definition('demo_msgs/msg/Only', prefixes=[prefix])
    assert only.encoding == ENCODING_IDL
    assert only.text == f'{SEPARATOR}\nIDL: demo_msgs/msg/Only\n{idl}'
    missing = full_definition('demo_msgs/msg/Missing', prefixes=[prefix])
    assert (missing.encoding, missing.text) == (ENCODING_NONE, '')
    assert full_definition('not a type', prefixes=[prefix]).encoding == ENCODING_UNKNOWN
    assert type_hash('demo_msgs/msg/Only', prefixes=[prefix]) == ''


def test_normalize_type() -> None:
    assert normalize_type('std_msgs/Header') == 'std_msgs/msg/Header'
    assert normalize_type('std_msgs/msg/Header') == 'std_msgs/msg/Header'
    with pytest.raises(ValueError, match='invalid message type name'):
        normalize_type('std_msgs')


def test_leading_stamp_kinds() -> None:
    assert leading_stamp(full_definition('panto_msgs/msg/PantographState')).header
    assert leading_stamp(full_definition('diagnostic_msgs/msg/DiagnosticArray')).header
    clock = leading_stamp(full_definition('rosgraph_msgs/msg/Clock'))
    assert clock.time and not clock.header
    string = leading_stamp(full_definition('std_msgs/msg/String'))
    assert not string.time and not string.header
    # constants before the first field are skipped (ImpactEvent starts with CAUSE_*)
    assert leading_stamp(full_definition('panto_msgs/msg/ImpactEvent')).header


def test_stamp_read_from_cdr_bytes() -> None:
    t_ns = 12_345_678_901
    assert stamp_ns(serialize(state_msg(3, t_ns))) == t_ns
    assert stamp_ns(serialize(impact_msg(1, t_ns))) == t_ns
    assert stamp_ns(b'\x00\x01\x00\x00') is None
    assert stamp_ns(b'\x07\x07\x00\x00' + bytes(8)) is None
