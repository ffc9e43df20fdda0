"""QoS of the contract topics, in one place so every publisher and subscriber agree."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Ship motion runs ahead of /clock (lockstep) and a late simulator or recorder must still
# get the look-ahead already published, so it is kept and re-sent to late joiners.
SHIP_MOTION = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=4096,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
# State and commands in the lockstep loop: reliable, nothing dropped in a burst. A reliable
# writer keeps only `depth` samples for a reader that has not acknowledged them: 1000 lets
# a recorder fall 10 s of sim time at 100 Hz behind (the demo's lockstep runs ~7x real
# time: 1.4 s wall) without a loss; 100 lost states to a recorder briefly descheduled.
STATE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
# Latched selections and descriptions (/arm/active_controller, /robot_description).
LATCHED = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
CLOCK = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,  # as STATE
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
