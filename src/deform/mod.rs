//! Measured deforming wings (seed 001, Yang et al. 2022, the Dove flapping-wing MAV): the tracked
//! markers of one flexible wing and its build give the wing's motion everywhere and the inertial
//! force of its deformation, part by part.
//!
//! The data flow, one way:
//! 1. [`markers`]: the markers CSV (`t`, the Hall sensor's `flap`, `<marker>_x/_y/_z`) into SI;
//!    [`wing`]: the wing description (marker roles, rods, film, weighed mass);
//! 2. [`fit`]: the period from the flap angle, the phase origin at its maximum, an order-8
//!    Fourier series per marker coordinate (positions, velocities, accelerations analytic);
//! 3. [`map`]: the thin-plate spline from the markers' reference positions (t/T = 0) to any
//!    material point of the wing;
//! 4. [`mass`]: the film's triangles and the rods' segments as particles, with the glue
//!    correction;
//! 5. [`inertia`]: `-sum m a` per part over the cycle; [`shape`]: the ribs' twist and the
//!    flapping expansion; [`report`]: the summary (the seed's Tables 3 and 4) and the files.

pub mod aero;
pub mod fit;
pub mod inertia;
pub mod lattice;
pub mod map;
pub mod markers;
pub mod mass;
pub mod report;
pub mod shape;
pub mod wing;

use crate::measure::MeasureError;
use glam::DVec3;
use std::path::Path;

/// Why a deforming wing cannot be built from its files.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeformError {
    /// The markers file.
    #[error(transparent)]
    Markers(#[from] MeasureError),
    /// The wing description.
    #[error(transparent)]
    Wing(#[from] wing::WingError),
    /// A marker of the description is not in the markers file, or the other way round.
    #[error("{wing}: marker `{marker}` {problem} {markers}")]
    Mismatch {
        /// The wing description.
        wing: String,
        /// The markers file.
        markers: String,
        /// The marker.
        marker: String,
        /// What is wrong.
        problem: &'static str,
    },
    /// The fits in time.
    #[error(transparent)]
    Fit(#[from] fit::FitError),
    /// The map in space.
    #[error("{file}: {source}")]
    Map {
        /// The markers file.
        file: String,
        /// Why.
        source: map::MapError,
    },
    /// The mass model.
    #[error(transparent)]
    Mass(#[from] mass::MassError),
}

/// A measured deforming wing: its build, its markers' motion, the map and the mass model.
#[derive(Debug, Clone)]
pub struct DeformingWing {
    /// The wing description.
    pub build: wing::WingBuild,
    /// The stroke: period, phase origin, flap angle.
    pub stroke: fit::Stroke,
    /// Each marker's fitted motion, in the build's marker order.
    pub motions: Vec<fit::MarkerMotion>,
    /// The map from the markers to material points.
    pub map: map::SurfaceMap,
    /// The particles.
    pub masses: mass::WingMasses,
    /// The vortex lattice's last run and what it was run with ([`lattice::cached_cycle`]): a
    /// summary and a load cell's comparison ask for the same cycle at different instants.
    lattice_run: std::sync::OnceLock<(wing::LatticeSettings, f64, lattice::LatticeCycle)>,
}

impl DeformingWing {
    /// Reads a wing description and its markers file and builds everything from them.
    pub fn load(wing_path: &Path, markers_path: &Path) -> Result<Self, DeformError> {
        let build = wing::load_wing(wing_path)?;
        let tracks = markers::read_markers(markers_path)?;
        Self::new(build, &tracks)
    }

    /// Builds the wing from a validated description and read tracks.
    pub fn new(
        build: wing::WingBuild,
        tracks: &markers::MarkerTracks,
    ) -> Result<Self, DeformError> {
        let mismatch = |marker: &str, problem| DeformError::Mismatch {
            wing: build.path.display().to_string(),
            markers: tracks.path.display().to_string(),
            marker: marker.to_string(),
            problem,
        };
        if let Some(m) = build.markers.iter().find(|m| tracks.marker(m).is_none()) {
            return Err(mismatch(m, "has no columns in"));
        }
        if let Some(m) = tracks
            .markers
            .iter()
            .find(|m| !build.markers.contains(&m.name))
        {
            return Err(mismatch(&m.name, "has no role here but columns in"));
        }
        let order = build.fourier_order;
        let stroke = fit::stroke(tracks, order)?;
        let motions = fit::fit_markers(tracks, &build.markers, &stroke, order)?;
        let t0 = stroke.time_at(0.0);
        let reference: Vec<DVec3> = motions.iter().map(|m| m.at(t0)[0]).collect();
        let map = map::SurfaceMap::new(&reference, &build.markers).map_err(|source| {
            DeformError::Map {
                file: tracks.path.display().to_string(),
                source,
            }
        })?;
        let masses = mass::discretise(&build, &map, &reference)?;
        Ok(Self {
            build,
            stroke,
            motions,
            map,
            masses,
            lattice_run: std::sync::OnceLock::new(),
        })
    }

    /// The markers' positions, velocities and accelerations at phase `phase` (t/T).
    pub fn markers_at(&self, phase: f64) -> Vec<[DVec3; 3]> {
        let t = self.stroke.time_at(phase);
        self.motions.iter().map(|m| m.at(t)).collect()
    }
}
