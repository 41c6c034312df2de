"""The bridge's ROS 2 mode (issue 10): `rmw_zenoh`'s keys, CDR with the 4-byte
encapsulation header and the 33-byte attachment, written here by hand from the format's
description (no ROS 2 installation is used). The same recorded stream as in
test_bridge.py, as `geometry_msgs/msg/PointStamped` with a `nav_msgs/msg/Odometry` rate,
gives the FMU's outputs bit for bit; the type hashes are the RIHS01 of the definitions."""

import hashlib
import json
import os
import re
import struct
import time

import numpy as np
import pytest

from bridge_peer import ROOT, BridgeProcess, Collector, session, wait_until
from test_bridge import N, SKIPPED, TS, recorded_stream, through_the_fmu

# RIHS01 (REP 2011): sha256 of the type description as JSON, default values left out.
NESTED, INT32, UINT32, DOUBLE, BOOLEAN, STRING, ARRAY = 1, 6, 7, 11, 15, 17, 48


def field(name, type_id, nested="", capacity=0):
    return {"name": name, "type": {"type_id": type_id, "capacity": capacity, "string_capacity": 0, "nested_type_name": nested}}


TYPES = {
    "std_msgs/msg/String": [field("data", STRING)],
    "std_msgs/msg/Bool": [field("data", BOOLEAN)],
    "std_msgs/msg/Int32": [field("data", INT32)],
    "builtin_interfaces/msg/Time": [field("sec", INT32), field("nanosec", UINT32)],
    "std_msgs/msg/Header": [field("stamp", NESTED, "builtin_interfaces/msg/Time"), field("frame_id", STRING)],
    "geometry_msgs/msg/Point": [field(c, DOUBLE) for c in "xyz"],
    "geometry_msgs/msg/Vector3": [field(c, DOUBLE) for c in "xyz"],
    "geometry_msgs/msg/Quaternion": [field(c, DOUBLE) for c in "xyzw"],
    "geometry_msgs/msg/PointStamped": [field("header", NESTED, "std_msgs/msg/Header"), field("point", NESTED, "geometry_msgs/msg/Point")],
    "geometry_msgs/msg/Pose": [field("position", NESTED, "geometry_msgs/msg/Point"), field("orientation", NESTED, "geometry_msgs/msg/Quaternion")],
    "geometry_msgs/msg/Twist": [field("linear", NESTED, "geometry_msgs/msg/Vector3"), field("angular", NESTED, "geometry_msgs/msg/Vector3")],
    "geometry_msgs/msg/PoseWithCovariance": [field("pose", NESTED, "geometry_msgs/msg/Pose"), field("covariance", DOUBLE + ARRAY, capacity=36)],
    "geometry_msgs/msg/TwistWithCovariance": [field("twist", NESTED, "geometry_msgs/msg/Twist"), field("covariance", DOUBLE + ARRAY, capacity=36)],
    "nav_msgs/msg/Odometry": [
        field("header", NESTED, "std_msgs/msg/Header"),
        field("child_frame_id", STRING),
        field("pose", NESTED, "geometry_msgs/msg/PoseWithCovariance"),
        field("twist", NESTED, "geometry_msgs/msg/TwistWithCovariance"),
    ],
}


def rihs01(name):
    refs, todo = set(), [name]
    while todo:
        for f in TYPES[todo.pop()]:
            n = f["type"]["nested_type_name"]
            if n and n not in refs:
                refs.add(n)
                todo.append(n)
    d = {
        "type_description": {"type_name": name, "fields": TYPES[name]},
        "referenced_type_descriptions": [{"type_name": r, "fields": TYPES[r]} for r in sorted(refs)],
    }
    text = json.dumps(d, ensure_ascii=True, separators=(", ", ": "))
    return "RIHS01_" + hashlib.sha256(text.encode()).hexdigest()


def dds_name(name):
    pkg, kind, t = name.split("/")
    return f"{pkg}::{kind}::dds_::{t}_"


def test_the_type_hashes_are_the_rihs01_of_the_definitions():
    # The algorithm against a hash published for std_msgs/msg/String (ROS 2 Jazzy).
    assert rihs01("std_msgs/msg/String") == "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    with open(os.path.join(ROOT, "bridge", "src", "ros2.rs")) as f:
        src = f.read()
    found = dict(re.findall(r'dds_name: "([^"]+)",\s*hash: "([^"]+)"', src))
    for name in ["geometry_msgs/msg/PointStamped", "nav_msgs/msg/Odometry", "std_msgs/msg/Bool", "std_msgs/msg/Int32"]:
        assert found[dds_name(name)] == rihs01(name), name


def key(topic, name):
    return f"0/{topic}/{dds_name(name)}/{rihs01(name)}"


class Cdr:
    """XCDR1 little endian, alignment from the start of the body."""

    def __init__(self):
        self.b = bytearray()

    def _align(self, n):
        while len(self.b) % n:
            self.b.append(0)

    def i32(self, x):
        self._align(4)
        self.b += struct.pack("<i", x)
        return self

    def u32(self, x):
        self._align(4)
        self.b += struct.pack("<I", x)
        return self

    def f64(self, x):
        self._align(8)
        self.b += struct.pack("<d", x)
        return self

    def string(self, s):
        self.u32(len(s) + 1)
        self.b += s.encode() + b"\0"
        return self

    def bytes(self):
        return b"\x00\x01\x00\x00" + bytes(self.b)


def header(c, t, frame):
    sec = int(np.floor(t))
    return c.i32(sec).u32(int(round((t - sec) * 1e9))).string(frame)


def point_stamped(t, x, y, z, frame="map"):
    return header(Cdr(), t, frame).f64(x).f64(y).f64(z).bytes()


def odometry(t, vx):
    c = header(Cdr(), t, "odom").string("base_link")
    for v in [0, 0, 0, 0, 0, 0, 1] + [0] * 36 + [vx, 0, 0, 0, 0, 0] + [0] * 36:
        c.f64(v)
    return c.bytes()


def attachment(seq, gid=bytes(range(16))):
    return struct.pack("<qqB", seq, time.time_ns(), 16) + gid


def decode_point_stamped(b):
    assert b[:4] == b"\x00\x01\x00\x00"
    body = b[4:]
    sec, nsec, n = struct.unpack_from("<iII", body, 0)
    frame = body[12 : 12 + n - 1].decode()
    off = 12 + n
    off += -off % 8
    x, y, z = struct.unpack_from("<ddd", body, off)
    assert off + 24 == len(body)
    return sec + nsec * 1e-9, frame, x, y, z


@pytest.fixture
def bridge(tmp_path):
    made = []

    def start(config):
        b = BridgeProcess(str(tmp_path), config)
        made.append(b)
        return b

    yield start
    for b in made:
        b.stop()


def test_the_ros2_mode_gives_the_fmus_outputs_bit_for_bit(dist, bridge):
    t, y, rate = recorded_stream()
    seen_y, seen_rate = y.copy(), rate.copy()
    seen_y[SKIPPED], seen_rate[SKIPPED] = np.nan, rate[SKIPPED + 1]
    expected = through_the_fmu(dist, {"use_aux_rate": True}, seen_y, seen_rate)

    b = bridge({"format": "ros2", "keys": {"rate": "robot/*/odom"}, "filter": {"use_aux_rate": True}, "queue_depth": 100000})
    z = session([b.endpoint])
    try:
        corrected = Collector(z, key("robot/r1/pose/corrected", "geometry_msgs/msg/PointStamped"), lambda p: p.to_bytes())
        attachments = []
        sub = z.declare_subscriber(
            key("robot/r1/pose/corrected", "geometry_msgs/msg/PointStamped"),
            lambda s: attachments.append(s.attachment.to_bytes() if s.attachment is not None else None),
        )
        alarms = Collector(z, key("robot/r1/pose/alarm", "std_msgs/msg/Bool"), lambda p: p.to_bytes())
        status = Collector(z, key("robot/r1/pose/status", "std_msgs/msg/Int32"), lambda p: p.to_bytes())
        time.sleep(0.5)
        measured = key("robot/r1/pose/measured", "geometry_msgs/msg/PointStamped")
        odom = key("robot/r1/odom", "nav_msgs/msg/Odometry")
        for k in range(N):
            if k == SKIPPED:
                continue
            z.put(odom, odometry(t[k], rate[k]), attachment=attachment(k + 1))
            z.put(measured, point_stamped(t[k], y[k], 2.5, -1.0), attachment=attachment(k + 1))
            if k == 50:
                z.put(measured, b"\x00\x01\x00\x00garbage", attachment=attachment(1000))  # bad CDR
                z.put(measured, point_stamped(t[k], 1.0, 0, 0), attachment=b"\x01" * 20)  # bad attachment
        got = corrected.wait_for(N - 1)
        assert len(got) == N - 1
        sent = [k for k in range(N) if k != SKIPPED]
        mismatches = []
        for k, (_, msg) in zip(sent, got):
            stamp, frame, x, yy, zz = decode_point_stamped(msg)
            assert (frame, yy, zz) == ("map", 2.5, -1.0)
            assert abs(stamp - t[k]) < 1e-9
            if x != expected[k][0]:
                mismatches.append((k, x, expected[k][0]))
        assert not mismatches, f"{len(mismatches)} differ, first {mismatches[:3]}"
        # rmw_zenoh's attachment on every sample: sequence 1, 2, ..., one GID.
        assert wait_until(lambda: len(attachments) == N - 1)
        seqs = [struct.unpack_from("<q", a, 0)[0] for a in attachments]
        assert all(len(a) == 33 and a[16] == 16 for a in attachments)
        assert seqs == list(range(1, N)) and len({a[17:] for a in attachments}) == 1
        # Bool and Int32 at each change of what was published (the missing sample is fed but
        # not answered), in CDR.
        published = [expected[k][2] for k in sent]
        want_alarms = [a for i, a in enumerate(published) if i == 0 or a != published[i - 1]]
        assert [a[1] for a in alarms.wait_for(len(want_alarms))] == [b"\x00\x01\x00\x00" + bytes([v]) for v in want_alarms]
        assert all(len(s[1]) == 8 for s in status.items)
        s = b.stats(z)["per_stream"]["r1"]
        # Rejected: the bad CDR, the bad attachment and the NaN (fed as a lost sample).
        assert (s["rejected"], s["missed"], s["late"], s["dropped"]) == (3, 1, 0, 0), s
        sub.undeclare()
    finally:
        z.close()
