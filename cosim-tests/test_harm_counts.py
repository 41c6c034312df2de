"""`harm_counts.py` against the committed smoke references: its count of runs with harm is
the one the campaign's own summary (written in Rust) states, its splits add up, and every
run with harm there outlasts the bound, as the README says of every set."""

import os
import re

from harm_counts import counts, together

REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "campaign", "reference")


def stated(folder):
    """(attacked runs, runs without harm) from the summary's first line."""
    text = open(os.path.join(folder, "summary.md"), encoding="utf-8").read()
    m = re.search(r"(\d+) attacked runs, no harm \([^)]*\) in (\d+) ", text)
    assert m, "the summary states its count"
    return int(m.group(1)), int(m.group(2))


def test_the_counts_are_the_summary_s_and_every_run_with_harm_outlasts_the_bound():
    checked = 0
    for sub in ("", "drawn", "measured", "relative"):
        folder = os.path.join(REFERENCE, sub)
        c = counts(folder)
        runs, no_harm = stated(folder)
        assert (c["runs"], c["harm"]) == (runs, runs - no_harm), folder
        for key in ("link", "attack", "timing", "route"):
            assert sum(c[key].values()) == c["harm"], (folder, key)
        assert c["outlast_bound"] == c["harm"], folder
        assert c["away_mitigated"] == 0 and c["away_unmitigated"] == 0, folder
        checked += c["harm"]
    # The references hold runs with harm (the rule before's smoke subset 16 of them), so
    # the checks above are not vacuous.
    assert checked >= 16


def test_folders_together_add_up_to_their_parts():
    folders = [os.path.join(REFERENCE, sub) for sub in ("", "drawn", "measured", "relative")]
    parts = [counts(f) for f in folders]
    c = together(folders)
    assert c["runs"] == sum(p["runs"] for p in parts)
    assert c["harm"] == sum(p["harm"] for p in parts) > 0
    assert c["worst"] == max(p["worst"] for p in parts)
    for key in ("link", "attack", "timing", "route"):
        assert sum(c[key].values()) == c["harm"]
        for name in c[key]:
            assert c[key][name] == sum(p[key][name] for p in parts)


def test_without_a_link_its_runs_and_harm_are_left_out():
    folder = os.path.join(REFERENCE, "drawn")
    whole = counts(folder)
    link = max(whole["link"], key=whole["link"].get)  # one with harm: the test is not vacuous
    rest = counts(folder, without=(link,))
    assert whole["link"][link] > 0
    assert rest["harm"] == whole["harm"] - whole["link"][link]
    assert link not in rest["link"] and all(rest["link"][k] == whole["link"][k] for k in rest["link"])
    # The campaign runs every link on the same cases: each is a quarter of the runs.
    assert rest["runs"] == whole["runs"] * 3 // 4
