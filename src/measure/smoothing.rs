//! A penalised smoothing spline of a measured angle that follows each wingbeat: a cubic
//! B-spline on uniform knots, its coefficients penalised by their third differences (the
//! P-spline of Eilers & Marx 1996, Statistical Science 11:89), with the smoothing chosen by
//! generalised cross-validation (Craven & Wahba 1979, Numer. Math. 31:377).
//!
//! For samples `y` at times `t`, design matrix `B` (`B_ij = B_j(t_i)`), third-difference matrix
//! `D`, the coefficients minimise `|y - B c|^2 + lambda |D c|^2`:
//! `c = (BᵀB + lambda DᵀD)^-1 Bᵀ y`. The fitted values are `S y` with the hat matrix
//! `S = B (BᵀB + lambda DᵀD)^-1 Bᵀ`, whose trace is the fit's effective number of parameters,
//! and `lambda` minimises `GCV = n RSS / (n - tr S)^2`.
//!
//! Every `lambda` is solved at once through one eigen-decomposition (the Demmler-Reinsch basis,
//! Demmler & Reinsch 1975, Numer. Math. 24:375): with `BᵀB = L Lᵀ` (Cholesky) and
//! `L^-1 DᵀD L^-ᵀ = U diag(s) Uᵀ`, `c = L^-ᵀ U diag(1 / (1 + lambda s)) Uᵀ L^-1 Bᵀ y` and
//! `tr S = sum 1 / (1 + lambda s)`. A ridge of `1e-9` of `BᵀB`'s mean diagonal keeps the
//! Cholesky defined where a knot interval holds no sample (the penalty decides the coefficient
//! there).
//!
//! The fit is linear in `y`, so the error marker noise of standard deviation `sigma` leaves in the
//! coefficients is exactly `(BᵀB + lambda DᵀD)^-1 Bᵀ sigma z`, `z` standard normal per sample
//! ([`Smoother::coefficient_error`]); `sigma^2 = RSS / (n - tr S)` (Wahba 1983, J. R. Stat. Soc.
//! B 45:133). A wingbeat that differs from the others is followed by the spline, not counted as
//! noise, which a periodic fit must do.

use crate::kinematics::BSplineCurve;
use nalgebra::{DMatrix, DVector};

/// What the smoothing fit needs to turn sample noise into coefficient error.
#[derive(Debug, Clone)]
pub struct Smoother {
    /// Row `i` of the design matrix: its first non-zero column and the four weights.
    rows: Vec<(usize, [f64; 4])>,
    /// Lower Cholesky factor `L` of `BᵀB` (with the ridge).
    l: DMatrix<f64>,
    /// Eigenvectors `U` of `L^-1 DᵀD L^-ᵀ`.
    u: DMatrix<f64>,
    /// `1 / (1 + lambda s_k)` per eigenvector.
    shrink: Vec<f64>,
}

impl Smoother {
    /// `Bᵀ v` for a vector over the samples.
    fn transpose_times(&self, v: &[f64], columns: usize) -> DVector<f64> {
        let mut out = DVector::zeros(columns);
        for (&(j, w), &x) in self.rows.iter().zip(v) {
            for k in 0..4 {
                out[j + k] += w[k] * x;
            }
        }
        out
    }

    /// The coefficients the fit gives for samples `v` (`(BᵀB + lambda DᵀD)^-1 Bᵀ v`).
    pub fn coefficients(&self, v: &[f64]) -> Vec<f64> {
        let k = self.l.nrows();
        let rhs = self.transpose_times(v, k);
        let Some(w) = self.l.solve_lower_triangular(&rhs) else {
            return vec![0.0; k];
        };
        let mut proj = self.u.transpose() * w;
        for (p, s) in proj.iter_mut().zip(&self.shrink) {
            *p *= s;
        }
        let back = &self.u * proj;
        self.l
            .transpose()
            .solve_upper_triangular(&back)
            .map_or_else(|| vec![0.0; k], |c| c.iter().copied().collect())
    }

    /// The coefficients' error from noise `sigma z` on the samples (`z` standard normal, one per
    /// sample).
    pub fn coefficient_error(&self, sigma: f64, z: &[f64]) -> Vec<f64> {
        let noise: Vec<f64> = z.iter().map(|v| sigma * v).collect();
        self.coefficients(&noise)
    }

    /// Number of samples the fit was made from (standard normals per draw).
    pub fn samples(&self) -> usize {
        self.rows.len()
    }
}

/// A smoothing-spline fit of one measured coordinate.
#[derive(Debug, Clone)]
pub struct SmoothingFit {
    /// The fitted curve.
    pub curve: BSplineCurve,
    /// The chosen smoothing, `lambda`.
    pub lambda: f64,
    /// Effective number of parameters, `tr S`.
    pub effective_dof: f64,
    /// The generalised cross-validation score at `lambda`, `n RSS / (n - tr S)^2` (the unit of
    /// `y` squared).
    pub gcv: f64,
    /// The residual standard deviation, `sqrt(RSS / (n - tr S))`.
    pub sigma: f64,
    /// The linear map from sample noise to coefficient error.
    pub smoother: Smoother,
}

/// The normal matrix `BᵀB` of the basis rows (each row's first basis function and its four
/// weights), with a ridge of 1e-9 of its mean diagonal, and the penalty `DᵀD` of the
/// coefficients' third differences, both `k x k`.
fn normal_and_penalty(rows: &[(usize, [f64; 4])], k: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut gram = DMatrix::<f64>::zeros(k, k);
    for &(j, w) in rows {
        for a in 0..4 {
            for b in 0..4 {
                gram[(j + a, j + b)] += w[a] * w[b];
            }
        }
    }
    let ridge = 1e-9 * gram.trace() / k as f64;
    for d in 0..k {
        gram[(d, d)] += ridge;
    }
    // third differences: (D c)_i = -c_i + 3 c_{i+1} - 3 c_{i+2} + c_{i+3}
    let mut penalty = DMatrix::<f64>::zeros(k, k);
    let stencil = [-1.0, 3.0, -3.0, 1.0];
    for i in 0..k.saturating_sub(3) {
        for a in 0..4 {
            for b in 0..4 {
                penalty[(i + a, i + b)] += stencil[a] * stencil[b];
            }
        }
    }
    (gram, penalty)
}

/// Fits a smoothing spline with knots `spacing` apart (or a little closer, to end on the last
/// sample) to `y` at strictly increasing times `t` (at least 4 samples).
pub fn smoothing_spline(t: &[f64], y: &[f64], spacing: f64) -> SmoothingFit {
    let n = t.len();
    let (t0, t1) = (t[0], t[n - 1]);
    let intervals = (((t1 - t0) / spacing).ceil() as usize).max(1);
    let h = (t1 - t0) / intervals as f64;
    let k = intervals + 3;
    let mut curve = BSplineCurve {
        t0,
        spacing: h,
        coefficients: vec![0.0; k],
    };
    let rows: Vec<(usize, [f64; 4])> = t.iter().map(|&ti| curve.weights(ti)).collect();
    let (gram, penalty) = normal_and_penalty(&rows, k);
    let l = gram
        .cholesky()
        .expect("BᵀB with a ridge is positive definite")
        .l();
    // A = L^-1 P L^-ᵀ
    let left = l
        .solve_lower_triangular(&penalty)
        .expect("L is non-singular");
    let a = l
        .solve_lower_triangular(&left.transpose())
        .expect("L is non-singular");
    let a = (&a + a.transpose()) * 0.5;
    let eigen = a.symmetric_eigen();
    let (u, s) = (eigen.eigenvectors, eigen.eigenvalues);
    let mut smoother = Smoother {
        rows,
        l,
        u,
        shrink: vec![1.0; k],
    };
    // the projections of the data, once: Uᵀ L^-1 Bᵀ y
    let rhs = smoother.transpose_times(y, k);
    let w = smoother
        .l
        .solve_lower_triangular(&rhs)
        .expect("L is non-singular");
    let proj = smoother.u.transpose() * w;
    let s_max = s.iter().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let s_min = s
        .iter()
        .copied()
        .filter(|&v| v > 1e-12 * s_max)
        .fold(s_max, f64::min);
    // lambda over the eigenvalues' range and two decades beyond, a quarter decade apart
    let (lo, hi) = ((1.0 / s_max).log10() - 2.0, (1.0 / s_min).log10() + 2.0);
    let steps = ((hi - lo) / 0.25).ceil() as usize;
    let evaluate = |lambda: f64| -> (f64, f64, Vec<f64>) {
        let shrink: Vec<f64> = s
            .iter()
            .map(|&v| 1.0 / (1.0 + lambda * v.max(0.0)))
            .collect();
        let mut p = proj.clone();
        for (pi, sh) in p.iter_mut().zip(&shrink) {
            *pi *= sh;
        }
        let back = &smoother.u * p;
        let c = smoother
            .l
            .transpose()
            .solve_upper_triangular(&back)
            .expect("L is non-singular");
        let rss: f64 = smoother
            .rows
            .iter()
            .zip(y)
            .map(|(&(j, wt), &yi)| {
                let fit: f64 = (0..4).map(|q| wt[q] * c[j + q]).sum();
                (yi - fit).powi(2)
            })
            .sum();
        let trace: f64 = shrink.iter().sum();
        (rss, trace, c.iter().copied().collect())
    };
    let mut best: Option<(f64, f64, f64, f64, Vec<f64>)> = None;
    for step in 0..=steps {
        let lambda = 10f64.powf(lo + step as f64 * (hi - lo) / steps.max(1) as f64);
        let (rss, trace, c) = evaluate(lambda);
        let dof = (n as f64 - trace).max(1.0);
        let gcv = n as f64 * rss / (dof * dof);
        if best.as_ref().is_none_or(|b| gcv < b.0) {
            best = Some((gcv, lambda, rss, trace, c));
        }
    }
    let (gcv, lambda, rss, trace, c) = best.expect("at least one lambda is tried");
    smoother.shrink = s
        .iter()
        .map(|&v| 1.0 / (1.0 + lambda * v.max(0.0)))
        .collect();
    curve.coefficients = c;
    SmoothingFit {
        curve,
        lambda,
        effective_dof: trace,
        gcv,
        sigma: (rss / (n as f64 - trace).max(1.0)).sqrt(),
        smoother,
    }
}
