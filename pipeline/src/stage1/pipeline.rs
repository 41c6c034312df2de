//! Stage I over a recorded series: frames (eq 4) → channel images (Algorithm 1)
//! → stacked images and their complexity (Algorithm 2).
//!
//! The two per-frame/per-image steps, [`FrameImager`] and [`ComplexityAnalyzer`],
//! are shared with [`super::streaming::Stage1Stream`]; this file keeps the
//! offline bookkeeping (slicing the frames that fit, see [`super::framing`], a queue of the last `c'`
//! channels), the stream keeps its own ring buffers. A stacked image `i` holds
//! frames `i, …, i + c' − 1`, so a series of `N_m` frames gives
//! `N_m − c' + 1` images.

use std::collections::VecDeque;

use super::config::{BinarizeThreshold, QuantizationChoice, Stage1Config};
use super::cwt::Cwt;
use super::entropy::fused::{fused_series, threshold};
use super::entropy::improved::ImprovedPermutationEntropy;
use super::entropy::levels::ComplexityLevels;
use super::entropy::oipe::LevelSelector;
use super::framing::{complete_frames, frame_start};
use super::scalogram::{GrayMapper, NearestResize};

/// Phase I for one frame: CWT, `|W|²` (eq 9), gray image (eqs 10–12) and the
/// `ζ × ζ` channel (eq 14). Planned once; `channel` allocates nothing.
#[derive(Debug)]
pub struct FrameImager {
    cwt: Cwt,
    scalogram: Vec<f64>,
    gray: Vec<f32>,
    mapper: GrayMapper,
    resize: NearestResize,
}

impl FrameImager {
    /// # Panics
    /// As [`Cwt::new`] and [`NearestResize::new`].
    pub fn new(cfg: &Stage1Config) -> Self {
        let cwt = Cwt::new(cfg.wavelet, cfg.frame_len, &cfg.scales);
        let n = cwt.num_scales() * cfg.frame_len;
        let resize = NearestResize::new(cwt.num_scales(), cfg.frame_len, cfg.image_size);
        Self {
            cwt,
            scalogram: vec![0.0; n],
            gray: vec![0.0; n],
            mapper: GrayMapper::default(),
            resize,
        }
    }

    /// The planned CWT.
    pub fn cwt(&self) -> &Cwt {
        &self.cwt
    }

    /// Scalogram of the last frame imaged, `S × M` row-major.
    pub fn last_scalogram(&self) -> &[f64] {
        &self.scalogram
    }

    /// The channel image (row-major `ζ × ζ`, rows = scales) of one frame.
    ///
    /// # Panics
    /// Panics on wrong buffer lengths.
    pub fn channel(&mut self, frame: &[f64], out: &mut [f32]) {
        self.cwt.scalogram(frame, &mut self.scalogram);
        self.mapper.gray(&self.scalogram, &mut self.gray);
        self.resize.resize(&self.gray, out);
    }
}

/// Phase II for one stacked image: fused series (eqs 17–19), IPE (eqs 20–24)
/// at a fixed or cross-validated `H` (eqs 25–26) and the level (eq 28).
#[derive(Debug)]
pub struct ComplexityAnalyzer {
    binarize: BinarizeThreshold,
    quantization: QuantizationChoice,
    levels: ComplexityLevels,
    counts: Vec<f64>,
    fused: Vec<f64>,
    ipe: ImprovedPermutationEntropy,
    selector: LevelSelector,
}

/// What [`ComplexityAnalyzer::analyze`] finds for one image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Complexity {
    /// Normalised IPE `En` of the fused series (eq 27).
    pub entropy: f64,
    /// Quantisation levels `H` used.
    pub levels_h: usize,
    /// Complexity level `L_c ∈ 1..=r` (eq 28).
    pub level: usize,
}

impl ComplexityAnalyzer {
    /// # Panics
    /// As [`Stage1Config::validate`].
    pub fn new(cfg: &Stage1Config) -> Self {
        cfg.validate();
        let z = cfg.image_size;
        Self {
            binarize: cfg.binarize,
            quantization: cfg.quantization,
            levels: ComplexityLevels::new(cfg.thresholds.clone()),
            counts: vec![0.0; z],
            fused: vec![0.0; z],
            ipe: ImprovedPermutationEntropy::new(cfg.embedding_dim, cfg.delay, z),
            selector: LevelSelector::new(cfg.embedding_dim, cfg.delay, z),
        }
    }

    /// Fused series of the last image analysed.
    pub fn fused(&self) -> &[f64] {
        &self.fused
    }

    /// Analyses the channels of one stacked image, oldest first.
    ///
    /// # Panics
    /// Panics on an empty channel list or wrong channel lengths.
    pub fn analyze<'a, I>(&mut self, channels: I) -> Complexity
    where
        I: IntoIterator<Item = &'a [f32]> + Clone,
    {
        let tau_b = match self.binarize {
            BinarizeThreshold::Fixed(t) => t,
            rule => {
                let (lo, hi) = channels
                    .clone()
                    .into_iter()
                    .flatten()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                        (lo.min(v), hi.max(v))
                    });
                threshold(rule, lo, hi)
            }
        };
        fused_series(channels, tau_b, &mut self.counts, &mut self.fused);
        let (levels_h, entropy) = match self.quantization {
            QuantizationChoice::Fixed(h) => (h, self.ipe.compute(&self.fused, h)),
            QuantizationChoice::PerSeries { h_min, h_max, folds } => {
                self.selector.select(&self.fused, h_min, h_max, folds)
            }
        };
        Complexity {
            entropy,
            levels_h,
            level: self.levels.level(entropy),
        }
    }
}

/// One classification input: a stacked image and its complexity.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage1Input {
    /// 0-based index of the image (= index of its oldest frame).
    pub index: usize,
    /// One past the last sample the image covers (its newest frame's end).
    pub end_sample: usize,
    /// The stacked image `P_g`, `c' × ζ × ζ` f32, channel 0 the oldest frame,
    /// each channel row-major with rows = scales (smallest first), columns = time.
    pub image: Vec<f32>,
    /// Fused series `Y_F` (eq 19), length `ζ`.
    pub fused: Vec<f64>,
    /// Complexity of the fused series.
    pub complexity: Complexity,
}

impl Stage1Input {
    /// An empty input sized for `cfg`.
    pub fn zeroed(cfg: &Stage1Config) -> Self {
        Self {
            index: 0,
            end_sample: 0,
            image: vec![0.0; cfg.channels * cfg.image_size * cfg.image_size],
            fused: vec![0.0; cfg.image_size],
            complexity: Complexity {
                entropy: 0.0,
                levels_h: 0,
                level: 1,
            },
        }
    }
}

/// Stage I over whole series (the offline path).
#[derive(Debug)]
pub struct Stage1 {
    cfg: Stage1Config,
    imager: FrameImager,
    analyzer: ComplexityAnalyzer,
}

impl Stage1 {
    /// # Panics
    /// Panics on an inconsistent configuration.
    pub fn new(cfg: Stage1Config) -> Self {
        let analyzer = ComplexityAnalyzer::new(&cfg);
        let imager = FrameImager::new(&cfg);
        Self { cfg, imager, analyzer }
    }

    /// The configuration.
    pub fn config(&self) -> &Stage1Config {
        &self.cfg
    }

    /// The frame imager (e.g. for its scales).
    pub fn imager(&mut self) -> &mut FrameImager {
        &mut self.imager
    }

    /// Number of stacked images a series of `n` samples gives.
    pub fn image_count(&self, n: usize) -> usize {
        let m = complete_frames(n, self.cfg.frame_len, self.cfg.overlap);
        (m + 1).saturating_sub(self.cfg.channels)
    }

    /// Runs both phases over `y`, calling `visit` for each stacked image in
    /// order with a reused buffer (so a long series never holds all images).
    pub fn process_series_with<F: FnMut(&Stage1Input)>(&mut self, y: &[f64], mut visit: F) {
        let (m, l, c, z) = (
            self.cfg.frame_len,
            self.cfg.overlap,
            self.cfg.channels,
            self.cfg.image_size,
        );
        let z2 = z * z;
        let n_frames = complete_frames(y.len(), m, l);
        let mut queue: VecDeque<Vec<f32>> = VecDeque::with_capacity(c + 1);
        let mut out = Stage1Input::zeroed(&self.cfg);
        for f in 0..n_frames {
            let start = frame_start(f, m, l);
            let mut ch = if queue.len() == c {
                queue.pop_front().expect("queue holds c channels")
            } else {
                vec![0.0; z2]
            };
            self.imager.channel(&y[start..start + m], &mut ch);
            queue.push_back(ch);
            if queue.len() == c {
                for (dst, src) in out.image.chunks_exact_mut(z2).zip(&queue) {
                    dst.copy_from_slice(src);
                }
                out.complexity = self.analyzer.analyze(queue.iter().map(|v| v.as_slice()));
                out.fused.copy_from_slice(self.analyzer.fused());
                out.index = f + 1 - c;
                out.end_sample = start + m;
                visit(&out);
            }
        }
    }

    /// Runs both phases over `y` and collects every stacked image.
    pub fn process_series(&mut self, y: &[f64]) -> Vec<Stage1Input> {
        let mut all = Vec::with_capacity(self.image_count(y.len()));
        self.process_series_with(y, |x| all.push(x.clone()));
        all
    }
}
