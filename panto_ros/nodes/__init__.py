"""The executables of panto_ros: one ROS 2 node per module, each with a ``main``."""
