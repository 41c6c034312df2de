//! NumPy `.npy` files, the one implementation of the project: a writer (format version
//! 1.0; the benchmark data for the Python training code) and a length-checked reader of
//! the `<f8`/`<f4` arrays the training package stores (the parity tensors).
//!
//! Layout (numpy.lib.format): the magic `\x93NUMPY`, a version, a little-endian header
//! length (u16 in version 1, u32 in 2 and 3), then an ASCII dict
//! `{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }` padded with spaces and
//! ended by `\n` so that the data start at a multiple of 64 bytes; then the data, C order,
//! little-endian.

use std::fmt;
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

/// Why a file could not be read.
#[derive(Clone, Debug, PartialEq)]
pub struct NpyError(pub String);

impl fmt::Display for NpyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NpyError {}

/// An array read by [`parse`]: its shape and its elements in C order.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

/// Reads an array of little-endian `<f8` or `<f4` in C order (as f64); every read is
/// length-checked, so a short or damaged file is an error, never a panic.
pub fn parse(bytes: &[u8]) -> Result<Array, NpyError> {
    let bad = |m: &str| NpyError(format!("npy: {m}"));
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("missing magic"));
    }
    // Every read below is length-checked: a short or damaged file is an error, not a panic.
    let short = || bad("short header");
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 => {
            let b: [u8; 4] = bytes.get(8..12).ok_or_else(short)?.try_into().expect("4 bytes");
            (u32::from_le_bytes(b) as usize, 12usize)
        }
        v => return Err(bad(&format!("unsupported version {v}"))),
    };
    let end = start.checked_add(header_len).ok_or_else(short)?;
    let header =
        std::str::from_utf8(bytes.get(start..end).ok_or_else(short)?).map_err(|_| bad("header is not UTF-8"))?;
    if !header.contains("'fortran_order': False") {
        return Err(bad("expected C order"));
    }
    let width = if header.contains("'descr': '<f8'") {
        8
    } else if header.contains("'descr': '<f4'") {
        4
    } else {
        return Err(bad(&format!("expected dtype <f8 or <f4 in {header}")));
    };
    let open = header.find("'shape': (").ok_or_else(|| bad("no shape"))? + "'shape': (".len();
    let close = open + header[open..].find(')').ok_or_else(|| bad("no shape"))?;
    let shape = header[open..close]
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("bad shape")))
        .collect::<Result<Vec<_>, _>>()?;
    let body = &bytes[end..];
    let size = shape
        .iter()
        .try_fold(width as usize, |n: usize, &d| n.checked_mul(d))
        .ok_or_else(|| bad("shape overflows"))?;
    if body.len() != size {
        return Err(bad(&format!("expected {size} data bytes, got {}", body.len())));
    }
    let data = if width == 8 {
        body.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect()
    } else {
        body.chunks_exact(4)
            .map(|c| f64::from(f32::from_le_bytes(c.try_into().expect("4 bytes"))))
            .collect()
    };
    Ok(Array { shape, data })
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

    fn npy(descr: &str, shape: &str, body: &[u8]) -> Vec<u8> {
        let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        out.extend_from_slice(body);
        out
    }

    #[test]
    fn reads_f8_and_f4_in_c_order() {
        let body: Vec<u8> = [1.5f64, -2.0, 3.25].iter().flat_map(|x| x.to_le_bytes()).collect();
        let a = parse(&npy("<f8", "(3,)", &body)).unwrap();
        assert_eq!(
            a,
            Array {
                shape: vec![3],
                data: vec![1.5, -2.0, 3.25]
            }
        );
        let body: Vec<u8> = [0.5f32, 4.0, -1.0, 2.0].iter().flat_map(|x| x.to_le_bytes()).collect();
        let a = parse(&npy("<f4", "(2, 2)", &body)).unwrap();
        assert_eq!(a.shape, vec![2, 2]);
        assert_eq!(a.data, vec![0.5, 4.0, -1.0, 2.0]);
    }

    #[test]
    fn refuses_what_it_cannot_read() {
        assert!(parse(b"not an npy file").is_err());
        assert!(parse(&npy("<i8", "(1,)", &[0; 8])).is_err());
        assert!(parse(&npy("<f8", "(2,)", &[0; 8])).is_err(), "short body");
        // Version 2 with its 4-byte header length cut off, a header length past the end, and
        // a shape whose byte count overflows: errors, never panics.
        for short in [&b"\x93NUMPY\x02\x00\x10\x00"[..], b"\x93NUMPY\x02\x00\x10\x00\x00"] {
            assert!(parse(short).is_err());
        }
        assert!(parse(b"\x93NUMPY\x02\x00\xff\xff\xff\xff{}").is_err());
        let huge = npy("<f8", "(4294967296, 4294967296, 4294967296)", &[]);
        assert!(parse(&huge).unwrap_err().to_string().contains("overflows"));
    }
}
