//! Nearest-neighbour resizing of one image channel to `ζ × ζ` (eq 14).
//!
//! `P_g(p_x, p_y) = P_gr(⌊p_x w/ζ⌋, ⌊p_y h/ζ⌋)` with `p_x` along the `w = M`
//! time columns and `p_y` along the `h = S` scale rows, 0-based. The index maps
//! are computed once; resizing is then a gather.

/// Planned nearest-neighbour resize from `rows × cols` to `size × size`.
#[derive(Clone, Debug)]
pub struct NearestResize {
    rows: usize,
    cols: usize,
    size: usize,
    row_of: Vec<usize>,
    col_of: Vec<usize>,
}

impl NearestResize {
    /// # Panics
    /// Panics if any size is zero.
    pub fn new(rows: usize, cols: usize, size: usize) -> Self {
        assert!(
            rows > 0 && cols > 0 && size > 0,
            "Expected non-zero sizes, got rows = {rows}, cols = {cols}, size = {size}"
        );
        Self {
            rows,
            cols,
            size,
            row_of: (0..size).map(|p| p * rows / size).collect(),
            col_of: (0..size).map(|p| p * cols / size).collect(),
        }
    }

    /// Output side `ζ`.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Source column (time index) of output column `p_x`.
    pub fn source_col(&self, p_x: usize) -> usize {
        self.col_of[p_x]
    }

    /// Resizes row-major `src` (`rows × cols`) into row-major `dst` (`ζ × ζ`).
    ///
    /// # Panics
    /// Panics on wrong buffer lengths.
    pub fn resize(&self, src: &[f32], dst: &mut [f32]) {
        assert_eq!(
            src.len(),
            self.rows * self.cols,
            "Expected src len = {}, got len = {}",
            self.rows * self.cols,
            src.len()
        );
        assert_eq!(
            dst.len(),
            self.size * self.size,
            "Expected dst len = {}, got len = {}",
            self.size * self.size,
            dst.len()
        );
        for (dst_row, &r) in dst.chunks_exact_mut(self.size).zip(&self.row_of) {
            let src_row = &src[r * self.cols..(r + 1) * self.cols];
            for (d, &c) in dst_row.iter_mut().zip(&self.col_of) {
                *d = src_row[c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsamples_by_repetition_and_downsamples_by_picking() {
        // 2 × 3 image, values 10·row + col.
        let src = [0.0, 1.0, 2.0, 10.0, 11.0, 12.0];
        let r = NearestResize::new(2, 3, 4);
        let mut dst = [0f32; 16];
        r.resize(&src, &mut dst);
        // rows: ⌊p·2/4⌋ = 0,0,1,1; cols: ⌊p·3/4⌋ = 0,0,1,2
        assert_eq!(&dst[0..4], &[0.0, 0.0, 1.0, 2.0]);
        assert_eq!(&dst[8..12], &[10.0, 10.0, 11.0, 12.0]);
        let r = NearestResize::new(2, 3, 1);
        let mut one = [0f32; 1];
        r.resize(&src, &mut one);
        assert_eq!(one, [0.0]);
    }
}
