"""A Python zenoh peer for the field bridge (`target/release/fdi-bridge`): starts the bridge
on a free loopback port, opens a session to it, and packs and unpacks the bridge's payloads
(README, "Field bridge")."""

import json
import os
import queue
import socket
import subprocess
import threading
import time

import zenoh
from zenoh.ext import Float64, Int32, UInt64, z_deserialize, z_serialize

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BRIDGE = os.environ.get("FDI_BRIDGE", os.path.join(ROOT, "target", "release", "fdi-bridge"))

RECORD = tuple[UInt64, Float64, Float64, Float64, Float64, bool, Int32, Float64]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def measurement(seq, t, y):
    return z_serialize((UInt64(seq), Float64(t), Float64(y)))


def sequenced(payload):
    seq, t, y = z_deserialize(tuple[UInt64, Float64, Float64], payload)
    return int(seq), float(t), float(y)


def record(payload):
    seq, t, ym, yc, est, alarm, status, score = z_deserialize(RECORD, payload)
    return int(seq), float(t), float(ym), float(yc), float(est), bool(alarm), int(status), float(score)


def session(endpoints, mode="peer", listen=None):
    c = zenoh.Config()
    c.insert_json5("mode", json.dumps(mode))
    c.insert_json5("connect/endpoints", json.dumps(endpoints))
    if listen:
        c.insert_json5("listen/endpoints", json.dumps(listen))
    c.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(c)


class BridgeProcess:
    """`fdi-bridge` with a config written to `tmp_path`, listening on a free port; waits for
    its "ready" line."""

    def __init__(self, tmp_path, config, args=(), timeout=20.0):
        assert os.path.isfile(BRIDGE), f"{BRIDGE} is missing: `cargo test --release --workspace` builds it"
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        cfg = {"zenoh": {"mode": "peer", "listen": {"endpoints": [self.endpoint]}}}
        cfg.update(config)
        path = os.path.join(tmp_path, f"bridge-{self.port}.json5")
        with open(path, "w") as f:
            json.dump(cfg, f)
        self.proc = subprocess.Popen([BRIDGE, "-c", path, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lines = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        line = self.lines.get(timeout=timeout)
        assert line is not None and "ready" in line, f"the bridge did not start: {line!r} {self.proc.stderr.read()}"
        self.name = cfg.get("name", "fdi-bridge")

    def _read(self):
        for line in self.proc.stdout:
            self.lines.put(line)
        self.lines.put(None)

    def stats(self, z, timeout=5.0):
        for reply in z.get(f"fdi/bridge/{self.name}/stats", timeout=timeout):
            return json.loads(reply.ok.payload.to_string())
        raise AssertionError("the bridge's stats queryable did not answer")

    def alive(self):
        return self.proc.poll() is None

    def stop(self):
        if self.alive():
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class Collector:
    """A subscriber that keeps what it receives, decoded."""

    def __init__(self, z, key, decode):
        self.items = []
        self._lock = threading.Lock()
        self._sub = z.declare_subscriber(key, self._on)
        self._decode = decode

    def _on(self, sample):
        with self._lock:
            self.items.append((str(sample.key_expr), self._decode(sample.payload)))

    def wait_for(self, n, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                if len(self.items) >= n:
                    return list(self.items)
            time.sleep(0.005)
        with self._lock:
            return list(self.items)

    def undeclare(self):
        self._sub.undeclare()


def wait_until(predicate, timeout=10.0, period=0.02):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = predicate()
        if v:
            return v
        time.sleep(period)
    return predicate()
