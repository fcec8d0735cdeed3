//! The map from the markers to any point of the wing (seed 001, section 2.4: the surface mesh is
//! carried from the reference instant to every other by radial basis functions on the markers).
//!
//! A material point of the wing is named by its coordinates `(u, v)` in the best-fit plane of
//! the markers at the reference instant (t/T = 0). Its position at any instant is a thin-plate
//! spline in `(u, v)` with a linear polynomial term, interpolating the markers' positions:
//! `X(u, v) = sum_j lambda_j phi(|(u, v) - (u_j, v_j)|) + c_0 + c_1 u + c_2 v`,
//! `phi(r) = r^2 ln r`, with `sum_j lambda_j = sum_j lambda_j u_j = sum_j lambda_j v_j = 0`
//! (Duchon 1977, "Splines minimizing rotation-invariant semi-norms in Sobolev spaces"; Wahba,
//! *Spline Models for Observational Data*, 1990, section 2.4; its use for moving meshes:
//! de Boer, van der Schoot & Bijl 2007, Comput. Struct. 85:784). The interpolant is linear in
//! the markers' positions, so it is written once per material point as weights `w_j(u, v)`,
//! `X = sum_j w_j x_j`, and velocities and accelerations are the same weights on the markers'
//! fitted velocities and accelerations. The weights reproduce constants and linear functions
//! exactly (`sum w_j = 1`, `sum w_j (u_j, v_j) = (u, v)`), so markers moving rigidly move every
//! mapped point rigidly, to round-off.

use glam::DVec3;
use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen};

/// Why a set of markers cannot carry a map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// Fewer than three markers, or all on one line: a linear term in two coordinates is not
    /// determined.
    #[error(
        "the reference markers are fewer than three or lie on one line; the map needs a surface"
    )]
    Degenerate,
    /// Two markers at one place at the reference instant.
    #[error("markers `{0}` and `{1}` are at one place at the reference instant")]
    Coincident(String, String),
}

/// The thin-plate spline kernel `r^2 ln r` (zero at `r = 0`).
fn kernel(r: f64) -> f64 {
    if r > 0.0 { r * r * r.ln() } else { 0.0 }
}

/// The markers' reference plane and the factored interpolation system.
#[derive(Debug, Clone)]
pub struct SurfaceMap {
    /// Centroid of the reference markers, m.
    pub origin: DVec3,
    /// In-plane unit axes (`u`, `v`) and the plane's normal.
    pub axes: [DVec3; 3],
    /// The markers' `(u, v)`, m.
    pub centres: Vec<[f64; 2]>,
    system: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl SurfaceMap {
    /// The map on the markers' reference positions `reference` (names for messages). The plane
    /// is the one of least squares (the covariance's two largest eigenvectors); `u` is the
    /// in-plane direction nearest the rig's `y` (root to tip), the normal has a positive `z`.
    pub fn new(reference: &[DVec3], names: &[String]) -> Result<Self, MapError> {
        let n = reference.len();
        if n < 3 {
            return Err(MapError::Degenerate);
        }
        let origin = reference.iter().copied().sum::<DVec3>() / n as f64;
        let mut cov = Matrix3::<f64>::zeros();
        for p in reference {
            let d = *p - origin;
            let d = nalgebra::Vector3::new(d.x, d.y, d.z);
            cov += d * d.transpose();
        }
        let eig = SymmetricEigen::new(cov);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let col = |i: usize| {
            let c = eig.eigenvectors.column(order[i]);
            DVec3::new(c[0], c[1], c[2])
        };
        let scale = eig.eigenvalues[order[0]].max(f64::MIN_POSITIVE);
        if eig.eigenvalues[order[1]] <= 1e-12 * scale {
            return Err(MapError::Degenerate);
        }
        let mut normal = col(0).cross(col(1)).normalize();
        if normal.z < 0.0 {
            normal = -normal;
        }
        // u: the rig's y projected on the plane (or the first principal axis if y is normal to it)
        let y_in_plane = DVec3::Y - normal * normal.dot(DVec3::Y);
        let u = if y_in_plane.length() > 1e-6 {
            y_in_plane.normalize()
        } else {
            col(0)
        };
        let v = normal.cross(u);
        let centres: Vec<[f64; 2]> = reference
            .iter()
            .map(|p| [(*p - origin).dot(u), (*p - origin).dot(v)])
            .collect();
        for i in 0..n {
            for j in 0..i {
                let d = (centres[i][0] - centres[j][0]).hypot(centres[i][1] - centres[j][1]);
                if d <= 1e-9 * scale.sqrt() {
                    return Err(MapError::Coincident(names[j].clone(), names[i].clone()));
                }
            }
        }
        let mut a = DMatrix::<f64>::zeros(n + 3, n + 3);
        for i in 0..n {
            for j in 0..n {
                let d = (centres[i][0] - centres[j][0]).hypot(centres[i][1] - centres[j][1]);
                a[(i, j)] = kernel(d);
            }
            for (k, p) in [1.0, centres[i][0], centres[i][1]].into_iter().enumerate() {
                a[(i, n + k)] = p;
                a[(n + k, i)] = p;
            }
        }
        Ok(Self {
            origin,
            axes: [u, v, normal],
            centres,
            system: a.lu(),
        })
    }

    /// `(u, v)` of a point (its projection on the reference plane).
    pub fn uv(&self, p: DVec3) -> [f64; 2] {
        let d = p - self.origin;
        [d.dot(self.axes[0]), d.dot(self.axes[1])]
    }

    /// The weights `w_j` of the markers at material point `uv`: its position is
    /// `sum_j w_j x_j` for marker positions `x_j` at any instant.
    pub fn weights(&self, uv: [f64; 2]) -> Vec<f64> {
        let n = self.centres.len();
        let mut b = DVector::<f64>::zeros(n + 3);
        for (j, c) in self.centres.iter().enumerate() {
            b[j] = kernel((uv[0] - c[0]).hypot(uv[1] - c[1]));
        }
        b[n] = 1.0;
        b[n + 1] = uv[0];
        b[n + 2] = uv[1];
        // The system is symmetric, so the weights are A^-1 b restricted to the markers.
        let x = self
            .system
            .solve(&b)
            .expect("a map whose markers span a surface has a regular system");
        x.as_slice()[..n].to_vec()
    }
}

/// `sum_j w_j x_j`.
pub fn apply(weights: &[f64], points: &[DVec3]) -> DVec3 {
    weights.iter().zip(points).map(|(w, p)| *w * *p).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn markers() -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 0.1, 0.01),
            DVec3::new(0.0, 0.3, -0.02),
            DVec3::new(-0.1, 0.05, 0.0),
            DVec3::new(-0.08, 0.25, 0.01),
            DVec3::new(-0.05, 0.15, 0.005),
        ]
    }

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("M{i}")).collect()
    }

    #[test]
    fn the_weights_interpolate_and_reproduce_linear_fields() {
        let m = markers();
        let map = SurfaceMap::new(&m, &names(m.len())).unwrap();
        for (j, c) in map.centres.iter().enumerate() {
            let w = map.weights(*c);
            for (k, wk) in w.iter().enumerate() {
                assert!((wk - f64::from(j == k)).abs() < 1e-12, "{j} {k} {wk}");
            }
        }
        let uv = [0.11, -0.03];
        let w = map.weights(uv);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        let su: f64 = w.iter().zip(&map.centres).map(|(w, c)| w * c[0]).sum();
        let sv: f64 = w.iter().zip(&map.centres).map(|(w, c)| w * c[1]).sum();
        assert!((su - uv[0]).abs() < 1e-13 && (sv - uv[1]).abs() < 1e-13);
    }

    #[test]
    fn collinear_or_coincident_markers_are_refused() {
        let line: Vec<DVec3> = (0..4)
            .map(|i| DVec3::new(0.0, 0.1 * i as f64, 0.0))
            .collect();
        assert_eq!(
            SurfaceMap::new(&line, &names(4)).unwrap_err(),
            MapError::Degenerate
        );
        let mut m = markers();
        m[3] = m[1];
        assert!(matches!(
            SurfaceMap::new(&m, &names(m.len())).unwrap_err(),
            MapError::Coincident(..)
        ));
    }
}
