//! The campaign's CSV files and its summary tables (Markdown).

use std::fmt::Write as _;

use crate::day::{DayCase, DayFigures, Episode};
use crate::matrix::{attacks, Class, Route, LINKS};
use crate::metrics::AttackFigures;
use crate::metrics::{NOISE_FREE_MARGIN, ODOMETRY_TARGET};
use crate::Results;

fn f(x: f64) -> String {
    if x.is_nan() {
        "".into()
    } else {
        format!("{x:.4}")
    }
}

/// One row per waypoint of the routes that have them (the custom route's): the route's
/// run length and maneuver instant, then the waypoint, absolute.
pub fn routes_csv(routes: &[Route]) -> String {
    let mut s = String::from("route,duration,maneuver,waypoint,x,y,speed,dwell\n");
    for r in routes {
        for (k, w) in r.waypoints.iter().enumerate() {
            let _ = writeln!(
                s,
                "{},{},{},{},{:.3},{:.3},{:.3},{:.3}",
                r.name,
                r.duration,
                r.maneuver,
                k + 1,
                w[0],
                w[1],
                w[2],
                w[3]
            );
        }
    }
    s
}

/// One row per attacked run.
pub fn attacked_csv(r: &Results) -> String {
    let mut s = String::from(
        "route,link,attack,class,timing,seed,t_start,t_stop,max_mitigated,rms_mitigated,max_unmitigated,rms_unmitigated,harm,no_harm,detection_delay,time_to_clear,false_alarm_samples,false_alarm_episodes,max_error_outside,degraded_samples\n",
    );
    for (c, m) in &r.attacked {
        let _ = writeln!(
            s,
            "{},{},{},{:?},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.route.name,
            c.link.name,
            c.attack.name,
            c.attack.class,
            c.timing.name(),
            c.seed,
            c.t_start(),
            if c.t_stop().is_finite() {
                c.t_stop().to_string()
            } else {
                "never".into()
            },
            f(m.max_mitigated),
            f(m.rms_mitigated),
            f(m.max_unmitigated),
            f(m.rms_unmitigated),
            f(m.harm()),
            m.no_harm(),
            f(m.detection_delay),
            f(m.time_to_clear),
            m.false_alarm_samples,
            m.false_alarm_episodes,
            f(m.max_error_outside),
            m.degraded_samples
        );
    }
    s
}

/// One row per no-attack run.
pub fn clean_csv(r: &Results) -> String {
    let mut s = String::from(
        "route,link,seed,duration,max_deviation,max_correction,false_alarm_samples,false_alarm_episodes,longest_episode,degraded_samples,max_deviation_noise_free\n",
    );
    for (c, m) in &r.clean {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            c.route.name,
            c.link.name,
            c.seed,
            c.route.duration,
            f(m.max_deviation),
            f(m.max_correction),
            m.false_alarm_samples,
            m.false_alarm_episodes,
            f(m.longest_episode),
            m.degraded_samples,
            f(m.max_deviation_noise_free)
        );
    }
    s
}

fn worst(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, f64::max)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.retain(|v| !v.is_nan());
    if x.is_empty() {
        return f64::NAN;
    }
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// Mitigated over unmitigated largest deviation (a millimetre floor for the divisor).
fn ratio(m: &crate::metrics::AttackFigures) -> f64 {
    m.max_mitigated / m.max_unmitigated.max(1e-3)
}

fn cell(x: f64, digits: usize) -> String {
    if x.is_nan() {
        "–".into()
    } else {
        format!("{x:.digits$}")
    }
}

/// `part` of `whole` as a percentage with one decimal, rounded down: 100.0 % only where
/// every run counts (2639 of 2640 is 99.9 %, not 100.0 %).
pub fn share(part: usize, whole: usize) -> String {
    let tenths = (1000 * part) / whole.max(1);
    format!("{}.{} %", tenths / 10, tenths % 10)
}

/// The summary: no harm and the worst figures per link, per attack, and without attack.
pub fn summary(r: &Results) -> String {
    let mut s = String::new();
    let total = r.attacked.len();
    let harmless = r.attacked.iter().filter(|(_, m)| m.no_harm()).count();
    let _ = writeln!(
        s,
        "{total} attacked runs, no harm (mitigated max deviation ≤ unmitigated + {} m) in {harmless} ({}); {} runs without attack.\n",
        crate::metrics::AttackFigures::HARM_MARGIN,
        share(harmless, total),
        r.clean.len()
    );
    s.push_str("| link | runs | no harm | worst harm [m] | abrupt: median mitigated / unmitigated | abrupt: worst max dev mitigated / unmitigated [m] | subtle: worst mitigated / unmitigated [m] | abrupt: median detection [s] | worst time to clear [s] | worst error outside attacks [m] |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for link in LINKS {
        let rows: Vec<_> = r.attacked.iter().filter(|(c, _)| c.link == link).collect();
        let class = |k: Class| rows.iter().filter(move |(c, _)| c.attack.class == k);
        let ok = rows.iter().filter(|(_, m)| m.no_harm()).count();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} / {} | {} / {} | {} | {} | {} |",
            link.name,
            rows.len(),
            share(ok, rows.len()),
            cell(worst(rows.iter().map(|(_, m)| m.harm())), 3),
            cell(median(class(Class::Abrupt).map(|(_, m)| ratio(m)).collect()), 2),
            cell(worst(class(Class::Abrupt).map(|(_, m)| m.max_mitigated)), 3),
            cell(worst(class(Class::Abrupt).map(|(_, m)| m.max_unmitigated)), 3),
            cell(worst(class(Class::Subtle).map(|(_, m)| m.max_mitigated)), 3),
            cell(worst(class(Class::Subtle).map(|(_, m)| m.max_unmitigated)), 3),
            cell(
                median(class(Class::Abrupt).map(|(_, m)| m.detection_delay).collect()),
                2
            ),
            cell(
                worst(rows.iter().map(|(_, m)| m.time_to_clear).filter(|v| !v.is_nan())),
                2
            ),
            cell(worst(rows.iter().map(|(_, m)| m.max_error_outside)), 3),
        );
    }
    s.push_str("\nPer attack: the median over routes, timings and seeds of the largest deviation mitigated / unmitigated, and the worst mitigated / worst unmitigated [m]:\n\n| attack | ");
    s.push_str(&LINKS.map(|l| l.name).join(" | "));
    s.push_str(" |\n|---|");
    s.push_str(&"---:|".repeat(LINKS.len()));
    s.push('\n');
    for a in attacks() {
        let _ = write!(s, "| {} |", a.name);
        for link in LINKS {
            let rows: Vec<_> = r
                .attacked
                .iter()
                .filter(|(c, _)| c.link == link && c.attack.name == a.name)
                .collect();
            let harm = rows.iter().any(|(_, m)| !m.no_harm());
            let _ = write!(
                s,
                " {}: {} / {}{} |",
                cell(median(rows.iter().map(|(_, m)| ratio(m)).collect()), 2),
                cell(worst(rows.iter().map(|(_, m)| m.max_mitigated)), 3),
                cell(worst(rows.iter().map(|(_, m)| m.max_unmitigated)), 3),
                if harm { " **harm**" } else { "" }
            );
        }
        s.push('\n');
    }
    s.push_str("\nWithout attack, mitigation in the loop:\n\n| link | runs | worst max |y_corrected − y| [m] | worst false-alarm episodes per 10 min | longest episode [s] | worst deviation [m] | degraded samples | worst deviation, noise-free sensor, no mitigation [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for link in LINKS {
        let rows: Vec<_> = r.clean.iter().filter(|(c, _)| c.link == link).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            link.name,
            rows.len(),
            cell(worst(rows.iter().map(|(_, m)| m.max_correction)), 3),
            cell(
                worst(
                    rows.iter()
                        .map(|(c, m)| m.false_alarm_episodes as f64 * 600.0 / c.route.duration)
                ),
                2
            ),
            cell(worst(rows.iter().map(|(_, m)| m.longest_episode)), 2),
            cell(worst(rows.iter().map(|(_, m)| m.max_deviation)), 3),
            rows.iter().map(|(_, m)| m.degraded_samples).sum::<usize>(),
            cell(worst(rows.iter().map(|(_, m)| m.max_deviation_noise_free)), 3),
        );
    }
    for link in LINKS.iter().filter(|l| l.use_aux) {
        let over: Vec<_> = r
            .attacked
            .iter()
            .filter(|(c, m)| c.link == *link && m.max_mitigated > ODOMETRY_TARGET)
            .collect();
        let at_floor = over
            .iter()
            .filter(|(c, m)| m.max_mitigated <= r.noise_free(c) + NOISE_FREE_MARGIN)
            .count();
        let _ = writeln!(
            s,
            "\n{}: {} attacked runs deviate more than {ODOMETRY_TARGET} m; {at_floor} of them no more than the same route and seed with a noise-free sensor in the link (+ {NOISE_FREE_MARGIN} m).",
            link.name,
            over.len(),
        );
    }
    // The largest deviation over the run does not show an alarm that outlasts the attack
    // for good: the robot may stay off its twin after the attack by as much as at its worst.
    let stuck: Vec<_> = r
        .attacked
        .iter()
        .filter(|(c, m)| c.t_stop() < c.route.duration && m.time_to_clear.is_nan())
        .collect();
    if !stuck.is_empty() {
        let _ = writeln!(
            s,
            "\n{} attacked runs whose attack ended within the run were still in alarm when it ended (the worst time to clear above leaves them out):",
            stuck.len()
        );
        for (c, m) in stuck {
            let _ = writeln!(
                s,
                "- {} / {} / {} / {} / seed {}: largest |y_corrected − y| outside the attack {:.3} m",
                c.route.name,
                c.link.name,
                c.attack.name,
                c.timing.name(),
                c.seed,
                m.max_error_outside
            );
        }
    }
    s
}

/// The working day, one row per link, seed and episode.
pub fn day_episodes_csv(plan: &[Episode], r: &[(DayCase, DayFigures)]) -> String {
    let mut s = String::from(
        "link,seed,episode,attack,class,t_start,t_stop,max_mitigated,max_unmitigated,harm,no_harm,detection_delay,time_to_clear,false_alarm_samples,false_alarm_episodes,max_error_outside,degraded_samples\n",
    );
    for (c, d) in r {
        for (i, (e, m)) in plan.iter().zip(&d.episodes).enumerate() {
            let _ = writeln!(
                s,
                "{},{},{i},{},{:?},{},{},{},{},{},{},{},{},{},{},{},{}",
                c.link.name,
                c.seed,
                e.attack.name,
                e.attack.class,
                e.t_start,
                e.t_stop,
                f(m.max_mitigated),
                f(m.max_unmitigated),
                f(m.harm()),
                m.no_harm(),
                f(m.detection_delay),
                f(m.time_to_clear),
                m.false_alarm_samples,
                m.false_alarm_episodes,
                f(m.max_error_outside),
                m.degraded_samples
            );
        }
    }
    s
}

/// The working day without attack, one row per link and seed.
pub fn day_clean_csv(hours: f64, r: &[(DayCase, DayFigures)]) -> String {
    let mut s = String::from(
        "link,seed,hours,max_deviation,max_correction,false_alarm_samples,false_alarm_episodes,longest_episode,degraded_samples,max_deviation_noise_free\n",
    );
    for (c, d) in r {
        let m = &d.clean;
        let _ = writeln!(
            s,
            "{},{},{hours},{},{},{},{},{},{},{}",
            c.link.name,
            c.seed,
            f(m.max_deviation),
            f(m.max_correction),
            m.false_alarm_samples,
            m.false_alarm_episodes,
            f(m.longest_episode),
            m.degraded_samples,
            f(m.max_deviation_noise_free)
        );
    }
    s
}

/// The working day's summary: without attack and with the day's attacks, per link.
pub fn day_summary(hours: f64, plan: &[Episode], r: &[(DayCase, DayFigures)]) -> String {
    let mut s = String::new();
    let seeds: Vec<String> = r
        .iter()
        .filter(|(c, _)| c.link == LINKS[1])
        .map(|(c, _)| c.seed.to_string())
        .collect();
    let _ = writeln!(
        s,
        "A working day: the patrol for {hours} h on each link, seeds {}; without attack, and with {} attack episodes (one every {} min, each a different attack of the campaign).\n",
        seeds.join(", "),
        plan.len(),
        crate::day::EPISODE_SPACING / 60.0
    );
    s.push_str("Without attack, mitigation in the loop:\n\n| link | seeds | worst max |y_corrected − y| [m] | worst false-alarm episodes per hour | longest episode [s] | worst deviation [m] | degraded samples | worst deviation, noise-free sensor, no mitigation [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for link in LINKS {
        let rows: Vec<_> = r
            .iter()
            .filter(|(c, _)| c.link == link)
            .map(|(_, d)| &d.clean)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            link.name,
            rows.len(),
            cell(worst(rows.iter().map(|m| m.max_correction)), 3),
            cell(worst(rows.iter().map(|m| m.false_alarm_episodes as f64 / hours)), 2),
            cell(worst(rows.iter().map(|m| m.longest_episode)), 2),
            cell(worst(rows.iter().map(|m| m.max_deviation)), 3),
            rows.iter().map(|m| m.degraded_samples).sum::<usize>(),
            cell(worst(rows.iter().map(|m| m.max_deviation_noise_free)), 3),
        );
    }
    s.push_str("\nWith the attacks, each episode judged on its window:\n\n| link | episodes | no harm | worst harm [m] | abrupt: median mitigated / unmitigated | abrupt: worst max dev mitigated / unmitigated [m] | worst time to clear [s] | worst false-alarm episodes per hour outside attacks | worst error outside attacks [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut harmed = Vec::new();
    for link in LINKS {
        let days: Vec<_> = r.iter().filter(|(c, _)| c.link == link).collect();
        if days.is_empty() {
            continue;
        }
        let eps: Vec<(&Episode, &AttackFigures)> =
            days.iter().flat_map(|(_, d)| plan.iter().zip(&d.episodes)).collect();
        let abrupt = || eps.iter().filter(|(e, _)| e.attack.class == Class::Abrupt);
        for (c, d) in &days {
            for (e, m) in plan.iter().zip(&d.episodes) {
                if !m.no_harm() {
                    harmed.push(format!(
                        "{} seed {}: {} at {} s, {:.3} against {:.3} m",
                        link.name, c.seed, e.attack.name, e.t_start, m.max_mitigated, m.max_unmitigated
                    ));
                }
            }
        }
        let ok = eps.iter().filter(|(_, m)| m.no_harm()).count();
        let _ = writeln!(
            s,
            "| {} | {} | {ok} ({}) | {} | {} | {} / {} | {} | {} | {} |",
            link.name,
            eps.len(),
            share(ok, eps.len()),
            cell(worst(eps.iter().map(|(_, m)| m.harm())), 3),
            cell(median(abrupt().map(|(_, m)| ratio(m)).collect()), 2),
            cell(worst(abrupt().map(|(_, m)| m.max_mitigated)), 3),
            cell(worst(abrupt().map(|(_, m)| m.max_unmitigated)), 3),
            cell(
                worst(eps.iter().map(|(_, m)| m.time_to_clear).filter(|v| !v.is_nan())),
                2
            ),
            cell(
                worst(
                    days.iter()
                        .map(|(_, d)| d.episodes.iter().map(|m| m.false_alarm_episodes).sum::<usize>() as f64 / hours)
                ),
                2
            ),
            cell(worst(eps.iter().map(|(_, m)| m.max_error_outside)), 3),
        );
    }
    if harmed.is_empty() {
        s.push_str("\nNo episode does harm.\n");
    } else {
        let _ = writeln!(s, "\nEpisodes that do harm ({}):\n", harmed.len());
        for h in harmed {
            let _ = writeln!(s, "- {h}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::share;

    #[test]
    fn a_share_is_rounded_down_so_that_one_run_short_is_not_all() {
        assert_eq!(share(2639, 2640), "99.9 %");
        assert_eq!(share(2640, 2640), "100.0 %");
        assert_eq!(share(347, 352), "98.5 %");
        assert_eq!(share(0, 0), "0.0 %");
    }
}
