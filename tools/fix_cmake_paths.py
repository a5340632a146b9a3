"""Map the wheel build machine's include paths in exported CMake files to this interpreter.

The message wheels of ros-python-wheels export CMake targets whose
INTERFACE_INCLUDE_DIRECTORIES name the build machine's paths
(``/opt/python/cp311-cp311/include/python3.11`` and a numpy include under its
site-packages). CMake refuses to configure any interface package that links them
("includes non-existent path"). This script rewrites those prefixes in
``<venv>/share/*/cmake/*.cmake`` to the real include dir of this interpreter and the
venv's site-packages. It is idempotent: a second run finds nothing to change.

Run it with the venv's python: ``.venv/bin/python tools/fix_cmake_paths.py``.
"""

from __future__ import annotations

import os
import re
import sys
import sysconfig
import tempfile
from pathlib import Path

# /opt/python/cp311-cp311/include/python3.11  and  /opt/python/cp311-cp311/lib/python3.11/...
_BUILD_ROOT = r'/opt/python/cp3\d+-cp3\d+m?'
_INCLUDE_RE = re.compile(_BUILD_ROOT + r'/include/python3\.\d+m?')
_SITE_RE = re.compile(_BUILD_ROOT + r'/lib/python3\.\d+/site-packages')


def real_paths() -> tuple[str, str]:
    """Return (python include dir, site-packages dir) of the running interpreter."""
    include = sysconfig.get_paths()['include']
    site = sysconfig.get_paths()['purelib']
    return include, site


def fix_text(text: str, include: str, site: str) -> str:
    """Return ``text`` with the build machine's prefixes replaced."""
    text = _INCLUDE_RE.sub(include.replace('\\', '\\\\'), text)
    return _SITE_RE.sub(site.replace('\\', '\\\\'), text)


def _write_atomically(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.')
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as out:
            out.write(text)
        os.chmod(tmp, path.stat().st_mode & 0o7777)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main() -> int:
    """Rewrite the exported CMake files of the current venv; print what was done."""
    prefix = Path(sys.prefix)
    include, site = real_paths()
    if not Path(include, 'Python.h').is_file():
        print(f'fix_cmake_paths: no Python.h in {include}; install the Python headers',
              file=sys.stderr)
        return 1
    changed: list[Path] = []
    already = 0
    for path in sorted(prefix.glob('share/*/cmake/*.cmake')):
        text = path.read_text(encoding='utf-8')
        if '/opt/python/' not in text:
            if include in text:
                already += 1
            continue
        new = fix_text(text, include, site)
        if new != text:
            _write_atomically(path, new)
            changed.append(path)
    missing = []
    for path in changed:
        for match in re.findall(r'INTERFACE_INCLUDE_DIRECTORIES "([^"]*)"', path.read_text()):
            missing += [d for d in match.split(';') if d and not d.startswith('$')
                        and not Path(d).exists()]
    if changed:
        print(f'fix_cmake_paths: mapped /opt/python/... -> {include} and {site} '
              f'in {len(changed)} exported CMake file(s):')
        for path in changed:
            print(f'  {path.relative_to(prefix)}')
    else:
        print(f'fix_cmake_paths: nothing to do ({already} exported CMake file(s) '
              f'already name {include})')
    if missing:
        print(f'fix_cmake_paths: still non-existent include dirs: {sorted(set(missing))}',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
