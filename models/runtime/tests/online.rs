//! The learned stack as the mitigator's forecaster, on the committed models: Stage I
//! classifies on its frame grid only, eq 3.13 picks the assigned model or the fallback
//! mean, and the choice survives a state round trip.

mod common;

use std::sync::Arc;

use common::{models_dir, trusted, window_of};
use fdi_models::online::{model_number, FALLBACK_MEAN};
use fdi_models::{ModelStack, StackForecaster};
use fdi_pipeline::estimator::{History, WindowForecaster};
use fdi_tools::benchmark_data::{generate, BenchmarkConfig, BenchmarkVariant};

fn stack() -> Arc<ModelStack> {
    Arc::new(ModelStack::load(&models_dir()).unwrap())
}

fn history(values: impl Iterator<Item = f64>) -> History {
    let mut h = History::with_capacity(200);
    for z in values {
        h.push(trusted(z));
    }
    h
}

/// A sum of two tones sampled at the benchmark's 10 ms (generating class 1).
fn tones(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(|k| {
        let t = k as f64 * 0.01;
        3.0 * (std::f64::consts::TAU * 1.1 * t).sin() + 2.0 * (std::f64::consts::TAU * 0.6 * t + 0.4).sin()
    })
}

/// Seeded uniform white noise in [-5, 5] (generating class 3).
fn noise(n: usize) -> impl Iterator<Item = f64> {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    (0..n).map(move |_| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0
    })
}

#[test]
fn before_any_classification_the_fallback_mean_predicts() {
    let stack = stack();
    let mut f = StackForecaster::new(Arc::clone(&stack)).unwrap();
    assert_eq!(f.choice().level, 0);
    assert_eq!(f.choice().model, FALLBACK_MEAN);
    let w: Vec<f64> = tones(60).collect();
    let fallback = &stack.config.selection.fallback;
    let mean = fallback
        .iter()
        .map(|name| {
            let (_, model) = stack.forecasters.iter().find(|(n, _)| n == name).unwrap();
            model.predict(&w).unwrap()
        })
        .sum::<f64>()
        / fallback.len() as f64;
    assert_eq!(f.predict(&w), mean);
}

#[test]
fn stage1_classifies_on_its_grid_and_eq_3_13_selects() {
    let stack = stack();
    let mut f = StackForecaster::new(Arc::clone(&stack)).unwrap();
    let span = f.history_needed();
    assert_eq!(span, 102, "M + (c' - 1)(M - L) with the paper's M = 60, L = 54, c' = 8");

    // Too few samples: nothing classified.
    f.observe(&history(tones(span - 6)), (span - 6) as u64);
    assert_eq!(f.choice().level, 0);

    let h = history(tones(span));
    f.observe(&h, span as u64);
    let c = f.choice();
    assert_eq!(c.level, 1, "a sum of tones is class 1, got {c:?}");
    let assigned = &stack.config.assignment.per_level[0].model;
    let tau = stack.config.selection.tau_c[0];
    assert!(c.confidence >= tau, "{c:?} below tau_c {tau}");
    assert_eq!(c.model, model_number(assigned).unwrap());
    let w = window_of(&h, 60);
    let (_, model) = stack.forecasters.iter().find(|(n, _)| n == assigned).unwrap();
    assert_eq!(f.predict(&w), model.predict(&w).unwrap());

    // White noise arrives: off the frame grid nothing changes, on it the level follows.
    let h = history(tones(span).chain(noise(span)));
    f.observe(&h, 2 * span as u64 - 1);
    assert_eq!(f.choice(), c);
    f.observe(&h, 2 * span as u64);
    assert_eq!(f.choice().level, 3, "white noise is class 3, got {:?}", f.choice());
}

#[test]
fn the_choice_round_trips_and_bad_states_are_refused() {
    let mut f = StackForecaster::new(stack()).unwrap();
    let h = history(noise(102));
    f.observe(&h, 102);
    let state = f.export_state();
    assert_eq!(state.len(), 2);
    let mut g = StackForecaster::new(stack()).unwrap();
    g.import_state(&state).unwrap();
    assert_eq!(g.choice(), f.choice());
    g.import_state(&[]).unwrap();
    assert_eq!(g.choice().level, 0);
    for bad in [&[0.0, 0.5][..], &[4.0, 0.5], &[1.5, 0.5], &[1.0, 1.5], &[1.0]] {
        assert!(g.import_state(bad).is_err(), "{bad:?} accepted");
    }
}

/// The online stack of `dir`, fed the switching test series of `variant` sample by sample,
/// reproduces the stacked RMSE that `python -m models.train select` reported from
/// PyTorch's predictions (`dir/results.json`): the FMU runs the selection the report
/// describes.
fn reproduces_the_reported_stacked_rmse(dir: &std::path::Path, variant: BenchmarkVariant) {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    let results: serde_json::Value = serde_json::from_str(&text).unwrap();
    let reported = &results["selection"]["evaluation"]["test"];
    let stack = Arc::new(ModelStack::load(dir).unwrap());
    let selection: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("selection.json")).unwrap()).unwrap();
    assert_eq!(
        selection["data"]["seed"].as_u64(),
        Some(BenchmarkConfig::default().seed),
        "the models were trained on the generator's default seed"
    );
    assert_eq!(
        selection["data"]["variant"].as_str().unwrap_or("segments"),
        variant.name()
    );
    let series = generate(&BenchmarkConfig {
        variant,
        ..BenchmarkConfig::default()
    })
    .test
    .samples;
    let mut f = StackForecaster::new(Arc::clone(&stack)).unwrap();
    let k = f.window();
    let mut h = History::with_capacity(f.history_needed());
    let (mut sum, mut n, mut first) = (0.0, 0usize, None);
    for (t, &y) in series.iter().enumerate() {
        if t >= k && f.choice().level > 0 {
            let e = f.predict(&window_of(&h, k)) - y;
            sum += e * e;
            n += 1;
            first.get_or_insert(t);
        }
        h.push(trusted(y));
        f.observe(&h, t as u64 + 1);
    }
    assert_eq!(first, reported["first_target"].as_u64().map(|t| t as usize));
    assert_eq!(n as u64, reported["windows"].as_u64().unwrap());
    let rmse = (sum / n as f64).sqrt();
    let expected = reported["stacked_rmse"].as_f64().unwrap();
    // tract and PyTorch differ by ~1e-6 of a window's spread per prediction (parity test);
    // over 1399 predictions the RMSEs agree to about 2e-9.
    assert!(
        (rmse - expected).abs() <= 1e-6 * expected,
        "{}: online stack RMSE {rmse}, reported {expected}",
        dir.display()
    );
    eprintln!(
        "{}: online stack RMSE {rmse:.9}, reported {expected:.9}, relative difference {:.1e}",
        dir.display(),
        (rmse - expected).abs() / expected
    );
}

#[test]
fn the_online_stack_reproduces_the_reported_stacked_rmse() {
    reproduces_the_reported_stacked_rmse(&models_dir(), BenchmarkVariant::Segments);
}

#[test]
fn the_faithful_online_stack_reproduces_its_reported_stacked_rmse() {
    reproduces_the_reported_stacked_rmse(&models_dir().join("faithful"), BenchmarkVariant::Faithful);
}

#[test]
fn streamed_stage1_equals_reimaging() {
    // One forecaster observes every sample of tones turning into noise, as in the loop:
    // between classifications the history moves on by one hop and Stage I streams one
    // frame, and before the first image each frame is pushed as it completes. At each
    // classification a fresh forecaster re-images the whole span of the same history; the
    // two agree bit for bit. A rewritten sample (as when an alarm's samples are
    // accepted back) makes the streaming one re-image too.
    let stack = stack();
    let mut streamed = StackForecaster::new(Arc::clone(&stack)).unwrap();
    let (span, n) = (streamed.history_needed(), 600);
    let series: Vec<f64> = tones(n / 2).chain(noise(n / 2)).collect();
    let mut h = History::with_capacity(200);
    let (mut classifications, mut levels) = (0, std::collections::BTreeSet::new());
    for (k, &z) in series.iter().enumerate() {
        h.push(trusted(z));
        if k == 400 {
            h.get_mut(30).z += 0.5;
        }
        let samples = k as u64 + 1;
        let before = streamed.choice();
        streamed.observe(&h, samples);
        let mut fresh = StackForecaster::new(Arc::clone(&stack)).unwrap();
        fresh.observe(&h, samples);
        if fresh.choice().level > 0 {
            classifications += 1;
            levels.insert(fresh.choice().level);
            let (a, b) = (streamed.choice(), fresh.choice());
            assert_eq!(
                (a.level, a.confidence.to_bits()),
                (b.level, b.confidence.to_bits()),
                "sample {samples}"
            );
        } else {
            assert_eq!(
                streamed.choice(),
                before,
                "off the grid nothing changes (sample {samples})"
            );
        }
    }
    assert_eq!(classifications, (n - span) / 6 + 1);
    assert!(levels.len() >= 2, "the series should reach two levels, got {levels:?}");
    // Only the image after the rewritten sample: before the first image the frames were
    // pushed as they completed, so the first one streamed its last frame too.
    assert_eq!(streamed.reimaged(), 1);
}

#[test]
fn a_classifier_run_in_parts_equals_the_whole_run() {
    let stack = stack();
    let (classifier, model) = (&stack.classifier, stack.classifier.model());
    let image: Vec<f32> = (0..model.input_len()).map(|i| (i * 37 % 256) as f32).collect();
    let whole: Vec<u64> = classifier
        .confidences(&image)
        .unwrap()
        .iter()
        .map(|c| c.to_bits())
        .collect();
    for steps in 1..=6 {
        let ends = model.split(steps);
        assert_eq!(ends.len(), steps);
        assert!(ends.windows(2).all(|w| w[0] <= w[1]), "{ends:?}");
        let mut run = classifier.start(&image).unwrap();
        for &end in &ends {
            model.advance(&mut run, end).unwrap();
            assert_eq!(run.done(), end);
        }
        let parts: Vec<u64> = classifier.finish(run).unwrap().iter().map(|c| c.to_bits()).collect();
        assert_eq!(parts, whole, "{steps} parts");
    }
}

#[test]
fn a_spread_classification_applies_after_its_last_part_and_survives_a_state_round_trip() {
    // Tones, then noise: the level changes. With the classifier spread over three samples,
    // each choice is the one-step forecaster's of two samples before, bit for bit; a state
    // taken while a classification is under way continues as the original does.
    let stack = stack();
    let mut once = StackForecaster::new(Arc::clone(&stack)).unwrap();
    let spread = |s| StackForecaster::new(Arc::clone(&stack)).unwrap().spread_classifier(s);
    assert!(
        spread(0).is_err() && spread(7).is_err(),
        "1..=6, the samples between images"
    );
    let mut three = spread(3).unwrap();
    assert_eq!(three.classifier_steps(), 3);
    let span = three.history_needed();
    let series: Vec<f64> = tones(span + 30).chain(noise(span)).collect();
    let mut h = History::with_capacity(250);
    let (mut choices, mut restored, mut levels) = (Vec::new(), None::<StackForecaster>, Vec::new());
    let key = |c: fdi_pipeline::estimator::ForecastChoice| (c.level, c.confidence.to_bits(), c.model);
    for (k, &z) in series.iter().enumerate() {
        h.push(trusted(z));
        let samples = k as u64 + 1;
        once.observe(&h, samples);
        three.observe(&h, samples);
        choices.push(key(once.choice()));
        if k >= 2 {
            assert_eq!(key(three.choice()), choices[k - 2], "sample {samples}");
        }
        if let Some(r) = restored.as_mut() {
            r.observe(&h, samples);
            assert_eq!(key(r.choice()), key(three.choice()), "restored, sample {samples}");
        }
        if samples == span as u64 + 30 {
            // At the image of this sample: one part done of three.
            let state = three.export_state();
            assert_eq!(state.len(), 3 + stack.classifier.model().input_len());
            assert_eq!(state[2], 1.0);
            let mut r = spread(3).unwrap();
            r.import_state(&state).unwrap();
            assert_eq!(key(r.choice()), key(three.choice()));
            let mut bad = state.clone();
            bad[2] = 3.0;
            assert!(
                spread(3).unwrap().import_state(&bad).is_err(),
                "all parts done is no state"
            );
            assert!(StackForecaster::new(Arc::clone(&stack))
                .unwrap()
                .import_state(&state)
                .is_err());
            restored = Some(r);
        }
        levels.push(three.choice().level);
    }
    assert!(levels.contains(&1) && levels.contains(&3), "{levels:?}");
}
