//! Continuous wavelet transform with the generalized Morse wavelet (eqs 6–8).
//!
//! Eq 7 of the paper is garbled (its sum runs over `t < s` and multiplies by
//! `e^{−j2πt}`, which is 1); we implement the standard CWT instead,
//! `W(s, m) = Σ_n y_n ψ*_s(n − m)`, computed in the frequency domain as
//! `W(s, ·) = IFFT(Y(ω) · Ψ(sω))` with Ψ real, so the conjugate drops out.
//!
//! - [`morse`]: the wavelet in the frequency domain and its spreads.
//! - [`scales`]: the scale rules (MATLAB `cwtfilterbank`'s, or an explicit count).
//! - [`transform`]: the planned transform of one frame.

pub mod morse;
pub mod scales;
pub mod transform;

pub use morse::MorseWavelet;
pub use scales::ScaleRule;
pub use transform::Cwt;
