//! The generalized Morse wavelet (eq 8) and the spreads that set its scales.
//!
//! `Ψ_{β,γ}(ω) = U(ω) a_{β,γ} ω^β e^{−ω^γ}` (Lilly and Olhede 2009). We use the
//! L1 ("bandpass") normalisation of MATLAB and ssqueezepy: `a_{β,γ}` makes the
//! peak value 2 at the peak frequency `ω_p = (β/γ)^{1/γ}`, so a unit cosine at
//! the peak frequency of a scale gives `|W| = 1` there, at every scale.

/// A generalized Morse wavelet with time-decay `β` and frequency-decay `γ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorseWavelet {
    /// Frequency-domain decay `γ` (paper and MATLAB default 3).
    pub gamma: f64,
    /// Time-domain decay `β` (paper and MATLAB default 20).
    pub beta: f64,
}

impl Default for MorseWavelet {
    fn default() -> Self {
        Self { gamma: 3.0, beta: 20.0 }
    }
}

impl MorseWavelet {
    /// # Panics
    /// Panics unless `γ > 0` and `β > 0`.
    pub fn new(gamma: f64, beta: f64) -> Self {
        assert!(
            gamma > 0.0 && beta > 0.0,
            "Expected gamma > 0 and beta > 0, got gamma = {gamma}, beta = {beta}"
        );
        Self { gamma, beta }
    }

    /// Peak (modal) radian frequency at unit scale, `ω_p = (β/γ)^{1/γ}`.
    pub fn peak_frequency(&self) -> f64 {
        (self.beta / self.gamma).powf(1.0 / self.gamma)
    }

    /// Bandpass-normalised wavelet at radian frequency `omega` (eq 8, peak 2).
    ///
    /// Written as `2 exp(β ln(ω/ω_p) − ω^γ + ω_p^γ)` (ssqueezepy's and jLab's
    /// form): the power `ω^β` alone overflows for large β.
    pub fn psi_hat(&self, omega: f64) -> f64 {
        if omega <= 0.0 {
            return 0.0;
        }
        let wp = self.peak_frequency();
        2.0 * (-self.beta * wp.ln() + wp.powf(self.gamma) + self.beta * omega.ln() - omega.powf(self.gamma)).exp()
    }

    /// The frequency above the peak where `Ψ` has fallen to `fraction` of its
    /// peak value; MATLAB places the smallest scale so that this frequency is
    /// Nyquist (`fraction` = 0.5, its 50 % cut-off).
    ///
    /// # Panics
    /// Panics unless `0 < fraction < 1`.
    pub fn cutoff_frequency(&self, fraction: f64) -> f64 {
        assert!(
            fraction > 0.0 && fraction < 1.0,
            "Expected 0 < fraction < 1, got fraction = {fraction}"
        );
        let wp = self.peak_frequency();
        // g is the log of Ψ/Ψ_peak minus ln(fraction): positive at ω_p, strictly
        // decreasing above it, so bisection on a bracket is safe and exact enough.
        let g = |w: f64| self.beta * (w / wp).ln() - w.powf(self.gamma) + wp.powf(self.gamma) - fraction.ln();
        let (mut lo, mut hi) = (wp, 2.0 * wp);
        while g(hi) > 0.0 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= f64::EPSILON * hi {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// Time-domain standard deviation `σ_t` of the wavelet at unit scale, in samples.
    ///
    /// Because Ψ is real, `|ψ(t)|` is even and centred at 0; by Parseval
    /// `σ_t² = ∫|Ψ'(ω)|²dω / ∫|Ψ(ω)|²dω`, and every term is a moment
    /// `I(p) = ∫_0^∞ ω^p e^{−2ω^γ} dω = Γ((p+1)/γ) / (γ 2^{(p+1)/γ})`.
    pub fn time_spread(&self) -> f64 {
        let (b, g) = (self.beta, self.gamma);
        let ln_moment = |p: f64| {
            let a = (p + 1.0) / g;
            ln_gamma(a) - g.ln() - a * std::f64::consts::LN_2
        };
        let den = ln_moment(2.0 * b);
        let term = |coef: f64, p: f64| coef * (ln_moment(p) - den).exp();
        let var =
            term(b * b, 2.0 * b - 2.0) - term(2.0 * b * g, 2.0 * b + g - 2.0) + term(g * g, 2.0 * b + 2.0 * g - 2.0);
        var.sqrt()
    }
}

/// `ln Γ(x)` for `x > 0` by the Lanczos approximation (g = 7, 9 terms),
/// relative error below 1e-14 over the range the moments need.
pub(crate) fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection keeps the series in its accurate range.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_value_is_two_at_peak_frequency() {
        let w = MorseWavelet::default();
        let wp = w.peak_frequency();
        assert!((w.psi_hat(wp) - 2.0).abs() < 1e-14);
        assert!(w.psi_hat(wp * 0.99) < 2.0 && w.psi_hat(wp * 1.01) < 2.0);
        assert_eq!(w.psi_hat(0.0), 0.0);
        assert_eq!(w.psi_hat(-1.0), 0.0);
    }

    #[test]
    fn cutoff_is_where_half_the_peak_remains() {
        let w = MorseWavelet::default();
        let wc = w.cutoff_frequency(0.5);
        assert!(wc > w.peak_frequency());
        assert!((w.psi_hat(wc) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn ln_gamma_matches_factorials() {
        let mut f = 1.0f64;
        for n in 1..30 {
            // Γ(n) = (n−1)!
            assert!((ln_gamma(n as f64) - f.ln()).abs() < 1e-12 * f.ln().abs().max(1.0));
            f *= n as f64;
        }
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
    }

    #[test]
    fn time_spread_matches_quadrature() {
        for &(g, b) in &[(3.0, 20.0), (3.0, 60.0), (2.0, 5.0)] {
            let w = MorseWavelet::new(g, b);
            // Riemann sums of |Ψ'|² and |Ψ|² on a fine grid (Ψ' by central difference).
            let (n, top) = (200_000, 6.0 * w.peak_frequency());
            let dw = top / n as f64;
            let (mut num, mut den) = (0.0, 0.0);
            for i in 1..n {
                let x = i as f64 * dw;
                let d = (w.psi_hat(x + 1e-6) - w.psi_hat(x - 1e-6)) / 2e-6;
                num += d * d;
                den += w.psi_hat(x).powi(2);
            }
            let q = (num / den).sqrt();
            assert!((w.time_spread() - q).abs() < 1e-6 * q, "{} vs {q}", w.time_spread());
        }
    }
}
