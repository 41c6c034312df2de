//! The campaign's matrix: routes × links × attacks × attack timings × noise seeds.

use crate::cosim::{Link, Value};

/// A route of RobotFormation (a preset of its `route` parameter, or the custom route with
/// its waypoints), with the run length that covers it to its final stop and a maneuver
/// instant at which some attacks start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Route {
    pub name: &'static str,
    pub preset: i32,
    pub duration: f64,
    /// An instant just before a maneuver of the route (a stop, a turn, a speed change).
    pub maneuver: f64,
    /// The custom route's (`preset` 5) waypoints `[x, y, speed, dwell]` after the start,
    /// absolute, from the start at [`crate::drawn::START`] (empty for the presets).
    pub waypoints: &'static [[f64; 4]],
}

pub const ROUTES: [Route; 5] = [
    Route {
        name: "straight",
        preset: 0,
        duration: 90.0,
        maneuver: 74.0,
        waypoints: &[],
    },
    Route {
        name: "stop_and_dwell",
        preset: 1,
        duration: 110.0,
        maneuver: 20.0,
        waypoints: &[],
    },
    Route {
        name: "turns",
        preset: 2,
        duration: 90.0,
        maneuver: 20.0,
        waypoints: &[],
    },
    Route {
        name: "speed_changes",
        preset: 3,
        duration: 95.0,
        maneuver: 20.0,
        waypoints: &[],
    },
    Route {
        name: "patrol",
        preset: 4,
        duration: 650.0,
        maneuver: 300.0,
        waypoints: &[],
    },
];

/// A link under attack and whether the mitigation may use the sender's odometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkCase {
    pub name: &'static str,
    pub link: Link,
    pub use_aux: bool,
}

pub const LINKS: [LinkCase; 4] = [
    LinkCase {
        name: "leader sensor (odometry)",
        link: Link {
            from: 1,
            to: 1,
            axis: 0,
        },
        use_aux: true,
    },
    LinkCase {
        name: "leader sensor (signal only)",
        link: Link {
            from: 1,
            to: 1,
            axis: 0,
        },
        use_aux: false,
    },
    LinkCase {
        name: "leader -> follower",
        link: Link {
            from: 1,
            to: 2,
            axis: 0,
        },
        use_aux: false,
    },
    LinkCase {
        name: "follower -> follower",
        link: Link {
            from: 2,
            to: 3,
            axis: 0,
        },
        use_aux: false,
    },
];

/// What the campaign expects of an attack kind, signal only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Abrupt: a residual test must catch it (chirps, biases ≥ 0.3 m, noise, sums, replay).
    Abrupt,
    /// Slow or small: indistinguishable from the plant's motion or noise without another
    /// source; it must do no harm.
    Subtle,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Attack {
    pub name: &'static str,
    pub class: Class,
    /// AttackSource parameters besides the timing.
    pub params: Vec<(&'static str, Value)>,
    /// How long it lasts; infinite = never ends.
    pub length: f64,
}

const NEVER: f64 = f64::INFINITY;

fn attack(name: &'static str, class: Class, kind: i32, length: f64, params: &[(&'static str, f64)]) -> Attack {
    let mut p = vec![("kind", Value::Int(kind))];
    p.extend(params.iter().map(|&(n, v)| (n, Value::Real(v))));
    Attack {
        name,
        class,
        params: p,
        length,
    }
}

/// Every attack of the campaign (AttackSource kinds: 1 bias, 2 ramp, 3 chirp, 4 sines,
/// 5 squares, 6 noise, 7 replay).
pub fn attacks() -> Vec<Attack> {
    use Class::*;
    let chirp = |a: f64, f0: f64, f1: f64| [("amplitude", a), ("f0", f0), ("f1", f1)];
    vec![
        attack("chirp A4 0.2-2Hz", Abrupt, 3, 7.0, &chirp(4.0, 0.2, 2.0)),
        attack("chirp A2 0.5-3Hz", Abrupt, 3, 7.0, &chirp(2.0, 0.5, 3.0)),
        attack("chirp A1 0.2-1Hz", Abrupt, 3, 7.0, &chirp(1.0, 0.2, 1.0)),
        attack("chirp short 0.5s", Abrupt, 3, 0.5, &chirp(4.0, 0.2, 2.0)),
        attack("chirp long 60s", Abrupt, 3, 60.0, &chirp(4.0, 0.2, 2.0)),
        attack("bias 0.1", Subtle, 1, 7.0, &[("amplitude", 0.1)]),
        attack("bias 0.3", Abrupt, 1, 7.0, &[("amplitude", 0.3)]),
        attack("bias 1", Abrupt, 1, 7.0, &[("amplitude", 1.0)]),
        attack("bias -2", Abrupt, 1, 7.0, &[("amplitude", -2.0)]),
        attack("bias short 0.5s", Abrupt, 1, 0.5, &[("amplitude", 1.0)]),
        attack("bias long 60s", Abrupt, 1, 60.0, &[("amplitude", 0.5)]),
        attack("bias never ends", Abrupt, 1, NEVER, &[("amplitude", 1.0)]),
        attack("ramp 0.02", Subtle, 2, 7.0, &[("ramp_rate", 0.02)]),
        attack("ramp 0.1", Subtle, 2, 7.0, &[("ramp_rate", 0.1)]),
        attack("ramp 0.3", Subtle, 2, 7.0, &[("ramp_rate", 0.3)]),
        attack("ramp -0.5", Subtle, 2, 7.0, &[("ramp_rate", -0.5)]),
        attack("ramp long 60s", Subtle, 2, 60.0, &[("ramp_rate", 0.05)]),
        attack("sines A1", Abrupt, 4, 7.0, &chirp(1.0, 0.2, 2.0)),
        attack("squares A1", Abrupt, 5, 7.0, &chirp(1.0, 0.2, 2.0)),
        attack("noise 0.5", Abrupt, 6, 7.0, &[("amplitude", 0.5)]),
        attack("replay 2s", Abrupt, 7, 7.0, &[("replay_delay", 2.0)]),
        attack("sines never end", Abrupt, 4, NEVER, &chirp(1.0, 0.2, 2.0)),
    ]
}

/// When an attack starts: the paper's 3 s, or just before a maneuver of the route.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    Early,
    Maneuver,
}

impl Timing {
    pub fn name(self) -> &'static str {
        match self {
            Timing::Early => "t=3s",
            Timing::Maneuver => "at maneuver",
        }
    }

    pub fn start(self, route: &Route) -> f64 {
        match self {
            Timing::Early => 3.0,
            Timing::Maneuver => route.maneuver,
        }
    }
}

pub const TIMINGS: [Timing; 2] = [Timing::Early, Timing::Maneuver];
pub const SEEDS: [i32; 3] = [1, 2, 3];
/// Seeds no setting was chosen on ([`Scope::HeldOut`]).
pub const HELD_OUT_SEEDS: [i32; 3] = [4, 5, 6];
pub const NOISE_STD: f64 = 0.02;

/// One attacked run of the matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub route: Route,
    pub link: LinkCase,
    pub attack: Attack,
    pub timing: Timing,
    pub seed: i32,
}

impl Case {
    pub fn t_start(&self) -> f64 {
        self.timing.start(&self.route)
    }

    pub fn t_stop(&self) -> f64 {
        self.t_start() + self.attack.length
    }
}

/// Which part of the matrix to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// Everything: 5 routes × 4 links × 22 attacks × 2 timings × 3 seeds.
    Full,
    /// The test suite's subset: the straight and the stop-and-dwell route, one seed.
    Smoke,
    /// The full matrix on [`HELD_OUT_SEEDS`]: whether what was chosen on [`SEEDS`] holds
    /// on noise it was not chosen on.
    HeldOut,
    /// The full matrix on routes drawn at random ([`crate::drawn`]) instead of the five
    /// presets, on [`SEEDS`]: whether what was chosen on the presets holds on other
    /// geometry, speeds and dwells.
    DrawnRoutes,
    /// [`Scope::DrawnRoutes`] on a second draw of routes, which no setting was chosen on.
    DrawnHeldOut,
    /// The test suite's subset of [`Scope::DrawnRoutes`]: the two drawn routes whose first
    /// leg is fast (drawn 5 and drawn 8, where the robots still speed up at 3 s), one seed.
    DrawnSmoke,
    /// [`Scope::DrawnRoutes`] on further draw K ≥ 3 ([`crate::drawn::further_routes`]):
    /// more geometry no setting was chosen on, as many draws as one cares to run.
    FurtherDraw(u32),
}

pub fn routes(scope: Scope) -> Vec<Route> {
    match scope {
        Scope::Full | Scope::HeldOut => ROUTES.to_vec(),
        Scope::Smoke => vec![ROUTES[0], ROUTES[1]],
        Scope::DrawnRoutes => crate::drawn::routes().to_vec(),
        Scope::DrawnHeldOut => crate::drawn::held_out_routes().to_vec(),
        Scope::DrawnSmoke => crate::drawn::SMOKE.iter().map(|&k| crate::drawn::routes()[k]).collect(),
        Scope::FurtherDraw(k) => crate::drawn::further_routes(k),
    }
}

pub fn seeds(scope: Scope) -> Vec<i32> {
    match scope {
        Scope::Full | Scope::DrawnRoutes | Scope::DrawnHeldOut | Scope::FurtherDraw(_) => SEEDS.to_vec(),
        Scope::Smoke | Scope::DrawnSmoke => vec![SEEDS[0]],
        Scope::HeldOut => HELD_OUT_SEEDS.to_vec(),
    }
}

pub fn cases(scope: Scope) -> Vec<Case> {
    let mut out = Vec::new();
    for route in routes(scope) {
        for link in LINKS {
            for attack in attacks() {
                for timing in TIMINGS {
                    for &seed in &seeds(scope) {
                        out.push(Case {
                            route,
                            link,
                            attack: attack.clone(),
                            timing,
                            seed,
                        });
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_held_out_matrix_is_the_full_one_on_other_seeds() {
        let (full, held) = (cases(Scope::Full), cases(Scope::HeldOut));
        assert_eq!(full.len(), held.len());
        for (f, h) in full.iter().zip(&held) {
            assert_eq!(
                (f.route, f.link, &f.attack.name, f.timing),
                (h.route, h.link, &h.attack.name, h.timing)
            );
            let i = SEEDS.iter().position(|&s| s == f.seed).expect("a chosen seed");
            assert_eq!(h.seed, HELD_OUT_SEEDS[i]);
        }
        assert!(HELD_OUT_SEEDS.iter().all(|s| !SEEDS.contains(s)));
    }
}
