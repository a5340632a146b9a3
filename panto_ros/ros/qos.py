"""Named QoS profiles of panto_ros, one per kind of traffic, each with the reason for it.

No profile uses the "depth 10" default: depths are chosen for the traffic they carry.
"""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

#: History depth of the keep-last profiles that carry commands: a speed programme of a
#: scenario is a handful of commands; 1000 keeps any realistic programme for late joiners.
COMMAND_HISTORY_DEPTH = 1000

#: Depth of /clock: consumers only need the latest time, but a reliable recorder should not
#: lose ticks in as-fast-as-possible runs, so keep one second of 1 kHz ticks.
CLOCK_HISTORY_DEPTH = 1000

#: Depth of the low-rate monitor outputs (stats, diagnostics): 100 s of 10 Hz output.
REPORT_HISTORY_DEPTH = 1000

#: State and impacts: reliable and KEEP_ALL on both sides. Nothing recorded may be dropped
#: silently (DESIGN.md section 4): a keep-last history would overwrite samples a slow
#: subscriber has not taken yet; keep-all makes the middleware flow-control the writer
#: instead, and the simulator never has more than ``ACK_WINDOW`` samples unacknowledged.
#: Volatile: a late joiner starts with the live stream (sequence numbers show where).
STREAM = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Loss-of-contact events: rare and each one matters, same guarantees as the stream.
EVENTS = STREAM

#: Speed commands: reliable + transient local (DESIGN.md section 4), so that a simulator
#: started after the speed_command node still receives the whole programme.
COMMANDS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=COMMAND_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: /clock: reliable (rclpy's TimeSource subscribes best effort, which matches a reliable
#: writer) and volatile: a late joiner needs the next tick, not old ones.
CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=CLOCK_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Contact statistics and /diagnostics: reliable, keep-last deep enough that a recorder
#: keeps up in fast runs; each message supersedes the previous, so old ones may go.
REPORTS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=REPORT_HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Samples the simulator may publish before it waits for every reliable subscriber to
#: acknowledge them (well below Fast DDS's default keep-all resource limit of 5000, so a
#: publish never blocks).
ACK_WINDOW = 1000
