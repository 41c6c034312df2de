//! What the campaign measures in each run.

use crate::cosim::{deviation, Trace, STEP};

/// Figures of one attacked run, mitigated, against the same attack unmitigated.
#[derive(Clone, Debug, PartialEq)]
pub struct AttackFigures {
    /// Attacked robot's largest and RMS distance from its no-attack twin [m].
    pub max_mitigated: f64,
    pub rms_mitigated: f64,
    pub max_unmitigated: f64,
    pub rms_unmitigated: f64,
    /// Seconds from the attack's start to the first alarm (NaN: never raised in it).
    pub detection_delay: f64,
    /// Seconds from the attack's end to the alarm's first clearing after it (NaN: never
    /// clears, or the attack never ends).
    pub time_to_clear: f64,
    /// Alarm samples and rising edges outside the attack: before it starts, and after the
    /// alarm first cleared once it ended.
    pub false_alarm_samples: usize,
    pub false_alarm_episodes: usize,
    /// Largest |y_corrected − genuine measurement| outside the attack window [m].
    pub max_error_outside: f64,
    /// Samples whose status is degraded (2).
    pub degraded_samples: usize,
}

impl AttackFigures {
    /// Mitigated worse than unmitigated by more than this is harm.
    pub const HARM_MARGIN: f64 = 0.02;

    pub fn harm(&self) -> f64 {
        self.max_mitigated - self.max_unmitigated
    }

    pub fn no_harm(&self) -> bool {
        self.harm() <= Self::HARM_MARGIN
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn max(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, f64::max)
}

fn episodes(alarm: impl IntoIterator<Item = bool>) -> (usize, usize, usize) {
    let (mut samples, mut edges, mut longest, mut run, mut last) = (0, 0, 0, 0, false);
    for a in alarm {
        if a {
            samples += 1;
            run += 1;
            longest = longest.max(run);
            if !last {
                edges += 1;
            }
        } else {
            run = 0;
        }
        last = a;
    }
    (samples, edges, longest)
}

pub const DEGRADED: i32 = 2;

/// With odometry, the largest deviation an attacked run may have [m] …
pub const ODOMETRY_TARGET: f64 = 0.05;
/// … unless it is no more than this above the same route and seed with a noise-free sensor
/// in the link (an output that removes the attack exactly, and the noise with it, lands
/// there) [m].
pub const NOISE_FREE_MARGIN: f64 = 0.005;

pub fn attack_figures(
    mitigated: &Trace,
    unmitigated: &Trace,
    twin: &Trace,
    robot: usize,
    t_start: f64,
    t_stop: f64,
) -> AttackFigures {
    let dm = deviation(mitigated, twin, robot);
    let du = deviation(unmitigated, twin, robot);
    let n = mitigated.alarm.len();
    let k_start = ((t_start / STEP).round() as usize).min(n);
    let mut k_stop = if t_stop.is_finite() {
        ((t_stop / STEP).round() as usize).min(n)
    } else {
        n
    };
    // AttackSource compares its own clock, a sum of steps, with `t_stop`: where the sum
    // falls a rounding error short of it, the attack is still injected at the sample that
    // `t_stop` names, and that sample belongs to the attack.
    if k_stop < n && mitigated.a[k_stop] != 0.0 {
        k_stop += 1;
    }
    let alarm = &mitigated.alarm;
    let detection_delay = alarm[k_start..k_stop]
        .iter()
        .position(|&a| a)
        .map_or(f64::NAN, |k| k as f64 * STEP);
    let cleared = if k_stop < n {
        alarm[k_stop..].iter().position(|&a| !a).map(|k| k + k_stop)
    } else {
        None
    };
    let time_to_clear = cleared.map_or(f64::NAN, |k| (k - k_stop) as f64 * STEP);
    let outside = |k: usize| k < k_start || cleared.is_some_and(|c| k >= c);
    let (false_alarm_samples, false_alarm_episodes, _) =
        episodes((0..n).map(|k| alarm[k] && outside(k)).collect::<Vec<_>>());
    let max_error_outside = max((0..n)
        .filter(|&k| k < k_start || k >= k_stop)
        .map(|k| (mitigated.y_corrected[k] - mitigated.y[k]).abs()));
    AttackFigures {
        max_mitigated: max(dm.iter().copied()),
        rms_mitigated: rms(&dm),
        max_unmitigated: max(du.iter().copied()),
        rms_unmitigated: rms(&du),
        detection_delay,
        time_to_clear,
        false_alarm_samples,
        false_alarm_episodes,
        max_error_outside,
        degraded_samples: mitigated.status.iter().filter(|&&s| s == DEGRADED).count(),
    }
}

/// Figures of a run without attack, with the mitigation in the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct CleanFigures {
    /// Attacked robot's largest distance from its twin without mitigation [m].
    pub max_deviation: f64,
    /// Largest |y_corrected − measurement| [m].
    pub max_correction: f64,
    pub false_alarm_samples: usize,
    pub false_alarm_episodes: usize,
    /// Longest false-alarm episode [s].
    pub longest_episode: f64,
    pub degraded_samples: usize,
    /// The robot's largest distance from its twin with a noise-free sensor in the link and
    /// no mitigation [m] (a reference for the attacked runs of the same route and seed).
    pub max_deviation_noise_free: f64,
}

/// `noise_free`: the same route and seed with the link carrying the true position.
pub fn clean_figures(mitigated: &Trace, noise_free: &Trace, twin: &Trace, robot: usize) -> CleanFigures {
    let (samples, edges, longest) = episodes(mitigated.alarm.iter().copied());
    CleanFigures {
        max_deviation: max(deviation(mitigated, twin, robot)),
        max_correction: max(mitigated
            .y_corrected
            .iter()
            .zip(&mitigated.y)
            .map(|(c, y)| (c - y).abs())),
        false_alarm_samples: samples,
        false_alarm_episodes: edges,
        longest_episode: longest as f64 * STEP,
        degraded_samples: mitigated.status.iter().filter(|&&s| s == DEGRADED).count(),
        max_deviation_noise_free: max(deviation(noise_free, twin, robot)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of `n` samples whose link carries `a` on top of a constant measurement and
    /// whose output passes it all, in alarm wherever `a` is not 0.
    fn passed(a: &[f64]) -> Trace {
        let n = a.len();
        Trace {
            pose: vec![[[0.0; 2]; plant::robot_formation::N]; n],
            meas: vec![[[0.0; 2]; plant::robot_formation::N]; n],
            y: vec![1.0; n],
            y_attacked: a.iter().map(|v| 1.0 + v).collect(),
            y_corrected: a.iter().map(|v| 1.0 + v).collect(),
            a: a.to_vec(),
            alarm: a.iter().map(|&v| v != 0.0).collect(),
            status: vec![0; n],
            aux: vec![f64::NAN; n],
            reference: vec![0.0; n],
        }
    }

    #[test]
    fn a_sample_the_attack_source_still_attacked_at_t_stop_is_inside_the_attack() {
        // Window 0.10 s to 0.20 s: samples 2 and 3; the source's clock, a rounding error
        // short at sample 4, injects there too.
        let late = passed(&[0.0, 0.0, 3.0, 3.0, 3.0, 0.0, 0.0]);
        let f = attack_figures(&late, &late, &late, 0, 0.1, 0.2);
        assert_eq!(f.max_error_outside, 0.0);
        assert_eq!(f.time_to_clear, 0.0);
        // A sample after the window that the source did not attack stays outside: an output
        // off the measurement there is counted.
        let mut off = passed(&[0.0, 0.0, 3.0, 3.0, 0.0, 0.0, 0.0]);
        off.y_corrected[4] = 1.5;
        let f = attack_figures(&off, &off, &off, 0, 0.1, 0.2);
        assert_eq!(f.max_error_outside, 0.5);
    }
}
