//! A minimal writer of NumPy `.npy` files (format version 1.0), so the
//! benchmark data reach the Python training code without a dependency.
//!
//! Layout (numpy.lib.format): the magic `\x93NUMPY`, version `1 0`, a
//! little-endian u16 header length, then an ASCII dict
//! `{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }` padded with
//! spaces and ended by `\n` so that the data start at a multiple of 64 bytes;
//! then the data, C order, little-endian.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Element types the writer supports.
pub trait NpyElement: Copy {
    /// numpy `descr` string.
    const DESCR: &'static str;
    /// Little-endian bytes of one element.
    fn write_le<W: Write>(self, w: &mut W) -> io::Result<()>;
}

macro_rules! element {
    ($t:ty, $d:expr) => {
        impl NpyElement for $t {
            const DESCR: &'static str = $d;
            fn write_le<W: Write>(self, w: &mut W) -> io::Result<()> {
                w.write_all(&self.to_le_bytes())
            }
        }
    };
}
element!(f64, "<f8");
element!(f32, "<f4");
element!(u8, "|u1");
element!(i64, "<i8");
element!(u32, "<u4");

/// The header bytes of an array of `T` with `shape`.
pub fn header<T: NpyElement>(shape: &[usize]) -> Vec<u8> {
    let shape_str = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        ),
    };
    let mut dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        T::DESCR,
        shape_str
    );
    // 10 bytes of magic, version and length precede the dict; pad to 64.
    let total = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - total % 64) % 64));
    dict.push('\n');
    let mut out = Vec::with_capacity(10 + dict.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes an array whose data are streamed in, checking the element count.
pub struct NpyWriter<T: NpyElement> {
    out: BufWriter<File>,
    expected: usize,
    written: usize,
    _t: std::marker::PhantomData<T>,
}

impl<T: NpyElement> NpyWriter<T> {
    /// Creates `path` and writes the header for `shape`.
    pub fn create(path: &Path, shape: &[usize]) -> io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        out.write_all(&header::<T>(shape))?;
        Ok(Self {
            out,
            expected: shape.iter().product(),
            written: 0,
            _t: std::marker::PhantomData,
        })
    }

    /// Appends elements in C order.
    pub fn write(&mut self, data: &[T]) -> io::Result<()> {
        for &v in data {
            v.write_le(&mut self.out)?;
        }
        self.written += data.len();
        Ok(())
    }

    /// Flushes, failing if the element count differs from the shape's.
    pub fn finish(mut self) -> io::Result<()> {
        if self.written != self.expected {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "Expected {} elements for the shape, got {}",
                    self.expected, self.written
                ),
            ));
        }
        self.out.flush()
    }
}

/// Writes a whole array at once.
pub fn write_npy<T: NpyElement>(path: &Path, shape: &[usize], data: &[T]) -> io::Result<()> {
    let mut w = NpyWriter::<T>::create(path, shape)?;
    w.write(data)?;
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_and_parsable() {
        let h = header::<f32>(&[2, 3]);
        assert_eq!(h.len() % 64, 0);
        assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([h[8], h[9]]) as usize;
        assert_eq!(len + 10, h.len());
        let dict = std::str::from_utf8(&h[10..]).unwrap();
        assert!(dict.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"));
        assert!(dict.ends_with('\n'));
        let h1 = header::<u8>(&[5]);
        assert!(std::str::from_utf8(&h1[10..]).unwrap().contains("'shape': (5,)"));
    }

    #[test]
    fn writer_checks_the_count() {
        let dir = std::env::temp_dir().join(format!("npy-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.npy");
        write_npy(&p, &[2, 2], &[1.0f64, 2.0, 3.0, 4.0]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let h = header::<f64>(&[2, 2]).len();
        assert_eq!(bytes.len(), h + 32);
        assert_eq!(&bytes[h..h + 8], &1.0f64.to_le_bytes());
        assert_eq!(&bytes[h + 24..h + 32], &4.0f64.to_le_bytes());
        let mut w = NpyWriter::<f64>::create(&p, &[3]).unwrap();
        w.write(&[1.0]).unwrap();
        assert!(w.finish().is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
