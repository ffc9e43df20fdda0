"""QoS of the contract topics, in one place so every publisher and subscriber agree."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Ship motion runs ahead of /clock (lockstep) and a late simulator or recorder must still
# get the look-ahead already published, so it is kept and re-sent to late joiners.
SHIP_MOTION = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=4096,
                         reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
# State and commands in the lockstep loop: reliable, nothing dropped in a burst.
STATE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                   reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Latched selections and descriptions (/arm/active_controller, /robot_description).
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                   reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
