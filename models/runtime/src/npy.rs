//! A reader for the `.npy` files the training package stores (little-endian f4/f8,
//! C order): enough for the parity tensors, nothing more.

use crate::error::{ModelError, Result};

#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub shape: Vec<usize>,
    pub data: Vec<f64>,
}

pub fn parse(bytes: &[u8]) -> Result<Array> {
    let bad = |m: &str| ModelError::Config(format!("npy: {m}"));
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
        .collect::<Result<Vec<_>>>()?;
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
