"""The bridge's ROS 2 mode (issue 10): `rmw_zenoh`'s keys, CDR with the 4-byte
encapsulation header and the 33-byte attachment, written here by hand from the format's
description (no ROS 2 installation is used). The same recorded stream as in
test_bridge.py, as `geometry_msgs/msg/PointStamped` with a `nav_msgs/msg/Odometry` rate,
gives the FMU's outputs bit for bit; the type hashes are the RIHS01 of the definitions. The
bridge appears in the ROS graph with `rmw_zenoh`'s liveliness tokens (`@ros2_lv/...`, the
layout of rmw_zenoh_cpp on zenoh 1.x as read from its source), built here independently."""

import hashlib
import json
import os
import re
import struct
import time

import numpy as np
import pytest
import xxhash
import zenoh

from bridge_peer import ROOT, BridgeProcess, Collector, session, wait_until
from test_bridge import N, SKIPPED, TS, recorded_stream, route, through_the_fmu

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


def key(topic, name, domain=0):
    return f"{domain}/{topic}/{dds_name(name)}/{rihs01(name)}"


def graph_token(domain, zid, node_id, entity_id, kind, namespace, node, topic=None, name=None, qos=None):
    """`@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<kind>/<enclave>/<namespace>/<node>`,
    then `/<topic>/<DDS type>/<hash>/<QoS>` for an endpoint; names absolute, '/' as '%'."""

    def mangle(n):
        return ("/" + n.strip("/")).replace("/", "%")

    t = f"@ros2_lv/{domain}/{zid}/{node_id}/{entity_id}/{kind}/%/{mangle(namespace)}/{node}"
    if topic is not None:
        t += f"/{mangle(topic)}/{dds_name(name)}/{rihs01(name)}/{qos}"
    return t


def read_qos(q, default_durability):
    """A token's QoS as rmw_zenoh reads it, empty fields taking its defaults (reliable 1,
    keep last 1 with depth 42; durability volatile 2, or transient local 1 before 2025)."""
    reliability, durability, history, deadline, lifespan, liveliness = q.split(":")
    kind, depth = history.split(",")
    assert (deadline, lifespan, liveliness) == (",", ",", ",,"), q  # infinite, automatic
    return int(reliability or 1), int(durability or default_durability), int(kind or 1), int(depth or 42)


def graph_tokens(z):
    return sorted(str(r.ok.key_expr) for r in z.liveliness().get("@ros2_lv/**", timeout=2.0) if r.ok is not None)


def bridge_zid(z):
    """The zenoh id of the one peer of `z` (the bridge), as zenoh prints it."""
    peers = wait_until(lambda: [str(p) for p in z.info.peers_zid()])
    assert len(peers) == 1, peers
    assert re.fullmatch(r"[1-9a-f][0-9a-f]*", peers[0]), peers[0]
    return peers[0]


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
        # The attachments of the alarm and status publishers, for their GIDs.
        urgent = {"alarm": [], "status": []}
        urgent_subs = [
            z.declare_subscriber(
                key(f"robot/r1/pose/{name}", ty),
                lambda s, name=name: urgent[name].append(s.attachment.to_bytes() if s.attachment is not None else None),
            )
            for name, ty in [("alarm", "std_msgs/msg/Bool"), ("status", "std_msgs/msg/Int32")]
        ]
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
        # The default node in the graph: /fdi_bridge, domain 0; the queue depth in the
        # measured topic's subscription token.
        zid = bridge_zid(z)
        found = graph_tokens(z)
        assert graph_token(0, zid, 0, 0, "NN", "", "fdi_bridge") in found, found
        # The GID is rmw_zenoh's: XXH3-128 of the publisher's graph token, low half first.
        publisher = [t for t in found if t.split("/")[5] == "MP" and "%robot%r1%pose%corrected/" in t]
        assert len(publisher) == 1, found
        assert attachments[0][17:] == xxhash.xxh3_128_intdigest(publisher[0].encode()).to_bytes(16, "little")
        # So are the alarm's and the status's, each its own publisher's.
        for name in ("alarm", "status"):
            token = [t for t in found if t.split("/")[5] == "MP" and f"%robot%r1%pose%{name}/" in t]
            assert len(token) == 1, found
            assert urgent[name] and all(a is not None and len(a) == 33 for a in urgent[name]), name
            assert {a[17:] for a in urgent[name]} == {xxhash.xxh3_128_intdigest(token[0].encode()).to_bytes(16, "little")}, name
        for u in urgent_subs:
            u.undeclare()
        measured_token = graph_token(0, zid, 0, 1, "MS", "", "fdi_bridge", "robot/r1/pose/measured", "geometry_msgs/msg/PointStamped", ":2:,100000:,:,:,,")
        assert measured_token in found, found
        sub.undeclare()
    finally:
        z.close()


def test_the_bridge_is_a_node_of_the_ros_graph_and_its_stream_endpoints_go_with_the_stream(bridge):
    b = bridge(
        {
            "format": "ros2",
            "ros2": {"domain": 3, "node_name": "fdi_test", "namespace": "/fleet/a"},
            "keys": {"rate": "robot/*/odom"},
            "queue_depth": 50,
            "stale_after": 0.3,
            "evict_after": 1.5,
        }
    )
    z = session([b.endpoint])
    try:
        zid = bridge_zid(z)
        node = graph_token(3, zid, 0, 0, "NN", "/fleet/a", "fdi_test")
        assert node == f"@ros2_lv/3/{zid}/0/0/NN/%/%fleet%a/fdi_test"
        # Before any stream: the node alone.
        assert wait_until(lambda: graph_tokens(z) == [node]), graph_tokens(z)
        changes = []
        watcher = z.liveliness().declare_subscriber("@ros2_lv/3/**", lambda s: changes.append((s.kind, str(s.key_expr))))
        time.sleep(0.3)
        for k in range(10):
            z.put(key("robot/r7/odom", "nav_msgs/msg/Odometry", 3), odometry(k * TS, 0.5), attachment=attachment(k + 1))
            z.put(key("robot/r7/pose/measured", "geometry_msgs/msg/PointStamped", 3), point_stamped(k * TS, 0.1 * k, 0, 0), attachment=attachment(k + 1))
        assert wait_until(lambda: b.stats(z)["totals"]["published"] == 10)

        def endpoint(entity_id, kind, topic, name, qos):
            return graph_token(3, zid, 0, entity_id, kind, "/fleet/a", "fdi_test", topic, name, qos)

        # Ids 1.. in the order the stream's endpoints are declared; reliable (empty: rmw_zenoh's
        # default) and volatile (2, written out: older releases defaulted to transient local),
        # keep last 50 (the queue) for the measured topic, keep last 1 for the rate, keep last
        # 10 for the corrected topic, keep all (2) for the alarm and status, which block
        # rather than drop.
        endpoints = [
            ("MS", "robot/r7/pose/measured", "geometry_msgs/msg/PointStamped", ":2:,50:,:,:,,"),
            ("MS", "robot/r7/odom", "nav_msgs/msg/Odometry", ":2:,1:,:,:,,"),
            ("MP", "robot/r7/pose/corrected", "geometry_msgs/msg/PointStamped", ":2:,10:,:,:,,"),
            ("MP", "robot/r7/pose/alarm", "std_msgs/msg/Bool", ":2:2,:,:,:,,"),
            ("MP", "robot/r7/pose/status", "std_msgs/msg/Int32", ":2:2,:,:,:,,"),
        ]
        expected = [endpoint(i + 1, *e) for i, e in enumerate(endpoints)]
        assert wait_until(lambda: graph_tokens(z) == sorted([node, *expected])), graph_tokens(z)
        assert expected[2] == (
            f"@ros2_lv/3/{zid}/0/3/MP/%/%fleet%a/fdi_test/%robot%r7%pose%corrected/geometry_msgs::msg::dds_::PointStamped_/"
            "RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897/:2:,10:,:,:,,"
        )
        # Field by field, as rmw_zenoh splits them (13 fields for an endpoint, 9 for a node,
        # none empty): topic, type and hash are those of the endpoint's data key.
        assert node.split("/")[3:6] == ["0", "0", "NN"] and len(node.split("/")) == 9
        for t, (kind, topic, name, _) in zip(expected, endpoints):
            f = t.split("/")
            assert len(f) == 13 and all(f), f
            assert f[:4] == ["@ros2_lv", "3", zid, "0"] and f[5] == kind
            assert (f[6], f[7], f[8]) == ("%", "%fleet%a", "fdi_test")
            assert "/".join(["3", f[9].replace("%", "/")[1:], f[10], f[11]]) == key(topic, name, 3)
        # Reliable (1) and volatile (2) whichever durability default the reader has; keep
        # last (1) 50, 1, 10, keep all (2).
        for default_durability in (2, 1):
            qos = [read_qos(t.split("/")[12], default_durability) for t in expected]
            assert qos == [(1, 2, 1, 50), (1, 2, 1, 1), (1, 2, 1, 10), (1, 2, 2, 42), (1, 2, 2, 42)], qos

        # Silent: the stream is evicted, its endpoints leave the graph, the node stays.
        assert wait_until(lambda: b.stats(z)["evicted"] == 1, timeout=5.0)
        assert wait_until(lambda: graph_tokens(z) == [node]), graph_tokens(z)
        gone = lambda: sorted(k for kind, k in changes if kind == zenoh.SampleKind.DELETE)  # noqa: E731
        assert wait_until(lambda: gone() == sorted(expected)), changes
        assert sorted(k for kind, k in changes if kind == zenoh.SampleKind.PUT) == sorted(expected)
        # A stream that comes back gets new ids.
        z.put(key("robot/r7/pose/measured", "geometry_msgs/msg/PointStamped", 3), point_stamped(1.0, 0.0, 0, 0))
        again = endpoint(6, *endpoints[0])
        assert wait_until(lambda: again in graph_tokens(z)), graph_tokens(z)
        # With the bridge, its node goes.
        b.stop()
        assert wait_until(lambda: graph_tokens(z) == []), graph_tokens(z)
        assert wait_until(lambda: node in gone()), changes
        watcher.undeclare()
    finally:
        z.close()


def test_the_ros2_mode_takes_the_reference_from_a_point_stamped_and_gives_the_fmus_relative_outputs(dist, bridge):
    # The neighbour's attacked x against the receiver's own pose (a PointStamped, its x),
    # from the first sample on: bit for bit the FMU's with `y_reference` connected. The
    # reference's subscription is in the graph, keep last 1 like the rate's.
    t, y, _ = recorded_stream()
    own = route(t)[1] - 0.8 + np.random.default_rng(3).normal(0.0, 0.02, N)
    parameters = {"relative_rate_limit": 3.5}
    expected = through_the_fmu(dist, parameters, y, np.zeros(N), own)
    assert any(e[0] != y[k] for k, e in enumerate(expected)), "the FMU corrects"

    b = bridge({"format": "ros2", "keys": {"reference": "robot/*/own"}, "filter": parameters, "queue_depth": 100000})
    z = session([b.endpoint])
    try:
        corrected = Collector(z, key("robot/r4/pose/corrected", "geometry_msgs/msg/PointStamped"), lambda p: p.to_bytes())
        time.sleep(0.5)
        for k in range(N):
            z.put(key("robot/r4/own", "geometry_msgs/msg/PointStamped"), point_stamped(t[k], own[k], 9.0, 0.0), attachment=attachment(k + 1))
            z.put(key("robot/r4/pose/measured", "geometry_msgs/msg/PointStamped"), point_stamped(t[k], y[k], 2.5, 0.0), attachment=attachment(k + 1))
        got = [decode_point_stamped(m)[2] for _, m in corrected.wait_for(N)]
        mismatches = [(k, g, e[0]) for k, (g, e) in enumerate(zip(got, expected)) if g != e[0]]
        assert len(got) == N and not mismatches, f"{len(got)} samples, {len(mismatches)} differ, first {mismatches[:3]}"
        s = b.stats(z)["per_stream"]["r4"]
        assert (s["unreferenced"], s["published"]) == (0, N), s
        subscriptions = [tok for tok in graph_tokens(z) if tok.split("/")[5] == "MS" and "%robot%r4%own/" in tok]
        assert len(subscriptions) == 1 and "geometry_msgs::msg::dds_::PointStamped_" in subscriptions[0], graph_tokens(z)
        assert read_qos(subscriptions[0].split("/")[12], 2) == (1, 2, 1, 1), subscriptions
    finally:
        z.close()
