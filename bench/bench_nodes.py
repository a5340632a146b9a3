"""Benchmark of the node suite over the middleware (recorded in docs/bench_nodes.txt).

    tools/run.sh python bench/bench_nodes.py > docs/bench_nodes.txt

simulator -> contact_monitor (and recorder) in one process and one SingleThreadedExecutor,
as bringup runs them, at 40 km/h (impact oscillation: ~56 impacts/s) with 1 kHz state
samples: state messages per second delivered with zero loss, and the real-time factor
reached; then a paced run at real_time_factor 1.0 for the pacing error. Each loss check
compares the monitor's processed samples (and the bag's count) with the samples published,
and the monitor's missing-sample count from the sequence numbers.
Not a timed test: the numbers depend on the machine (recorded one: 2 shared cores).
"""

from __future__ import annotations

import os
import platform
import random
import sys
import tempfile
import time

# a domain of its own in 1..101, not the shell's: another process of the checkout with a
# reliable /panto/state subscriber would (rightly) throttle the lossless simulator to it
os.environ['ROS_DOMAIN_ID'] = os.environ.get('PANTO_BENCH_DOMAIN_ID') or str(
    random.SystemRandom().randint(1, 101))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

import rclpy  # noqa: E402

from panto_ros.nodes.bringup import Bringup, Scenario  # noqa: E402


def run(label: str, duration_s: float, rtf: float, batch: int, record: bool) -> None:
    """One bringup run; prints one result line."""
    with tempfile.TemporaryDirectory() as tmp:
        scenario = Scenario(
            name=label,
            simulator={'initial_speed_kmh': 40.0, 'duration_s': duration_s,
                       'real_time_factor': rtf, 'batch_size': batch},
            speed={'speed_kmh': 40.0},
            record={'output': os.path.join(tmp, 'bag')} if record else None)
        context = rclpy.context.Context()
        rclpy.init(context=context)
        try:
            bringup = Bringup(scenario, context=context)
            try:
                start = time.perf_counter()
                result = bringup.run()
                total = time.perf_counter() - start
            finally:
                bringup.close()
        finally:
            rclpy.shutdown(context=context)
    samples = result['samples']
    wall = result['wall_time_s']
    lost = samples - result['monitor_samples'] + result['missing_samples']
    recorded = result.get('recorded', {}).get('/panto/state')
    rec = f', recorded {recorded}' if recorded is not None else ''
    print(f'{label:<34} {samples:>6} samples {result["impacts"]:>5} impacts  '
          f'{samples / wall:>8.0f} msg/s  {result["real_time_factor"]:>6.2f}x real time  '
          f'lost {lost}{rec}  (wall {wall:.2f} s, incl. drain {total:.2f} s; '
          f'{result["state_subscribers"]} state subscriber(s))')
    sys.stdout.flush()


def main() -> None:
    """Run the benchmark cases."""
    print(f'# bench_nodes.py: {platform.node()} {platform.processor() or platform.machine()}, '
          f'{os.cpu_count()} CPUs, Python {platform.python_version()}, rclpy (Kilted wheels), '
          'Fast DDS, one process, SingleThreadedExecutor')
    print(f'# ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]}, discovery LOCALHOST')
    print('# 40 km/h, 1 kHz state samples; msg/s = state messages delivered per wall second')
    run('monitor, batch 1 (rtf 0)', 5.0, 0.0, 1, False)
    run('monitor, batch 50 (rtf 0, bringup)', 20.0, 0.0, 50, False)
    run('monitor + recorder, batch 50 (rtf 0)', 20.0, 0.0, 50, True)
    run('monitor, paced rtf 1.0', 3.0, 1.0, 50, False)
    run('monitor, paced rtf 5.0', 5.0, 5.0, 50, False)


if __name__ == '__main__':
    main()
