//! A small binary codec for FMU states: little-endian, length-prefixed slices, exact for
//! every `f64` bit pattern (NaN included), so a state round trip is bit-identical.

use crate::model::ModelError;

#[derive(Default, Debug)]
pub struct SnapshotWriter {
    buf: Vec<u8>,
}

impl SnapshotWriter {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }

    pub fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }

    pub fn bool(&mut self, v: bool) {
        self.buf.push(v as u8);
    }

    /// Bytes without a length prefix (a fixed-size header).
    pub fn raw(&mut self, v: &[u8]) {
        self.buf.extend_from_slice(v);
    }

    pub fn bytes(&mut self, v: &[u8]) {
        self.usize(v.len());
        self.buf.extend_from_slice(v);
    }

    pub fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        for &x in v {
            self.f64(x);
        }
    }

    pub fn bools(&mut self, v: &[bool]) {
        self.usize(v.len());
        for &x in v {
            self.bool(x);
        }
    }
}

#[derive(Debug)]
pub struct SnapshotReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> SnapshotReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        SnapshotReader { data, pos: 0 }
    }

    /// Bytes not read yet; a complete decode leaves none.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], ModelError> {
        if self.remaining() < n {
            return Err(ModelError::BadState(format!(
                "truncated: needed {n} more bytes at offset {} of {}",
                self.pos,
                self.data.len()
            )));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// `n` bytes without a length prefix.
    pub fn raw(&mut self, n: usize) -> Result<&'a [u8], ModelError> {
        self.take(n)
    }

    pub fn u64(&mut self) -> Result<u64, ModelError> {
        let b = self.take(8)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    pub fn usize(&mut self) -> Result<usize, ModelError> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| ModelError::BadState(format!("length {v} does not fit")))
    }

    pub fn i32(&mut self) -> Result<i32, ModelError> {
        let b = self.take(4)?;
        Ok(i32::from_le_bytes(b.try_into().expect("4 bytes")))
    }

    pub fn f64(&mut self) -> Result<f64, ModelError> {
        Ok(f64::from_bits(self.u64()?))
    }

    pub fn bool(&mut self) -> Result<bool, ModelError> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(ModelError::BadState(format!("byte {b} is not a boolean"))),
        }
    }

    pub fn bytes(&mut self) -> Result<&'a [u8], ModelError> {
        let n = self.usize()?;
        self.take(n)
    }

    /// Reads a slice written by [`SnapshotWriter::f64s`] into `out`, whose length must match
    /// (buffers are sized by the parameters, which the state carries before them).
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), ModelError> {
        let n = self.usize()?;
        if n != out.len() {
            return Err(ModelError::BadState(format!(
                "expected {} values but the state holds {n}",
                out.len()
            )));
        }
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(())
    }

    pub fn f64s(&mut self) -> Result<Vec<f64>, ModelError> {
        let n = self.usize()?;
        if n > self.remaining() / 8 {
            return Err(ModelError::BadState(format!("length {n} exceeds the state")));
        }
        (0..n).map(|_| self.f64()).collect()
    }

    pub fn bools(&mut self) -> Result<Vec<bool>, ModelError> {
        let n = self.usize()?;
        if n > self.remaining() {
            return Err(ModelError::BadState(format!("length {n} exceeds the state")));
        }
        (0..n).map(|_| self.bool()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bit_exact() {
        let mut w = SnapshotWriter::new();
        w.f64(f64::NAN);
        w.f64(-0.0);
        w.i32(-7);
        w.bool(true);
        w.f64s(&[1.5, f64::INFINITY]);
        let bytes = w.into_bytes();
        let mut r = SnapshotReader::new(&bytes);
        assert!(r.f64().unwrap().is_nan());
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.i32().unwrap(), -7);
        assert!(r.bool().unwrap());
        assert_eq!(r.f64s().unwrap(), vec![1.5, f64::INFINITY]);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn truncated_state_is_an_error() {
        let mut r = SnapshotReader::new(&[1, 2, 3]);
        assert!(matches!(r.f64(), Err(ModelError::BadState(_))));
    }
}
