//! Zero-phase Butterworth low-pass filtering (the rig's 30 Hz filter, applied to measurements
//! and, identically, to the model's output).
//!
//! A second-order section designed by the bilinear transform with frequency pre-warping
//! (Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., 7.1.2), cascaded for order
//! 2 n (each section a Butterworth pole pair, Q_k = 1 / (2 cos((2k - 1) pi / (4n)))), run forward
//! and then backward (zero phase, squared magnitude: -6 dB at the cut-off), with the ends padded
//! by odd reflection so that the edges carry no start-up transient (Gustafsson, IEEE Trans.
//! Signal Process. 44, 1996, discusses the choice; odd reflection is the common one).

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

/// Zero-phase Butterworth low-pass of order `2 * sections` (forward and backward).
pub fn filtfilt_lowpass(x: &[f64], rate_hz: f64, cutoff_hz: f64, sections: usize) -> Vec<f64> {
    if x.len() < 3 || cutoff_hz >= 0.5 * rate_hz {
        return x.to_vec();
    }
    let n = sections.max(1);
    let stages: Vec<Biquad> = (1..=n)
        .map(|k| {
            let q =
                1.0 / (2.0 * ((2 * k - 1) as f64 * std::f64::consts::PI / (4 * n) as f64).cos());
            Biquad::lowpass(cutoff_hz, rate_hz, q)
        })
        .collect();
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
