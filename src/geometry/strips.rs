//! Spanwise strips of a planform: the elements of the strip (blade-element) methods.

use super::planform::Planform;

/// One spanwise strip, described in the (left) wing frame by the rectangle of equal area and
/// equal chordwise centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Spanwise position of the strip's centroid, m.
    pub y_mid: f64,
    /// Chordwise position of the strip's centroid, m (the mid-chord of the equivalent rectangle).
    pub x_mid: f64,
    /// Spanwise width, m.
    pub width: f64,
    /// Mean chord `area / width`, m.
    pub chord: f64,
    /// Area, m^2.
    pub area: f64,
}

impl Strip {
    /// Leading-edge x of the equivalent rectangle.
    pub fn x_leading_edge(&self) -> f64 {
        self.x_mid + 0.5 * self.chord
    }
}

/// Cuts the planform into `n` strips of equal width from the root (y = 0) to the tip; strips with
/// no area (a notch) are dropped. Areas sum to the planform area exactly (clipping is exact).
pub fn strips(planform: &Planform, n: usize) -> Vec<Strip> {
    let span = planform.span();
    let dy = span / n as f64;
    (0..n)
        .filter_map(|i| {
            let y0 = dy * i as f64;
            let band = planform.clip_band(y0, y0 + dy);
            let m = super::planform::polygon_moments(&band);
            (m.area > 0.0).then(|| Strip {
                y_mid: m.centroid[1],
                x_mid: m.centroid[0],
                width: dy,
                chord: m.area / dy,
                area: m.area,
            })
        })
        .collect()
}
