//! The no-harm campaign: the mitigation judged over routes with stops, turns and speed
//! changes, a 10-minute patrol, four kinds of link, every attack kind with variants of
//! amplitude, band and timing (short, long, never-ending, starting during a maneuver), and
//! several noise seeds. Each attacked run is compared with the same attack unmitigated and
//! with the no-attack twin (same route and seed, nothing in the link); each link also runs
//! without attack with the mitigation in the loop.
//!
//! The runs couple the three models through their `FmuModel` trait as the fmpy master
//! couples the packaged FMUs (`cosim`); `cosim-tests/test_campaign.py` checks that one
//! case gives the same samples through fmpy. `cargo xtask campaign` runs it and writes
//! the CSV and the summary; the test suite runs the smoke subset against committed
//! figures.

#![forbid(unsafe_code)]

pub mod cosim;
pub mod day;
pub mod drawn;
pub mod matrix;
pub mod metrics;
pub mod report;
pub mod tolerance;

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use cosim::{run, run_oracle, Choice, Oracle, Setup, Trace, Value};
use matrix::{Case, LinkCase, Route, Scope};
use metrics::{attack_figures, clean_figures, AttackFigures, CleanFigures};

/// The plant of a route and seed, with position-sensor noise `noise_std` [m] (the
/// campaign's is [`matrix::NOISE_STD`]).
pub fn plant_parameters(route: &Route, seed: i32, noise_std: f64) -> Vec<(&'static str, Value)> {
    let mut p = vec![
        ("noise_std", Value::Real(noise_std)),
        ("seed", Value::Int(seed)),
        ("sample_period", Value::Real(cosim::STEP)),
    ];
    p.extend(drawn::route_parameters(route));
    p
}

/// FdiMitigation with its defaults, the odometry switched as the link says.
pub fn mitigation_parameters(link: &LinkCase) -> Vec<(&'static str, Value)> {
    vec![
        ("sample_period", Value::Real(cosim::STEP)),
        ("use_aux_rate", Value::Bool(link.use_aux)),
    ]
}

/// Campaign settings beyond the matrix.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// FdiMitigation parameters set on top of the defaults (e.g. to compare a setting).
    pub mitigation: Vec<(&'static str, Value)>,
    /// RobotFormation parameters set on top of the route's and seed's in every run with
    /// something in the link, attacked or not (e.g. an odometry scale error). The no-attack
    /// twins keep the plain plant: a parameter that changes the true motion itself would
    /// change what the deviation is measured against.
    pub plant: Vec<(&'static str, Value)>,
    /// The position sensors' noise [m] in every run, the no-attack twins' and the
    /// noise-free references' included (None: [`matrix::NOISE_STD`]); unlike `plant`, it
    /// changes what the deviation is measured against, so that the twin's sensors are as
    /// noisy as the attacked run's.
    pub sensor_noise: Option<f64>,
    /// The learned models' folder given to FdiMitigation (see [`cosim::Setup::models`]).
    pub models: Option<std::path::PathBuf>,
    /// Every run with the mitigation as the per-hop oracle over these forecasters instead
    /// ([`cosim::run_oracle`]).
    pub oracle: Option<Oracle>,
    /// The links between two robots wired relative to the receiver (see
    /// [`cosim::Setup::relative`]), on FdiMitigation's settings for a connected reference
    /// (`relative_rate_limit`, `relative_pass_wideband`: README, "Relative links"); the
    /// leader's own sensor links stay on the measurement itself.
    pub relative_links: bool,
}

impl Options {
    /// The position sensors' noise of every run [m].
    pub fn noise_std(&self) -> f64 {
        self.sensor_noise.unwrap_or(matrix::NOISE_STD)
    }

    /// Whether a learned forecaster is set (`forecaster` ≠ 0): those read the signal only,
    /// so the links with odometry are left out of the matrix.
    pub fn learned(&self) -> bool {
        let learned = |&c: &i32| c != 0;
        self.mitigation
            .iter()
            .any(|&(name, value)| name == "forecaster" && value != Value::Int(0))
            || self.oracle.as_ref().is_some_and(|o| o.candidates.iter().any(learned))
    }

    /// A run with the mitigation in the loop: plain, or the per-hop oracle's (`twin`: the
    /// no-attack run of the same route and seed, for an oracle judged on the deviation).
    pub fn simulate(&self, setup: &Setup, twin: &Trace) -> Result<(Trace, Vec<Choice>), String> {
        match &self.oracle {
            Some(o) => run_oracle(setup, o, Some((twin, setup.link.attacked_robot()))),
            None => run(setup).map(|t| (t, Vec::new())),
        }
    }

    /// Whether FdiMitigation works on `link` relative to the receiving robot.
    pub fn relative(&self, link: &LinkCase) -> bool {
        self.relative_links && link.link.from != link.link.to
    }

    /// FdiMitigation's parameters on `link`: the link's, then the settings (which override
    /// them).
    pub fn mitigation_on(&self, link: &LinkCase) -> Vec<(&'static str, Value)> {
        let mut p = mitigation_parameters(link);
        p.extend(self.mitigation.iter().copied());
        p
    }

    fn runs(&self, link: &LinkCase) -> bool {
        !(link.use_aux && self.learned())
    }
}

pub fn attack_parameters(case: &Case) -> Vec<(&'static str, Value)> {
    let mut p = case.attack.params.clone();
    p.push(("sample_period", Value::Real(cosim::STEP)));
    p.push(("seed", Value::Int(case.seed)));
    p.push(("t_start", Value::Real(case.t_start())));
    p.push(("t_stop", Value::Real(case.t_stop().min(1e9))));
    p
}

/// The setups of an attacked case: (mitigated, unmitigated).
pub fn attacked_setups(case: &Case, options: &Options) -> (Setup, Setup) {
    let mut plant = plant_parameters(&case.route, case.seed, options.noise_std());
    plant.extend(options.plant.iter().copied());
    let base = Setup {
        plant,
        link: case.link.link,
        attack: vec![attack_parameters(case)],
        mitigation: Some(options.mitigation_on(&case.link)),
        models: options.models.clone(),
        stop_time: case.route.duration,
        noise_free: false,
        relative: options.relative(&case.link),
    };
    let unmitigated = Setup {
        mitigation: None,
        ..base.clone()
    };
    (base, unmitigated)
}

/// The no-attack run without anything in the links (`noise_std`: the sensors' noise [m]).
pub fn twin_setup(route: &Route, seed: i32, noise_std: f64) -> Setup {
    Setup::plant_only(plant_parameters(route, seed, noise_std), route.duration)
}

pub fn clean_setup(route: &Route, link: &LinkCase, seed: i32, options: &Options) -> Setup {
    let mut plant = plant_parameters(route, seed, options.noise_std());
    plant.extend(options.plant.iter().copied());
    Setup {
        plant,
        mitigation: Some(options.mitigation_on(link)),
        models: options.models.clone(),
        link: link.link,
        relative: options.relative(link),
        ..twin_setup(route, seed, options.noise_std())
    }
}

/// The no-attack run with the link carrying the sending robot's true position: how far a
/// noise-free sensor in this link alone takes the robot from its twin (an output that
/// removes an attack exactly, and the measurement's noise with it, lands there, not on 0).
pub fn noise_free_setup(route: &Route, link: &LinkCase, seed: i32, noise_std: f64) -> Setup {
    Setup {
        link: link.link,
        noise_free: true,
        ..twin_setup(route, seed, noise_std)
    }
}

/// A no-attack run with the mitigation in one link.
#[derive(Clone, Debug, PartialEq)]
pub struct CleanCase {
    pub route: Route,
    pub link: LinkCase,
    pub seed: i32,
}

pub fn clean_cases(scope: Scope) -> Vec<CleanCase> {
    let mut out = Vec::new();
    for route in matrix::routes(scope) {
        for link in matrix::LINKS {
            for seed in matrix::seeds(scope) {
                out.push(CleanCase { route, link, seed });
            }
        }
    }
    out
}

/// Runs `f` over `items` on `threads` threads; results keep the order of `items`.
pub fn parallel<T: Sync, R: Send>(items: &[T], threads: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= items.len() {
                    break;
                }
                let r = f(&items[i]);
                out.lock().expect("no worker panics while holding the lock")[i] = Some(r);
            });
        }
    });
    out.into_inner()
        .expect("workers done")
        .into_iter()
        .map(|r| r.expect("every item ran"))
        .collect()
}

/// The whole campaign's figures.
pub struct Results {
    pub attacked: Vec<(Case, AttackFigures)>,
    pub clean: Vec<(CleanCase, CleanFigures)>,
    /// With [`Options::oracle`]: per candidate, the hops it was chosen for over every run,
    /// and of those the decisive ones (where the candidates' hops differed).
    pub oracle_choices: Vec<(i32, usize, usize)>,
}

impl Results {
    /// The noise-free sensor's largest deviation on `case`'s route, link and seed (NaN if
    /// that no-attack run is not in the results).
    pub fn noise_free(&self, case: &Case) -> f64 {
        self.clean
            .iter()
            .find(|(c, _)| c.route == case.route && c.link == case.link && c.seed == case.seed)
            .map_or(f64::NAN, |(_, m)| m.max_deviation_noise_free)
    }
}

pub fn campaign(scope: Scope, threads: usize, options: &Options) -> Result<Results, String> {
    let twin_keys: Vec<(Route, i32)> = matrix::routes(scope)
        .into_iter()
        .flat_map(|r| matrix::seeds(scope).into_iter().map(move |s| (r, s)))
        .collect();
    let twins: Vec<Trace> = parallel(&twin_keys, threads, |(r, s)| {
        run(&twin_setup(r, *s, options.noise_std()))
    })
    .into_iter()
    .collect::<Result<_, _>>()?;
    let twin: HashMap<(&str, i32), &Trace> = twin_keys
        .iter()
        .zip(&twins)
        .map(|((r, s), t)| ((r.name, *s), t))
        .collect();
    let cases: Vec<Case> = matrix::cases(scope)
        .into_iter()
        .filter(|c| options.runs(&c.link))
        .collect();
    let attacked = parallel(
        &cases,
        threads,
        |case| -> Result<(AttackFigures, Vec<Choice>), String> {
            let (m, u) = attacked_setups(case, options);
            let twin = twin[&(case.route.name, case.seed)];
            let ((m, choices), u) = (options.simulate(&m, twin)?, run(&u)?);
            let figures = attack_figures(
                &m,
                &u,
                twin,
                case.link.link.attacked_robot(),
                case.t_start(),
                case.t_stop(),
            );
            Ok((figures, choices))
        },
    );
    let clean_list: Vec<CleanCase> = clean_cases(scope)
        .into_iter()
        .filter(|c| options.runs(&c.link))
        .collect();
    let clean = parallel(
        &clean_list,
        threads,
        |c| -> Result<(CleanFigures, Vec<Choice>), String> {
            let twin = twin[&(c.route.name, c.seed)];
            let (m, choices) = options.simulate(&clean_setup(&c.route, &c.link, c.seed, options), twin)?;
            let noise_free = run(&noise_free_setup(&c.route, &c.link, c.seed, options.noise_std()))?;
            let figures = clean_figures(&m, &noise_free, twin, c.link.link.attacked_robot());
            Ok((figures, choices))
        },
    );
    fn keep<C, F>(
        items: Vec<C>,
        runs: Vec<Result<(F, Vec<Choice>), String>>,
        all: &mut Vec<Choice>,
    ) -> Result<Vec<(C, F)>, String> {
        items
            .into_iter()
            .zip(runs)
            .map(|(c, r)| {
                r.map(|(f, choices)| {
                    all.extend(choices);
                    (c, f)
                })
            })
            .collect()
    }
    let mut all_choices = Vec::new();
    let attacked = keep(cases, attacked, &mut all_choices)?;
    let clean = keep(clean_list, clean, &mut all_choices)?;
    let oracle_choices = options
        .oracle
        .iter()
        .flat_map(|o| o.candidates.iter())
        .map(|&c| {
            let taken = all_choices.iter().filter(|h| h.forecaster == c);
            (c, taken.clone().count(), taken.filter(|h| h.decisive).count())
        })
        .collect();
    Ok(Results {
        attacked,
        clean,
        oracle_choices,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plant_settings_reach_the_runs_with_something_in_the_link_and_not_the_twins() {
        let options = Options {
            plant: vec![("odometry_scale", Value::Real(0.98))],
            ..Options::default()
        };
        let case = &matrix::cases(Scope::Smoke)[0];
        let has = |s: &Setup| s.plant.contains(&("odometry_scale", Value::Real(0.98)));
        let (m, u) = attacked_setups(case, &options);
        assert!(has(&m) && has(&u));
        assert!(has(&clean_setup(&case.route, &case.link, case.seed, &options)));
        assert!(!has(&twin_setup(&case.route, case.seed, matrix::NOISE_STD)));
        assert!(!has(&noise_free_setup(
            &case.route,
            &case.link,
            case.seed,
            matrix::NOISE_STD
        )));
        let (m, _) = attacked_setups(case, &Options::default());
        assert!(!has(&m));
    }

    #[test]
    fn a_sensor_noise_reaches_every_run_the_twins_included() {
        let options = Options {
            sensor_noise: Some(0.003),
            ..Options::default()
        };
        let case = &matrix::cases(Scope::Smoke)[0];
        // The last setting of a name is the one the run gets.
        let noise = |s: &Setup| s.plant.iter().rev().find(|(n, _)| *n == "noise_std").map(|&(_, v)| v);
        let (m, u) = attacked_setups(case, &options);
        let n = options.noise_std();
        for s in [
            &m,
            &u,
            &clean_setup(&case.route, &case.link, case.seed, &options),
            &twin_setup(&case.route, case.seed, n),
            &noise_free_setup(&case.route, &case.link, case.seed, n),
        ] {
            assert_eq!(noise(s), Some(Value::Real(0.003)));
        }
        let (m, _) = attacked_setups(case, &Options::default());
        assert_eq!(noise(&m), Some(Value::Real(matrix::NOISE_STD)));
    }
}
