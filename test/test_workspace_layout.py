"""The colcon install tree is what ``ros2 run`` / ``ros2 interface`` expect on a full install.

Checks the isolated install of tools/setup.sh (``install/<pkg>/...``); set
``PANTO_INSTALL_BASE`` to check another install base.
"""

from __future__ import annotations

import importlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import MSG_DIR, ROOT, MsgSpec

INSTALL = Path(os.environ.get('PANTO_INSTALL_BASE', ROOT / 'install'))
EXECUTABLES = ('simulator', 'contact_monitor', 'speed_command', 'recorder', 'bringup', 'panto')
MESSAGES = ('PantographState', 'ImpactEvent', 'SpeedCommand', 'ContactLossEvent',
            'ContactStatistics')
RUNTIME_DEPS = {
    'rclpy', 'panto_msgs', 'std_msgs', 'builtin_interfaces', 'rosgraph_msgs',
    'diagnostic_msgs', 'std_srvs', 'rcl_interfaces', 'python3-numpy', 'python3-scipy',
    'python3-yaml', 'python3-matplotlib',
}
# .msg primitive names -> names reported by get_fields_and_field_types()
PRIMITIVES = {
    'bool': 'boolean', 'byte': 'octet', 'char': 'uint8', 'float32': 'float',
    'float64': 'double', 'int8': 'int8', 'uint8': 'uint8', 'int16': 'int16',
    'uint16': 'uint16', 'int32': 'int32', 'uint32': 'uint32', 'int64': 'int64',
    'uint64': 'uint64', 'string': 'string',
}


def _manifest(path: Path) -> ET.Element:
    return ET.parse(path).getroot()


@pytest.mark.parametrize('exe', EXECUTABLES)
def test_executable_installed_where_ros2_run_looks(exe: str) -> None:
    path = INSTALL / 'panto_ros' / 'lib' / 'panto_ros' / exe
    assert path.is_file(), f'{path} missing (did colcon build run?)'
    assert os.access(path, os.X_OK), f'{path} is not executable'
    shebang = path.read_text(encoding='utf-8').splitlines()[0]
    interpreter = shebang.removeprefix('#!').split()[0]
    assert Path(interpreter).exists(), f'{path}: interpreter {interpreter} does not exist'


@pytest.mark.parametrize('package', ['panto_ros', 'panto_msgs'])
def test_ament_index_marker(package: str) -> None:
    marker = INSTALL / package / 'share' / 'ament_index' / 'resource_index' / 'packages' / package
    assert marker.is_file(), f'ament index marker {marker} missing'
    assert (INSTALL / package / 'share' / package / 'package.xml').is_file()


@pytest.mark.parametrize('package', ['panto_ros', 'panto_msgs'])
def test_ament_index_lookup(package: str) -> None:
    from ament_index_python.packages import get_package_prefix

    assert Path(get_package_prefix(package)).resolve() == (INSTALL / package).resolve()


def test_msg_files_installed() -> None:
    share = INSTALL / 'panto_msgs' / 'share' / 'panto_msgs' / 'msg'
    for name in MESSAGES:
        installed = share / f'{name}.msg'
        assert installed.is_file(), f'{installed} missing'
        assert installed.read_bytes() == (MSG_DIR / f'{name}.msg').read_bytes()
    assert sorted(p.stem for p in MSG_DIR.glob('*.msg')) == sorted(MESSAGES)


def test_data_files_installed() -> None:
    for folder in ('config', 'scenarios'):
        sources = sorted(p.name for p in (ROOT / folder).glob('*.yaml'))
        share = INSTALL / 'panto_ros' / 'share' / 'panto_ros' / folder
        installed = sorted(p.name for p in share.glob('*.yaml'))
        assert installed == sources, f'{folder}/*.yaml not installed to {share}'


def test_panto_ros_manifest_declares_runtime_deps() -> None:
    root = _manifest(ROOT / 'package.xml')
    assert root.get('format') == '3'
    assert root.findtext('name') == 'panto_ros'
    assert root.findtext('export/build_type') == 'ament_python'
    declared = {e.text for tag in ('depend', 'exec_depend') for e in root.iter(tag)}
    assert RUNTIME_DEPS <= declared, f'undeclared: {sorted(RUNTIME_DEPS - declared)}'


def test_panto_msgs_manifest_is_an_interface_package() -> None:
    root = _manifest(ROOT / 'msg_defs' / 'package.xml')
    assert root.get('format') == '3'
    assert root.findtext('name') == 'panto_msgs'
    assert root.findtext('export/build_type') == 'ament_cmake'
    assert root.findtext('member_of_group') == 'rosidl_interface_packages'
    build = {e.text for tag in ('buildtool_depend', 'depend', 'build_depend')
             for e in root.iter(tag)}
    assert {'ament_cmake', 'rosidl_default_generators', 'std_msgs', 'builtin_interfaces'} <= build
    assert 'rosidl_default_runtime' in {e.text for e in root.iter('exec_depend')}


@pytest.mark.parametrize('manifest', ['package.xml', 'msg_defs/package.xml'])
def test_manifest_valid_for_catkin_pkg(manifest: str) -> None:
    from catkin_pkg.package import parse_package

    package = parse_package(str(ROOT / manifest))
    package.validate()


def test_setup_cfg_installs_scripts_to_lib() -> None:
    text = (ROOT / 'setup.cfg').read_text(encoding='utf-8')
    assert 'install_scripts=$base/lib/panto_ros' in text.replace(' ', '')
    assert 'script_dir=$base/lib/panto_ros' in text.replace(' ', '')


@pytest.mark.parametrize('name', MESSAGES)
def test_generated_message_matches_msg_file(name: str, msg_specs: dict[str, MsgSpec]) -> None:
    module = importlib.import_module('panto_msgs.msg')
    cls = getattr(module, name)
    spec = msg_specs[name]
    expected = {}
    for field in spec.fields:
        expected[field.name] = PRIMITIVES.get(field.type, field.type)
    assert cls.get_fields_and_field_types() == expected
    for const in spec.constants:
        assert getattr(cls, const.name) == int(const.value), const.name
