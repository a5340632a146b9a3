"""Contact-quality monitoring as plain Python (no ROS): the contact_monitor node's logic.

``records`` holds the input and output records, ``losses`` the loss-of-contact detector,
``stats`` the sliding-window statistics (railway practice, EN 50317/50367 style),
``quality`` the thresholds -> OK/WARN/ERROR, and ``monitor`` the stream driver that merges
state samples and impacts in simulation-time order. ``analyse`` runs the same logic on
arrays (e.g. read from a bag).
"""

from panto_ros.monitor.losses import LossDetector
from panto_ros.monitor.monitor import ContactMonitor, MonitorConfig, MonitorOutput, analyse
from panto_ros.monitor.quality import Check, Level, Thresholds, assess
from panto_ros.monitor.records import ContactLoss, ContactStats, ImpactRecord, StateRecord
from panto_ros.monitor.stats import LowPass, WindowStatistics

__all__ = [
    'Check', 'ContactLoss', 'ContactMonitor', 'ContactStats', 'ImpactRecord', 'Level',
    'LossDetector', 'LowPass', 'MonitorConfig', 'MonitorOutput', 'StateRecord', 'Thresholds',
    'WindowStatistics', 'analyse', 'assess',
]
