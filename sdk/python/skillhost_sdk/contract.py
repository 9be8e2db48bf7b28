"""The world-model contract: the attribute and relation names the host, the planner and
the simulator read or write, as in the Rust SDK's ``contract`` module (whose docs say
how the planner reads each one)."""

HOLDING = "holding"          # relation holding(ROBOT, ITEM)
ATTACHED = "attached"        # relation attached(THING, ROBOT): travels with the robot
APPROACH_X = "approach-x"    # location: where the base stands to work there [m]
APPROACH_Y = "approach-y"
APPROACH_YAW = "approach-yaw"  # [rad]
ROBOT_AT_XY = 0.10           # (robot-at ?l) tolerance [m]
ROBOT_AT_YAW = 0.10          # [rad]
ACCEPTS = "accepts"          # location: "empty" or "full"
CAPACITY = "capacity"        # location: fixed places (the rack's slots)
CALIBRATED = "calibrated"    # location: its pose was calibrated
ACTIVATED = "activated"      # machine: started
FULL = "full"                # item: a box with contents
MODEL = "model"              # item: object-database model (tabletop label)
CODE = "code"                # item or location marker: QR payload (QR label)
