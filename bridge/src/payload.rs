//! Payloads in zenoh's native serialisation (`zenoh_ext`): what a robot puts and what the
//! bridge publishes.
//!
//! | key | payload |
//! |---|---|
//! | measured, rate, reference | `f64`, or `(u64 sequence, f64 time [s], f64 value)` |
//! | corrected | the same form as the measurement it answers, value = `y_corrected` |
//! | record | `(u64 sequence, f64 time, f64 y_measured, f64 y_corrected, f64 attack_estimate, bool alarm, i32 status, f64 residual_score)` |
//! | alarm | `bool` |
//! | status | `i32`: 0 trusted, 1 mitigating, 2 degraded, 3 warming up, [`STALE`] |
//!
//! A bare `f64` carries no sequence number: the bridge numbers such samples by arrival. A
//! sequenced one lets it see a gap (missing samples reach the filter as untrusted ones)
//! and a late or repeated sample (rejected).

use zenoh::bytes::ZBytes;
use zenoh_ext::{z_deserialize, z_serialize, ZSerializer};

use fdi_models::filter::Output;

/// The `status` the bridge publishes for a stream that has gone silent (beyond the
/// filter's own 0..=3).
pub const STALE: i32 = 4;

/// One decoded measurement or rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// None for a bare `f64`.
    pub seq: Option<u64>,
    /// Seconds, as the publisher stamped it (NaN for a bare `f64`).
    pub time: f64,
    pub value: f64,
}

/// Why a payload was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejection {
    /// Not 8 or 24 bytes, or not what they should hold.
    Malformed,
    /// Decoded, but the value is NaN or infinite.
    NotFinite,
}

/// Decodes a measurement or a rate.
///
/// # Errors
/// A payload of another length than the two forms; a value that is not finite (the
/// reading is still returned with it, so that the sample's place in the sequence counts).
pub fn decode(payload: &ZBytes) -> Result<Reading, (Rejection, Option<Reading>)> {
    let r = match payload.len() {
        8 => z_deserialize::<f64>(payload).map(|value| Reading {
            seq: None,
            time: f64::NAN,
            value,
        }),
        24 => z_deserialize::<(u64, f64, f64)>(payload).map(|(seq, time, value)| Reading {
            seq: Some(seq),
            time,
            value,
        }),
        _ => return Err((Rejection::Malformed, None)),
    }
    .map_err(|_| (Rejection::Malformed, None))?;
    if r.value.is_finite() {
        Ok(r)
    } else {
        Err((Rejection::NotFinite, Some(r)))
    }
}

/// The corrected value, in the form of the measurement it answers.
pub fn corrected(seq: Option<u64>, time: f64, y: f64) -> ZBytes {
    match seq {
        Some(s) => z_serialize(&(s, time, y)),
        None => z_serialize(&y),
    }
}

/// The full record of one sample.
pub fn record(seq: u64, time: f64, y_measured: f64, o: &Output) -> ZBytes {
    let mut s = ZSerializer::new();
    s.serialize(seq);
    s.serialize(time);
    s.serialize(y_measured);
    s.serialize(o.y_corrected);
    s.serialize(o.attack_estimate);
    s.serialize(o.alarm);
    s.serialize(o.status);
    s.serialize(o.score);
    s.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_decode_and_anything_else_is_rejected() {
        let r = decode(&z_serialize(&1.5f64)).unwrap();
        assert_eq!((r.seq, r.value), (None, 1.5));
        assert!(r.time.is_nan());
        let r = decode(&z_serialize(&(7u64, 0.35f64, -2.0f64))).unwrap();
        assert_eq!((r.seq, r.time, r.value), (Some(7), 0.35, -2.0));
        for bad in [vec![], vec![0u8; 7], vec![0u8; 9], vec![0u8; 16], vec![0xff; 25]] {
            assert_eq!(decode(&ZBytes::from(bad)).unwrap_err().0, Rejection::Malformed);
        }
        let (why, kept) = decode(&z_serialize(&(3u64, 0.1f64, f64::NAN))).unwrap_err();
        assert_eq!((why, kept.unwrap().seq), (Rejection::NotFinite, Some(3)));
        assert_eq!(
            decode(&z_serialize(&f64::INFINITY)).unwrap_err().0,
            Rejection::NotFinite
        );
    }

    #[test]
    fn the_record_is_the_documented_tuple() {
        let o = Output {
            y_corrected: 1.0,
            attack_estimate: 0.5,
            alarm: true,
            score: 7.0,
            status: 1,
        };
        let b = record(9, 0.45, 1.5, &o);
        let t: (u64, f64, f64, f64, f64, bool, i32, f64) = z_deserialize(&b).unwrap();
        assert_eq!(t, (9, 0.45, 1.5, 1.0, 0.5, true, 1, 7.0));
        assert_eq!(b.len(), 8 * 6 + 1 + 4);
        let c: (u64, f64, f64) = z_deserialize(&corrected(Some(4), 0.2, 3.0)).unwrap();
        assert_eq!(c, (4, 0.2, 3.0));
        assert_eq!(z_deserialize::<f64>(&corrected(None, f64::NAN, 3.0)).unwrap(), 3.0);
    }
}
