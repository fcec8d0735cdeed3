//! The wing description (TOML): what each marker is, the rods as marker polylines with their
//! linear densities, the film's outline and surface density, and the weighed mass (seed 001,
//! sections 2.1 and 2.6; the Dove's wing is polyester film on carbon rods). Units are SI, in
//! the field names, as in scene files; unknown fields are rejected.
//!
//! ```toml
//! name = "dove_left_wing"
//! hinge_m = [0.0, 0.0, 0.0]          # a point on the flap axis (the axis is along x)
//! weighed_mass_kg = 6.0e-3           # the wing on the scales, glue included
//!
//! [markers]
//! leading_edge = ["L1", "L2", "L3"]  # root to tip
//! trailing_edge = ["T1", "T2"]       # root to tip
//! crossings = ["C1"]                 # where rods cross inside the wing
//!
//! [film]
//! outline = ["L1", "L2", "L3", "T2", "T1"]   # the film's edge, in order around it
//! surface_density_kg_m2 = 0.025
//!
//! [[rod]]
//! name = "leading"
//! markers = ["L1", "L2", "L3"]
//! linear_density_kg_m = 0.010
//!
//! [aero]                             # optional: the quasi-steady model (`flapsim wing-loads`)
//! strips = 20                        # chordwise strips along the leading edge
//! fit = "dickinson1999"              # or "wang2004"
//! rotational = true                  # Sane & Dickinson's rotational force about the leading edge
//! added_mass = true
//! air_density_kg_m3 = 1.225
//! model = "quasi_steady"             # (default) the blade elements above; or "vortex"
//!
//! [aero.vortex]                      # optional: the vortex lattice (`model = "vortex"`)
//! strips = 12                        # spanwise strips of the lattice
//! elements = 4                       # chordwise elements
//! steps_per_cycle = 68
//! cycles = 3                         # from rest; the last is reported
//! leading_edge_vortex = 1.0          # Polhamus's analogy (0: attached flow)
//! # wake_core_m = 0.007              # default: a tenth of the mean chord
//! # wake_core_growth_m2_s = 2e-3     # default: the core three tenths of it a quarter cycle on
//!
//! [rig]                              # optional: the load cell's low-pass
//! lowpass_hz = 30.0
//! lowpass_order = 2
//! lowpass_phase = "causal"           # (default) a real-time filter; or "zero"
//! ```

use crate::aero::quasi_steady::TranslationalFit;
use crate::measure::filter::LowPass;
use crate::toml_place::{line_col, locate};
use glam::DVec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A wing description that cannot be used: the file, the place and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}{}: {message}", file.display(), line_col.map_or(String::new(), |(l, c)| format!(":{l}:{c}")), field.as_ref().map_or(String::new(), |f| format!(": field `{f}`")))]
pub struct WingError {
    /// The wing description.
    pub file: PathBuf,
    /// 1-based line and column, where known.
    pub line_col: Option<(usize, usize)>,
    /// Dotted field path (`rod[2].markers`), where known.
    pub field: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WingFile {
    name: Option<String>,
    #[expect(dead_code, reason = "free text for the reader of the file")]
    description: Option<String>,
    hinge_m: [f64; 3],
    weighed_mass_kg: f64,
    markers: RolesFile,
    film: FilmFile,
    rod: Vec<RodFile>,
    fit: Option<FitFile>,
    aero: Option<AeroFile>,
    rig: Option<RigFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RolesFile {
    leading_edge: Vec<String>,
    trailing_edge: Vec<String>,
    #[serde(default)]
    crossings: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FilmFile {
    outline: Vec<String>,
    surface_density_kg_m2: f64,
    subdivisions: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RodFile {
    name: String,
    markers: Vec<String>,
    linear_density_kg_m: f64,
    segments: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitFile {
    fourier_order: Option<i64>,
    samples_per_cycle: Option<i64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AeroFile {
    strips: Option<i64>,
    fit: Option<String>,
    rotational: Option<bool>,
    added_mass: Option<bool>,
    air_density_kg_m3: Option<f64>,
    model: Option<String>,
    vortex: Option<LatticeFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeFile {
    strips: Option<i64>,
    elements: Option<i64>,
    steps_per_cycle: Option<i64>,
    cycles: Option<i64>,
    leading_edge_vortex: Option<f64>,
    wake_core_m: Option<f64>,
    wake_core_growth_m2_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RigFile {
    lowpass_hz: Option<f64>,
    lowpass_order: Option<i64>,
    lowpass_phase: Option<String>,
}

/// The quasi-steady blade-element model of the wing's aerodynamic force (`[aero]`,
/// [`super::aero`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroSettings {
    /// Chordwise strips along the span (default 20).
    pub strips: usize,
    /// The translational coefficients (default Dickinson et al. 1999).
    pub fit: TranslationalFit,
    /// Sane & Dickinson's rotational force of the strips pitching about the leading edge
    /// (default on).
    pub rotational: bool,
    /// The added mass of the strips' normal acceleration (default on).
    pub added_mass: bool,
    /// Air density, kg/m^3 (default 1.225, sea level).
    pub air_density_kg_m3: f64,
    /// Which model `flapsim wing-loads` uses (default the quasi-steady blade elements).
    pub model: AeroModelKind,
    /// The vortex lattice's settings (`[aero.vortex]`, used with [`AeroModelKind::Vortex`]).
    pub lattice: LatticeSettings,
}

impl AeroSettings {
    /// Whether the model the description asks for includes the part named `part` (one of
    /// `deform::aero`'s `AERO_PARTS` or `LATTICE_PARTS`): the quasi-steady rotational force and
    /// added mass can be switched off, every other part is always in.
    pub fn includes(&self, part: &str) -> bool {
        match part {
            "rotational" => self.rotational,
            "added_mass" => self.added_mass,
            _ => true,
        }
    }
}

/// The aerodynamic model of the measured wing (`[aero] model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AeroModelKind {
    /// Quasi-steady blade elements ([`super::aero`]).
    QuasiSteady,
    /// The vortex lattice with its free wake ([`super::lattice`]).
    Vortex,
}

/// The vortex lattice on the measured wing (`[aero.vortex]`, [`super::lattice`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSettings {
    /// Spanwise strips (default 12).
    pub strips: usize,
    /// Chordwise elements (default 4).
    pub elements: usize,
    /// Steps a cycle (default 68, twice the seed's 34 frames).
    pub steps_per_cycle: usize,
    /// Cycles from rest, the last reported (default 3).
    pub cycles: usize,
    /// Polhamus's leading-edge suction analogy's strength (default 1; 0 attached flow).
    pub leading_edge_vortex: f64,
    /// The wake's initial core radius, m (default a tenth of the mean chord).
    pub wake_core_m: Option<f64>,
    /// The core's growth `nu_eff`, m^2/s (0: a fixed core; default: the core three tenths of the
    /// mean chord a quarter cycle after it was shed).
    pub wake_core_growth_m2_s: Option<f64>,
}

/// The rig the wing was measured on (`[rig]`): the load cell's low-pass (seed 001: a
/// Butterworth at 30 Hz that runs in real time, so it lags), applied to the model before it is
/// compared with the load cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadCellRig {
    /// The low-pass, or `None` for a load cell read unfiltered.
    pub lowpass: Option<LowPass>,
}

/// What a marker marks (seed 001: seven on the leading edge, five on the trailing edge, five
/// where the stiffeners cross).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MarkerRole {
    /// On the leading edge.
    LeadingEdge,
    /// On the trailing edge.
    TrailingEdge,
    /// Where rods cross inside the wing.
    Crossing,
}

/// The film (membrane): a surface of uniform density bounded by a marker polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    /// Outline markers (indices into [`WingBuild::markers`]), in order around the edge.
    pub outline: Vec<usize>,
    /// Surface density, kg/m^2.
    pub surface_density_kg_m2: f64,
    /// Each triangle of the outline's triangulation is cut into `subdivisions^2` (default 6).
    pub subdivisions: usize,
}

/// One carbon rod: a polyline through markers with a linear density.
#[derive(Debug, Clone, PartialEq)]
pub struct Rod {
    /// Its name in outputs (`leading`, `rib4`).
    pub name: String,
    /// Markers along it (indices into [`WingBuild::markers`]).
    pub markers: Vec<usize>,
    /// Linear density as built, kg/m, before the glue correction.
    pub linear_density_kg_m: f64,
    /// Segments between consecutive markers (default 8).
    pub segments: usize,
}

/// A validated wing description.
#[derive(Debug, Clone, PartialEq)]
pub struct WingBuild {
    /// The file.
    pub path: PathBuf,
    /// Name in outputs (the file stem by default).
    pub name: String,
    /// A point of the flap axis, m (the axis is the rig's `x`).
    pub hinge: DVec3,
    /// The wing's weighed mass, kg.
    pub weighed_mass_kg: f64,
    /// Every marker, leading edge (root to tip) first, then trailing edge, then crossings.
    pub markers: Vec<String>,
    /// The role of each marker.
    pub roles: Vec<MarkerRole>,
    /// The film.
    pub film: Film,
    /// The rods.
    pub rods: Vec<Rod>,
    /// Order of the Fourier series fitted to each coordinate (default 8, seed 001).
    pub fourier_order: usize,
    /// Output instants per cycle (default 500, seed 001).
    pub samples_per_cycle: usize,
    /// The aerodynamic model (`[aero]`).
    pub aero: AeroSettings,
    /// The rig's load cell (`[rig]`).
    pub rig: LoadCellRig,
}

impl WingBuild {
    /// The markers with a role, in file order (the leading edge runs root to tip).
    pub fn with_role(&self, role: MarkerRole) -> Vec<usize> {
        (0..self.markers.len())
            .filter(|&i| self.roles[i] == role)
            .collect()
    }

    /// The rods that run from a leading-edge marker to a trailing-edge marker (the ribs).
    pub fn ribs(&self) -> impl Iterator<Item = &Rod> {
        self.rods.iter().filter(|r| {
            self.roles[r.markers[0]] == MarkerRole::LeadingEdge
                && self.roles[r.markers[r.markers.len() - 1]] == MarkerRole::TrailingEdge
        })
    }

    /// The tip marker: the last on the leading edge.
    pub fn tip(&self) -> usize {
        let le = self.with_role(MarkerRole::LeadingEdge);
        le[le.len() - 1]
    }
}

/// Reads and validates a wing description.
pub fn load_wing(path: &Path) -> Result<WingBuild, WingError> {
    let src = std::fs::read_to_string(path).map_err(|e| WingError {
        file: path.to_path_buf(),
        line_col: None,
        field: None,
        message: format!("cannot read the file: {e}"),
    })?;
    parse_wing(path, &src)
}

/// Errors about one description's fields, located in its text; and the markers named so far.
struct Checker<'a> {
    path: &'a Path,
    src: &'a str,
    markers: Vec<String>,
}

impl Checker<'_> {
    fn at(&self, field: &str, message: String) -> WingError {
        WingError {
            file: self.path.to_path_buf(),
            line_col: locate(self.src, field),
            field: Some(field.to_string()),
            message,
        }
    }

    /// The markers `names` as indices into the markers with roles.
    fn index(&self, names: &[String], field: &str) -> Result<Vec<usize>, WingError> {
        names
            .iter()
            .map(|n| {
                self.markers.iter().position(|m| m == n).ok_or_else(|| {
                    self.at(
                        field,
                        format!("marker `{n}` has no role; name it in [markers] (leading_edge, trailing_edge or crossings)"),
                    )
                })
            })
            .collect()
    }

    fn positive(&self, v: f64, field: &str, what: &str) -> Result<f64, WingError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.at(field, format!("{v} is not a positive {what}")))
        }
    }

    fn count(
        &self,
        v: Option<i64>,
        default: usize,
        field: &str,
        (lo, hi): (i64, i64),
    ) -> Result<usize, WingError> {
        match v {
            None => Ok(default),
            Some(n) if (lo..=hi).contains(&n) => Ok(n as usize),
            Some(n) => Err(self.at(field, format!("{n} is out of range; expected {lo} to {hi}"))),
        }
    }

    /// Every marker with its role, each named once; at least two on the leading edge.
    fn roles(&mut self, roles: &RolesFile) -> Result<Vec<MarkerRole>, WingError> {
        let mut out = Vec::new();
        for (list, role, field) in [
            (
                &roles.leading_edge,
                MarkerRole::LeadingEdge,
                "markers.leading_edge",
            ),
            (
                &roles.trailing_edge,
                MarkerRole::TrailingEdge,
                "markers.trailing_edge",
            ),
            (&roles.crossings, MarkerRole::Crossing, "markers.crossings"),
        ] {
            for name in list {
                if self.markers.contains(name) {
                    return Err(self.at(
                        field,
                        format!("marker `{name}` is named twice; each marker has one role"),
                    ));
                }
                self.markers.push(name.clone());
                out.push(role);
            }
        }
        if roles.leading_edge.len() < 2 {
            return Err(self.at(
                "markers.leading_edge",
                "expected at least two leading-edge markers, root to tip".into(),
            ));
        }
        Ok(out)
    }

    fn film(&self, film: &FilmFile) -> Result<Film, WingError> {
        let outline = self.index(&film.outline, "film.outline")?;
        if outline.len() < 3 {
            return Err(self.at(
                "film.outline",
                "expected at least three markers around the film".into(),
            ));
        }
        if let Some(n) = film
            .outline
            .iter()
            .enumerate()
            .find_map(|(i, n)| film.outline[..i].contains(n).then_some(n))
        {
            return Err(self.at(
                "film.outline",
                format!("marker `{n}` appears twice in the outline"),
            ));
        }
        Ok(Film {
            outline,
            surface_density_kg_m2: self.positive(
                film.surface_density_kg_m2,
                "film.surface_density_kg_m2",
                "surface density in kg/m^2",
            )?,
            subdivisions: self.count(film.subdivisions, 6, "film.subdivisions", (1, 64))?,
        })
    }

    fn aero(&self, aero: Option<&AeroFile>) -> Result<AeroSettings, WingError> {
        let fit = match aero.and_then(|a| a.fit.as_deref()) {
            None | Some("dickinson1999") => TranslationalFit::Dickinson1999,
            Some("wang2004") => TranslationalFit::Wang2004,
            Some(other) => {
                return Err(self.at(
                    "aero.fit",
                    format!("\"{other}\"; expected \"dickinson1999\" or \"wang2004\""),
                ));
            }
        };
        Ok(AeroSettings {
            strips: self.count(aero.and_then(|a| a.strips), 20, "aero.strips", (1, 1000))?,
            fit,
            rotational: aero.and_then(|a| a.rotational).unwrap_or(true),
            added_mass: aero.and_then(|a| a.added_mass).unwrap_or(true),
            air_density_kg_m3: match aero.and_then(|a| a.air_density_kg_m3) {
                None => 1.225,
                Some(v) => self.positive(v, "aero.air_density_kg_m3", "density in kg/m^3")?,
            },
            model: match aero.and_then(|a| a.model.as_deref()) {
                None | Some("quasi_steady") => AeroModelKind::QuasiSteady,
                Some("vortex") => AeroModelKind::Vortex,
                Some(other) => {
                    return Err(self.at(
                        "aero.model",
                        format!("\"{other}\"; expected \"quasi_steady\" or \"vortex\""),
                    ));
                }
            },
            lattice: self.lattice(aero.and_then(|a| a.vortex.as_ref()))?,
        })
    }

    fn lattice(&self, v: Option<&LatticeFile>) -> Result<LatticeSettings, WingError> {
        let optional_positive = |x: Option<f64>, field: &str, what: &str| {
            x.map(|x| self.positive(x, field, what)).transpose()
        };
        let leading_edge_vortex = match v.and_then(|v| v.leading_edge_vortex) {
            None => 1.0,
            Some(k) if k.is_finite() && (0.0..=1.0).contains(&k) => k,
            Some(k) => {
                return Err(self.at(
                    "aero.vortex.leading_edge_vortex",
                    format!("{k} is out of range; expected 0 to 1"),
                ));
            }
        };
        Ok(LatticeSettings {
            strips: self.count(v.and_then(|v| v.strips), 12, "aero.vortex.strips", (1, 200))?,
            elements: self.count(
                v.and_then(|v| v.elements),
                4,
                "aero.vortex.elements",
                (1, 50),
            )?,
            steps_per_cycle: self.count(
                v.and_then(|v| v.steps_per_cycle),
                68,
                "aero.vortex.steps_per_cycle",
                (8, 2000),
            )?,
            cycles: self.count(v.and_then(|v| v.cycles), 3, "aero.vortex.cycles", (1, 20))?,
            leading_edge_vortex,
            wake_core_m: optional_positive(
                v.and_then(|v| v.wake_core_m),
                "aero.vortex.wake_core_m",
                "radius in m",
            )?,
            wake_core_growth_m2_s: match v.and_then(|v| v.wake_core_growth_m2_s) {
                Some(nu) if !(nu.is_finite() && nu >= 0.0) => {
                    return Err(self.at(
                        "aero.vortex.wake_core_growth_m2_s",
                        format!(
                            "{nu} is not a non-negative eddy viscosity in m^2/s (0: a fixed core)"
                        ),
                    ));
                }
                nu => nu,
            },
        })
    }

    fn rig(&self, rig: Option<&RigFile>) -> Result<LoadCellRig, WingError> {
        let Some(r) = rig else {
            return Ok(LoadCellRig { lowpass: None });
        };
        let order = self.count(r.lowpass_order, 2, "rig.lowpass_order", (1, 12))?;
        let causal = match r.lowpass_phase.as_deref() {
            None | Some("causal") => true,
            Some("zero") => false,
            Some(other) => {
                return Err(self.at(
                    "rig.lowpass_phase",
                    format!("\"{other}\"; expected \"causal\" or \"zero\""),
                ));
            }
        };
        let lowpass = match r.lowpass_hz {
            None if r.lowpass_order.is_some() || r.lowpass_phase.is_some() => {
                return Err(self.at(
                    "rig",
                    "a low-pass order or phase without `lowpass_hz`; give its cut-off in Hz".into(),
                ));
            }
            None => None,
            Some(hz) => Some(LowPass {
                cutoff_hz: self.positive(hz, "rig.lowpass_hz", "cut-off in Hz")?,
                order,
                causal,
            }),
        };
        Ok(LoadCellRig { lowpass })
    }

    fn rods(&self, rods: &[RodFile]) -> Result<Vec<Rod>, WingError> {
        if rods.is_empty() {
            return Err(self.at("rod", "expected at least one [[rod]]".into()));
        }
        let mut out: Vec<Rod> = Vec::new();
        for (i, r) in rods.iter().enumerate() {
            let field = |f: &str| format!("rod[{i}].{f}");
            if out.iter().any(|o| o.name == r.name) || r.name.is_empty() {
                return Err(self.at(
                    &field("name"),
                    format!("rod name `{}` is empty or taken", r.name),
                ));
            }
            let markers = self.index(&r.markers, &field("markers"))?;
            if markers.len() < 2 || markers.windows(2).any(|w| w[0] == w[1]) {
                return Err(self.at(
                    &field("markers"),
                    "expected at least two markers along the rod, none repeated in a row".into(),
                ));
            }
            out.push(Rod {
                name: r.name.clone(),
                markers,
                linear_density_kg_m: self.positive(
                    r.linear_density_kg_m,
                    &field("linear_density_kg_m"),
                    "linear density in kg/m",
                )?,
                segments: self.count(r.segments, 8, &field("segments"), (1, 256))?,
            });
        }
        Ok(out)
    }
}

/// Validates a wing description's text (`path` names it in errors).
pub fn parse_wing(path: &Path, src: &str) -> Result<WingBuild, WingError> {
    let file: WingFile = toml::from_str(src).map_err(|e| WingError {
        file: path.to_path_buf(),
        line_col: e.span().map(|s| line_col(src, s.start)),
        field: None,
        message: e.message().to_string(),
    })?;
    let mut c = Checker {
        path,
        src,
        markers: Vec::new(),
    };
    let roles = c.roles(&file.markers)?;
    let weighed_mass_kg = c.positive(file.weighed_mass_kg, "weighed_mass_kg", "mass in kg")?;
    if file.hinge_m.iter().any(|v| !v.is_finite()) {
        return Err(c.at("hinge_m", "expected three finite numbers, m".into()));
    }
    let film = c.film(&file.film)?;
    let rods = c.rods(&file.rod)?;
    let fit = file.fit.as_ref();
    let fourier_order = c.count(
        fit.and_then(|f| f.fourier_order),
        8,
        "fit.fourier_order",
        (1, 40),
    )?;
    let samples_per_cycle = c.count(
        fit.and_then(|f| f.samples_per_cycle),
        500,
        "fit.samples_per_cycle",
        (8, 100_000),
    )?;
    let aero = c.aero(file.aero.as_ref())?;
    let rig = c.rig(file.rig.as_ref())?;
    Ok(WingBuild {
        path: path.to_path_buf(),
        name: file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("wing".into(), |s| s.to_string_lossy().into_owned())
        }),
        hinge: DVec3::from_array(file.hinge_m),
        weighed_mass_kg,
        markers: c.markers,
        roles,
        film,
        rods,
        fourier_order,
        samples_per_cycle,
        aero,
        rig,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
hinge_m = [0.0, 0.0, 0.0]
weighed_mass_kg = 1e-3
[markers]
leading_edge = ["L1", "L2"]
trailing_edge = ["T1", "T2"]
[film]
outline = ["L1", "L2", "T2", "T1"]
surface_density_kg_m2 = 0.02
[[rod]]
name = "leading"
markers = ["L1", "L2"]
linear_density_kg_m = 0.01
[[rod]]
name = "rib"
markers = ["L2", "T2"]
linear_density_kg_m = 0.002
"#;

    #[test]
    fn a_description_is_read_with_roles_ribs_and_defaults() {
        let w = parse_wing(Path::new("w.toml"), GOOD).unwrap();
        assert_eq!(w.markers, ["L1", "L2", "T1", "T2"]);
        assert_eq!(w.tip(), 1);
        assert_eq!(
            w.ribs().map(|r| r.name.as_str()).collect::<Vec<_>>(),
            ["rib"]
        );
        assert_eq!(
            (w.fourier_order, w.samples_per_cycle, w.film.subdivisions),
            (8, 500, 6)
        );
        assert_eq!(w.name, "w");
        assert_eq!(
            (
                w.aero.strips,
                w.aero.fit,
                w.aero.rotational,
                w.aero.added_mass
            ),
            (20, TranslationalFit::Dickinson1999, true, true)
        );
        assert_eq!(w.rig.lowpass, None);
        let with_rig = parse_wing(
            Path::new("w.toml"),
            &format!("{GOOD}[rig]\nlowpass_hz = 30.0\n"),
        )
        .unwrap();
        assert_eq!(
            with_rig.rig.lowpass,
            Some(LowPass {
                cutoff_hz: 30.0,
                order: 2,
                causal: true
            })
        );
    }

    #[test]
    fn errors_name_the_file_line_and_field() {
        let cases = [
            (GOOD.replace("1e-3", "-1e-3"), "field `weighed_mass_kg`"),
            (
                GOOD.replace(r#"["L2", "T2"]"#, r#"["L2", "X9"]"#),
                "marker `X9` has no role",
            ),
            (
                GOOD.replace(r#"name = "rib""#, r#"name = "leading""#),
                "field `rod[1].name`",
            ),
            (GOOD.replace("hinge_m", "hinge"), "unknown field `hinge`"),
            (
                format!("{GOOD}[aero]\nfit = \"robofly\"\n"),
                "field `aero.fit`: \"robofly\"; expected",
            ),
            (
                format!("{GOOD}[aero]\nstrips = 0\n"),
                "field `aero.strips`: 0 is out of range",
            ),
            (
                format!("{GOOD}[rig]\nlowpass_hz = 30.0\nlowpass_phase = \"late\"\n"),
                "field `rig.lowpass_phase`",
            ),
            (
                format!("{GOOD}[rig]\nlowpass_order = 4\n"),
                "without `lowpass_hz`",
            ),
            (
                GOOD.replace(
                    r#"trailing_edge = ["T1", "T2"]"#,
                    r#"trailing_edge = ["T1", "L1"]"#,
                ),
                "named twice",
            ),
        ];
        for (text, expected) in cases {
            let e = parse_wing(Path::new("w.toml"), &text).unwrap_err();
            let s = e.to_string();
            assert!(s.starts_with("w.toml:"), "{s}");
            assert!(e.line_col.is_some(), "{s}");
            assert!(s.contains(expected), "{s}\n  expected: {expected}");
        }
    }
}
