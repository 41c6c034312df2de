//! The smoke subset of the no-harm campaign (two routes, four links, every attack, one
//! seed): the product's requirements, and every figure against the committed reference
//! figures under the named tolerances of `fdi_campaign::tolerance`; the same for two of the
//! drawn routes.
//!
//! Reference: `cargo xtask campaign --smoke --out cosim-tests/campaign/reference`; the
//! drawn routes': `cargo xtask campaign --smoke --drawn-routes --out
//! cosim-tests/campaign/reference/drawn`; the working day's: `cargo xtask working-day
//! --smoke --out cosim-tests/campaign/reference/day`; the drawn routes' with the envelope
//! judging the measurement itself and the 2 s bound (the rule before the pace): `cargo
//! xtask campaign --smoke --drawn-routes --set follow_at_plant_pace=false --set
//! max_mitigation=2 --out cosim-tests/campaign/reference/measured`; the drawn routes' with
//! the links between robots relative to the receiver: `cargo xtask campaign --smoke
//! --drawn-routes --relative-links --out cosim-tests/campaign/reference/relative`.

use std::collections::HashMap;
use std::sync::OnceLock;

use fdi_campaign::cosim::Value;
use fdi_campaign::day::{schedule, working_day, DayCase, DayFigures, Episode, SMOKE_HOURS};
use fdi_campaign::matrix::{Class, Scope};
use fdi_campaign::tolerance::{no_worse, FLOOR_M, FLOOR_S, FLOOR_SAMPLES};
use fdi_campaign::{campaign, report, Options, Results};

fn results() -> &'static Results {
    static R: OnceLock<Results> = OnceLock::new();
    R.get_or_init(|| campaign(Scope::Smoke, 2, &Options::default()).expect("the smoke campaign runs"))
}

/// The drawn routes' smoke subset (drawn 5 and drawn 8, seed 1).
/// Reference: `cargo xtask campaign --smoke --drawn-routes --out cosim-tests/campaign/reference/drawn`.
fn drawn() -> &'static Results {
    static R: OnceLock<Results> = OnceLock::new();
    R.get_or_init(|| campaign(Scope::DrawnSmoke, 2, &Options::default()).expect("the drawn smoke campaign runs"))
}

/// The drawn routes' smoke subset with the envelope judging the measurement itself and the
/// alarm bounded at 2 s: the rule before the plant's pace, kept as a setting (README,
/// "Followed at the plant's pace").
fn measured() -> &'static Results {
    static R: OnceLock<Results> = OnceLock::new();
    R.get_or_init(|| {
        let options = Options {
            mitigation: vec![
                ("follow_at_plant_pace", Value::Bool(false)),
                ("max_mitigation", Value::Real(2.0)),
            ],
            ..Options::default()
        };
        campaign(Scope::DrawnSmoke, 2, &options).expect("the drawn smoke campaign judged as measured runs")
    })
}

/// The drawn routes' smoke subset with the links between two robots relative to the
/// receiving robot (README, "Relative links").
fn relative() -> &'static Results {
    static R: OnceLock<Results> = OnceLock::new();
    R.get_or_init(|| {
        let options = Options {
            relative_links: true,
            ..Options::default()
        };
        campaign(Scope::DrawnSmoke, 2, &options).expect("the drawn smoke campaign on relative links runs")
    })
}

/// Rows of a CSV as maps from column name to text.
fn rows(text: &str) -> Vec<HashMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().expect("a header").split(',').map(String::from).collect();
    lines
        .map(|l| head.iter().cloned().zip(l.split(',').map(String::from)).collect())
        .collect()
}

fn num(row: &HashMap<String, String>, col: &str) -> f64 {
    let v = &row[col];
    if v.is_empty() {
        f64::NAN
    } else {
        v.parse().unwrap_or_else(|e| panic!("{col} = {v}: {e}"))
    }
}

fn reference(name: &str) -> Vec<HashMap<String, String>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("reference")
        .join(name);
    rows(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// Compares `measured` with `reference` row by row (same cases, same order) on the given
/// columns and their floors; returns every figure that got worse.
fn regressions(
    measured: &str,
    reference: &[HashMap<String, String>],
    key: &[&str],
    columns: &[(&str, f64)],
) -> Vec<String> {
    let measured = rows(measured);
    assert_eq!(
        measured.len(),
        reference.len(),
        "the smoke matrix changed: regenerate the reference"
    );
    let mut worse = Vec::new();
    for (m, r) in measured.iter().zip(reference) {
        let id: Vec<&str> = key.iter().map(|k| m[*k].as_str()).collect();
        assert_eq!(
            id,
            key.iter().map(|k| r[*k].as_str()).collect::<Vec<_>>(),
            "case order changed"
        );
        for &(col, floor) in columns {
            let (a, b) = (num(m, col), num(r, col));
            if !no_worse(a, b, floor) {
                worse.push(format!("{}: {col} {a} (reference {b})", id.join(" / ")));
            }
        }
    }
    worse
}

/// A case's name in the CSV files.
fn key(row: &HashMap<String, String>) -> String {
    ["route", "link", "attack", "timing", "seed"]
        .map(|k| row[k].as_str())
        .join(" / ")
}

#[test]
fn harm_only_where_the_reference_admits_it() {
    // 1 of the subset's 352 runs since the pace's floor at 3 /s (3 at the floor of 2 /s).
    harm_only_where_admitted(results(), "attacked.csv", 150);
}

#[test]
fn on_drawn_routes_harm_only_where_the_reference_admits_it() {
    // These two routes held most of the drawn routes' harm judged as measured (README,
    // "Drawn routes"); followed at the plant's pace, 5 of the subset's 352 runs (4 with the
    // plant's wheel limit alone, before the desired speed was limited; 5 at the pace's
    // floor of 2 /s too).
    harm_only_where_admitted(drawn(), "drawn/attacked.csv", 70);
}

/// The reference records the runs that fall short of no harm (README, "No harm"); a change
/// that makes any other run worse than without mitigation fails here, and so does harm in
/// more than one run in `one_in`.
fn harm_only_where_admitted(r: &Results, reference_csv: &str, one_in: usize) {
    let admitted: Vec<String> = reference(reference_csv)
        .iter()
        .filter(|r| r["no_harm"] == "false")
        .map(key)
        .collect();
    let harmful: Vec<String> = rows(&report::attacked_csv(r))
        .iter()
        .filter(|r| r["no_harm"] == "false")
        .map(|r| format!("{} (harm {} m)", key(r), r["harm"]))
        .collect();
    let new: Vec<&String> = harmful
        .iter()
        .filter(|h| !admitted.iter().any(|a| h.starts_with(a.as_str())))
        .collect();
    assert!(new.is_empty(), "harm in runs the reference has none:\n{new:#?}");
    assert!(
        admitted.len() * one_in <= r.attacked.len(),
        "harm in more than one run in {one_in}: {admitted:#?}"
    );
}

#[test]
fn on_relative_links_harm_only_where_the_reference_admits_it() {
    harm_only_where_admitted(relative(), "relative/attacked.csv", 70);
}

#[test]
fn on_relative_links_figures_are_no_worse_than_the_reference() {
    no_worse_than_reference(relative(), "relative/");
}

#[test]
fn on_relative_links_without_attack_the_output_stays_the_measurement() {
    output_stays_the_measurement(relative());
}

#[test]
fn relative_links_do_less_harm_on_the_links_between_robots_and_the_same_on_the_leaders_own() {
    let harmful = |r: &Results, between: bool| {
        rows(&report::attacked_csv(r))
            .iter()
            .filter(|r| r["link"].contains("follower") == between && r["no_harm"] == "false")
            .count()
    };
    assert!(harmful(relative(), true) < harmful(drawn(), true));
    // The leader's own links are wired as before: the same runs, figure for figure.
    let own = |r: &Results| -> Vec<String> {
        report::attacked_csv(r)
            .lines()
            .filter(|l| l.contains("leader sensor"))
            .map(String::from)
            .collect()
    };
    assert_eq!(own(relative()), own(drawn()));
    assert_eq!(harmful(relative(), false), harmful(drawn(), false));
}

#[test]
fn judged_as_measured_harm_only_where_the_reference_admits_it() {
    // 16 of the subset's 352 runs, where the defaults do harm in 5.
    harm_only_where_admitted(measured(), "measured/attacked.csv", 20);
}

#[test]
fn judged_as_measured_figures_are_no_worse_than_the_reference() {
    no_worse_than_reference(measured(), "measured/");
}

#[test]
fn judged_as_measured_without_attack_the_output_stays_the_measurement() {
    output_stays_the_measurement(measured());
}

#[test]
fn without_attack_the_output_stays_the_measurement() {
    output_stays_the_measurement(results());
}

#[test]
fn on_drawn_routes_without_attack_the_output_stays_the_measurement() {
    output_stays_the_measurement(drawn());
}

fn output_stays_the_measurement(r: &Results) {
    for (c, m) in &r.clean {
        let what = format!("{} / {}", c.route.name, c.link.name);
        assert!(
            m.max_correction <= 0.1,
            "{what}: |y_corrected - y| up to {}",
            m.max_correction
        );
        assert!(
            m.false_alarm_episodes as f64 <= (c.route.duration / 600.0).ceil(),
            "{what}: {} false-alarm episodes",
            m.false_alarm_episodes
        );
        assert!(
            m.longest_episode <= 1.0,
            "{what}: an episode of {} s",
            m.longest_episode
        );
    }
}

#[test]
fn with_odometry_abrupt_attacks_stay_within_five_centimetres() {
    // Attacks of up to 7 s; the minute-long ones dead-reckon for a minute (within 0.1 m),
    // and a 0.02 m/s ramp while the robot moves, before the rate's check knows the rate's
    // gain, is below what the drift and reckoning tests see (it does no harm; 0.120 m in
    // this subset, as unmitigated).
    for (c, m) in results().attacked.iter().filter(|(c, _)| c.link.use_aux) {
        let limit = match (c.attack.class, c.attack.length <= 7.0) {
            (Class::Abrupt, true) => 0.05,
            _ => 0.13,
        };
        assert!(
            m.max_mitigated <= limit,
            "{} / {} / {}: {:.3} m > {limit} m",
            c.route.name,
            c.attack.name,
            c.timing.name(),
            m.max_mitigated
        );
    }
}

#[test]
fn figures_are_no_worse_than_the_reference() {
    no_worse_than_reference(results(), "");
}

#[test]
fn on_drawn_routes_figures_are_no_worse_than_the_reference() {
    no_worse_than_reference(drawn(), "drawn/");
}

/// Every figure of `r` against the reference in `reference/{dir}`.
fn no_worse_than_reference(r: &Results, dir: &str) {
    let mut worse = regressions(
        &report::attacked_csv(r),
        &reference(&format!("{dir}attacked.csv")),
        &["route", "link", "attack", "timing", "seed"],
        &[
            ("max_mitigated", FLOOR_M),
            ("rms_mitigated", FLOOR_M),
            ("max_error_outside", FLOOR_M),
            ("time_to_clear", FLOOR_S),
            ("false_alarm_samples", FLOOR_SAMPLES),
        ],
    );
    worse.extend(regressions(
        &report::clean_csv(r),
        &reference(&format!("{dir}clean.csv")),
        &["route", "link", "seed"],
        &[
            ("max_deviation", FLOOR_M),
            ("max_correction", FLOOR_M),
            ("max_deviation_noise_free", FLOOR_M),
            ("false_alarm_samples", FLOOR_SAMPLES),
        ],
    ));
    // Detection delay of the abrupt attacks (the subtle ones may go unseen).
    let reference_rows = reference(&format!("{dir}attacked.csv"));
    for ((c, m), row) in r.attacked.iter().zip(&reference_rows) {
        if c.attack.class == Class::Abrupt && !no_worse(m.detection_delay, num(row, "detection_delay"), FLOOR_S) {
            worse.push(format!(
                "{} / {} / {}: detection_delay {}",
                c.route.name, c.link.name, c.attack.name, m.detection_delay
            ));
        }
    }
    assert!(
        worse.is_empty(),
        "{} figures worse than the reference:\n{}",
        worse.len(),
        worse.join("\n")
    );
}

#[test]
fn the_campaign_is_deterministic() {
    let again = campaign(Scope::Smoke, 1, &Options::default()).expect("runs");
    assert_eq!(report::attacked_csv(results()), report::attacked_csv(&again));
    assert_eq!(report::clean_csv(results()), report::clean_csv(&again));
}

/// The working day's smoke subset: 0.75 h of patrol on every link, seed 1, without attack
/// and with two attack episodes.
/// Reference: `cargo xtask working-day --smoke --out cosim-tests/campaign/reference/day`.
type Day = (Vec<Episode>, Vec<(DayCase, DayFigures)>);

fn day() -> &'static Day {
    static R: OnceLock<Day> = OnceLock::new();
    R.get_or_init(|| {
        let r = working_day(SMOKE_HOURS, &[1], 2, &Options::default()).expect("the smoke day runs");
        (schedule(SMOKE_HOURS), r)
    })
}

#[test]
fn a_working_day_does_no_harm_and_its_figures_are_no_worse_than_the_reference() {
    let (plan, r) = day();
    assert_eq!(plan.len(), 2);
    for (c, d) in r {
        let what = format!("{} seed {}", c.link.name, c.seed);
        assert!(
            d.clean.max_correction <= 0.1,
            "{what}: |y_corrected - y| up to {}",
            d.clean.max_correction
        );
        assert!(
            d.clean.false_alarm_episodes as f64 <= SMOKE_HOURS * 6.0,
            "{what}: {} false-alarm episodes",
            d.clean.false_alarm_episodes
        );
        if !c.link.use_aux {
            assert_eq!(
                d.clean.max_correction, 0.0,
                "{what}: signal only, the output is the measurement"
            );
        }
        for (e, m) in plan.iter().zip(&d.episodes) {
            assert!(
                m.no_harm(),
                "{what}: {} at {} s does harm ({} m)",
                e.attack.name,
                e.t_start,
                m.harm()
            );
        }
    }
    let rel = |name: &str| format!("day/{name}");
    let mut worse = regressions(
        &report::day_episodes_csv(plan, r),
        &reference(&rel("episodes.csv")),
        &["link", "seed", "episode", "attack"],
        &[
            ("max_mitigated", FLOOR_M),
            ("max_error_outside", FLOOR_M),
            ("time_to_clear", FLOOR_S),
            ("false_alarm_samples", FLOOR_SAMPLES),
        ],
    );
    worse.extend(regressions(
        &report::day_clean_csv(SMOKE_HOURS, r),
        &reference(&rel("clean.csv")),
        &["link", "seed"],
        &[
            ("max_deviation", FLOOR_M),
            ("max_correction", FLOOR_M),
            ("false_alarm_samples", FLOOR_SAMPLES),
            ("longest_episode", FLOOR_S),
        ],
    ));
    assert!(
        worse.is_empty(),
        "{} figures worse than the reference:\n{}",
        worse.len(),
        worse.join("\n")
    );
}

#[test]
fn a_working_day_is_deterministic() {
    let again = working_day(SMOKE_HOURS, &[1], 1, &Options::default()).expect("runs");
    let (plan, r) = day();
    assert_eq!(
        report::day_episodes_csv(plan, r),
        report::day_episodes_csv(plan, &again)
    );
    assert_eq!(
        report::day_clean_csv(SMOKE_HOURS, r),
        report::day_clean_csv(SMOKE_HOURS, &again)
    );
}
