//! Further draws of routes (`Scope::FurtherDraw`), and what one of them found: on draw 5's
//! fifth route a follower the mitigated run leaves 1.4 m off at the 5 s bound is then driven
//! away for good by the plant's own controller with the wheel limit alone
//! (`limit_desired_speed` = false), while the unmitigated run of the same attack keeps it
//! within 1.7 m; with RobotFormation's default, the desired speed limited, it comes back
//! (README, "Further draws").

use fdi_campaign::cosim::{deviation, run, Value};
use fdi_campaign::matrix::{cases, routes, Scope};
use fdi_campaign::{attacked_setups, twin_setup, Options};

/// How far the figures may lie from those measured (`cargo xtask campaign --draw 5 --set
/// pace_floor=2`, row 2404 of `attacked.csv`, with and without `--plant-set
/// limit_desired_speed=false`).
const TOLERANCE: f64 = 1e-3;

#[test]
fn a_further_draw_is_the_drawn_routes_matrix_on_routes_of_its_own() {
    let (three, four) = (routes(Scope::FurtherDraw(3)), routes(Scope::FurtherDraw(4)));
    assert_eq!(three.len(), routes(Scope::DrawnRoutes).len());
    assert_eq!(three[0].name, "draw 3.1");
    assert_eq!(four[7].name, "draw 4.8");
    for (k, r) in three.iter().enumerate() {
        assert_ne!(r.waypoints, four[k].waypoints);
        assert_ne!(r.waypoints, routes(Scope::DrawnRoutes)[k].waypoints);
        assert_ne!(r.waypoints, routes(Scope::DrawnHeldOut)[k].waypoints);
    }
    // Drawn once per process: the same routes again.
    assert_eq!(routes(Scope::FurtherDraw(3)), three);
    assert_eq!(cases(Scope::FurtherDraw(3)).len(), cases(Scope::DrawnRoutes).len());
}

/// The attacked robot's largest deviation from its no-attack twin, mitigated and
/// unmitigated: draw 5.5, leader -> follower, the 60 s chirp from the maneuver on, seed 2.
fn largest_deviations(plant: &[(&'static str, Value)]) -> (f64, f64) {
    let case = cases(Scope::FurtherDraw(5))
        .into_iter()
        .find(|c| {
            c.route.name == "draw 5.5"
                && c.link.name == "leader -> follower"
                && c.attack.name == "chirp long 60s"
                && c.timing.name() == "at maneuver"
                && c.seed == 2
        })
        .expect("draw 5 has the case");
    // At the pace's floor of 2 /s, where the case was found and measured (README, "The
    // pace's floor"): the plant's behaviour, not the floor, is what this pins.
    let options = Options {
        mitigation: vec![("pace_floor", Value::Real(2.0))],
        plant: plant.to_vec(),
        ..Options::default()
    };
    let (mitigated, unmitigated) = attacked_setups(&case, &options);
    let twin = run(&twin_setup(&case.route, case.seed, options.noise_std())).unwrap();
    let robot = case.link.link.attacked_robot();
    let largest = |setup| {
        deviation(&run(setup).unwrap(), &twin, robot)
            .into_iter()
            .fold(0.0, f64::max)
    };
    (largest(&mitigated), largest(&unmitigated))
}

fn assert_near(what: &str, got: f64, measured: f64) {
    assert!(
        (got - measured).abs() <= TOLERANCE * measured,
        "{what}: {got} m, measured {measured} m"
    );
}

#[test]
fn a_follower_left_off_at_the_bound_drives_away_with_the_wheel_limit_alone_and_comes_back_with_the_speed_limited() {
    let (mitigated, unmitigated) = largest_deviations(&[("limit_desired_speed", Value::Bool(false))]);
    assert_near("wheel limit alone, mitigated", mitigated, 95.0712);
    assert_near("wheel limit alone, unmitigated", unmitigated, 1.6443);
    let (mitigated, unmitigated) = largest_deviations(&[]);
    assert_near("speed limited, mitigated", mitigated, 4.9625);
    assert_near("speed limited, unmitigated", unmitigated, 2.3583);
}
