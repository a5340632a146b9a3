"""``panto bag``: bag tools (``info``, ``play``), the parts of ``ros2 bag`` users need here.

Exit codes: 0 = done (``info``: the bag is complete and consistent); 1 = the bag cannot be
read, or (``info``) it is readable but has problems (incomplete file, no metadata.yaml,
counts that disagree, a type without definition) -- the report is printed and each
problem follows on stderr; 2 = bad command line. Errors are one line on stderr, never a
traceback.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from panto_ros.bag.errors import BagError, BagWarning

__all__ = ['main']

#: longest wait for subscribers to acknowledge the played messages [s]
DELIVERY_TIMEOUT_S = 10.0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='panto bag', description='Bag tools (rosbag2 layout, MCAP storage).'
    )
    commands = parser.add_subparsers(dest='verb', metavar='VERB', required=True)
    info = commands.add_parser(
        'info', help='summary of a bag (like ros2 bag info)', description='Summary of a bag.'
    )
    info.add_argument('bag', metavar='BAG', help='bag directory or .mcap file')
    play = commands.add_parser(
        'play',
        help='republish a bag with its simulation-time spacing',
        description='Republish the messages of a bag, spaced by their simulation time '
        '(header stamps and /clock), optionally publishing /clock.',
    )
    play.add_argument('bag', metavar='BAG', help='bag directory or .mcap file')
    play.add_argument(
        '--rate', '-r', type=float, default=1.0, help='speed factor (default 1.0; 2 = twice)'
    )
    play.add_argument('--topics', nargs='+', metavar='TOPIC', help='only these topics')
    play.add_argument(
        '--clock', action='store_true', help='publish /clock from the bag (recorded one skipped)'
    )
    play.add_argument(
        '--wait-for-subscribers',
        type=float,
        default=0.0,
        metavar='S',
        help='wait up to S seconds for a subscriber on every topic before starting',
    )
    compare = commands.add_parser(
        'compare',
        help='differences between a golden bag and another run (regression)',
        description='List the differences between a golden bag and a candidate bag: impacts, '
        'sampled states and monitor outputs (exit 0: they agree, 3: they differ).',
    )
    compare.add_argument('golden', metavar='GOLDEN', help='the reference bag')
    compare.add_argument('candidate', metavar='CANDIDATE', help='the bag to check')
    compare.add_argument('--time-tol', type=float, default=1.5e-9, metavar='S',
                         help='allowed time difference [s] (default 1.5e-9: stamps are whole ns)')
    compare.add_argument('--rel-tol', type=float, default=1e-7, metavar='R',
                         help="allowed difference relative to each field's scale (default 1e-7)")
    return parser


def _compare(args: argparse.Namespace) -> int:
    from panto_ros.analysis.regression import Tolerances, compare_bags

    differences = compare_bags(Path(args.golden), Path(args.candidate),
                               Tolerances(time_s=args.time_tol, relative=args.rel_tol))
    for line in differences:
        print(line)
    print(f'{len(differences)} difference(s)' if differences else 'bags agree')
    return 3 if differences else 0


def _info(path: str) -> int:
    from panto_ros.bag.info import format_info
    from panto_ros.bag.reader import BagReader

    with warnings.catch_warnings():
        warnings.simplefilter('ignore', BagWarning)
        with BagReader(path, warn=False) as reader:
            print(format_info(reader))
            problems = reader.problems
    for problem in problems:
        print(f'panto bag info: warning: {problem}', file=sys.stderr)
    return 1 if problems else 0


def _play(args: argparse.Namespace) -> int:
    import time

    import rclpy
    from rclpy.executors import ExternalShutdownException

    from panto_ros.bag.play import Player
    from panto_ros.bag.reader import BagReader

    if not args.rate > 0:
        print(f'panto bag play: error: --rate must be > 0, got {args.rate}', file=sys.stderr)
        return 2
    with BagReader(args.bag, warn=False) as reader:
        for problem in reader.problems:
            print(f'panto bag play: warning: {problem}', file=sys.stderr)
        with rclpy.init():
            node = rclpy.create_node('panto_bag_player')
            try:
                player = Player(node, reader, rate=args.rate, topics=args.topics, clock=args.clock)
                deadline = time.monotonic() + args.wait_for_subscribers
                while time.monotonic() < deadline and not all(
                    p.get_subscription_count() for p in player.publishers.values()
                ):
                    time.sleep(0.05)
                stats = player.play(should_stop=lambda: not rclpy.ok())
                if not player.wait_for_delivery(DELIVERY_TIMEOUT_S):
                    print('panto bag play: warning: not every subscriber acknowledged the '
                          f'last messages within {DELIVERY_TIMEOUT_S:g} s', file=sys.stderr)
            except (KeyboardInterrupt, ExternalShutdownException):
                print('panto bag play: interrupted', file=sys.stderr)
                return 1
            finally:
                node.destroy_node()
    total = sum(stats.counts.values())
    print(
        f'played {total} messages over {stats.span_ns / 1e9:.3f} s of bag time '
        f'(rate {args.rate:g}), {stats.clock_messages} /clock messages'
    )
    return 0


def main(argv: list[str]) -> int:
    """Run ``panto bag VERB ...``.

    Args:
        argv: The arguments after ``bag``.

    Returns:
        The exit code (see the module docstring).
    """
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code or 0)
    try:
        if args.verb == 'info':
            return _info(args.bag)
        if args.verb == 'compare':
            return _compare(args)
        return _play(args)
    except BagError as exc:
        print(f'panto bag {args.verb}: error: {exc}', file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f'panto bag {args.verb}: error: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'panto bag {args.verb}: error: {exc}', file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - the promise is one line, never a traceback
        print(
            f'panto bag {args.verb}: internal error: {type(exc).__name__}: {exc}', file=sys.stderr
        )
        return 1
