//! The working day: the component left in the loop for hours, as a user leaves it. The
//! leader patrols its rectangle for the whole day (`patrol_laps`: 5 s dwells, turns and
//! speed changes every lap), on every link of the campaign and several noise seeds, once
//! without attack and once with an attack episode every 20 minutes, each a different
//! attack of the campaign, starting at a different point of the lap.
//!
//! Each episode is judged on its own window (from 60 s before it starts, or the start of
//! the day, to 60 s before the next one starts, or the end of the day) with the campaign's
//! figures ([`attack_figures`]): the attacked robot's deviation from its no-attack twin
//! mitigated against the same attacks unmitigated, detection, clearing, and false alarms
//! and corrections outside the attack. Between episodes the robots come back to the route,
//! so the windows are comparable, and whatever an episode leaves behind (an alarm that
//! never clears, a drift, a handed-over rate) shows in the windows after it.

use crate::cosim::{run, Setup, Trace, Value, STEP};
use crate::matrix::{attacks, Attack, LinkCase, LINKS};
use crate::metrics::{attack_figures, clean_figures, AttackFigures, CleanFigures};
use crate::{parallel, Options};

/// The test suite's day: two episodes.
pub const SMOKE_HOURS: f64 = 0.75;
/// Seconds between two episodes' starts.
pub const EPISODE_SPACING: f64 = 1200.0;
/// The first episode's start.
pub const FIRST_EPISODE: f64 = 600.0;
/// An episode's window starts this long before the attack.
pub const WINDOW_LEAD: f64 = 60.0;
/// No episode starts later than this before the day's end.
pub const TAIL: f64 = 600.0;
/// Attacks that never end in the campaign end after this long in the day.
pub const NEVER_ENDING_CAP: f64 = 600.0;
/// One lap of the patrol with its dwell [s] (7 laps take 635.2 s, the last without dwell).
pub const LAP: f64 = (635.2 + 5.0) / 7.0;
/// The day's sample period is the campaign's.
const SAMPLE_PERIOD: f64 = STEP;

/// One attack of the day.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    pub attack: Attack,
    pub t_start: f64,
    pub t_stop: f64,
    /// Its window: [from, until).
    pub from: f64,
    pub until: f64,
}

/// The attacks of a day of `hours`: every [`EPISODE_SPACING`] from [`FIRST_EPISODE`],
/// shifted by 37 s more each time within the lap (modulo 91 s), cycling through the
/// campaign's attacks; none starts within [`TAIL`] of the day's end.
pub fn schedule(hours: f64) -> Vec<Episode> {
    let end = hours * 3600.0;
    let all = attacks();
    let mut starts = Vec::new();
    for e in 0.. {
        let t = FIRST_EPISODE + e as f64 * EPISODE_SPACING + ((37 * e) % 91) as f64;
        if t > end - TAIL {
            break;
        }
        starts.push(t);
    }
    let n = starts.len();
    (0..n)
        .map(|e| {
            let attack = all[e % all.len()].clone();
            let length = if attack.length.is_finite() {
                attack.length
            } else {
                NEVER_ENDING_CAP
            };
            Episode {
                t_start: starts[e],
                t_stop: starts[e] + length,
                from: if e == 0 { 0.0 } else { starts[e] - WINDOW_LEAD },
                until: if e + 1 < n { starts[e + 1] - WINDOW_LEAD } else { end },
                attack,
            }
        })
        .collect()
}

/// The patrol for `hours` (laps enough to be still under way at the end).
pub fn day_plant(seed: i32, hours: f64, noise_std: f64) -> Vec<(&'static str, Value)> {
    vec![
        ("noise_std", Value::Real(noise_std)),
        ("seed", Value::Int(seed)),
        ("sample_period", Value::Real(SAMPLE_PERIOD)),
        ("route", Value::Int(4)),
        ("patrol_laps", Value::Int((hours * 3600.0 / LAP).ceil() as i32 + 1)),
    ]
}

fn episode_parameters(e: &Episode, seed: i32) -> Vec<(&'static str, Value)> {
    let mut p = e.attack.params.clone();
    p.push(("sample_period", Value::Real(SAMPLE_PERIOD)));
    p.push(("seed", Value::Int(seed)));
    p.push(("t_start", Value::Real(e.t_start)));
    p.push(("t_stop", Value::Real(e.t_stop)));
    p
}

/// One link and seed of the day.
#[derive(Clone, Debug, PartialEq)]
pub struct DayCase {
    pub link: LinkCase,
    pub seed: i32,
}

/// What one link and seed gives over the day.
#[derive(Clone, Debug, PartialEq)]
pub struct DayFigures {
    /// Without attack, the mitigation in the loop, the whole day.
    pub clean: CleanFigures,
    /// With the attacks, one entry per episode of [`schedule`].
    pub episodes: Vec<AttackFigures>,
}

/// The samples [k0, k1) of a trace.
fn window(t: &Trace, k0: usize, k1: usize) -> Trace {
    Trace {
        pose: t.pose[k0..k1].to_vec(),
        meas: t.meas[k0..k1].to_vec(),
        y: t.y[k0..k1].to_vec(),
        y_attacked: t.y_attacked[k0..k1].to_vec(),
        y_corrected: t.y_corrected[k0..k1].to_vec(),
        a: t.a[k0..k1].to_vec(),
        alarm: t.alarm[k0..k1].to_vec(),
        status: t.status[k0..k1].to_vec(),
        aux: t.aux[k0..k1].to_vec(),
        reference: t.reference[k0..k1].to_vec(),
    }
}

fn sample(t: f64) -> usize {
    (t / STEP).round() as usize
}

/// Per episode, the campaign's figures over its window.
pub fn episode_figures(
    mitigated: &Trace,
    unmitigated: &Trace,
    twin: &Trace,
    robot: usize,
    plan: &[Episode],
) -> Vec<AttackFigures> {
    let n = mitigated.y.len();
    plan.iter()
        .map(|e| {
            let (k0, k1) = (sample(e.from).min(n), sample(e.until).min(n));
            let w = |t: &Trace| window(t, k0, k1);
            let t0 = k0 as f64 * STEP;
            attack_figures(
                &w(mitigated),
                &w(unmitigated),
                &w(twin),
                robot,
                e.t_start - t0,
                e.t_stop - t0,
            )
        })
        .collect()
}

/// The day for `hours` on every link and each of `seeds`, `threads` at a time; `options`
/// as in the campaign (FdiMitigation and plant settings; the learned models).
pub fn working_day(
    hours: f64,
    seeds: &[i32],
    threads: usize,
    options: &Options,
) -> Result<Vec<(DayCase, DayFigures)>, String> {
    let plan = schedule(hours);
    let twin_of = |seed: i32| Setup::plant_only(day_plant(seed, hours, options.noise_std()), hours * 3600.0);
    let twins: Vec<Trace> = parallel(seeds, threads, |&s| run(&twin_of(s)))
        .into_iter()
        .collect::<Result<_, _>>()?;
    let cases: Vec<DayCase> = LINKS
        .iter()
        .flat_map(|&link| seeds.iter().map(move |&seed| DayCase { link, seed }))
        .filter(|c| !(c.link.use_aux && options.learned()))
        .collect();
    let figures = parallel(&cases, threads, |c| -> Result<DayFigures, String> {
        let twin = &twins[seeds.iter().position(|&s| s == c.seed).expect("a seed of the day")];
        let robot = c.link.link.attacked_robot();
        let mut plant = day_plant(c.seed, hours, options.noise_std());
        plant.extend(options.plant.iter().copied());
        let mitigation = options.mitigation_on(&c.link);
        let relative = options.relative(&c.link);
        let clean = Setup {
            plant: plant.clone(),
            link: c.link.link,
            mitigation: Some(mitigation.clone()),
            relative,
            models: options.models.clone(),
            ..twin_of(c.seed)
        };
        let m = run(&clean)?;
        let noise_free = run(&Setup {
            link: c.link.link,
            noise_free: true,
            ..twin_of(c.seed)
        })?;
        let clean = clean_figures(&m, &noise_free, twin, robot);
        drop((m, noise_free));
        let attacked = Setup {
            plant,
            link: c.link.link,
            attack: plan.iter().map(|e| episode_parameters(e, c.seed)).collect(),
            mitigation: Some(mitigation),
            models: options.models.clone(),
            relative,
            ..twin_of(c.seed)
        };
        let m = run(&attacked)?;
        let u = run(&Setup {
            mitigation: None,
            ..attacked
        })?;
        Ok(DayFigures {
            clean,
            episodes: episode_figures(&m, &u, twin, robot, &plan),
        })
    });
    cases.into_iter().zip(figures).map(|(c, f)| f.map(|f| (c, f))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::NOISE_STD;

    #[test]
    fn a_days_episodes_are_spaced_cover_the_day_and_cycle_through_the_attacks() {
        let plan = schedule(8.0);
        assert_eq!(plan.len(), 23);
        assert_eq!(plan[0].from, 0.0);
        assert_eq!(plan.last().map(|e| e.until), Some(8.0 * 3600.0));
        for (a, b) in plan.iter().zip(&plan[1..]) {
            assert_eq!(a.until, b.from, "the windows tile the day");
            assert!(a.t_stop <= b.from, "{} ends before the next window", a.attack.name);
            assert!(b.t_start - a.t_start >= EPISODE_SPACING - 91.0);
        }
        let names: Vec<&str> = plan.iter().map(|e| e.attack.name).collect();
        assert_eq!(names[..22], attacks().iter().map(|a| a.name).collect::<Vec<_>>()[..]);
        assert!(plan.iter().all(|e| e.t_stop.is_finite()));
        // The patrol is still under way at the end of the day.
        let laps = match day_plant(1, 8.0, NOISE_STD)[4] {
            (_, Value::Int(n)) => n as f64,
            _ => unreachable!(),
        };
        assert!(laps * LAP > 8.0 * 3600.0);
    }
}
