//! Butterworth low-pass filtering (the rig's 30 Hz filter, applied to measurements and,
//! identically, to the model's output), zero-phase or causal.
//!
//! An order-`N` Butterworth low-pass is designed by the bilinear transform with frequency
//! pre-warping (Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., 7.1.2) as a
//! cascade of second-order sections, one per pole pair, `Q_k = 1 / (2 cos((2k - 1) pi / (2N)))`,
//! and for odd `N` one first-order section (the real pole). Pre-warping keeps the analog
//! response at the cut-off: `-3 dB` and a lag of `N x 45 deg` there. Run causally (as a rig's
//! analog or real-time filter does: seed 001's 30 Hz Butterworth shifts the phase) it lags;
//! run forward and then backward it has zero phase and the squared magnitude (`-6 dB` at the
//! cut-off), with the ends padded by odd reflection so that the edges carry no start-up
//! transient (Gustafsson, IEEE Trans. Signal Process. 44, 1996, discusses the choice; odd
//! reflection is the common one). A causal run starts at rest on the first sample.

/// One biquad: `y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// Low-pass section of quality factor `q` at `cutoff_hz` for sampling rate `rate_hz`.
    fn lowpass(cutoff_hz: f64, rate_hz: f64, q: f64) -> Self {
        let k = (std::f64::consts::PI * cutoff_hz / rate_hz).tan(); // pre-warped
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Self {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        }
    }

    /// The first-order section `1 / (1 + s / w_c)` at `cutoff_hz` (bilinear, pre-warped).
    fn first_order(cutoff_hz: f64, rate_hz: f64) -> Self {
        let k = (std::f64::consts::PI * cutoff_hz / rate_hz).tan();
        let b0 = k / (1.0 + k);
        Self {
            b: [b0, b0, 0.0],
            a: [(k - 1.0) / (k + 1.0), 0.0],
        }
    }

    fn run(&self, x: &[f64]) -> Vec<f64> {
        let (mut x1, mut x2, mut y1, mut y2) = (x[0], x[0], x[0], x[0]); // start at rest on x[0]
        x.iter()
            .map(|&xi| {
                let y = self.b[0] * xi + self.b[1] * x1 + self.b[2] * x2
                    - self.a[0] * y1
                    - self.a[1] * y2;
                (x2, x1, y2, y1) = (x1, xi, y1, y);
                y
            })
            .collect()
    }
}

/// The sections of an order-`order` Butterworth low-pass (module docs).
fn butterworth(cutoff_hz: f64, rate_hz: f64, order: usize) -> Vec<Biquad> {
    let n = order.max(1);
    let mut stages: Vec<Biquad> = (1..=n / 2)
        .map(|k| {
            // the pair's angle from the negative real axis
            let angle = (n + 1 - 2 * k) as f64 * std::f64::consts::PI / (2 * n) as f64;
            Biquad::lowpass(cutoff_hz, rate_hz, 1.0 / (2.0 * angle.cos()))
        })
        .collect();
    if n % 2 == 1 {
        stages.push(Biquad::first_order(cutoff_hz, rate_hz));
    }
    stages
}

/// A low-pass filter as a rig applies it: Butterworth of an order, zero-phase or causal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass {
    /// Cut-off, Hz.
    pub cutoff_hz: f64,
    /// The Butterworth design's order (each pass's).
    pub order: usize,
    /// Run once forward (a real-time filter, which lags) instead of forward and backward.
    pub causal: bool,
}

impl LowPass {
    /// `x` sampled at `rate_hz` through the filter.
    pub fn apply(&self, x: &[f64], rate_hz: f64) -> Vec<f64> {
        if self.causal {
            causal_lowpass(x, rate_hz, self.cutoff_hz, self.order)
        } else {
            zero_phase_lowpass(x, rate_hz, self.cutoff_hz, self.order)
        }
    }
}

/// Causal Butterworth low-pass of order `order`, started at rest on `x[0]`.
pub fn causal_lowpass(x: &[f64], rate_hz: f64, cutoff_hz: f64, order: usize) -> Vec<f64> {
    if x.is_empty() || cutoff_hz >= 0.5 * rate_hz {
        return x.to_vec();
    }
    butterworth(cutoff_hz, rate_hz, order)
        .iter()
        .fold(x.to_vec(), |y, s| s.run(&y))
}

/// Zero-phase Butterworth low-pass of order `2 * sections` (forward and backward).
pub fn filtfilt_lowpass(x: &[f64], rate_hz: f64, cutoff_hz: f64, sections: usize) -> Vec<f64> {
    zero_phase_lowpass(x, rate_hz, cutoff_hz, 2 * sections.max(1))
}

/// Zero-phase Butterworth low-pass: the order-`order` design run forward and backward.
pub fn zero_phase_lowpass(x: &[f64], rate_hz: f64, cutoff_hz: f64, order: usize) -> Vec<f64> {
    if x.len() < 3 || cutoff_hz >= 0.5 * rate_hz {
        return x.to_vec();
    }
    let stages = butterworth(cutoff_hz, rate_hz, order);
    // odd reflection at both ends, as long as the response needs to settle (or the data allow)
    let pad = (3.0 * rate_hz / cutoff_hz).ceil() as usize;
    let pad = pad.min(x.len() - 1);
    let (first, last) = (x[0], x[x.len() - 1]);
    let mut ext: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * first - x[i]).collect();
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * last - x[x.len() - 1 - i]));
    let mut y = ext;
    for s in &stages {
        y = s.run(&y);
    }
    y.reverse();
    for s in &stages {
        y = s.run(&y);
    }
    y.reverse();
    y[pad..pad + x.len()].to_vec()
}

/// A force balance as a spring-mass system (PHYSICS.md section 6): the reading `y` of a true
/// force `x` obeys `y'' + 2 zeta w y' + w^2 y = w^2 x` with `w = 2 pi natural_hz` (unit static
/// gain, resonance of height `1 / (2 zeta)` at `natural_hz`), discretised by the bilinear
/// transform pre-warped at the resonance (so its height and frequency are kept), run causally
/// (a balance lags). This is what the model's output goes through before it is compared.
pub fn balance(x: &[f64], rate_hz: f64, natural_hz: f64, damping_ratio: f64) -> Vec<f64> {
    if x.is_empty() || natural_hz >= 0.5 * rate_hz {
        return x.to_vec();
    }
    Biquad::lowpass(natural_hz, rate_hz, 1.0 / (2.0 * damping_ratio)).run(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Amplitude ratio and phase lag (rad) of a filter's steady response to a sine at `f_hz`.
    fn response(filter: &dyn Fn(&[f64]) -> Vec<f64>, rate: f64, f_hz: f64) -> (f64, f64) {
        let n = (rate * 40.0 / f_hz) as usize;
        let w = 2.0 * std::f64::consts::PI * f_hz;
        let x: Vec<f64> = (0..n).map(|k| (w * k as f64 / rate).sin()).collect();
        let y = filter(&x);
        // project the second half on sin and cos
        let (mut s, mut c) = (0.0, 0.0);
        let half = n / 2;
        let cycles = ((n - half) as f64 * f_hz / rate).floor();
        let m = (cycles * rate / f_hz).round() as usize;
        for (k, v) in y.iter().enumerate().skip(half).take(m) {
            let t = k as f64 / rate;
            s += v * (w * t).sin();
            c += v * (w * t).cos();
        }
        let (s, c) = (2.0 * s / m as f64, 2.0 * c / m as f64);
        (s.hypot(c), -(c.atan2(s)))
    }

    #[test]
    fn the_causal_butterworth_is_3_db_down_and_lags_order_times_45_deg_at_its_cut_off() {
        for order in [1, 2, 3, 4] {
            let (gain, lag) = response(
                &|x: &[f64]| causal_lowpass(x, 1000.0, 30.0, order),
                1000.0,
                30.0,
            );
            assert!(
                (gain - 0.5f64.sqrt()).abs() < 2e-3,
                "order {order}: gain {gain}"
            );
            let expected = order as f64 * std::f64::consts::FRAC_PI_4;
            let off = (lag - expected).rem_euclid(std::f64::consts::TAU);
            let off = off.min(std::f64::consts::TAU - off);
            assert!(off < 0.01, "order {order}: lag {lag} against {expected}");
            // unit gain at rest
            let y = causal_lowpass(&[2.0; 50], 1000.0, 30.0, order);
            assert!((y[49] - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn the_zero_phase_filter_does_not_lag_and_is_6_db_down_at_its_cut_off() {
        for order in [2, 3, 4] {
            let (gain, lag) = response(
                &|x: &[f64]| zero_phase_lowpass(x, 1000.0, 30.0, order),
                1000.0,
                30.0,
            );
            assert!((gain - 0.5).abs() < 2e-3, "order {order}: gain {gain}");
            assert!(lag.abs() < 0.01, "order {order}: lag {lag}");
        }
    }
}
