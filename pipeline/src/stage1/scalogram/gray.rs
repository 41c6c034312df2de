//! A scalogram to a grayscale image through a colormap (eqs 10–12).
//!
//! As MATLAB's `ind2rgb(im2uint8(rescale(SC)), cmap)`: the frame's `|W|²` is
//! rescaled to `[0, 1]` by its own minimum and maximum, rounded to one of 256
//! colormap indices, mapped to RGB (viridis, see [`super::viridis`]), and the
//! RGB image is reduced by the luminosity rule of eq 12,
//! `gray = 0.299 R + 0.587 G + 0.114 B` on the 0–255 scale. A frame whose
//! scalogram is constant maps to index 0.
//!
//! The RGB image is never materialised: eq 12 is linear, so the luminosity of
//! each of the 256 colours is folded into a table when the mapper is made, and
//! `gray` is one lookup per pixel. Gray values are kept unrounded (f32), so
//! viridis gives levels from 30.66 (index 0) to 215.55 (index 255), strictly
//! increasing with the index.

use super::viridis::VIRIDIS;

/// Luminosity weights of eq 12 (ITU-R BT.601).
pub const LUMA: [f64; 3] = [0.299, 0.587, 0.114];

/// Maps scalograms to grayscale images through a 256-entry colormap.
#[derive(Clone, Debug)]
pub struct GrayMapper {
    table: [f32; 256],
}

impl Default for GrayMapper {
    fn default() -> Self {
        Self::new(&VIRIDIS)
    }
}

impl GrayMapper {
    /// Folds eq 12 into a colormap table with RGB entries in `[0, 1]`.
    pub fn new(colormap: &[[f64; 3]; 256]) -> Self {
        let mut table = [0f32; 256];
        for (t, rgb) in table.iter_mut().zip(colormap) {
            *t = (255.0 * (LUMA[0] * rgb[0] + LUMA[1] * rgb[1] + LUMA[2] * rgb[2])) as f32;
        }
        Self { table }
    }

    /// Gray level (0–255) of colormap index `idx`.
    pub fn level(&self, idx: u8) -> f32 {
        self.table[idx as usize]
    }

    /// Colormap index of a rescaled value `v ∈ [0, 1]` (im2uint8's rounding).
    pub fn index(v: f64) -> u8 {
        (v * 255.0).round().clamp(0.0, 255.0) as u8
    }

    /// Grayscale image of the scalogram `sc` into `out` (same shape, any layout).
    ///
    /// # Panics
    /// Panics if `out.len() != sc.len()`.
    pub fn gray(&self, sc: &[f64], out: &mut [f32]) {
        assert_eq!(
            out.len(),
            sc.len(),
            "Expected out len = {}, got len = {}",
            sc.len(),
            out.len()
        );
        let (lo, hi) = sc.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
        let range = hi - lo;
        if range.is_nan() || range <= 0.0 {
            out.fill(self.table[0]);
            return;
        }
        let inv = 1.0 / range;
        for (o, &x) in out.iter_mut().zip(sc) {
            *o = self.table[Self::index((x - lo) * inv) as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_eq12_of_viridis_and_increasing() {
        let g = GrayMapper::default();
        for (i, rgb) in VIRIDIS.iter().enumerate() {
            let direct = 0.299 * 255.0 * rgb[0] + 0.587 * 255.0 * rgb[1] + 0.114 * 255.0 * rgb[2];
            assert!((g.level(i as u8) as f64 - direct).abs() < 1e-4);
        }
        assert!((1..256).all(|i| g.level(i as u8) > g.level(i as u8 - 1)));
    }

    #[test]
    fn rescales_per_frame_and_handles_constant_frames() {
        let g = GrayMapper::default();
        let mut out = [0f32; 3];
        g.gray(&[1.0, 3.0, 5.0], &mut out);
        assert_eq!(out, [g.level(0), g.level(128), g.level(255)]);
        // Scaling the scalogram does not change the image.
        let mut out2 = [0f32; 3];
        g.gray(&[10.0, 30.0, 50.0], &mut out2);
        assert_eq!(out, out2);
        g.gray(&[2.0, 2.0, 2.0], &mut out);
        assert_eq!(out, [g.level(0); 3]);
    }
}
