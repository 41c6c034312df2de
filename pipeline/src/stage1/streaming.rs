//! Stage I one sample at a time, for the FMU.
//!
//! A ring of the last `M` samples and a ring of the last `c'` channel images:
//! each sample is written once; when a frame completes (every `M − L` samples
//! once `M` have arrived: the complete frames of [`super::framing`]) only that new frame is
//! transformed and imaged, into the slot of the oldest channel; once `c'`
//! frames exist, each new frame yields a [`Stage1Input`] equal, bit for bit,
//! to the one [`super::Stage1`] computes offline. After construction nothing
//! is allocated.
//!
//! A non-finite sample (NaN, ±Inf: a lost or untrusted measurement) is
//! replaced by the last finite one (0 before any) and counted, so it never
//! reaches the transform; [`Stage1Stream::held_samples`] reports how many.

use super::config::Stage1Config;
use super::pipeline::{ComplexityAnalyzer, FrameImager, Stage1Input};

/// Streaming Stage I.
#[derive(Debug)]
pub struct Stage1Stream {
    cfg: Stage1Config,
    imager: FrameImager,
    analyzer: ComplexityAnalyzer,
    ring: Vec<f64>,
    frame: Vec<f64>,
    channels: Vec<f32>,
    pushed: usize,
    frames_done: usize,
    last_finite: f64,
    held: usize,
    out: Stage1Input,
}

impl Stage1Stream {
    /// # Panics
    /// Panics on an inconsistent configuration.
    pub fn new(cfg: Stage1Config) -> Self {
        let analyzer = ComplexityAnalyzer::new(&cfg);
        let imager = FrameImager::new(&cfg);
        let z2 = cfg.image_size * cfg.image_size;
        Self {
            ring: vec![0.0; cfg.frame_len],
            frame: vec![0.0; cfg.frame_len],
            channels: vec![0.0; cfg.channels * z2],
            out: Stage1Input::zeroed(&cfg),
            imager,
            analyzer,
            pushed: 0,
            frames_done: 0,
            last_finite: 0.0,
            held: 0,
            cfg,
        }
    }

    /// The configuration.
    pub fn config(&self) -> &Stage1Config {
        &self.cfg
    }

    /// Samples pushed so far.
    pub fn samples_pushed(&self) -> usize {
        self.pushed
    }

    /// Non-finite samples replaced by the previous finite value.
    pub fn held_samples(&self) -> usize {
        self.held
    }

    /// The last classification input, if any was produced.
    pub fn last(&self) -> Option<&Stage1Input> {
        (self.frames_done >= self.cfg.channels).then_some(&self.out)
    }

    /// Forgets every sample (as after an FMU reset); keeps the plans.
    pub fn reset(&mut self) {
        self.pushed = 0;
        self.frames_done = 0;
        self.last_finite = 0.0;
        self.held = 0;
    }

    /// Accepts one sample; returns a new classification input when this
    /// sample completes a frame and `c'` frames exist.
    pub fn push(&mut self, y: f64) -> Option<&Stage1Input> {
        let y = if y.is_finite() {
            self.last_finite = y;
            y
        } else {
            self.held += 1;
            self.last_finite
        };
        let (m, hop, c) = (self.cfg.frame_len, self.cfg.hop(), self.cfg.channels);
        self.ring[self.pushed % m] = y;
        self.pushed += 1;
        if self.pushed < m {
            return None;
        }
        // `%` rather than `is_multiple_of`: the workspace supports Rust 1.85.
        #[allow(clippy::manual_is_multiple_of)]
        let off_hop = (self.pushed - m) % hop != 0;
        if off_hop {
            return None;
        }
        // Sample t sits at t mod M; the frame is samples pushed−M .. pushed.
        let first = self.pushed - m;
        for (i, f) in self.frame.iter_mut().enumerate() {
            *f = self.ring[(first + i) % m];
        }
        let z2 = self.cfg.image_size * self.cfg.image_size;
        let slot = self.frames_done % c;
        self.imager
            .channel(&self.frame, &mut self.channels[slot * z2..(slot + 1) * z2]);
        self.frames_done += 1;
        if self.frames_done < c {
            return None;
        }
        let oldest = self.frames_done - c;
        let channels = &self.channels;
        let ordered = (0..c).map(move |j| {
            let s = (oldest + j) % c;
            &channels[s * z2..(s + 1) * z2]
        });
        for (dst, src) in self.out.image.chunks_exact_mut(z2).zip(ordered.clone()) {
            dst.copy_from_slice(src);
        }
        self.out.complexity = self.analyzer.analyze(ordered);
        self.out.fused.copy_from_slice(self.analyzer.fused());
        self.out.index = oldest;
        self.out.end_sample = self.pushed;
        Some(&self.out)
    }
}
