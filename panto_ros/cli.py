"""The ``panto`` command: one entry point, one module per sub-command.

Each sub-command lives in ``panto_ros.commands.<module>`` and exposes
``main(argv: list[str]) -> int``. Modules are imported only when their command runs, so
``panto --help`` stays fast and a command never pays for another's imports.
"""

from __future__ import annotations

import importlib
import sys

#: command name -> (module under panto_ros.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    'simulate': ('simulate', 'run a scenario on the core simulator (no ROS)'),
    'critical-speed': ('critical_speed', 'analytic critical speed(s) for loss of contact'),
    'sweep': ('sweep', 'speed sweep: bifurcation diagram, loss ratio, stability map'),
    'plot': ('plot', 'Figure-2 style plots from a bag or a simulate result'),
    'report': ('report', 'self-contained report of a run or a sweep'),
    'echo': ('echo', 'print the messages of a topic as YAML (like ros2 topic echo)'),
    'bag': ('bag', 'bag tools: info, play'),
}


def _usage() -> str:
    width = max(len(name) for name in COMMANDS)
    lines = ['usage: panto COMMAND [ARGS...]', '', 'commands:']
    lines += [f'  {name:<{width}}  {text}' for name, (_, text) in COMMANDS.items()]
    lines += ['', "Run 'panto COMMAND --help' for the options of one command."]
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``panto COMMAND ARGS...`` to ``panto_ros.commands.<module>.main``."""
    args = sys.argv[1:] if argv is None else list(argv)
    if not args or args[0] in ('-h', '--help', 'help'):
        print(_usage())
        return 0
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        print(f'panto: unknown command {name!r}\n\n{_usage()}', file=sys.stderr)
        return 2
    module = importlib.import_module(f'panto_ros.commands.{COMMANDS[name][0]}')
    return int(module.main(rest) or 0)


if __name__ == '__main__':
    sys.exit(main())
