"""Reads a skillhost recording with readers that are not ours — Foxglove's `mcap` package
and its ROS 2 CDR decoder (`mcap-ros2-support`), which decode each message from the
schema the file carries — and prints what it holds as one JSON object for the test
(host/cli/tests/record.rs) to check.

Usage: read_mcap.py FILE.mcap
"""

import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def xyz(v):
    return [v.x, v.y, v.z]


def main(path):
    out = {
        "counts": {},
        "events": {},
        "primitive_failures": 0,
        "steps_ok": [],
        "step_changes": 0,
        "world_changes": 0,
        "world_revisions": [],
        "tf_edges": [],
        "frames_last": {},
        "joint_names": None,
        "joint_samples": 0,
        "detections": 0,
        "detected": [],
        "base_last": None,
        "monotonic": True,
    }
    edges = set()
    detected = set()
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        out["profile"] = header.profile
        out["library"] = header.library
        summary = reader.get_summary()
        out["channels"] = {
            ch.topic: {
                "schema": summary.schemas[ch.schema_id].name,
                "schema_encoding": summary.schemas[ch.schema_id].encoding,
                "message_encoding": ch.message_encoding,
            }
            for ch in summary.channels.values()
        }
        out["statistics"] = {
            summary.channels[cid].topic: n
            for cid, n in summary.statistics.channel_message_counts.items()
        }
        first = last = None
        for _schema, channel, message, msg in reader.iter_decoded_messages(
            log_time_order=False
        ):
            topic = channel.topic
            out["counts"][topic] = out["counts"].get(topic, 0) + 1
            t = message.log_time
            if last is not None and t < last:
                out["monotonic"] = False
            first = t if first is None else first
            last = t
            if topic == "/joint_states":
                out["joint_names"] = list(msg.name)
                assert len(msg.name) == len(msg.position), msg
                out["joint_samples"] += 1
            elif topic == "/tf":
                for tr in msg.transforms:
                    edges.add(f"{tr.header.frame_id}>{tr.child_frame_id}")
                    out["frames_last"][tr.child_frame_id] = xyz(tr.transform.translation)
            elif topic == "/base_pose":
                assert msg.header.frame_id == "map", msg.header
                out["base_last"] = xyz(msg.pose.position)
            elif topic == "/detections":
                for d in msg.detections:
                    out["detections"] += 1
                    detected.add(f"{d.results[0].hypothesis.class_id}:{d.id}")
            elif topic == "/skillhost/world_changes":
                w = json.loads(msg.data)
                out["world_changes"] += len(w["changes"])
                out["world_revisions"].append(w["revision"])
            elif topic == "/skillhost/events":
                e = json.loads(msg.data)
                kind = e.get("type", "?")
                out["events"][kind] = out["events"].get(kind, 0) + 1
                if kind == "primitive" and not e["ok"]:
                    out["primitive_failures"] += 1
                if kind == "step-finished":
                    r = e["report"]
                    res = r["result"]
                    out["steps_ok"].append(
                        res.get("result") == "ran"
                        and res["outcome"]["result"] == "succeeded"
                    )
                    out["step_changes"] += len(r["changes"])
        out["span_s"] = 0 if first is None else (last - first) / 1e9
    out["tf_edges"] = sorted(edges)
    out["detected"] = sorted(detected)
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
