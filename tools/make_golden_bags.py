"""Regenerate the golden bags in bags/ from their scenario files.

    tools/run.sh python tools/make_golden_bags.py [NAME ...]

Each ``bags/NAME.yaml`` is run by ``bringup`` with recording into ``bags/NAME/``; the
bringup stores the run's parameters in the bag as ``parameters.json``. The
physics of the results is checked by test/analysis/test_golden_bags_physics.py; regenerate
only after a deliberate change, and say why in the commit.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from panto_ros.analysis.golden import record_scenario  # noqa: E402


def main(names: list[str]) -> int:
    scenarios = sorted((ROOT / 'bags').glob('*.yaml'))
    if names:
        scenarios = [s for s in scenarios if s.stem in names]
    for scenario in scenarios:
        out = ROOT / 'bags' / scenario.stem
        if out.exists():
            shutil.rmtree(out)
        try:
            record_scenario(scenario, out)
        except subprocess.CalledProcessError as err:
            print(f'{scenario.name}: bringup failed ({err.returncode})', file=sys.stderr)
            return 1
        size = sum(f.stat().st_size for f in out.iterdir())
        print(f'{out.relative_to(ROOT)}: {size / 1e6:.2f} MB')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
