//! The online mitigator on synthetic signals: no drift without attack, detection, leak
//! replacement, re-synchronisation, NaN handling, determinism and state round trips.

use fdi_pipeline::estimator::{ArConfig, Mitigator, MitigatorConfig, Mode};

/// A small seeded generator for test noise (SplitMix64 + Box–Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 + 1e-300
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
    let mut noise = Noise(7);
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
    let mut noise = Noise(1);
    for k in 0..4000 {
        let t = k as f64 * TS;
        let y = motion(t) + 0.3 * (0.4 * t).sin() + 0.02 * noise.gaussian();
        let e = m.step(y, 0.0);
        assert!(!e.alarm, "false alarm at sample {k}");
        assert_eq!(e.output, y);
    }
}

#[test]
fn chirp_is_removed_and_the_alarm_clears_after_it() {
    let (out, alarm) = run(MitigatorConfig::default(), 300, 0.02, motion, chirp);
    for k in 0..300 {
        let t = k as f64 * TS;
        if chirp(t).abs() > 0.3 {
            assert!(alarm[k], "attack sample {k} not flagged");
        }
        if (3.0..10.0).contains(&t) {
            assert!((out[k] - motion(t)).abs() < 0.1, "t = {t}: {} vs {}", out[k], motion(t));
        }
    }
    let cleared = (200..300).find(|&k| !alarm[k]).expect("alarm clears");
    assert!(cleared as f64 * TS < 11.5, "cleared at {}", cleared as f64 * TS);
    assert!(alarm[cleared..].iter().all(|a| !a));
}

#[test]
fn noise_free_signal_resynchronises() {
    let (out, alarm) = run(MitigatorConfig::default(), 300, 0.0, |t| 0.3 * t, chirp);
    let cleared = (200..300).find(|&k| !alarm[k]).expect("alarm clears");
    assert!(cleared as f64 * TS < 11.0, "cleared at {}", cleared as f64 * TS);
    assert!((out[150] - 0.3 * 150.0 * TS).abs() < 1e-6);
}

#[test]
fn bias_is_detected_within_two_samples_and_leaked_samples_are_replaced() {
    // A small bias (4 σ of the increments) leaks for a few samples before the CUSUM fires.
    let bias = |t: f64| if t >= 5.0 { 0.12 } else { 0.0 };
    let (out, alarm) = run(MitigatorConfig::default(), 200, 0.02, motion, bias);
    // 100 samples of bias: within the drift horizon the bias is not taken for drift.
    let first = alarm.iter().position(|&a| a).unwrap();
    assert!((100..=102).contains(&first), "alarm at sample {first}");
    // Once raised, the output follows the motion, not the biased measurement.
    for k in first + 1..200 {
        let t = k as f64 * TS;
        assert!(
            (out[k] - motion(t)).abs() < 0.08,
            "sample {k}: {} vs {}",
            out[k],
            motion(t)
        );
    }
    // A persistent bias is not mistaken for the end of the attack.
    assert!(alarm[first..].iter().all(|&a| a));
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
        let mut noise = Noise(5);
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
    let mut noise = Noise(9);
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
    let mut noise = Noise(11);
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
