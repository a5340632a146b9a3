"""The physics of panto_ros: a plain Python library with no ROS import.

Parameters and nondimensionalisation (``parameters``), closed-form modes (``modes``),
certified event location (``trig``), the event-driven integrator (``simulator``), speed
schedules (``schedule``) and the analytic theory (``theory``).
"""
