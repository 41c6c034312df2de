//! The sample history the forecaster reads: a ring buffer allocated once.

/// One committed sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// The trusted value `z_t = y̆_t` (the measurement when trusted, else the prediction).
    pub z: f64,
    /// The auxiliary rate input at this sample (0 when unused).
    pub u: f64,
    /// Whether `z` is an accepted measurement (only those rows fit the forecaster).
    pub measured: bool,
    /// The measurement as received, possibly attacked or NaN.
    pub raw: f64,
}

#[derive(Clone, Debug)]
pub struct History {
    buf: Vec<Sample>,
    /// Index of the next write.
    head: usize,
    len: usize,
}

impl History {
    pub fn with_capacity(capacity: usize) -> Self {
        History {
            buf: vec![Sample::default(); capacity.max(1)],
            head: 0,
            len: 0,
        }
    }

    pub fn capacity(&self) -> usize {
        self.buf.len()
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn push(&mut self, s: Sample) {
        self.buf[self.head] = s;
        self.head = (self.head + 1) % self.buf.len();
        self.len = (self.len + 1).min(self.buf.len());
    }

    fn index(&self, back: usize) -> usize {
        debug_assert!(back < self.len, "Expected back < {}, got back = {back}", self.len);
        (self.head + self.buf.len() - 1 - back) % self.buf.len()
    }

    /// The sample `back` steps ago (0 is the newest).
    ///
    /// # Panics
    /// In debug builds when `back >= len`.
    pub fn get(&self, back: usize) -> &Sample {
        &self.buf[self.index(back)]
    }

    pub fn get_mut(&mut self, back: usize) -> &mut Sample {
        let i = self.index(back);
        &mut self.buf[i]
    }

    /// Oldest first, for serialisation.
    pub fn iter_oldest_first(&self) -> impl Iterator<Item = &Sample> {
        (0..self.len).rev().map(move |b| self.get(b))
    }

    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_newest_samples() {
        let mut h = History::with_capacity(3);
        for k in 0..5 {
            h.push(Sample {
                z: k as f64,
                ..Sample::default()
            });
        }
        assert_eq!(h.len(), 3);
        assert_eq!(h.get(0).z, 4.0);
        assert_eq!(h.get(2).z, 2.0);
        let zs: Vec<f64> = h.iter_oldest_first().map(|s| s.z).collect();
        assert_eq!(zs, vec![2.0, 3.0, 4.0]);
    }
}
