"""Streams coming and going through the bridge, as over a working day: each cycle, N
robots declare their liveliness, put 30 samples each and leave; the bridge evicts every
stream. Prints, every few cycles, the bridge's resident memory and its counters, so that
what an eviction leaves behind shows.

Usage: python cosim-tests/bridge_churn.py [--cycles 40] [--streams 100] [--unique]
    [--session-per-cycle]
(--unique: new robot names every cycle; default: the same N names come back;
--session-per-cycle: each cycle's robots put from a zenoh session of their own, closed when
they leave, as robots that shut down do; default: one session plays every robot)
"""

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bridge_peer import BridgeProcess, measurement, session, wait_until  # noqa: E402


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS"):
                return int(line.split()[1])
    return -1


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=40)
    ap.add_argument("--streams", type=int, default=100)
    ap.add_argument("--unique", action="store_true")
    ap.add_argument("--session-per-cycle", action="store_true")
    a = ap.parse_args()
    print("| cycles | streams evicted | bridge RSS [MiB] | received | published | dropped | late |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as d:
        b = BridgeProcess(d, {"name": "churn", "queue_depth": 1000})
        z = session([b.endpoint])
        try:
            for cycle in range(a.cycles):
                names = [f"c{cycle}_{i}" if a.unique else f"c{i}" for i in range(a.streams)]
                robots = session([b.endpoint]) if a.session_per_cycle else z
                tokens = [robots.liveliness().declare_token(f"robot/{n}/alive") for n in names]
                for k in range(30):
                    for n in names:
                        robots.put(f"robot/{n}/pose/measured", measurement(k, 0.05 * k, 0.01 * k))
                wait_until(lambda: b.stats(z)["streams"] == a.streams, timeout=10)
                for t in tokens:
                    t.undeclare()
                if a.session_per_cycle:
                    robots.close()
                wait_until(lambda: b.stats(z)["evicted"] == (cycle + 1) * a.streams, timeout=10)
                if cycle % 5 == 4 or cycle == a.cycles - 1:
                    s = b.stats(z)
                    t = s["totals"]
                    print(f"| {cycle + 1} | {s['evicted']} | {rss_kib(b.proc.pid) / 1024:.1f} | {t['received']} | {t['published']} | {t['dropped']} | {t['late']} |", flush=True)
        finally:
            z.close()
            b.stop()


if __name__ == "__main__":
    main()
