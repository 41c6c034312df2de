//! The complexity classifier CNN (Table 4.1): a stacked scalogram image in, the
//! normalised confidences C_n (eq 33) out.

use crate::config::{Affine, ClassifierSpec};
use crate::error::Result;
use crate::onnx::{OnnxModel, PartialRun};

#[derive(Debug)]
pub struct Classifier {
    model: OnnxModel,
    normalisation: Affine,
}

impl Classifier {
    pub fn new(spec: &ClassifierSpec, onnx: &[u8]) -> Result<Self> {
        Ok(Classifier {
            model: OnnxModel::from_bytes(&spec.name, onnx)?,
            normalisation: spec.normalisation,
        })
    }

    pub fn model(&self) -> &OnnxModel {
        &self.model
    }

    /// C_n for each level, from an image laid out `c' × ζ × ζ` (Stage I's layout) in the
    /// generator's gray levels.
    pub fn confidences(&self, image: &[f32]) -> Result<Vec<f64>> {
        let p = self.model.run(&self.input(image))?;
        Ok(normalised(&p))
    }

    /// [`Classifier::confidences`] as a run that [`Classifier::finish`] completes, carried
    /// on part by part with the model's [`OnnxModel::advance`] in between.
    pub fn start(&self, image: &[f32]) -> Result<PartialRun> {
        self.model.start(&self.input(image))
    }

    /// The confidences of a run from [`Classifier::start`], equal bit for bit to
    /// [`Classifier::confidences`] of its image.
    pub fn finish(&self, run: PartialRun) -> Result<Vec<f64>> {
        Ok(normalised(&self.model.finish(run)?))
    }

    fn input(&self, image: &[f32]) -> Vec<f32> {
        let Affine { offset, scale } = self.normalisation;
        image
            .iter()
            .map(|&x| ((f64::from(x) - offset) / scale) as f32)
            .collect()
    }
}

/// Eq 33: the graph ends in a softmax already; dividing by the sum keeps it exact.
fn normalised(p: &[f32]) -> Vec<f64> {
    let sum: f64 = p.iter().map(|&x| f64::from(x)).sum();
    p.iter().map(|&x| f64::from(x) / sum).collect()
}

/// Eq 34: the 1-based level with the highest confidence, and that confidence.
pub fn predicted_level(confidences: &[f64]) -> (usize, f64) {
    let (i, c) = confidences.iter().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |best, (i, &c)| if c > best.1 { (i, c) } else { best },
    );
    (i + 1, c)
}

#[cfg(test)]
mod tests {
    use super::predicted_level;

    #[test]
    fn eq_34_picks_the_most_confident_level() {
        assert_eq!(predicted_level(&[0.2, 0.7, 0.1]), (2, 0.7));
        assert_eq!(predicted_level(&[0.5, 0.25, 0.25]), (1, 0.5));
    }
}
