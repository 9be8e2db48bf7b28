"""An independent ROS 2 peer for `skillhost sim ros2`: Eclipse Cyclone DDS (the
`cyclonedds` Python package), with the standard ROS 2 message types written here as
IDL structs under their ROS 2 DDS names, talking to the simulator as an
rmw_cyclonedds node would.

It reads /joint_states and /tf, sends cmd_vel and reads /odom to see the base move,
calls the FollowJointTrajectory action's send_goal and get_result services (with
rmw_cyclonedds's request header: the client's GUID and a sequence number), and points
the head with the PointHead action and reads the detections (vision_msgs) and the depth
image the look publishes. It prints one JSON object with what it saw; the Rust test
judges it.

    python3 cyclone_probe.py DOMAIN_ID
"""

import json
import math
import os
import sys
import time
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int8, int32, int64, sequence, uint8, uint16, uint32, uint64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


def ros(package, kind, name):
    """The DDS type name of a ROS 2 type: `pkg::msg::dds_::Name_`."""
    return f"{package}::{kind}::dds_::{name}_"


@dataclass
class Time(IdlStruct, typename=ros("builtin_interfaces", "msg", "Time")):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Duration(IdlStruct, typename=ros("builtin_interfaces", "msg", "Duration")):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename=ros("std_msgs", "msg", "Header")):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class JointState(IdlStruct, typename=ros("sensor_msgs", "msg", "JointState")):
    header: Header = field(default_factory=Header)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


@dataclass
class Vector3(IdlStruct, typename=ros("geometry_msgs", "msg", "Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Point(IdlStruct, typename=ros("geometry_msgs", "msg", "Point")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename=ros("geometry_msgs", "msg", "Quaternion")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Pose(IdlStruct, typename=ros("geometry_msgs", "msg", "Pose")):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class Transform(IdlStruct, typename=ros("geometry_msgs", "msg", "Transform")):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename=ros("geometry_msgs", "msg", "TransformStamped")):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@dataclass
class TFMessage(IdlStruct, typename=ros("tf2_msgs", "msg", "TFMessage")):
    transforms: sequence[TransformStamped] = field(default_factory=list)


@dataclass
class Twist(IdlStruct, typename=ros("geometry_msgs", "msg", "Twist")):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class PoseWithCovariance(IdlStruct, typename=ros("geometry_msgs", "msg", "PoseWithCovariance")):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class TwistWithCovariance(IdlStruct, typename=ros("geometry_msgs", "msg", "TwistWithCovariance")):
    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
class Odometry(IdlStruct, typename=ros("nav_msgs", "msg", "Odometry")):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class JointTrajectoryPoint(IdlStruct, typename=ros("trajectory_msgs", "msg", "JointTrajectoryPoint")):
    positions: sequence[float64] = field(default_factory=list)
    velocities: sequence[float64] = field(default_factory=list)
    accelerations: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)
    time_from_start: Duration = field(default_factory=Duration)


@dataclass
class JointTrajectory(IdlStruct, typename=ros("trajectory_msgs", "msg", "JointTrajectory")):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    points: sequence[JointTrajectoryPoint] = field(default_factory=list)


@dataclass
class MultiDOFJointTrajectoryPoint(IdlStruct, typename=ros("trajectory_msgs", "msg", "MultiDOFJointTrajectoryPoint")):
    transforms: sequence[Transform] = field(default_factory=list)
    velocities: sequence[Twist] = field(default_factory=list)
    accelerations: sequence[Twist] = field(default_factory=list)
    time_from_start: Duration = field(default_factory=Duration)


@dataclass
class MultiDOFJointTrajectory(IdlStruct, typename=ros("trajectory_msgs", "msg", "MultiDOFJointTrajectory")):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    points: sequence[MultiDOFJointTrajectoryPoint] = field(default_factory=list)


@dataclass
class JointTolerance(IdlStruct, typename=ros("control_msgs", "msg", "JointTolerance")):
    name: str = ""
    position: float64 = 0.0
    velocity: float64 = 0.0
    acceleration: float64 = 0.0


@dataclass
class JointComponentTolerance(IdlStruct, typename=ros("control_msgs", "msg", "JointComponentTolerance")):
    joint_name: str = ""
    component: uint16 = 0
    position: float64 = 0.0
    velocity: float64 = 0.0
    acceleration: float64 = 0.0


@dataclass
class FollowJointTrajectoryGoal(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_Goal")):
    trajectory: JointTrajectory = field(default_factory=JointTrajectory)
    multi_dof_trajectory: MultiDOFJointTrajectory = field(default_factory=MultiDOFJointTrajectory)
    path_tolerance: sequence[JointTolerance] = field(default_factory=list)
    component_path_tolerance: sequence[JointComponentTolerance] = field(default_factory=list)
    goal_tolerance: sequence[JointTolerance] = field(default_factory=list)
    component_goal_tolerance: sequence[JointComponentTolerance] = field(default_factory=list)
    goal_time_tolerance: Duration = field(default_factory=Duration)


@dataclass
class FollowJointTrajectoryResult(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_Result")):
    error_code: int32 = 0
    error_string: str = ""


@dataclass
class UUID(IdlStruct, typename=ros("unique_identifier_msgs", "msg", "UUID")):
    uuid: array[uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class PointStamped(IdlStruct, typename=ros("geometry_msgs", "msg", "PointStamped")):
    header: Header = field(default_factory=Header)
    point: Point = field(default_factory=Point)


@dataclass
class PointHeadGoal(IdlStruct, typename=ros("control_msgs", "action", "PointHead_Goal")):
    target: PointStamped = field(default_factory=PointStamped)
    pointing_axis: Vector3 = field(default_factory=Vector3)
    pointing_frame: str = ""
    min_duration: Duration = field(default_factory=Duration)
    max_velocity: float64 = 0.0


@dataclass
class PointHeadResult(IdlStruct, typename=ros("control_msgs", "action", "PointHead_Result")):
    structure_needs_at_least_one_member: uint8 = 0


@dataclass
class ObjectHypothesis(IdlStruct, typename=ros("vision_msgs", "msg", "ObjectHypothesis")):
    class_id: str = ""
    score: float64 = 0.0


@dataclass
class ObjectHypothesisWithPose(IdlStruct, typename=ros("vision_msgs", "msg", "ObjectHypothesisWithPose")):
    hypothesis: ObjectHypothesis = field(default_factory=ObjectHypothesis)
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)


@dataclass
class BoundingBox3D(IdlStruct, typename=ros("vision_msgs", "msg", "BoundingBox3D")):
    center: Pose = field(default_factory=Pose)
    size: Vector3 = field(default_factory=Vector3)


@dataclass
class Detection3D(IdlStruct, typename=ros("vision_msgs", "msg", "Detection3D")):
    header: Header = field(default_factory=Header)
    results: sequence[ObjectHypothesisWithPose] = field(default_factory=list)
    bbox: BoundingBox3D = field(default_factory=BoundingBox3D)
    id: str = ""


@dataclass
class Detection3DArray(IdlStruct, typename=ros("vision_msgs", "msg", "Detection3DArray")):
    header: Header = field(default_factory=Header)
    detections: sequence[Detection3D] = field(default_factory=list)


@dataclass
class Image(IdlStruct, typename=ros("sensor_msgs", "msg", "Image")):
    header: Header = field(default_factory=Header)
    height: uint32 = 0
    width: uint32 = 0
    encoding: str = ""
    is_bigendian: uint8 = 0
    step: uint32 = 0
    data: sequence[uint8] = field(default_factory=list)


@dataclass
class PointHeadSendGoalRequest(IdlStruct, typename=ros("control_msgs", "action", "PointHead_SendGoal_Request")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    goal_id: UUID = field(default_factory=UUID)
    goal: PointHeadGoal = field(default_factory=PointHeadGoal)


@dataclass
class PointHeadSendGoalResponse(IdlStruct, typename=ros("control_msgs", "action", "PointHead_SendGoal_Response")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    accepted: bool = False
    stamp: Time = field(default_factory=Time)


@dataclass
class PointHeadGetResultRequest(IdlStruct, typename=ros("control_msgs", "action", "PointHead_GetResult_Request")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    goal_id: UUID = field(default_factory=UUID)


@dataclass
class PointHeadGetResultResponse(IdlStruct, typename=ros("control_msgs", "action", "PointHead_GetResult_Response")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    status: int8 = 0
    result: PointHeadResult = field(default_factory=PointHeadResult)


# rmw_cyclonedds puts a request header (the client's GUID, a sequence number) before
# every request and reply: ServiceMapping::Cyclone on the simulator's side.
@dataclass
class SendGoalRequest(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_SendGoal_Request")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    goal_id: UUID = field(default_factory=UUID)
    goal: FollowJointTrajectoryGoal = field(default_factory=FollowJointTrajectoryGoal)


@dataclass
class SendGoalResponse(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_SendGoal_Response")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    accepted: bool = False
    stamp: Time = field(default_factory=Time)


@dataclass
class GetResultRequest(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_GetResult_Request")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    goal_id: UUID = field(default_factory=UUID)


@dataclass
class GetResultResponse(IdlStruct, typename=ros("control_msgs", "action", "FollowJointTrajectory_GetResult_Response")):
    client_guid: uint64 = 0
    sequence_number: int64 = 0
    status: int8 = 0
    result: FollowJointTrajectoryResult = field(default_factory=FollowJointTrajectoryResult)


RELIABLE = Qos(
    Policy.Reliability.Reliable(duration(milliseconds=100)),
    Policy.Durability.Volatile,
    Policy.History.KeepLast(10),
)


def take_one(reader, seconds):
    """The first sample `reader` gets within `seconds`, or None."""
    deadline = time.time() + seconds
    while time.time() < deadline:
        for s in reader.take(N=10):
            return s
        time.sleep(0.01)
    return None


def call(participant, service, req_type, resp_type, request, seconds):
    """One rmw_cyclonedds-style service call: the reply that echoes our header."""
    writer = DataWriter(participant, Topic(participant, f"rq/{service}Request", req_type, qos=RELIABLE), qos=RELIABLE)
    reader = DataReader(participant, Topic(participant, f"rr/{service}Reply", resp_type, qos=RELIABLE), qos=RELIABLE)
    # Wait for the server's reader and writer to match ours.
    deadline = time.time() + seconds
    while time.time() < deadline:
        if writer.get_matched_subscriptions() and reader.get_matched_publications():
            break
        time.sleep(0.05)
    else:
        return None, "the service never matched"
    time.sleep(0.2)
    writer.write(request)
    while time.time() < deadline:
        for reply in reader.take(N=10):
            if reply.client_guid == request.client_guid and reply.sequence_number == request.sequence_number:
                return reply, None
        time.sleep(0.01)
    return None, "no reply"


def main():
    domain = int(sys.argv[1])
    dp = DomainParticipant(domain)
    out = {}

    joints = DataReader(dp, Topic(dp, "rt/joint_states", JointState, qos=RELIABLE), qos=RELIABLE)
    tf = DataReader(dp, Topic(dp, "rt/tf", TFMessage, qos=RELIABLE), qos=RELIABLE)
    odom = DataReader(dp, Topic(dp, "rt/odom", Odometry, qos=RELIABLE), qos=RELIABLE)
    cmd = DataWriter(dp, Topic(dp, "rt/cmd_vel", Twist, qos=RELIABLE), qos=RELIABLE)

    js = take_one(joints, 20)
    out["joint_names"] = list(js.name) if js else None
    out["joint_positions"] = list(js.position) if js else None
    frames = take_one(tf, 10)
    out["tf"] = [[t.header.frame_id, t.child_frame_id] for t in frames.transforms] if frames else None

    # Turn on the spot at 0.3 rad/s for 1 s through cmd_vel; odometry must follow.
    start = take_one(odom, 10)
    out["odom_frames"] = [start.header.frame_id, start.child_frame_id] if start else None
    t_end = time.time() + 1.0
    while time.time() < t_end:
        cmd.write(Twist(angular=Vector3(z=0.3)))
        time.sleep(0.05)
    time.sleep(0.7)  # the watchdog stops the base
    odom.take(N=1000)
    after = take_one(odom, 5)
    if start and after:
        q0, q1 = start.pose.pose.orientation, after.pose.pose.orientation
        yaw = lambda q: math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        out["odom_turned"] = yaw(q1) - yaw(q0)

    # FollowJointTrajectory: move the first joint by 0.1 rad through send_goal, then
    # get_result.
    if js:
        # The arm controller's joints: the joint states also carry the gripper's.
        arm = [(n, p) for n, p in zip(js.name, js.position) if n != "gripper_finger_joint"]
        target = [p for _, p in arm]
        target[0] += 0.1
        goal = FollowJointTrajectoryGoal(
            trajectory=JointTrajectory(
                joint_names=[n for n, _ in arm],
                points=[JointTrajectoryPoint(positions=target, time_from_start=Duration(sec=1))],
            )
        )
        goal_id = UUID(uuid=list(os.urandom(16)))
        guid = int.from_bytes(os.urandom(8), "little")
        service = "arm_controller/follow_joint_trajectory/_action/"
        reply, err = call(dp, service + "send_goal", SendGoalRequest, SendGoalResponse,
                          SendGoalRequest(client_guid=guid, sequence_number=1, goal_id=goal_id, goal=goal), 20)
        out["accepted"] = reply.accepted if reply else err
        if reply and reply.accepted:
            result, err = call(dp, service + "get_result", GetResultRequest, GetResultResponse,
                               GetResultRequest(client_guid=guid, sequence_number=2, goal_id=goal_id), 20)
            out["result"] = {"status": result.status, "error_code": result.result.error_code,
                             "error_string": result.result.error_string} if result else err
            moved = take_one(joints, 5)
            joints.take(N=1000)
            moved = take_one(joints, 5)
            out["joint0_after"] = moved.position[0] if moved else None
            out["joint0_target"] = target[0]
        # A goal for a joint the arm does not have is rejected.
        bad = FollowJointTrajectoryGoal(trajectory=JointTrajectory(
            joint_names=["no_such_joint"], points=[JointTrajectoryPoint(positions=[0.0])]))
        reply, err = call(dp, service + "send_goal", SendGoalRequest, SendGoalResponse,
                          SendGoalRequest(client_guid=guid, sequence_number=3,
                                          goal_id=UUID(uuid=list(os.urandom(16))), goal=bad), 20)
        out["bad_accepted"] = reply.accepted if reply else err

    # PointHead at the work surface in front of the robot, then the look's readings.
    detections = DataReader(dp, Topic(dp, "rt/detections", Detection3DArray, qos=RELIABLE), qos=RELIABLE)
    depth = DataReader(dp, Topic(dp, "rt/camera/depth/image_raw", Image, qos=RELIABLE), qos=RELIABLE)
    deadline = time.time() + 10
    while time.time() < deadline and not (detections.get_matched_publications() and depth.get_matched_publications()):
        time.sleep(0.05)
    head = "head_controller/point_head/_action/"
    target = PointStamped(header=Header(frame_id="base_link"), point=Point(x=0.9, y=0.0, z=0.85))
    goal_id = UUID(uuid=list(os.urandom(16)))
    reply, err = call(dp, head + "send_goal", PointHeadSendGoalRequest, PointHeadSendGoalResponse,
                      PointHeadSendGoalRequest(client_guid=guid, sequence_number=4, goal_id=goal_id,
                                               goal=PointHeadGoal(target=target, pointing_axis=Vector3(x=1.0),
                                                                  pointing_frame="camera_link")), 20)
    out["head_accepted"] = reply.accepted if reply else err
    if reply and reply.accepted:
        result, err = call(dp, head + "get_result", PointHeadGetResultRequest, PointHeadGetResultResponse,
                           PointHeadGetResultRequest(client_guid=guid, sequence_number=5, goal_id=goal_id), 20)
        out["head_status"] = result.status if result else err
        seen = take_one(detections, 5)
        out["detections"] = [{"frame": d.header.frame_id, "class": d.results[0].hypothesis.class_id if d.results else None,
                              "id": d.id, "size": [d.bbox.size.x, d.bbox.size.y, d.bbox.size.z]}
                             for d in seen.detections] if seen else None
        image = take_one(depth, 5)
        out["depth"] = {"frame": image.header.frame_id, "encoding": image.encoding, "width": image.width,
                        "height": image.height, "bytes": len(image.data)} if image else None
    print(json.dumps(out))


if __name__ == "__main__":
    main()
