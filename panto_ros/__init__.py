"""panto_ros: a ROS 2 node suite emulating a pantograph on a rigid overhead contact line.

The package is layered: ``core`` (physics, never imports rclpy), ``nodes`` (one ROS node
per module), ``bag`` (rosbag2-layout MCAP reading and writing) and the ``panto`` command
line in ``cli``. See README.md and DESIGN.md.
"""

__all__ = []
