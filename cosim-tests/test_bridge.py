"""The zenoh field bridge on loopback (issue 10): the same stream through the FMU (fmpy) and
through the bridge gives bit-identical outputs; lost, late, repeated and malformed samples
are counted and do the filter no harm; silent streams go stale and are evicted."""

import math
import os
import time

import numpy as np
import pytest

from bridge_peer import BridgeProcess, Collector, measurement, record, sequenced, session, wait_until
from cosim.fmu import Fmu
from zenoh.ext import Float64, z_deserialize, z_serialize

TS = 0.05
N = 600
LOST = 150  # sent with a NaN value: rejected, fed to the filter as a lost sample
SKIPPED = 300  # never sent: a gap in the sequence, fed as a lost sample
GARBAGE = [b"", b"\x01" * 7, b"\x02" * 25, b"\x03" * 16]


def route(t):
    """A robot's speed and x: accelerates from rest, cruises at 0.7 m/s, stops at t = 15 s
    and dwells."""
    v = np.clip(np.minimum(t / 2.0, 1.0) * 0.7, 0, None) * (t < 15.0)
    return v, np.cumsum(v) * TS


def recorded_stream(seed=7):
    """The robot's x (`route`) with noise 0.02 m; a 1 m chirp (0.5 to 2 Hz) is injected
    from 4 s to 9 s. The rate is the true speed with odometry noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(N) * TS
    v, x = route(t)
    f = 0.5 + (2.0 - 0.5) * (t - 4.0) / 10.0
    attack = np.where((t >= 4.0) & (t < 9.0), np.sin(2 * np.pi * f * (t - 4.0)), 0.0)
    y = x + rng.normal(0.0, 0.02, N) + attack
    y[LOST] = np.nan
    rate = v + rng.normal(0.0, 0.01, N)
    return t, y, rate


def through_the_fmu(dist, parameters, y, rate, reference=None):
    fmu = Fmu(os.path.join(dist, "FdiMitigation.fmu"), "bridge-twin", parameters)
    names = ["y_corrected", "attack_estimate", "residual_score"]
    vr_in = [fmu.vr("y_measured"), fmu.vr("aux_rate"), fmu.vr("y_reference")]
    reference = np.zeros(len(y)) if reference is None else reference
    out = []
    try:
        for k in range(len(y)):
            fmu.set_reals(vr_in, [float(y[k]), float(rate[k]), float(reference[k])])
            fmu.step(k * TS, TS)
            yc, est, score = fmu.get_reals([fmu.vr(n) for n in names])
            out.append((yc, est, fmu.get("alarm"), fmu.get("status"), score))
    finally:
        fmu.close()
    return out


@pytest.fixture
def bridge(tmp_path):
    made = []

    def start(config, **kwargs):
        b = BridgeProcess(str(tmp_path), config, **kwargs)
        made.append(b)
        return b

    yield start
    for b in made:
        b.stop()


@pytest.mark.parametrize("use_aux_rate", [False, True], ids=["signal_only", "with_rate"])
def test_the_bridge_gives_the_fmus_outputs_bit_for_bit(dist, bridge, use_aux_rate):
    t, y, rate = recorded_stream()
    # What the filter sees of the sample that never comes: a lost one, with the latest rate
    # the bridge knows when the gap shows (that of the sample after it).
    seen_y, seen_rate = y.copy(), rate.copy()
    seen_y[SKIPPED], seen_rate[SKIPPED] = np.nan, rate[SKIPPED + 1]
    expected = through_the_fmu(dist, {"use_aux_rate": use_aux_rate}, seen_y, seen_rate)
    assert any(e[2] for e in expected), "the attack raises the alarm in the FMU"

    b = bridge({"filter": {"use_aux_rate": use_aux_rate}, "keys": {"rate": "robot/*/odom/rate"}, "queue_depth": 100000})
    z = session([b.endpoint])
    try:
        records = Collector(z, "robot/r1/pose/record", record)
        corrected = Collector(z, "robot/r1/pose/corrected", sequenced)
        time.sleep(0.5)
        for k in range(N):
            if k == SKIPPED:
                continue
            z.put("robot/r1/odom/rate", measurement(k, t[k], rate[k]))
            z.put("robot/r1/pose/measured", measurement(k, t[k], y[k]))
            if k % 97 == 0:
                z.put("robot/r1/pose/measured", GARBAGE[(k // 97) % len(GARBAGE)])
        got = records.wait_for(N - 1)
        assert len(got) == N - 1
        assert len(corrected.wait_for(N - 1)) == N - 1
        by_seq = {r[1][0]: r[1] for r in got}
        assert sorted(by_seq) == [k for k in range(N) if k != SKIPPED]
        mismatches = []
        for k, (seq, tk, ym, yc, est, alarm, status, score) in sorted(by_seq.items()):
            want = expected[k]
            if (yc, est, alarm, status, score) != want:
                mismatches.append((k, (yc, est, alarm, status, score), want))
            assert tk == t[k]
        assert not mismatches, f"{len(mismatches)} samples differ, first {mismatches[:3]}"
        assert all(math.isfinite(r[1][2]) for r in corrected.items)
        garbage = len(range(0, N, 97))
        s = b.stats(z)["per_stream"]["r1"]
        assert s["received"] == N - 1 + garbage
        assert s["rejected"] == garbage + 1  # the garbage and the NaN
        assert (s["missed"], s["late"], s["dropped"], s["restarts"]) == (1, 0, 0, 0)
        assert s["published"] == N - 1
        # The rate is the true speed: its check finds no error (and without it, no report).
        assert s.get("rate_miscalibrated") is (False if use_aux_rate else None), s
        assert s["rate_handovers"] == 0
        assert b.alive()
    finally:
        z.close()


def test_a_stream_relative_to_a_reference_gives_the_fmus_relative_outputs_bit_for_bit(dist, bridge):
    # A follower's link: the neighbour's attacked x (`recorded_stream`) against the
    # receiver's own x, 0.8 m behind with its own noise, on `keys.reference`. The first
    # UNREFERENCED samples come before any reference: passed on as they are (warming up),
    # not fed. The filter starts at the first reference, as an FMU started there with
    # `y_reference` connected; a NaN reference is rejected and the last one stands for it,
    # as the FMU holds it.
    unreferenced, lost_reference = 20, 200
    t, y, _ = recorded_stream()
    own = route(t)[1] - 0.8 + np.random.default_rng(3).normal(0.0, 0.02, N)
    own[lost_reference] = np.nan
    parameters = {"relative_rate_limit": 3.5}
    expected = through_the_fmu(dist, parameters, y[unreferenced:], np.zeros(N), own[unreferenced:])
    assert any(e[2] for e in expected), "the attack raises the alarm in the FMU"
    assert any(e[0] != y[unreferenced + k] for k, e in enumerate(expected)), "the FMU corrects"

    b = bridge({"filter": parameters, "keys": {"reference": "robot/*/own/x"}, "queue_depth": 100000})
    z = session([b.endpoint])
    try:
        records = Collector(z, "robot/r3/pose/record", record)
        time.sleep(0.5)
        for k in range(N):
            if k >= unreferenced:
                z.put("robot/r3/own/x", measurement(k, t[k], own[k]))
                if k % 97 == 0:
                    z.put("robot/r3/own/x", GARBAGE[(k // 97) % len(GARBAGE)])  # rejected, own[k] stays
            z.put("robot/r3/pose/measured", measurement(k, t[k], y[k]))
        got = {r[1][0]: r[1] for r in records.wait_for(N)}
        assert sorted(got) == list(range(N))
        for k in range(unreferenced):
            assert got[k][3:] == (y[k], 0.0, False, 3, 0.0), got[k]
        mismatches = [
            (k, got[k][3:], expected[k - unreferenced])
            for k in range(unreferenced, N)
            if got[k][3:] != tuple(expected[k - unreferenced])
        ]
        assert not mismatches, f"{len(mismatches)} samples differ, first {mismatches[:3]}"
        s = b.stats(z)["per_stream"]["r3"]
        assert s["unreferenced"] == unreferenced, s
        garbage = len(range(97, N, 97))
        assert s["rejected"] == 2 + garbage, s  # the NaN measurement, the NaN reference, the garbage
        assert s["published"] == N, s
    finally:
        z.close()


def test_a_miscalibrated_rate_is_reported_and_its_stream_handed_over_to_signal_only(dist, bridge):
    # An odometry that reads 5 % short and no attack: the filter's rate check hands the
    # stream over to signal only, the counters report it once, with the gain the check
    # fitted, and the outputs stay the FMU's bit for bit.
    rng = np.random.default_rng(11)
    t = np.arange(N) * TS
    v = np.minimum(t / 2.0, 1.0) * 0.7 * (t < 20.0)
    y = np.cumsum(v) * TS + rng.normal(0.0, 0.02, N)
    rate = 0.95 * v
    expected = through_the_fmu(dist, {"use_aux_rate": True}, y, rate)

    b = bridge({"filter": {"use_aux_rate": True}, "keys": {"rate": "robot/*/odom/rate"}, "queue_depth": 100000})
    z = session([b.endpoint])
    try:
        records = Collector(z, "robot/r2/pose/record", record)
        time.sleep(0.5)
        for k in range(N):
            z.put("robot/r2/odom/rate", measurement(k, t[k], rate[k]))
            z.put("robot/r2/pose/measured", measurement(k, t[k], y[k]))
        got = {r[1][0]: r[1][3:] for r in records.wait_for(N)}
        assert [got[k] for k in range(N)] == [tuple(e) for e in expected]
        st = b.stats(z)
        s = st["per_stream"]["r2"]
        assert s["rate_miscalibrated"] is True, s
        assert abs(s["rate_gain"] - 1 / 0.95) < 0.005, s
        assert s["rate_handovers"] == 1 and st["totals"]["rate_handovers"] == 1, st
    finally:
        z.close()


def test_late_and_repeated_samples_are_counted_and_not_fed(bridge):
    b = bridge({"queue_depth": 1000})
    z = session([b.endpoint])
    try:
        out = Collector(z, "robot/r3/pose/corrected", sequenced)
        time.sleep(0.5)
        for k in range(40):
            z.put("robot/r3/pose/measured", measurement(k, k * TS, 0.035 * k))
        z.put("robot/r3/pose/measured", measurement(20, 20 * TS, 99.0))  # late
        z.put("robot/r3/pose/measured", measurement(39, 39 * TS, 99.0))  # repeated
        z.put("robot/r3/pose/measured", measurement(40, 40 * TS, 0.035 * 40))
        got = out.wait_for(41)
        assert [g[1][0] for g in got] == list(range(41))
        assert all(abs(g[1][2] - 0.035 * g[1][0]) < 1e-9 for g in got), "the 99s were never fed"
        s = wait_until(lambda: (lambda s: s if s["late"] == 2 else None)(b.stats(z)["per_stream"]["r3"]))
        assert (s["late"], s["received"], s["published"]) == (2, 43, 41)
    finally:
        z.close()


def test_a_silent_stream_goes_stale_and_is_evicted(bridge):
    b = bridge({"stale_after": 0.3, "evict_after": 1.5})
    z = session([b.endpoint])
    try:
        status = Collector(z, "robot/r4/pose/status", lambda p: z_deserialize(int, p))
        time.sleep(0.5)
        for k in range(30):
            z.put("robot/r4/pose/measured", measurement(k, k * TS, 0.01 * k))
            time.sleep(0.002)
        seen = wait_until(lambda: [v for _, v in status.items if v == 4], timeout=3.0)
        assert seen, f"no stale status (4) published: {status.items}"
        values = [v for _, v in status.items]
        assert values[0] == 3 and values[-1] == 4, values  # warming up first, stale last
        assert wait_until(lambda: b.stats(z)["evicted"] == 1, timeout=5.0)
        s = b.stats(z)
        assert s["streams"] == 0 and s["totals"]["published"] == 30
    finally:
        z.close()


def test_a_publisher_whose_liveliness_ends_is_evicted(bridge):
    b = bridge({})
    z = session([b.endpoint])
    try:
        token = z.liveliness().declare_token("robot/r5/alive")
        time.sleep(0.5)
        for k in range(10):
            z.put("robot/r5/pose/measured", z_serialize(Float64(0.1 * k)))
        assert wait_until(lambda: b.stats(z)["streams"] == 1)
        token.undeclare()
        assert wait_until(lambda: b.stats(z)["evicted"] == 1, timeout=5.0)
        t = b.stats(z)["totals"]
        # What was queued when the token ended is still processed and stays in the totals.
        assert (t["received"], t["published"], t["dropped"]) == (10, 10, 0), t
    finally:
        z.close()


def test_robots_that_shut_down_with_samples_in_flight_have_every_sample_processed(bridge):
    # Robots that put and shut down at once (their session closes, their liveliness with
    # it): the eviction overtakes samples still queued, which are processed all the same.
    # A sample that arrives after its stream's eviction starts a new one, evicted when silent.
    b = bridge({"queue_depth": 1000, "stale_after": 0.2, "evict_after": 0.5})
    z = session([b.endpoint])
    try:
        for cycle in range(3):
            robots = session([b.endpoint])
            names = [f"robot/s{cycle}_{i}" for i in range(100)]
            tokens = [robots.liveliness().declare_token(f"{n}/alive") for n in names]
            for k in range(30):
                for n in names:
                    robots.put(f"{n}/pose/measured", measurement(k, 0.05 * k, 0.01 * k))
            assert wait_until(lambda: b.stats(z)["streams"] >= 100, timeout=10)
            del tokens
            robots.close()
            assert wait_until(lambda: b.stats(z)["evicted"] >= 100 * (cycle + 1), timeout=10)
            assert wait_until(lambda: b.stats(z)["streams"] == 0, timeout=10)
        t = b.stats(z)["totals"]
        # What a closing session had not sent is not received; what was received is published.
        assert t["received"] > 8000 and (t["published"], t["dropped"]) == (t["received"], 0), t
    finally:
        z.close()


def test_the_bridge_reconnects_after_the_router_restarts_and_counts_what_it_missed(bridge, tmp_path):
    from bridge_peer import ROOT, free_port
    import subprocess

    router_bin = os.path.join(ROOT, "target", "release", "fdi-router")
    assert os.path.isfile(router_bin), f"{router_bin} is missing: `cargo test --release --workspace` builds it"
    endpoint = f"tcp/127.0.0.1:{free_port()}"

    def router():
        p = subprocess.Popen([router_bin, "-l", endpoint], stdout=subprocess.PIPE, text=True)
        assert "ready" in p.stdout.readline()
        return p

    r = router()
    # Samples go out at 100 Hz here, five times the sample clock: a long max_gap keeps the
    # filter through the outage, which the counters then show as missed samples.
    b = bridge({"queue_depth": 1000, "max_gap": 1000}, args=["-m", "client", "-e", endpoint])
    z = session([endpoint], mode="client")
    try:
        out = Collector(z, "robot/r6/pose/corrected", sequenced)
        time.sleep(0.5)
        k = 0

        def send(n):
            nonlocal k
            for _ in range(n):
                z.put("robot/r6/pose/measured", measurement(k, k * TS, 0.035 * k))
                k += 1
                time.sleep(0.01)

        send(50)
        assert len(out.wait_for(50)) == 50
        r.terminate()
        r.wait(timeout=10)
        send(30)  # while the router is down: lost
        r = router()
        # Both clients find the router again; what they put meanwhile is lost.
        before = len(out.items)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and len(out.items) == before:
            send(1)
        assert len(out.items) > before, "no corrected sample after the router came back"
        send(20)
        last = k - 1
        got = out.wait_for(len(out.items) + 1, timeout=2.0)
        assert got[-1][1][0] == last
        s = b.stats(z)["per_stream"]["r6"]
        assert s["missed"] >= 30, s
        assert s["received"] + s["missed"] == last + 1, s
        assert s["published"] == s["received"] and s["restarts"] == 0, s
        assert b.alive()
    finally:
        z.close()
        r.terminate()
        r.wait(timeout=10)


@pytest.mark.parametrize("relative, figure", [(False, 0.374), (True, 0.309)], ids=["paper_wiring", "relative"])
def test_scenario_ii_through_the_bridge_in_real_time_matches_the_co_simulation(dist, tmp_path, relative, figure):
    """The field simulator: the robots live at 20 Hz, the chirp applied on the wire, the
    bridge's corrections fed back. On loopback every correction comes back within the 40 ms
    deadline, and then the loop is the co-simulation's, sample for sample; relative, with
    robot 2's own sensor on the bridge's reference key, as the FMU with `y_reference`."""
    from field_sim import compare

    c = compare(2, dist, str(tmp_path), relative)
    assert c["late"] == 0, f"{c['late']} corrections missed the 40 ms deadline (max latency {c['latency_ms_max']:.1f} ms)"
    assert c["same_corrections"]
    assert c["field"] == c["cosim"]
    assert c["cosim"] == pytest.approx(figure, abs=0.001)  # the demo's Scenario II figures
