//! The per-hop oracle (`cosim::run_oracle`): each hop's candidates start from the loop's
//! state so far, taken over through the models' FMU state, so candidates that are the same
//! forecaster must run every hop bit for bit alike, and the run must be the plain run's.

use std::path::PathBuf;

use fdi_campaign::cosim::{deviation, output_error, run, run_oracle, Judge, Oracle, Setup, Trace, Value};
use fdi_campaign::matrix::{cases, Scope};
use fdi_campaign::{attacked_setups, Options};

fn squares(x: &[f64]) -> f64 {
    x.iter().map(|d| d * d).sum()
}

/// The 4 m chirp on the leader's own sensor, signal only, from 3 s on the straight route:
/// the alarm rises and the forecaster's free run is the output.
fn chirp_case(options: &Options) -> Setup {
    let case = cases(Scope::Smoke)
        .into_iter()
        .find(|c| {
            c.route.name == "straight"
                && c.link.name == "leader sensor (signal only)"
                && c.attack.name == "chirp A4 0.2-2Hz"
                && c.timing.name() == "t=3s"
        })
        .expect("the smoke subset has the case");
    let (mut mitigated, _) = attacked_setups(&case, options);
    // The chirp and what follows it are enough.
    mitigated.stop_time = 15.0;
    mitigated
}

/// The no-attack run of the chirp case's plant.
fn chirp_twin(setup: &Setup) -> Trace {
    run(&Setup {
        attack: Vec::new(),
        mitigation: None,
        ..setup.clone()
    })
    .unwrap()
}

fn with_forecaster(setup: &Setup, forecaster: i32) -> Setup {
    let mut s = setup.clone();
    let m = s.mitigation.as_mut().expect("mitigated");
    m.retain(|&(n, _)| n != "forecaster");
    m.push(("forecaster", Value::Int(forecaster)));
    s
}

/// The FMU's learned models, as the campaign gives them.
/// The plant-trained models, with the envelope judging the measurement itself and the 2 s
/// bound (the rule the forecasters were compared under, README "Forecasters on the
/// campaign"). Followed at the plant's pace, the default, the oracle keeps the straight
/// line at every hop of this chirp, and its run is the line's own.
fn plant_options() -> Options {
    Options {
        models: Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/plant")),
        mitigation: vec![
            ("follow_at_plant_pace", Value::Bool(false)),
            ("max_mitigation", Value::Real(2.0)),
        ],
        ..Options::default()
    }
}

/// Two candidates of one forecaster: the second takes over the first one's state at every
/// hop and must give the same hop to the bit (no choice is decisive), and the run is
/// the plain run with that forecaster.
fn twins_agree(setup: &Setup, forecaster: i32) {
    let plain = run(&with_forecaster(setup, forecaster)).unwrap();
    assert!(plain.alarm.iter().any(|&a| a), "the case raises an alarm");
    for hop in [1, 6, 7] {
        let oracle = Oracle {
            candidates: vec![forecaster, forecaster],
            hop,
            lookahead: 40,
            judge: Judge::Output,
        };
        let (trace, choices) = run_oracle(setup, &oracle, None).unwrap();
        assert_eq!(choices.len(), plain.y.len().div_ceil(hop));
        let decisive = choices.iter().filter(|c| c.decisive).count();
        assert_eq!(
            decisive, 0,
            "forecaster {forecaster}, hop {hop}: the copy differed on {decisive} hops"
        );
        assert_eq!(trace, plain, "forecaster {forecaster}, hop {hop}");
    }
}

#[test]
fn a_candidate_that_takes_over_the_state_runs_the_hop_as_the_original_least_squares() {
    twins_agree(&chirp_case(&Options::default()), 0);
}

#[test]
fn a_candidate_that_takes_over_the_state_runs_the_hop_as_the_original_learned_stack() {
    // The stack itself: Stage I's classification spread over samples, taken over mid-way.
    let options = plant_options();
    twins_agree(&chirp_case(&options), 1);
}

#[test]
fn the_oracle_chooses_where_the_forecasters_differ() {
    let options = plant_options();
    let setup = chirp_case(&options);
    // The straight line against holding the last value.
    let oracle = Oracle {
        candidates: vec![9, 8],
        hop: 6,
        lookahead: 40,
        judge: Judge::Output,
    };
    let (trace, choices) = run_oracle(&setup, &oracle, None).unwrap();
    let decisive: Vec<_> = choices.iter().filter(|c| c.decisive).collect();
    assert!(!decisive.is_empty(), "the free runs differ in the alarm");
    // Where nothing is mitigated the hops are alike: the chirp is 7 s of a 15 s run.
    assert!(
        decisive.len() < choices.len() / 2,
        "{} of {} hops decisive",
        decisive.len(),
        choices.len()
    );
    // Hop by hop the nearer of the two: the whole run lies nearer the genuine measurement
    // than either candidate's run alone.
    let alone: Vec<f64> = [9, 8]
        .iter()
        .map(|&f| output_error(&run(&with_forecaster(&setup, f)).unwrap()))
        .collect();
    let oracle_err = output_error(&trace);
    assert!(
        oracle_err < alone[0].min(alone[1]),
        "oracle {oracle_err} against line {} and persistence {}",
        alone[0],
        alone[1]
    );
    assert!(Options {
        oracle: Some(oracle),
        ..Options::default()
    }
    .learned());
}

#[test]
fn judged_on_the_deviation_the_oracle_keeps_the_robot_nearer_its_path() {
    let options = plant_options();
    let setup = chirp_case(&options);
    let twin = chirp_twin(&setup);
    let robot = setup.link.attacked_robot();
    let oracle = Oracle {
        candidates: vec![9, 8],
        hop: 6,
        lookahead: 40,
        judge: Judge::Deviation,
    };
    let (trace, choices) = run_oracle(&setup, &oracle, Some((&twin, robot))).unwrap();
    assert!(choices.iter().any(|c| c.decisive));
    let alone: Vec<f64> = [9, 8]
        .iter()
        .map(|&f| squares(&deviation(&run(&with_forecaster(&setup, f)).unwrap(), &twin, robot)))
        .collect();
    let oracle_dev = squares(&deviation(&trace, &twin, robot));
    assert!(
        oracle_dev < alone[0].min(alone[1]),
        "oracle {oracle_dev} against line {} and persistence {}",
        alone[0],
        alone[1]
    );
    // Without the twin there is nothing to judge by.
    assert!(run_oracle(&setup, &oracle, None).is_err());
}

#[test]
fn an_oracle_without_candidates_or_hop_is_an_error() {
    let setup = chirp_case(&Options::default());
    for oracle in [
        Oracle {
            candidates: vec![],
            hop: 6,
            lookahead: 0,
            judge: Judge::Output,
        },
        Oracle {
            candidates: vec![0],
            hop: 0,
            lookahead: 0,
            judge: Judge::Output,
        },
    ] {
        assert!(run_oracle(&setup, &oracle, None).is_err());
    }
}
