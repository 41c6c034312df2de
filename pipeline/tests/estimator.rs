//! The online mitigator on synthetic signals: no drift without attack, detection, leak
//! replacement, re-synchronisation, NaN handling, determinism and state round trips.

use fdi_pipeline::estimator::{
    ArConfig, DegradedPolicy, Evaluation, LevelShift, Mitigator, MitigatorConfig, Mode, Status,
};
use fdi_rng::SplitMix64;

/// Seeded test noise: the project's SplitMix64, Box–Muller (the streams the measured
/// figures below were taken with).
struct Noise(SplitMix64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64 + 1e-300
    }

    fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

const TS: f64 = 0.05;

fn chirp(t: f64) -> f64 {
    if (3.0..10.0).contains(&t) {
        let tau = t - 3.0;
        4.0 * (std::f64::consts::TAU * (0.2 * tau + 1.8 / 14.0 * tau * tau)).sin()
    } else {
        0.0
    }
}

/// Runs `truth(t) + noise + attack(t)` through a mitigator; returns (outputs, alarms).
fn run(
    cfg: MitigatorConfig,
    n: usize,
    sigma: f64,
    truth: impl Fn(f64) -> f64,
    attack: impl Fn(f64) -> f64,
) -> (Vec<f64>, Vec<bool>) {
    let mut m = Mitigator::new(cfg).unwrap();
    let mut noise = Noise(SplitMix64(7));
    let (mut out, mut alarm) = (Vec::new(), Vec::new());
    for k in 0..n {
        let t = k as f64 * TS;
        let e = m.step(truth(t) + sigma * noise.gaussian() + attack(t), 0.0);
        out.push(e.output);
        alarm.push(e.alarm);
    }
    (out, alarm)
}

fn motion(t: f64) -> f64 {
    40.0 - 0.48 * t
}

#[test]
fn no_attack_no_alarm_and_output_is_the_measurement() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    let mut noise = Noise(SplitMix64(1));
    for k in 0..4000 {
        let t = k as f64 * TS;
        let y = motion(t) + 0.3 * (0.4 * t).sin() + 0.02 * noise.gaussian();
        let e = m.step(y, 0.0);
        assert!(!e.alarm, "false alarm at sample {k}");
        assert_eq!(e.output, y);
    }
}

/// The defaults with the free run unbounded and no envelope (the paper's 7 s chirp on a
/// straight line is mitigated whole).
fn unbounded() -> MitigatorConfig {
    MitigatorConfig {
        max_alarm: 0,
        accel_limit: 0.0,
        ..MitigatorConfig::default()
    }
}

/// The rule before the plant's pace: the envelope judges the measurement itself, and the
/// alarm is bounded at 2 s (40 samples). What the free run and the envelope do shows
/// undisturbed there; the pace's own tests are in `mitigator.rs`.
fn measured() -> MitigatorConfig {
    MitigatorConfig {
        follow_at_plant_pace: false,
        max_alarm: 40,
        ..MitigatorConfig::default()
    }
}

/// The largest error of the output while the chirp runs before the stop (0.3 s – 4 s),
/// noise-free, with the envelope: measured 1.4e-14 (the chirp is outside the envelope and
/// the free run is exact); a hull or margin that lets the chirp in shows here.
const ENVELOPE_BEFORE_STOP: f64 = 1e-9;

/// The last alarm sample [s] with the rate after a 0.02 m/s ramp ends at 10 s: measured
/// 11.25 s; 20 % of the 1.25 s after the end more fails. (10.60 s while the forecast was
/// the output and the history until the alarm cleared; the measurement, output and
/// committed once it is back at the reckoning, keeps the alarm up longer here, and in the
/// campaign ends alarms sooner: README, "Design decisions".)
const RECKONING_CLEARS_BY: f64 = 11.5;
/// Samples after that ramp's end with the output more than 0.05 m off the measurement
/// (the ramp's offset is 0.14 m): measured 3, the sample that raises the alarm and two
/// before the measurement is back at the reckoning (10 while the output was the forecast
/// until the alarm cleared).
const RECKONING_HOLDS_OFF: usize = 3;

#[test]
fn chirp_is_removed_and_the_alarm_clears_after_it() {
    let (out, alarm) = run(unbounded(), 300, 0.02, motion, chirp);
    for k in 0..300 {
        let t = k as f64 * TS;
        if chirp(t).abs() > 0.3 {
            assert!(alarm[k], "attack sample {k} not flagged");
        }
        // The jump's own sample passes (whether it starts an attack or ends an undetected
        // drift is known one sample later), every later one is the free run.
        if (3.1..10.0).contains(&t) {
            assert!((out[k] - motion(t)).abs() < 0.1, "t = {t}: {} vs {}", out[k], motion(t));
        }
    }
    let cleared = (200..300).find(|&k| !alarm[k]).expect("alarm clears");
    assert!(cleared as f64 * TS < 11.5, "cleared at {}", cleared as f64 * TS);
    assert!(alarm[cleared..].iter().all(|a| !a));
}

#[test]
fn noise_free_signal_resynchronises() {
    let (out, alarm) = run(unbounded(), 300, 0.0, |t| 0.3 * t, chirp);
    let cleared = (200..300).find(|&k| !alarm[k]).expect("alarm clears");
    assert!(cleared as f64 * TS < 11.0, "cleared at {}", cleared as f64 * TS);
    assert!((out[150] - 0.3 * 150.0 * TS).abs() < 1e-6);
}

#[test]
fn the_free_run_is_bounded_then_the_measurement_passes() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    let mut noise = Noise(SplitMix64(3));
    let mut statuses = Vec::new();
    for k in 0..300 {
        let t = k as f64 * TS;
        let y = motion(t) + 0.02 * noise.gaussian() + chirp(t);
        let e = m.step(y, 0.0);
        statuses.push(e.status);
        if e.status == Status::Degraded {
            assert_eq!(e.output, y, "pass-through at sample {k}");
        }
    }
    // The chirp starts at sample 60: 100 samples of mitigation (max_alarm), then degraded,
    // then trusted again within a second of the chirp's end.
    assert_eq!(statuses[61], Status::Mitigating);
    assert_eq!(statuses[160], Status::Mitigating);
    assert_eq!(statuses[161], Status::Degraded);
    assert_eq!(statuses[199], Status::Degraded);
    let trusted = (200..300)
        .find(|&k| statuses[k] == Status::Trusted)
        .expect("trusted again");
    assert!(trusted < 220, "trusted again at sample {trusted}");
}

#[test]
fn with_the_hold_policy_a_lost_signal_holds_its_last_value() {
    let cfg = MitigatorConfig {
        degraded_policy: DegradedPolicy::Hold,
        ..MitigatorConfig::default()
    };
    let mut m = Mitigator::new(cfg).unwrap();
    for k in 0..80 {
        m.step(motion(k as f64 * TS), 0.0);
    }
    let mut last = 0.0;
    for k in 0..2000 {
        let e = m.step(f64::NAN, 0.0);
        assert!(e.output.is_finite());
        if k == 100 {
            assert_eq!(e.status, Status::Degraded);
            last = e.output;
        }
        if k > 100 {
            assert_eq!(e.output, last, "sample {k}");
        }
    }
    // 100 samples of free run at the motion's rate (the last at sample 179), then held.
    assert!(
        (last - motion(179.0 * TS)).abs() < 0.01,
        "{last} vs {}",
        motion(179.0 * TS)
    );
}

#[test]
fn a_stop_raises_no_alarm() {
    // Moving at 0.48 m/s, then standing from t = 5 s: the plant's own maneuver.
    let truth = |t: f64| if t < 5.0 { motion(t) } else { motion(5.0) };
    let (out, alarm) = run(MitigatorConfig::default(), 2000, 0.02, truth, |_| 0.0);
    assert!(
        !alarm.iter().any(|&a| a),
        "alarm at sample {:?}",
        alarm.iter().position(|&a| a)
    );
    assert!((out[1999] - motion(5.0)).abs() < 0.1);
}

/// The signal: a sum of two sinusoids, noise-free (an AR(2) on increments predicts
/// it nearly exactly).
fn two_sines(k: usize) -> f64 {
    let k = k as f64;
    10.0 + 2.0 * (0.05 * k).sin() + 0.01 * (1.7 * k).sin()
}

#[test]
fn one_lost_sample_is_flagged_alone() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    for k in 0..2300 {
        let y = if k == 300 { f64::NAN } else { two_sines(k) };
        let e = m.step(y, 0.0);
        assert_eq!(e.alarm, k == 300, "sample {k}");
        if k != 300 {
            assert_eq!(e.output, y, "sample {k}");
        } else {
            // The straight line of the trend window misses the sinusoid's curvature a little.
            assert!(
                (e.output - two_sines(k)).abs() < 0.05,
                "{} vs {}",
                e.output,
                two_sines(k)
            );
        }
    }
}

#[test]
fn a_held_bias_is_flagged_at_both_ends_and_taken_as_a_level_shift() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    for k in 0..2300 {
        let bias = if (300..340).contains(&k) { 3.0 } else { 0.0 };
        let y = two_sines(k) + bias;
        let e = m.step(y, 0.0);
        // The jump and the sample after it are flagged (and, two samples later, the jump
        // is accepted as a level shift) at both ends; every sample passes.
        assert_eq!(e.alarm, [300, 301, 340, 341].contains(&k), "sample {k}");
        assert_eq!(e.output, y, "sample {k}");
    }
}

#[test]
fn removing_level_shifts_keeps_a_bias_out() {
    let cfg = MitigatorConfig {
        level_shift: LevelShift::Remove,
        ..unbounded()
    };
    let bias = |t: f64| if t >= 5.0 { 0.3 } else { 0.0 };
    let (out, alarm) = run(cfg, 300, 0.02, motion, bias);
    assert_eq!(alarm.iter().position(|&a| a), Some(100));
    for k in 101..300 {
        let t = k as f64 * TS;
        assert!(alarm[k], "sample {k}");
        // Carried along the noisy increments, the offset wanders a little.
        assert!(
            (out[k] - motion(t)).abs() < 0.15,
            "sample {k}: {} vs {}",
            out[k],
            motion(t)
        );
    }
}

#[test]
fn accepting_level_shifts_lets_a_bias_pass_after_two_samples() {
    let bias = |t: f64| if t >= 5.0 { 0.3 } else { 0.0 };
    let (out, alarm) = run(MitigatorConfig::default(), 300, 0.02, motion, bias);
    assert_eq!(alarm.iter().position(|&a| a), Some(100));
    assert!(alarm[101]);
    assert!(!alarm[102..].iter().any(|&a| a));
    for k in 100..300 {
        assert!((out[k] - (motion(k as f64 * TS) + 0.3)).abs() < 0.08, "sample {k}");
    }
}

/// With `pass_wideband`, an alarm raised within 0.5 s of an accepted level shift (here a
/// swinging attack 5 samples after a 0.3 m bias was taken as one) passes the measurement
/// from its first sample: the shift was the flank of noise, and the free run would start
/// from it. Without `pass_wideband` the same alarm is mitigated, and so is one raised
/// 22 samples after the shift, with it or without.
#[test]
fn with_pass_wideband_an_alarm_right_after_a_level_shift_passes() {
    let run = |pass_wideband: bool, at: usize| {
        let mut m = Mitigator::new(MitigatorConfig {
            pass_wideband,
            ..MitigatorConfig::default()
        })
        .unwrap();
        let mut noise = Noise(SplitMix64(7));
        (0..150)
            .map(|k| {
                let attack = match k {
                    ..=99 => 0.0,
                    k if k < at => 0.3,
                    k => 0.3 + if k % 2 == 0 { 0.5 } else { -0.5 },
                };
                let y = motion(k as f64 * TS) + 0.02 * noise.gaussian() + attack;
                let e = m.step(y, 0.0);
                (y, e.output, e.alarm)
            })
            .collect::<Vec<_>>()
    };
    for (at, passes) in [(105, true), (124, false)] {
        let with = run(true, at);
        let without = run(false, at);
        assert!(with[100].2 && with[101].2 && !with[102].2, "the bias is a level shift");
        assert!(with[at].2 && without[at].2, "the swings raise an alarm");
        let passed = |r: &[(f64, f64, bool)]| (at..at + 6).all(|k| r[k].1 == r[k].0);
        assert_eq!(passed(&with), passes, "alarm at {at}, with pass_wideband");
        assert!(!passed(&without), "alarm at {at}, without pass_wideband");
    }
}

/// An attack from sample 100 on: the values `first`, then `then(t)`.
fn from_sample_100(first: &'static [f64], then: impl Fn(f64) -> f64) -> impl Fn(f64) -> f64 {
    move |t| match (t / TS).round() as usize {
        ..=99 => 0.0,
        k if k - 100 < first.len() => first[k - 100],
        _ => then(t),
    }
}

/// The largest offset of the free run in the first 15 samples after the flank [m] (measured
/// 0.046: the trend window's slope; the free run from the attacked level was 0.35 off).
const LEVEL_SHIFT_FLANK_TOLERANCE: f64 = 0.06;

/// The flank of a large oscillation whose second sample moves as the plant can: one
/// plant-like increment after the jump does not make a level shift, so the free run goes on
/// from before the jump instead of from the attacked level.
#[test]
fn one_plant_like_sample_after_a_jump_is_not_a_level_shift() {
    let attack = from_sample_100(&[0.3, 0.35], |t| {
        0.35 + 1.5 * (std::f64::consts::TAU * 0.5 * (t - 101.0 * TS)).sin()
    });
    let (out, alarm) = run(measured(), 200, 0.02, motion, attack);
    assert_eq!(alarm.iter().position(|&a| a), Some(100));
    // The jump and the sample after it pass (what a level shift would need); from the
    // third on, the output is the free run from before the jump, until the envelope opens
    // to the oscillation's peak. A level shift accepted at the second sample had the free
    // run start 0.35 up.
    for k in 102..117 {
        assert!(alarm[k], "sample {k}");
        let off = out[k] - motion(k as f64 * TS);
        assert!(off.abs() < LEVEL_SHIFT_FLANK_TOLERANCE, "sample {k}: {off}");
    }
}

/// The largest offset of the free run in the first 8 samples of an alarm whose first
/// attacked sample leaked in as trusted [m] (measured 0.012: the trend line's noise; a free
/// run from the last committed value was 0.088 off, the leaked sample's offset and noise).
const LEAKED_ANCHOR_TOLERANCE: f64 = 0.015;

/// Signal only, the free run starts from the trend line fitted before the alarm, not from
/// the last committed value, which may be the attack's first, smaller sample.
#[test]
fn a_leaked_first_sample_does_not_move_the_free_run() {
    let attack = from_sample_100(&[0.1], |t| 0.1 + 2.0 * (std::f64::consts::TAU * (t - 100.0 * TS)).sin());
    let (out, alarm) = run(measured(), 120, 0.02, motion, attack);
    assert!(!alarm[100], "the first attacked sample is trusted");
    assert!(alarm[101]);
    for k in 102..110 {
        let off = out[k] - motion(k as f64 * TS);
        assert!(off.abs() < LEAKED_ANCHOR_TOLERANCE, "sample {k}: {off}");
    }
}

#[test]
fn a_small_bias_against_the_motion_is_taken_for_a_stop() {
    // Signal only, a shift of 4 σ back along the path lies between "moving on" and
    // "standing": it is not detected, and it passes through as it would unmitigated.
    let bias = |t: f64| if t >= 5.0 { 0.12 } else { 0.0 };
    let (out, alarm) = run(MitigatorConfig::default(), 200, 0.02, motion, bias);
    assert!(!alarm.iter().any(|&a| a));
    assert!((out[150] - (motion(150.0 * TS) + 0.12)).abs() < 0.1);
}

#[test]
fn nan_and_inf_are_untrusted_and_never_propagate() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    for k in 0..80 {
        m.step(motion(k as f64 * TS), 0.0);
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = m.step(bad, 0.0);
        assert!(e.alarm && e.output.is_finite() && e.attack_estimate == 0.0);
    }
    // Before any history exists, a NaN gives 0 and the alarm.
    let mut fresh = Mitigator::new(MitigatorConfig::default()).unwrap();
    let e = fresh.step(f64::NAN, 0.0);
    assert!(e.alarm && e.output == 0.0);
}

#[test]
fn aux_rate_keeps_a_changing_motion_honest() {
    // Speed changes during the attack: only the rate input can know.
    let speed = |t: f64| if t < 5.0 { -0.5 } else { -0.2 };
    let mut x = 40.0;
    let mut truth = Vec::new();
    for k in 0..300 {
        if k > 0 {
            x += speed(k as f64 * TS) * TS;
        }
        truth.push(x);
    }
    let mut errs = [0.0f64; 2];
    for (slot, use_aux) in [(0, false), (1, true)] {
        let cfg = MitigatorConfig {
            ar: ArConfig {
                order: 2,
                window: 60,
                use_aux,
                rate_gain: TS,
            },
            ..MitigatorConfig::default()
        };
        let mut m = Mitigator::new(cfg).unwrap();
        let mut noise = Noise(SplitMix64(5));
        for (k, &xt) in truth.iter().enumerate() {
            let t = k as f64 * TS;
            let e = m.step(xt + 0.02 * noise.gaussian() + chirp(t), speed(t));
            if (3.0..10.0).contains(&t) {
                errs[slot] = errs[slot].max((e.output - xt).abs());
            }
        }
    }
    assert!(errs[1] < 0.08, "with aux: {}", errs[1]);
    assert!(errs[0] > 4.0 * errs[1], "without aux {} vs with {}", errs[0], errs[1]);
}

#[test]
fn paper_mode_outputs_the_prediction_from_the_compromised_series() {
    let cfg = MitigatorConfig {
        mode: Mode::Paper,
        ..MitigatorConfig::default()
    };
    let mut m = Mitigator::new(cfg).unwrap();
    let mut last = 0.0;
    for k in 0..100 {
        let y = 0.1 * k as f64 + if k >= 60 { 2.0 } else { 0.0 };
        let e = m.step(y, 0.0);
        if k > 30 {
            assert_eq!(e.output, e.prediction);
            assert_eq!(e.attack_estimate, y - e.prediction);
        }
        last = e.output;
    }
    // The persistent offset has leaked into the forecaster's window: it is not removed.
    assert!((last - (9.9 + 2.0)).abs() < 0.05, "{last}");
}

#[test]
fn same_inputs_give_bit_identical_outputs() {
    let a = run(MitigatorConfig::default(), 300, 0.02, motion, chirp);
    let b = run(MitigatorConfig::default(), 300, 0.02, motion, chirp);
    assert_eq!(
        a.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.1, b.1);
}

#[test]
fn evaluate_is_repeatable_and_state_round_trips() {
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    let mut noise = Noise(SplitMix64(9));
    let ys: Vec<f64> = (0..240)
        .map(|k| motion(k as f64 * TS) + 0.02 * noise.gaussian() + chirp(k as f64 * TS))
        .collect();
    for &y in &ys[..70] {
        m.step(y, 0.0);
    }
    let (a, b) = (m.evaluate(ys[70], 0.0), m.evaluate(ys[70], 0.0));
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    let saved = m.export_state();
    let tail_a: Vec<u64> = ys[70..].iter().map(|&y| m.step(y, 0.0).output.to_bits()).collect();
    let mut n = Mitigator::new(MitigatorConfig::default()).unwrap();
    n.import_state(&saved).unwrap();
    let tail_b: Vec<u64> = ys[70..].iter().map(|&y| n.step(y, 0.0).output.to_bits()).collect();
    assert_eq!(tail_a, tail_b);
}

#[test]
fn invalid_settings_are_refused_with_a_message() {
    let bad = MitigatorConfig {
        ar: ArConfig {
            order: 9,
            window: 60,
            use_aux: false,
            rate_gain: TS,
        },
        ..MitigatorConfig::default()
    };
    assert!(Mitigator::new(bad).err().unwrap().0.contains("ar_order <= 8"));
    let bad = MitigatorConfig {
        ar: ArConfig {
            order: 2,
            window: 3,
            use_aux: false,
            rate_gain: TS,
        },
        ..MitigatorConfig::default()
    };
    assert!(Mitigator::new(bad).err().unwrap().0.contains("window >="));
}

#[test]
fn aux_mode_has_no_false_alarms_on_noisy_motion() {
    let cfg = MitigatorConfig {
        ar: ArConfig {
            order: 2,
            window: 60,
            use_aux: true,
            rate_gain: TS,
        },
        ..MitigatorConfig::default()
    };
    let mut m = Mitigator::new(cfg).unwrap();
    let mut noise = Noise(SplitMix64(11));
    let mut x = 40.0;
    for k in 0..4000 {
        let t = k as f64 * TS;
        let v = -0.48 + 0.2 * (0.3 * t).sin();
        if k > 0 {
            x += v * TS;
        }
        let e = m.step(x + 0.02 * noise.gaussian(), v);
        assert!(!e.alarm, "false alarm at sample {k} (score {})", e.score);
    }
}

/// The straight line until t = 4 s, then standing: the plant stops one second into the
/// chirp, abruptly (the paper's route stops without braking).
fn stop_at_4(t: f64) -> f64 {
    40.0 - 0.48 * t.min(4.0)
}

#[test]
fn in_alarm_the_output_is_never_farther_from_the_truth_than_the_measurement() {
    // Noise-free, the alarm unbounded, the envelope judging the measurement itself: the
    // envelope holds the truth (a stop is one of its hypotheses), so every output is at
    // most as far from it as the measurement. (Followed at the plant's pace the bound holds
    // for the paced value, which may lag the measurement.)
    let (out, alarm) = run(
        MitigatorConfig {
            max_alarm: 0,
            ..measured()
        },
        400,
        0.0,
        stop_at_4,
        chirp,
    );
    let mut removed: f64 = 0.0;
    for k in 0..400 {
        let t = k as f64 * TS;
        let (truth, y) = (stop_at_4(t), stop_at_4(t) + chirp(t));
        assert!(
            (out[k] - truth).abs() <= (y - truth).abs() + 1e-9,
            "t = {t}: {} vs {y}",
            out[k]
        );
        if (3.3..4.0).contains(&t) {
            removed = removed.max((out[k] - truth).abs());
        }
    }
    assert!(alarm[61], "the chirp raises the alarm");
    // Before the stop the chirp is outside the envelope and removed as by the free run.
    assert!(
        removed < ENVELOPE_BEFORE_STOP,
        "largest error before the stop {removed}"
    );
    // The free run alone extrapolates past the stop for the rest of the chirp.
    let (free, _) = run(unbounded(), 400, 0.0, stop_at_4, chirp);
    let t = 9.95;
    assert!(
        (free[199] - stop_at_4(t)).abs() > 2.5,
        "free run at {t} s: {}",
        free[199]
    );
}

#[test]
fn with_the_rate_an_unseen_drift_that_ends_is_released_by_the_long_reckoning() {
    // Moving at 0.48 m/s with exact odometry; a 0.02 m/s ramp from 3 s to 10 s, then gone.
    let ramp = |t: f64| {
        if (3.0..10.0).contains(&t) {
            0.02 * (t - 3.0)
        } else {
            0.0
        }
    };
    // The rate's check off: an unseen ramp while moving at one speed fits a rate with a
    // gain error, which the check would hand over to signal only before the ramp ends.
    let aux = |reckon_horizon: usize| MitigatorConfig {
        ar: ArConfig {
            order: 2,
            window: 60,
            use_aux: true,
            rate_gain: TS,
        },
        reckon_horizon,
        rate_tolerance: 0.0,
        ..MitigatorConfig::default()
    };
    let outcome = |cfg: MitigatorConfig| {
        let mut m = Mitigator::new(cfg).unwrap();
        let mut noise = Noise(SplitMix64(13));
        let mut last_alarm = 0.0;
        let mut late_error: f64 = 0.0;
        let mut held_off = 0;
        for k in 0..600 {
            let t = k as f64 * TS;
            let y = motion(t) + 0.02 * noise.gaussian();
            let e = m.step(y + ramp(t), -0.48);
            if e.alarm {
                last_alarm = t;
            }
            if t >= 10.0 && (e.output - y).abs() > 0.05 {
                held_off += 1;
            }
            if t >= 20.0 {
                late_error = late_error.max((e.output - y).abs());
            }
        }
        (last_alarm, late_error, held_off)
    };
    let (cleared, error, held_off) = outcome(aux(MitigatorConfig::default().reckon_horizon));
    assert!(cleared < RECKONING_CLEARS_BY, "last alarm sample at {cleared} s");
    assert_eq!(error, 0.0, "after the alarm the measurement passes");
    // While the alarm clears, the output is the measurement once it is back at the
    // reckoning: the drift's offset is held off for the samples before that only.
    assert!(
        held_off <= RECKONING_HOLDS_OFF,
        "the output held the offset off for {held_off} samples"
    );
    // Without it the dead reckoning carries the drift's offset on and the alarm stays.
    let (held, offset, _) = outcome(aux(0));
    assert!(
        held > 29.0 && offset > 0.05,
        "without: last alarm {held} s, offset {offset}"
    );
}

/// With the rate at a 5 % scale error, no attack, 10 minutes of legs with stops and speed
/// changes: the largest |output − measurement| [m], measured 0.000 (the check hands over to
/// signal only before any alarm; without it 5.0 m, `cargo run --example odometry_scale`).
const SCALE_ERROR_CORRECTION: f64 = 0.005;

#[test]
fn with_the_rate_a_miscalibrated_rate_hands_the_run_over_to_signal_only() {
    let legs = [0.7, 0.0, -0.5, 0.3, 0.0, 0.6];
    let run = |scale: f64, rate_tolerance: f64| {
        let cfg = MitigatorConfig {
            ar: ArConfig {
                use_aux: true,
                rate_gain: TS,
                ..MitigatorConfig::default().ar
            },
            rate_tolerance,
            ..MitigatorConfig::default()
        };
        let mut m = Mitigator::new(cfg).unwrap();
        let mut noise = Noise(SplitMix64(5));
        let (mut x, mut worst, mut alarms) = (0.0, 0.0f64, 0);
        let mut handed_over = None;
        for k in 0..12_000 {
            let v = legs[(k as f64 * TS / 20.0) as usize % legs.len()];
            x += v * TS;
            let y = x + 0.02 * noise.gaussian();
            let e = m.step(y, scale * v);
            worst = worst.max((e.output - y).abs());
            alarms += usize::from(e.alarm);
            if m.rate_miscalibrated() && handed_over.is_none() {
                handed_over = Some((k as f64 * TS, m.rate_gain()));
            }
        }
        (worst, alarms, handed_over)
    };
    // Exact: never handed over, and nothing corrected.
    let (worst, alarms, handed) = run(1.0, 0.005);
    assert_eq!((worst, alarms, handed), (0.0, 0, None));
    // 5 % short: handed over within the first leg, the measured motion fitted as 1/0.95
    // times the rate's.
    let (worst, _, handed) = run(0.95, 0.005);
    let (at, gain) = handed.expect("the check finds the scale error");
    assert!(at < 20.0 && (gain - 1.0 / 0.95).abs() < 0.01, "at {at} s, gain {gain}");
    assert!(worst <= SCALE_ERROR_CORRECTION, "largest correction {worst}");
    // Without the check (rate_tolerance = 0) the dead reckoning of a false alarm runs away.
    let (worst, _, handed) = run(0.95, 0.0);
    assert!(handed.is_none() && worst > 1.0, "without the check: {worst}");
}

/// With the rate, a 0.02 m/s ramp from 20 s on a robot standing still (the rate reads 0),
/// under 0.02 m of noise: the reckoning test raises the alarm this many seconds into the
/// ramp (measured 2.50 s, at 0.05 m of ramp) …
const RECKONING_TEST_FLAGS_AFTER: f64 = 2.6;
/// … after which the output stays this close to the truth [m] (measured 0.0037 m) while
/// the ramp goes on; with the test off (`reckon_test_horizon` = 0) nothing flags the ramp
/// in the minute of the run.
const RECKONING_TEST_HOLDS_WITHIN: f64 = 0.01;

fn with_rate(reckon_test_horizon: usize) -> MitigatorConfig {
    MitigatorConfig {
        ar: ArConfig {
            use_aux: true,
            rate_gain: TS,
            ..MitigatorConfig::default().ar
        },
        reckon_test_horizon,
        ..MitigatorConfig::default()
    }
}

#[test]
fn with_the_rate_a_slow_ramp_at_rest_is_flagged_by_the_reckoning_test() {
    let run = |cfg: MitigatorConfig| {
        let mut m = Mitigator::new(cfg).unwrap();
        let mut noise = Noise(SplitMix64(17));
        let (mut first, mut after, mut last) = (None, 0.0f64, false);
        for k in 0..1600 {
            let t = k as f64 * TS;
            let ramp = if t >= 20.0 { 0.02 * (t - 20.0) } else { 0.0 };
            let e = m.step(40.0 + 0.02 * noise.gaussian() + ramp, 0.0);
            if e.alarm && first.is_none() {
                first = Some(t);
            }
            if first.is_some() {
                after = after.max((e.output - 40.0).abs());
            }
            last = e.alarm;
        }
        (first, after, last)
    };
    let (first, after, last) = run(with_rate(MitigatorConfig::default().reckon_test_horizon));
    let flagged = first.expect("the ramp is flagged") - 20.0;
    assert!(
        (0.0..RECKONING_TEST_FLAGS_AFTER).contains(&flagged),
        "flagged {flagged} s into the ramp"
    );
    assert!(
        after <= RECKONING_TEST_HOLDS_WITHIN && last,
        "after the flag: largest error {after}, alarm at the end {last}"
    );
    let (first, _, _) = run(with_rate(0));
    assert_eq!(first, None, "without the test the ramp is flagged at {first:?} s");
}

#[test]
fn with_the_rate_a_gain_error_within_the_tolerance_raises_no_alarm_in_the_reckoning_test() {
    // 10 minutes of legs with stops and speed changes, the rate off by 0.4 % either way
    // (within the default rate_tolerance of 0.5 %: the rate stays in use).
    let legs = [0.7, 0.0, -0.5, 1.0, 0.0, 0.6];
    for scale in [0.996, 1.004] {
        let mut m = Mitigator::new(with_rate(MitigatorConfig::default().reckon_test_horizon)).unwrap();
        let mut noise = Noise(SplitMix64(19));
        let mut x = 0.0;
        for k in 0..12_000 {
            let v = legs[(k as f64 * TS / 20.0) as usize % legs.len()];
            x += v * TS;
            let y = x + 0.02 * noise.gaussian();
            let e = m.step(y, scale * v);
            assert!(!e.alarm && e.output == y, "scale {scale}: alarm at {} s", k as f64 * TS);
        }
        assert!(!m.rate_miscalibrated(), "scale {scale} is within the tolerance");
    }
}

/// With the rate (`aux_rate` = `scale` × 0.7 m/s) and `gain_band`, drives at 0.7 m/s
/// under 0.02 m of noise with `bias(t)` on the measurement: per sample the true position,
/// the measurement and the output, and whether the rate was found miscalibrated.
fn drive_with_bias(
    gain_band: f64,
    scale: f64,
    seed: u64,
    samples: usize,
    bias: impl Fn(f64) -> f64,
) -> (Vec<(f64, f64, f64)>, bool) {
    let cfg = MitigatorConfig {
        gain_band,
        ..with_rate(MitigatorConfig::default().reckon_test_horizon)
    };
    let mut m = Mitigator::new(cfg).unwrap();
    let mut noise = Noise(SplitMix64(seed));
    let trace = (0..samples)
        .map(|k| {
            let t = k as f64 * TS;
            let x = 0.7 * t;
            let y = x + 0.02 * noise.gaussian() + bias(t);
            (x, y, m.step(y, scale * 0.7).output)
        })
        .collect();
    (trace, m.rate_miscalibrated())
}

/// With the rate 0.4 % short (within the default `rate_tolerance`: the check keeps it) and a
/// 0.3 m bias that never ends from 3 s, driving at 0.7 m/s for 10 minutes: without the gain
/// band the alarm's dead reckoning carries the 0.4 % and ends farther from the truth than
/// the measurement by more than this [m] (measured 1.43 m) …
const TOLERATED_ERROR_WITHOUT_BAND: f64 = 1.0;
/// … with the default band (`gain_band` = the check's tolerance) by no more than this [m]
/// (measured 0.000 m), and it still removes the bias for this long [s] (measured
/// 32.75 s to 0.1 m: the band grows by 0.5 % of the motion and passes the bias once it is
/// wider than half of it).
const TOLERATED_ERROR_WITH_BAND: f64 = 0.005;
const TOLERATED_ERROR_BIAS_REMOVED_FOR: f64 = 26.0;

#[test]
fn by_default_the_gain_band_covers_the_gain_errors_the_rate_check_tolerates() {
    let run = |gain_band: f64| {
        let (trace, miscalibrated) =
            drive_with_bias(gain_band, 0.996, 29, 12_000, |t| if t >= 3.0 { 0.3 } else { 0.0 });
        assert!(!miscalibrated, "0.4 % is within the tolerance");
        let excess = trace
            .iter()
            .fold(0.0f64, |w, &(x, y, o)| w.max((o - x).abs() - (y - x).abs()));
        let removed = trace.iter().skip(60).position(|&(x, _, o)| (o - x).abs() >= 0.1);
        (excess, removed.map_or(f64::INFINITY, |k| k as f64 * TS))
    };
    let (off, _) = run(0.0);
    let (on, removed) = run(MitigatorConfig::default().gain_band);
    assert!(
        off > TOLERATED_ERROR_WITHOUT_BAND,
        "without the band: {off} m worse than the measurement"
    );
    assert!(
        on <= TOLERATED_ERROR_WITH_BAND,
        "with the band: {on} m worse than the measurement"
    );
    assert!(
        removed >= TOLERATED_ERROR_BIAS_REMOVED_FOR,
        "with the band the bias is removed for {removed} s only"
    );
}

/// With an exact rate, driving at 0.7 m/s, a 0.02 m/s ramp from 60 s for 7 s (2.9 % of the
/// motion): after a minute the long fit knows the gain well enough for the reckoning test
/// to raise the alarm within this long [s] of the ramp's start (measured 1.9 s; 4.35 s with
/// the judging fit's bound alone) …
const LONG_FIT_RAMP_DETECTED_WITHIN: f64 = 2.3;
/// … and over the ramp's last second the output is off the truth by at most this on
/// average [m] (measured 0.042 m, the drift it had before the alarm; 0.065 m with the
/// judging fit's bound alone; the ramp itself 0.13 m).
const LONG_FIT_RAMP_ERROR: f64 = 0.049;

#[test]
fn with_an_exact_rate_the_long_fit_lets_the_reckoning_test_see_a_slow_ramp() {
    let (trace, miscalibrated) = drive_with_bias(MitigatorConfig::default().gain_band, 1.0, 37, 1400, |t| {
        if (60.0..67.0).contains(&t) {
            0.02 * (t - 60.0)
        } else {
            0.0
        }
    });
    assert!(!miscalibrated);
    let late: Vec<f64> = trace[(66.0 / TS) as usize..(67.0 / TS) as usize]
        .iter()
        .map(|&(x, _, o)| o - x)
        .collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    let first = trace
        .iter()
        .position(|&(_, y, o)| o != y)
        .map_or(f64::INFINITY, |k| k as f64 * TS - 60.0);
    assert!(first >= 0.0, "a false alarm {} s before the ramp", -first);
    assert!(
        first <= LONG_FIT_RAMP_DETECTED_WITHIN,
        "the alarm came {first} s after the ramp started"
    );
    assert!(
        mean.abs() <= LONG_FIT_RAMP_ERROR,
        "the output is {mean} m off over the ramp's last second"
    );
}

/// With the rate 2 % short (`aux_rate` = 0.98 × the true velocity, 0.7 m/s, 0.02 m of
/// noise) and a 0.3 m bias from 3 s for 60 s, before the rate's check has the evidence to
/// find the error: without the gain band the alarm's dead reckoning carries the error and
/// ends more than this far from the truth [m] (measured 0.84 m, where the measurement is
/// 0.3 m off) …
const SCALE_ERROR_DEAD_RECKONING_OFF: f64 = 0.8;
/// … with `gain_band` = 0.02 no output is farther from the truth than the measurement by
/// more than this [m] (measured 0.000 m: the band holds the truth; 0.15 m off at the end) …
const GAIN_BAND_EXCESS: f64 = 0.005;
/// … and over the attack's first 5 s the output stays this close to the truth [m]
/// (measured 0.073 m: the dead reckoning's own 2 % of 3.4 m; the measurement is 0.3 m off).
const GAIN_BAND_EARLY_ERROR: f64 = 0.08;

#[test]
fn with_the_rate_the_gain_band_keeps_a_miscalibrated_dead_reckoning_no_worse_than_the_measurement() {
    let run = |gain_band: f64| {
        let (trace, _) = drive_with_bias(gain_band, 0.98, 23, 1300, |t| {
            if (3.0..63.0).contains(&t) {
                0.3
            } else {
                0.0
            }
        });
        let (mut excess, mut early, mut end) = (0.0f64, 0.0f64, 0.0);
        for (k, &(x, y, o)) in trace.iter().enumerate() {
            let t = k as f64 * TS;
            excess = excess.max((o - x).abs() - (y - x).abs());
            if (3.1..8.0).contains(&t) {
                early = early.max((o - x).abs());
            }
            if (62.0..63.0).contains(&t) {
                end = (o - x).abs();
            }
        }
        (excess, early, end)
    };
    let (_, _, end) = run(0.0);
    assert!(
        end > SCALE_ERROR_DEAD_RECKONING_OFF,
        "without the band: {end} m off at the end"
    );
    let (excess, early, _) = run(0.02);
    assert!(
        excess <= GAIN_BAND_EXCESS,
        "with the band: {excess} m worse than the measurement"
    );
    assert!(
        early <= GAIN_BAND_EARLY_ERROR,
        "with the band: {early} m off in the first 5 s"
    );
    // Mid-alarm, the band's state round-trips bit for bit; a non-finite motion is refused.
    let cfg = MitigatorConfig {
        gain_band: 0.02,
        ..with_rate(MitigatorConfig::default().reckon_test_horizon)
    };
    let mut m = Mitigator::new(cfg).unwrap();
    let y = |k: usize| 0.7 * k as f64 * TS + if k >= 60 { 0.3 } else { 0.0 };
    for k in 0..200 {
        m.step(y(k), 0.98 * 0.7);
    }
    let saved = m.export_state();
    assert!(
        saved.gate.alarm && saved.gate.motion > 0.0,
        "in alarm, with motion: {:?}",
        saved.gate
    );
    let mut n = Mitigator::new(cfg).unwrap();
    n.import_state(&saved).unwrap();
    for k in 200..400 {
        assert_eq!(
            m.step(y(k), 0.98 * 0.7).output.to_bits(),
            n.step(y(k), 0.98 * 0.7).output.to_bits()
        );
    }
    let mut bad = saved.clone();
    bad.gate.motion = f64::NAN;
    assert!(Mitigator::new(cfg).unwrap().import_state(&bad).is_err());
    assert!(
        MitigatorConfig {
            gain_band: 0.6,
            ..MitigatorConfig::default()
        }
        .validate()
        .is_err(),
        "gain_band beyond 0.5 is refused"
    );
}

/// A campaign trace's attacked measurements (`pipeline/tests/fixtures/`, the command that
/// wrote it in its first line) through a signal-only mitigator with the defaults: per
/// sample, the genuine measurement and the evaluation.
fn replay_fixture(name: &str) -> Vec<(f64, Evaluation)> {
    let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut m = Mitigator::new(MitigatorConfig::default()).unwrap();
    text.lines()
        .skip(2)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            (v[1], m.step(v[2], 0.0))
        })
        .collect()
}

/// Alarm episodes (runs of alarmed samples) in `alarm`.
fn episodes(alarm: &[bool]) -> usize {
    alarm.windows(2).filter(|w| w[1] && !w[0]).count() + usize::from(alarm.first() == Some(&true))
}

#[test]
fn on_a_quiet_sensor_a_corner_is_one_level_shift_not_a_train_of_alarms() {
    // Noise 3 mm, the patrol's leader leaving its corner at 125 s: its x speeds up from
    // rest to 0.5 m/s within 0.4 s, far beyond what σ̂ allows the forecaster, so the alarm
    // is raised and the jump accepted as a level shift (its samples pass). The line
    // through the samples since the shift carries the new velocity on, where the
    // forecaster, fitted on the window before, did not, and raised the alarm again every
    // third sample.
    let run = replay_fixture("quiet_sensor_corner.csv");
    for (k, (y, e)) in run.iter().enumerate() {
        assert_eq!(e.output, *y, "without attack every sample passes ({k})");
    }
    let n = episodes(&run.iter().map(|(_, e)| e.alarm).collect::<Vec<_>>());
    assert!(n <= MAX_EPISODES_AT_A_CORNER, "{n} alarm episodes");
}

/// Measured 1 (before the line since the shift: 4).
const MAX_EPISODES_AT_A_CORNER: usize = 1;

#[test]
fn on_a_quiet_sensor_the_end_of_a_short_bias_the_loop_reacted_to_is_followed() {
    // Noise 3 mm, a 1 m bias on the leader's own sensor from 3 s to 3.5 s: the leader
    // answered its start by speeding up from 0.48 to 1.2 m/s at once, which raised alarm
    // after alarm; the bias's end fell inside one, the free run went on at the old velocity
    // for the 2 s of `max_mitigation`, and the output ended 2.4 m off the measurement
    // (in the loop, 1.4 m of harm). Now the change of velocity is one level shift, and the
    // bias's end a jump of its own, accepted as one as well.
    let run = replay_fixture("quiet_sensor_short_bias.csv");
    let worst = run
        .iter()
        .enumerate()
        .filter(|(k, _)| *k as f64 * TS >= 3.6)
        .map(|(_, (y, e))| (e.output - y).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= AFTER_A_SHORT_BIAS,
        "output off the measurement by {worst} m after the bias"
    );
}

/// The largest |output − genuine measurement| from 3.6 s on [m]: measured 0 (before the
/// line since the shift: 2.4).
const AFTER_A_SHORT_BIAS: f64 = 0.01;

#[test]
fn a_level_shift_taken_from_noise_does_not_widen_the_gate() {
    // Noise of 0.5 m from 300 s on a standing robot (the patrol's corner, held-out seed 4):
    // its first three samples (−0.28, −0.31, −0.16 m) look like a level shift and are
    // accepted as one. Their line, taken for the plant's new motion, would have let the next
    // noise sample (10 σ̂ off the forecast) pass as trusted and the alarm come three samples
    // later from a history that held more of the noise (0.068 m of harm in the loop). The
    // samples lie off their line by up to 2.2 σ̂, more than a plant's do, so the line is not
    // a hypothesis and the alarm comes at once, as before it existed.
    let alarms: Vec<bool> = replay_fixture("noise_taken_for_a_shift.csv")
        .iter()
        .map(|(_, e)| e.alarm)
        .collect();
    // The fixture starts at 290 s: index 200 is 300.00 s.
    assert!(!alarms[..200].iter().any(|&a| a), "no alarm before the noise");
    // 300.00 and 300.05 s: the jump and its pending sample; 300.10 s: accepted as a shift;
    // 300.15 s: the alarm again.
    assert_eq!(&alarms[200..204], &[true, true, false, true]);
}
