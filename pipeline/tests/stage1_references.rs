//! Stage I against external references (fixtures written by
//! `pipeline/tools/stage1_fixtures.py`): ssqueezepy's Morse CWT, ordpy's
//! permutation entropy, and a numpy IPE written from the paper's equations.

mod stage1_common;
use stage1_common::*;

use fdi_pipeline::stage1::cwt::{Cwt, MorseWavelet, ScaleRule};
use fdi_pipeline::stage1::entropy::oipe::LevelSelector;
use fdi_pipeline::stage1::{improved_permutation_entropy, permutation_entropy};
use rustfft::num_complex::Complex64;

fn check_cwt(name: &str, rule: ScaleRule) {
    let f = fixture(name);
    let x = floats(&f["x"]);
    let scales = floats(&f["scales"]);
    // The Rust scale rule against scipy's independent computation of the same rule.
    let ours = rule.scales(&MorseWavelet::default(), x.len());
    assert_eq!(ours.len(), scales.len(), "{name}: scale count");
    assert!(
        max_rel_diff(&ours, &scales) < VERY_APPROXIMATE,
        "{name}: scales differ by {}",
        max_rel_diff(&ours, &scales)
    );
    // The transform on exactly the fixture's scales.
    let mut cwt = Cwt::new(
        MorseWavelet::new(3.0, 20.0),
        x.len(),
        &ScaleRule::Explicit(scales.clone()),
    );
    let mut w = vec![Complex64::default(); scales.len() * x.len()];
    cwt.transform(&x, &mut w);
    let re: Vec<f64> = w.iter().map(|c| c.re).collect();
    let im: Vec<f64> = w.iter().map(|c| c.im).collect();
    let (dr, di) = (
        max_rel_diff(&re, &floats(&f["re"])),
        max_rel_diff(&im, &floats(&f["im"])),
    );
    eprintln!("{name}: max relative difference re {dr:.2e}, im {di:.2e}");
    assert!(dr < CLOSE && di < CLOSE, "{name}: re {dr:e}, im {di:e}");
}

#[test]
fn cwt_matches_ssqueezepy_matlab_scales_noise() {
    check_cwt("cwt_matlab10_noise.json", ScaleRule::matlab(10));
}

#[test]
fn cwt_matches_ssqueezepy_matlab_scales_tones() {
    check_cwt("cwt_matlab10_tones.json", ScaleRule::matlab(10));
}

#[test]
fn cwt_matches_ssqueezepy_paper_92_scales() {
    check_cwt("cwt_log92_noise.json", ScaleRule::log_uniform(92));
}

#[test]
fn permutation_entropy_matches_ordpy() {
    let f = fixture("pe.json");
    let cases = f["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 18);
    for c in cases {
        let x = floats(&c["x"]);
        let (d, tau) = (
            c["dim"].as_u64().unwrap() as usize,
            c["delay"].as_u64().unwrap() as usize,
        );
        let got = permutation_entropy(&x, d, tau);
        let want = c["value"].as_f64().unwrap();
        assert!(
            (got - want).abs() < CLOSE,
            "n={} D={d} τ={tau}: {got} vs {want}",
            x.len()
        );
    }
}

#[test]
fn improved_permutation_entropy_matches_numpy_reference() {
    let f = fixture("ipe.json");
    let cases = f["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 64);
    for c in cases {
        let x = floats(&c["x"]);
        let d = c["dim"].as_u64().unwrap() as usize;
        let tau = c["delay"].as_u64().unwrap() as usize;
        let h = c["levels"].as_u64().unwrap() as usize;
        let got = improved_permutation_entropy(&x, d, tau, h);
        let want = c["value"].as_f64().unwrap();
        assert!(
            (got - want).abs() < CLOSE,
            "{} D={d} τ={tau} H={h}: {got} vs {want}",
            c["name"]
        );
    }
}

#[test]
fn kfold_error_and_choice_of_h_match_numpy_reference() {
    let f = fixture("ipe.json");
    for c in f["cv"].as_array().unwrap() {
        let x = floats(&c["x"]);
        let want = floats(&c["errors"]);
        let folds = c["folds"].as_u64().unwrap() as usize;
        let mut sel = LevelSelector::new(4, 1, x.len());
        for (i, w) in want.iter().enumerate() {
            let got = sel.cv_error(&x, 2 + i, folds);
            assert!((got - w).abs() < CLOSE, "{} H={}: {got} vs {w}", c["name"], 2 + i);
        }
        let (h, _) = sel.select(&x, 2, 32, folds);
        assert_eq!(h as u64, c["h_star"].as_u64().unwrap(), "{}", c["name"]);
    }
}
