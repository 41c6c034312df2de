"""`scorecard.py`: each target is met at its threshold and missed just past it, on folders
written here; and on the committed smoke references its no-harm count is the campaign's
own summary's."""

import csv
import os
import re

import pytest

import scorecard
from test_harm_counts import REFERENCE, stated

ATTACKED = ["route", "link", "attack", "class", "timing", "seed", "max_mitigated", "max_unmitigated", "harm",
            "no_harm", "detection_delay", "max_error_outside", "degraded_samples"]
CLEAN = ["route", "link", "seed", "duration", "max_correction", "false_alarm_episodes", "longest_episode",
         "max_deviation_noise_free"]


def run(link="follower -> follower", cls="Abrupt", mitigated=0.1, unmitigated=1.0, **kw):
    row = dict(route="straight", link=link, attack="chirp", **{"class": cls}, timing="t=3s", seed="1",
               max_mitigated=f"{mitigated}", max_unmitigated=f"{unmitigated}", harm=f"{mitigated - unmitigated}",
               no_harm="true" if mitigated <= unmitigated + 0.02 else "false", detection_delay="0.05",
               max_error_outside="0.0", degraded_samples="0")
    row.update(kw)
    return row


def quiet(link="follower -> follower", **kw):
    row = dict(route="straight", link=link, seed="1", duration="600", max_correction="0.0",
               false_alarm_episodes="0", longest_episode="0.0", max_deviation_noise_free="0.03")
    row.update(kw)
    return row


def folder(tmp_path, attacked, clean):
    for name, fields, rows in (("attacked.csv", ATTACKED, attacked), ("clean.csv", CLEAN, clean)):
        with open(tmp_path / name, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            w.writerows(rows)
    return str(tmp_path)


def met(tmp_path, attacked, clean):
    """Target name -> met, for one folder."""
    rows = scorecard.scorecard(*scorecard.load([folder(tmp_path, attacked, clean)]))
    return {name: m for name, _, _, m in rows}


def test_a_folder_within_every_target_meets_them_all(tmp_path):
    got = met(tmp_path, [run(), run(link="leader sensor (odometry)", mitigated=scorecard.ODOMETRY_M),
                         run(cls="Subtle", mitigated=0.5, unmitigated=0.5, detection_delay="")],
              [quiet(max_correction=f"{scorecard.CORRECTION_M}", false_alarm_episodes="1",
                     longest_episode=f"{scorecard.EPISODE_S}")])
    assert got == {"no harm": True, "no false correction": True, "false alarms": True,
                   "false alarms cleared": True, "with odometry": True, "signal only, abrupt": True,
                   "signal only, subtle": True, "a free run never runs away": None}


@pytest.mark.parametrize("target, attacked, clean", [
    ("no harm", [run(mitigated=0.15, unmitigated=0.1)], [quiet()]),
    ("no false correction", [run()], [quiet(max_correction="0.101")]),
    ("false alarms", [run()], [quiet(false_alarm_episodes="2")]),
    ("false alarms cleared", [run()], [quiet(false_alarm_episodes="1", longest_episode="1.05")]),
    ("with odometry", [run(link="leader sensor (odometry)", mitigated=0.051)], [quiet()]),
    ("signal only, abrupt", [run(mitigated=0.151)], [quiet()]),
    ("signal only, subtle", [run(cls="Subtle", mitigated=0.2, unmitigated=0.1)], [quiet()]),
])
def test_a_figure_just_past_its_target_misses_that_target_alone(tmp_path, target, attacked, clean):
    got = met(tmp_path, attacked, clean)
    missed = {name for name, m in got.items() if m is False}
    # Harm in a subtle run is harm too.
    assert missed == ({target, "no harm"} if target == "signal only, subtle" else {target})


def test_false_alarms_are_counted_per_ten_minutes_of_each_run(tmp_path):
    # Two episodes in 20 minutes are one per 10 minutes; in 10 minutes, two.
    assert met(tmp_path, [run()], [quiet(duration="1200", false_alarm_episodes="2")])["false alarms"]
    assert not met(tmp_path, [run()], [quiet(duration="600", false_alarm_episodes="2")])["false alarms"]
    # A shorter run counts as 10 minutes: one episode in 85 s is one in those 10 minutes,
    # two are two.
    assert met(tmp_path, [run()], [quiet(duration="85", false_alarm_episodes="1")])["false alarms"]
    assert not met(tmp_path, [run()], [quiet(duration="85", false_alarm_episodes="2")])["false alarms"]


def test_an_odometry_run_over_target_is_set_against_the_noise_free_sensor_of_its_route_and_seed(tmp_path):
    odometry = "leader sensor (odometry)"
    rows = scorecard.scorecard(*scorecard.load([folder(
        tmp_path,
        [run(link=odometry, mitigated=0.07), run(link=odometry, mitigated=0.07, seed="2")],
        [quiet(link=odometry, max_deviation_noise_free="0.066"),
         quiet(link=odometry, seed="2", max_deviation_noise_free="0.06")])]))
    measured = {name: text for name, _, text, _ in rows}["with odometry"]
    assert measured.startswith("2 of 2 runs over, worst 0.070 m; 1 of them within")


def test_shares_round_down_so_that_100_percent_means_every_run():
    assert scorecard.share(2639, 2640) == "99.9 %"
    assert scorecard.share(13710, 13728) == "99.8 %"
    assert scorecard.share(2640, 2640) == "100.0 %"


def test_on_the_smoke_references_the_no_harm_count_is_the_summary_s():
    for sub in ("", "drawn", "measured", "day"):
        path = os.path.join(REFERENCE, sub)
        attacked, clean = scorecard.load([path])
        no_harm = sum(r["no_harm"] == "true" for r in attacked)
        if sub != "day":
            assert (len(attacked), no_harm) == stated(path), sub
        measured = {name: text for name, _, text, _ in scorecard.scorecard(attacked, clean)}["no harm"]
        assert measured.startswith(f"{no_harm} of {len(attacked)} "), sub


def test_the_targets_the_campaign_s_metrics_share_are_the_same_figures():
    # The campaign's summary (Rust) states the odometry target and the noise-free sensor's
    # slack too; the two must not drift apart.
    path = os.path.join(REFERENCE, "..", "src", "metrics.rs")
    text = open(path, encoding="utf-8").read()

    def rust(name):
        m = re.search(rf"pub const {name}: f64 = ([0-9.]+);", text)
        assert m, name
        return float(m.group(1))

    assert rust("ODOMETRY_TARGET") == scorecard.ODOMETRY_M
    assert rust("NOISE_FREE_MARGIN") == scorecard.NOISE_FREE_SLACK_M
