"""The physics core is a plain library: importing and running it never loads ROS."""

from __future__ import annotations

import subprocess
import sys


def test_core_never_imports_rclpy() -> None:
    code = ('import sys\n'
            'import panto_ros.core.run, panto_ros.core.theory, panto_ros.core.output\n'
            'panto_ros.core.run.simulate(panto_ros.core.parameters.PantographParameters(),'
            ' 11.1, 0.1)\n'
            'bad = [m for m in sys.modules if m.split(".")[0] in ("rclpy", "rosidl_runtime_py",'
            ' "panto_msgs", "std_msgs")]\n'
            'print(bad)\n'
            'sys.exit(1 if bad else 0)\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
