//! Whatever a measurement or a rate carries (NaN, ±inf, ±1e308, subnormals, glitches that
//! alternate with good samples), every number the mitigator returns is finite, in both
//! modes, signal only and with the rate.

use fdi_pipeline::estimator::{Mitigator, MitigatorConfig, Mode, MAX_ABS_INPUT, MAX_ABS_SCORE};

const HOSTILE: [f64; 10] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -1e308,
    f64::MAX,
    1e-308,
    5e-324,
    1e16,
    -1e15,
];

/// A moving signal with hostile values in it: alone, in bursts, alternating with good ones.
fn hostile_stream(n: usize, seed: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let good = 10.0 + 2.0 * (0.05 * k as f64).sin() + 0.01 * k as f64;
            let pick = (k * 7 + seed * 13) % 23;
            if k > 60 && (pick < 4 || (k / 40) % 3 == seed % 3 && k % 2 == 0) {
                HOSTILE[(k + seed) % HOSTILE.len()]
            } else {
                good
            }
        })
        .collect()
}

fn config(mode: Mode, use_aux: bool) -> MitigatorConfig {
    let mut c = MitigatorConfig::default();
    c.mode = mode;
    c.ar.use_aux = use_aux;
    c.ar.rate_gain = 0.05;
    c.max_alarm = 40;
    c
}

#[test]
fn every_output_is_finite_for_every_input() {
    for mode in [Mode::Gated, Mode::Paper] {
        for use_aux in [false, true] {
            for seed in 0..4 {
                let mut m = Mitigator::new(config(mode, use_aux)).unwrap();
                let ys = hostile_stream(3000, seed);
                let us = hostile_stream(3000, seed + 1);
                for (k, (&y, &u)) in ys.iter().zip(&us).enumerate() {
                    let e = m.step(y, u * 0.01);
                    let what = format!("{mode:?}, aux {use_aux}, seed {seed}, sample {k}: y {y}, u {u}");
                    assert!(e.output.is_finite(), "output {} ({what})", e.output);
                    assert!(e.attack_estimate.is_finite(), "estimate {} ({what})", e.attack_estimate);
                    assert!(e.prediction.is_finite(), "prediction {} ({what})", e.prediction);
                    assert!(e.score.abs() <= MAX_ABS_SCORE, "score {} ({what})", e.score);
                }
            }
        }
    }
}

#[test]
fn an_absurd_measurement_is_a_lost_sample_and_an_absurd_rate_is_held() {
    let mut m = Mitigator::new(config(Mode::Gated, true)).unwrap();
    for k in 0..200 {
        m.step(0.05 * k as f64, 1.0);
    }
    // The last committed rate stands in for an untrusted one.
    for bad in [f64::NAN, f64::INFINITY, 2.0 * MAX_ABS_INPUT] {
        assert_eq!(m.rate(bad), 1.0, "rate {bad}");
    }
    assert_eq!(m.rate(-3.0), -3.0);
    // A measurement beyond the bound is treated exactly as a NaN one.
    let mut lost = Mitigator::new(config(Mode::Gated, true)).unwrap();
    for k in 0..200 {
        lost.step(0.05 * k as f64, 1.0);
    }
    let (a, b) = (m.step(1e300, 1.0), lost.step(f64::NAN, 1.0));
    assert_eq!(a.output.to_bits(), b.output.to_bits());
    assert_eq!(a.alarm, b.alarm);
    assert_eq!(a.attack_estimate, 0.0);
}
