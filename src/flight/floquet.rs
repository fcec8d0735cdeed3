//! Floquet stability of a periodic orbit: the monodromy matrix (the Jacobian of the Poincare
//! map `x(0) -> x(T)`) by central finite differences, its eigenvalues (the Floquet
//! multipliers) and eigenvectors. A periodic orbit is asymptotically stable when every
//! multiplier lies inside the unit circle (Floquet 1883; e.g. Guckenheimer & Holmes, *Nonlinear
//! Oscillations, Dynamical Systems, and Bifurcations of Vector Fields*, 1983, section 1.5).

use nalgebra::{Complex, DMatrix, DVector};
use rayon::prelude::*;

/// A Poincare map: the state after one period from the state `x0`, or why it failed (`E`).
pub type PoincareMap<'a, E> = dyn Fn(&[f64]) -> Result<Vec<f64>, E> + Sync + 'a;

/// Why the monodromy matrix could not be formed.
#[derive(Debug, thiserror::Error)]
pub enum MonodromyError<E: std::error::Error + 'static> {
    /// The map failed from a perturbed start.
    #[error("perturbing state {state}: {source}")]
    Map {
        /// The index of the perturbed state.
        state: usize,
        /// The map's error.
        source: E,
    },
    /// The map returned a state of another length.
    #[error("the map returned {returned} states for {expected}")]
    Length {
        /// States returned.
        returned: usize,
        /// States in the start.
        expected: usize,
    },
}

/// The monodromy matrix `dP/dx` at `x0` by central differences, column `j` with step `steps[j]`
/// (error O(step^2)); the columns are evaluated in parallel.
pub fn monodromy<E: std::error::Error + Send>(
    map: &PoincareMap<E>,
    x0: &[f64],
    steps: &[f64],
) -> Result<DMatrix<f64>, MonodromyError<E>> {
    let n = x0.len();
    let columns: Vec<Result<Vec<f64>, E>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let mut plus = x0.to_vec();
            let mut minus = x0.to_vec();
            plus[j] += steps[j];
            minus[j] -= steps[j];
            let (a, b) = (map(&plus)?, map(&minus)?);
            Ok(a.iter()
                .zip(&b)
                .map(|(p, m)| (p - m) / (2.0 * steps[j]))
                .collect())
        })
        .collect();
    let mut m = DMatrix::zeros(n, n);
    for (j, c) in columns.into_iter().enumerate() {
        let c = c.map_err(|source| MonodromyError::Map { state: j, source })?;
        if c.len() != n {
            return Err(MonodromyError::Length {
                returned: c.len(),
                expected: n,
            });
        }
        for i in 0..n {
            m[(i, j)] = c[i];
        }
    }
    Ok(m)
}

/// A Floquet multiplier and its mode.
#[derive(Debug, Clone)]
pub struct Multiplier {
    /// The eigenvalue of the monodromy matrix.
    pub value: Complex<f64>,
    /// Its eigenvector, normalised to unit length with its largest component real.
    pub mode: Vec<Complex<f64>>,
}

/// The multipliers of a monodromy matrix, largest modulus first, with their eigenvectors (by
/// inverse iteration on `M - mu I`).
pub fn multipliers(m: &DMatrix<f64>) -> Vec<Multiplier> {
    let n = m.nrows();
    let mut values: Vec<Complex<f64>> = m.clone().complex_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let mc: DMatrix<Complex<f64>> = m.map(|x| Complex::new(x, 0.0));
    values
        .into_iter()
        .map(|mu| {
            // a shift a little off the eigenvalue keeps the system solvable
            let shift = mu + Complex::new(1e-10 * (1.0 + mu.norm()), 1e-10 * (1.0 + mu.norm()));
            let a = &mc - DMatrix::from_diagonal_element(n, n, shift);
            let lu = a.lu();
            let mut v = DVector::from_element(n, Complex::new(1.0, 0.3));
            for _ in 0..3 {
                if let Some(x) = lu.solve(&v) {
                    let norm = x.norm();
                    if norm > 0.0 && norm.is_finite() {
                        v = x / Complex::new(norm, 0.0);
                    }
                }
            }
            let big = v
                .iter()
                .copied()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()));
            if let Some(b) = big.filter(|b| b.norm() > 0.0) {
                let phase = b / b.norm();
                v = v.map(|x| x / phase);
            }
            Multiplier {
                value: mu,
                mode: v.iter().copied().collect(),
            }
        })
        .collect()
}

/// A multiplier's mode in words: the states it moves most, with their relative amplitude and
/// phase, e.g. `theta_t 1.00, x_dot 0.62 (in phase)`.
pub fn describe_mode(names: &[String], mode: &[Complex<f64>], scale: &[f64]) -> String {
    // compare the states in the units of their typical size
    let scaled: Vec<Complex<f64>> = mode
        .iter()
        .zip(scale)
        .map(|(v, s)| v / if *s > 0.0 { *s } else { 1.0 })
        .collect();
    let largest = scaled.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if largest == 0.0 {
        return "no mode".into();
    }
    let lead = scaled
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or_default();
    let mut parts: Vec<(f64, String)> = scaled
        .iter()
        .zip(names)
        .filter(|(c, _)| c.norm() >= 0.25 * largest)
        .map(|(c, n)| {
            let rel = c / lead;
            let phase = rel.arg().to_degrees();
            let how = if phase.abs() < 30.0 {
                "in phase".to_string()
            } else if phase.abs() > 150.0 {
                "in opposition".to_string()
            } else {
                format!("{phase:+.0} deg")
            };
            (c.norm(), format!("{n} {:.2} ({how})", c.norm() / largest))
        })
        .collect();
    parts.sort_by(|a, b| b.0.total_cmp(&a.0));
    parts
        .into_iter()
        .map(|p| p.1)
        .collect::<Vec<_>>()
        .join(", ")
}
