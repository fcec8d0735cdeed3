//! The results of a deforming wing as files: the inertial force per part over the cycle
//! (`inertia.csv`), the ribs' twist (`twist.csv`) and a summary (`summary.json`) with the means,
//! peaks and their phases per part (the seed's Tables 3 and 4 report means in gram-force; both
//! units are given), the masses and the glue factor, the fits' residuals and the expansion.

use super::DeformingWing;
use super::aero::AeroSeries;
use super::inertia::InertiaSeries;
use super::mass::PartKind;
use super::shape::{Expansion, RibTwist};
use super::wing::AeroSettings;
use crate::aero::quasi_steady::TranslationalFit;
use serde::Serialize;
use std::path::{Path, PathBuf};

use crate::measure::units::GRAM_FORCE_N;

/// Mean, extremes with their phases, and RMS of one channel over the cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ChannelStats {
    /// Cycle mean, N.
    pub mean_n: f64,
    /// Cycle mean in gram-force (the seed's unit).
    pub mean_gf: f64,
    /// Largest value, N.
    pub max_n: f64,
    /// Its phase, t/T.
    pub phase_of_max: f64,
    /// Smallest value, N.
    pub min_n: f64,
    /// Its phase, t/T.
    pub phase_of_min: f64,
    /// Root mean square, N.
    pub rms_n: f64,
}

impl ChannelStats {
    /// The statistics of `values` at `phase`.
    pub fn of(phase: &[f64], values: &[f64]) -> Self {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let (imax, imin) = (0..values.len()).fold((0, 0), |(a, b), i| {
            (
                if values[i] > values[a] { i } else { a },
                if values[i] < values[b] { i } else { b },
            )
        });
        Self {
            mean_n: mean,
            mean_gf: mean / GRAM_FORCE_N,
            max_n: values[imax],
            phase_of_max: phase[imax],
            min_n: values[imin],
            phase_of_min: phase[imin],
            rms_n: (values.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
        }
    }
}

/// A part's mass and its inertial force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartSummary {
    /// `film` or the rod's name.
    pub name: String,
    /// Film or rod (none for the whole wing).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kind: Option<PartKind>,
    /// Mass as described (rods before the glue correction), kg.
    pub nominal_mass_kg: f64,
    /// Mass in the model, kg.
    pub mass_kg: f64,
    /// Area (film, m^2) or length (rod, m).
    pub size: f64,
    /// Thrust direction (`x`).
    pub thrust: ChannelStats,
    /// Lift direction (`z`).
    pub lift: ChannelStats,
    /// Spanwise (`y`), which the two wings cancel.
    pub side: ChannelStats,
    /// The force's noise from the markers' scatter about their fits: the RMS over the cycle
    /// of its standard deviation, `x, y, z`, N (the error a repeat of the measurement would
    /// show, given the same wing and noise).
    pub noise_rms_n: [f64; 3],
}

/// A rib's twist summarised, degrees.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwistSummary {
    /// The rib.
    pub rib: String,
    /// Mean over the cycle, deg.
    pub mean_deg: f64,
    /// Largest, deg.
    pub max_deg: f64,
    /// Its phase.
    pub phase_of_max: f64,
    /// Smallest, deg.
    pub min_deg: f64,
    /// Its phase.
    pub phase_of_min: f64,
}

/// Everything a run of `flapsim inertia` found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The wing's name.
    pub wing: String,
    /// The wing description.
    pub wing_file: PathBuf,
    /// Flapping period, s.
    pub period_s: f64,
    /// Flapping frequency, Hz.
    pub frequency_hz: f64,
    /// The phase origin (the flap angle's maximum) in the markers file's clock, s.
    pub origin_s: f64,
    /// Half the flap angle's range, deg.
    pub flap_amplitude_deg: f64,
    /// RMS residual of the flap angle's fit, deg.
    pub flap_residual_deg: f64,
    /// Order of the Fourier series.
    pub fourier_order: usize,
    /// RMS residual of each marker's fit, mm, in the build's marker order.
    pub marker_residual_mm: Vec<(String, f64)>,
    /// The weighed mass, kg.
    pub weighed_mass_kg: f64,
    /// The model's mass, kg (equal to the weighed mass after the glue correction).
    pub model_mass_kg: f64,
    /// The factor on every rod's linear density.
    pub glue_scale: f64,
    /// Per part.
    pub parts: Vec<PartSummary>,
    /// All parts of the measured wing.
    pub wing_total: PartSummary,
    /// Both wings (thrust and lift doubled, side cancelled).
    pub both_wings_thrust: ChannelStats,
    /// Both wings, lift.
    pub both_wings_lift: ChannelStats,
    /// Each rib's twist about the leading edge.
    pub twist: Vec<TwistSummary>,
    /// The flapping expansion.
    pub expansion: Expansion,
    /// The aerodynamic force and the sum (`flapsim wing-loads`; absent from `flapsim
    /// inertia`'s summary).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aero: Option<AeroSummary>,
}

/// One aerodynamic part's force on the measured wing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AeroPartSummary {
    /// `translational`, `rotational`, `added_mass` or `aero` (their sum).
    pub name: String,
    /// Thrust (`x`).
    pub thrust: ChannelStats,
    /// Lift (`z`).
    pub lift: ChannelStats,
    /// Side force (`y`).
    pub side: ChannelStats,
}

/// The aerodynamic force of the quasi-steady model and the sum with the inertia (seed 001,
/// Table 3 and Fig. 17).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AeroSummary {
    /// The model: `quasi-steady blade elements` with its fit and options.
    pub model: String,
    /// Chordwise strips of the quasi-steady model (0 for the lattice, whose size `model` names).
    pub strips: usize,
    /// The vortex lattice's warnings (strips the wake's core reaches), none for blade elements.
    pub warnings: Vec<String>,
    /// Per part on the measured wing, then their sum.
    pub parts: Vec<AeroPartSummary>,
    /// Both wings' aerodynamic thrust.
    pub both_wings_thrust: ChannelStats,
    /// Both wings' aerodynamic lift.
    pub both_wings_lift: ChannelStats,
    /// Both wings, aerodynamic plus inertial: what an ideal load cell reads, thrust.
    pub both_wings_total_thrust: ChannelStats,
    /// The same, lift.
    pub both_wings_total_lift: ChannelStats,
    /// The aerodynamic lift's range (max - min) over the inertial lift's (the seed: about 2).
    pub lift_range_ratio_aero_to_inertia: f64,
}

/// The summary of the aerodynamic force beside the inertia of the same cycle.
pub fn summarise_aero(
    settings: &AeroSettings,
    aero: &AeroSeries,
    inertia: &InertiaSeries,
) -> AeroSummary {
    let ph = &aero.phase;
    let part = |name: &str, f: &[glam::DVec3]| AeroPartSummary {
        name: name.to_string(),
        thrust: ChannelStats::of(ph, &axis(f, 0)),
        lift: ChannelStats::of(ph, &axis(f, 2)),
        side: ChannelStats::of(ph, &axis(f, 1)),
    };
    let mut parts: Vec<AeroPartSummary> = aero
        .parts
        .iter()
        .zip(&aero.force)
        .map(|(n, f)| part(n, f))
        .collect();
    parts.push(part("aero", &aero.total));
    let both = aero.both_wings();
    let total: Vec<glam::DVec3> = both
        .iter()
        .zip(inertia.both_wings())
        .map(|(a, i)| *a + i)
        .collect();
    let range = |s: &ChannelStats| s.max_n - s.min_n;
    let aero_lift = ChannelStats::of(ph, &axis(&both, 2));
    let inertia_lift = ChannelStats::of(ph, &axis(&inertia.both_wings(), 2));
    AeroSummary {
        model: match &aero.lattice {
            Some(run) => format!(
                "vortex lattice ({} x {} rings a wing, free wake at zero wind, {} steps a cycle, cycle {} from rest, leading-edge vortex {}, wake core {:.1} mm growing with nu_eff {:.2e} m^2/s)",
                settings.lattice.strips,
                settings.lattice.elements,
                settings.lattice.steps_per_cycle,
                settings.lattice.cycles,
                settings.lattice.leading_edge_vortex,
                run.wake_core_m * 1e3,
                run.wake_core_growth_m2_s
            ),
            None => format!(
                "quasi-steady blade elements ({} translational fit{}{})",
                match settings.fit {
                    TranslationalFit::Dickinson1999 => "dickinson1999",
                    TranslationalFit::Wang2004 => "wang2004",
                },
                if settings.rotational {
                    ", rotational force"
                } else {
                    ""
                },
                if settings.added_mass {
                    ", added mass"
                } else {
                    ""
                }
            ),
        },
        strips: aero.strips.len(),
        warnings: aero
            .lattice
            .as_ref()
            .map_or_else(Vec::new, |l| l.warnings.clone()),
        parts,
        both_wings_thrust: ChannelStats::of(ph, &axis(&both, 0)),
        both_wings_lift: aero_lift,
        both_wings_total_thrust: ChannelStats::of(ph, &axis(&total, 0)),
        both_wings_total_lift: ChannelStats::of(ph, &axis(&total, 2)),
        lift_range_ratio_aero_to_inertia: range(&aero_lift)
            / range(&inertia_lift).max(f64::MIN_POSITIVE),
    }
}

/// The table of `aero.csv`: phase, time from the phase origin, each aerodynamic part's and
/// their sum's force on the measured wing (`x, y, z`), both wings' aerodynamic thrust and lift
/// and both wings' aerodynamic plus inertial thrust and lift, N.
pub fn aero_table(
    aero: &AeroSeries,
    inertia: &InertiaSeries,
    period_s: f64,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = vec!["phase [1]".to_string(), "t [s]".to_string()];
    for name in aero.parts.iter().copied().chain(["aero"]) {
        for a in ["x", "y", "z"] {
            header.push(format!("{name}_{a} [N]"));
        }
    }
    for h in [
        "both_wings_aero_thrust [N]",
        "both_wings_aero_lift [N]",
        "both_wings_total_thrust [N]",
        "both_wings_total_lift [N]",
    ] {
        header.push(h.into());
    }
    let both = aero.both_wings();
    let inertial = inertia.both_wings();
    let rows = aero
        .phase
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let mut row = vec![p, p * period_s];
            for f in aero.force.iter().map(|f| f[k]).chain([aero.total[k]]) {
                row.extend(f.to_array());
            }
            let total = both[k] + inertial[k];
            row.extend([both[k].x, both[k].z, total.x, total.z]);
            row
        })
        .collect();
    (header, rows)
}

fn axis(series: &[glam::DVec3], k: usize) -> Vec<f64> {
    series.iter().map(|f| f.to_array()[k]).collect()
}

/// The summary of a wing's inertia, twist and expansion.
pub fn summarise(
    wing: &DeformingWing,
    inertia: &InertiaSeries,
    twist: &[RibTwist],
    expansion: Expansion,
) -> Summary {
    let ph = &inertia.phase;
    let rms = |sd: &[glam::DVec3]| {
        let m = sd.iter().map(|v| *v * *v).sum::<glam::DVec3>() / sd.len() as f64;
        m.map(f64::sqrt).to_array()
    };
    let part = |name: &str, kind, nominal, mass, size, f: &[glam::DVec3], sd: &[glam::DVec3]| {
        PartSummary {
            name: name.to_string(),
            kind,
            nominal_mass_kg: nominal,
            mass_kg: mass,
            size,
            thrust: ChannelStats::of(ph, &axis(f, 0)),
            lift: ChannelStats::of(ph, &axis(f, 2)),
            side: ChannelStats::of(ph, &axis(f, 1)),
            noise_rms_n: rms(sd),
        }
    };
    let masses = &wing.masses;
    let parts = masses
        .parts
        .iter()
        .zip(inertia.force.iter().zip(&inertia.noise_sd))
        .map(|(p, (f, sd))| {
            part(
                &p.name,
                Some(p.kind),
                p.nominal_mass_kg,
                p.mass_kg,
                p.size,
                f,
                sd,
            )
        })
        .collect();
    let nominal: f64 = masses.parts.iter().map(|p| p.nominal_mass_kg).sum();
    let both = inertia.both_wings();
    let flap: Vec<f64> = (0..1000)
        .map(|k| {
            wing.stroke
                .flap
                .sample(wing.stroke.time_at(k as f64 / 1000.0))
                .value
        })
        .collect();
    let range = flap.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - flap.iter().copied().fold(f64::INFINITY, f64::min);
    Summary {
        wing: wing.build.name.clone(),
        wing_file: wing.build.path.clone(),
        period_s: wing.stroke.period_s,
        frequency_hz: 1.0 / wing.stroke.period_s,
        origin_s: wing.stroke.origin_s,
        flap_amplitude_deg: 0.5 * range.to_degrees(),
        flap_residual_deg: wing.stroke.flap_residual_rad.to_degrees(),
        fourier_order: wing.build.fourier_order,
        marker_residual_mm: wing
            .build
            .markers
            .iter()
            .zip(&wing.motions)
            .map(|(n, m)| (n.clone(), m.residual_m * 1e3))
            .collect(),
        weighed_mass_kg: wing.build.weighed_mass_kg,
        model_mass_kg: masses.mass_kg(),
        glue_scale: masses.glue_scale,
        parts,
        wing_total: part(
            "wing",
            None,
            nominal,
            masses.mass_kg(),
            0.0,
            &inertia.total,
            &inertia.total_noise_sd,
        ),
        both_wings_thrust: ChannelStats::of(ph, &axis(&both, 0)),
        both_wings_lift: ChannelStats::of(ph, &axis(&both, 2)),
        twist: twist
            .iter()
            .map(|r| {
                let deg: Vec<f64> = r.twist_rad.iter().map(|v| v.to_degrees()).collect();
                let s = ChannelStats::of(ph, &deg);
                TwistSummary {
                    rib: r.rib.clone(),
                    mean_deg: s.mean_n,
                    max_deg: s.max_n,
                    phase_of_max: s.phase_of_max,
                    min_deg: s.min_n,
                    phase_of_min: s.phase_of_min,
                }
            })
            .collect(),
        expansion,
        aero: None,
    }
}

/// The table of `inertia.csv`: its header and, per instant, phase, time from the phase origin,
/// each part's and the wing's force (`x, y, z`) and both wings' thrust and lift, N.
pub fn inertia_table(inertia: &InertiaSeries, period_s: f64) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = vec!["phase [1]".to_string(), "t [s]".to_string()];
    for name in inertia.parts.iter().map(String::as_str).chain(["wing"]) {
        for a in ["x", "y", "z"] {
            header.push(format!("{name}_{a} [N]"));
        }
    }
    header.push("both_wings_thrust [N]".into());
    header.push("both_wings_lift [N]".into());
    let both = inertia.both_wings();
    let rows = inertia
        .phase
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let mut row = vec![p, p * period_s];
            for f in inertia.force.iter().map(|f| f[k]).chain([inertia.total[k]]) {
                row.extend(f.to_array());
            }
            row.push(both[k].x);
            row.push(both[k].z);
            row
        })
        .collect();
    (header, rows)
}

/// The table of `twist.csv`: phase and each rib's twist, deg.
pub fn twist_table(phase: &[f64], twist: &[RibTwist]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header = vec!["phase [1]".to_string()];
    header.extend(twist.iter().map(|r| format!("{} [deg]", r.rib)));
    let rows = phase
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            std::iter::once(p)
                .chain(twist.iter().map(|r| r.twist_rad[k].to_degrees()))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Writes `inertia.csv`, `twist.csv`, `aero.csv` (with an aerodynamic series) and
/// `summary.json` into `dir` (created if needed); returns the files written.
pub fn write_outputs(
    dir: &Path,
    inertia: &InertiaSeries,
    aero: Option<&AeroSeries>,
    twist: &[RibTwist],
    summary: &Summary,
    period_s: f64,
) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    let forces: fn(&f64) -> String = |v| format!("{v:.9e}");
    let angles: fn(&f64) -> String = |v| format!("{v:.6}");
    let mut tables = vec![
        ("inertia.csv", inertia_table(inertia, period_s), forces),
        ("twist.csv", twist_table(&inertia.phase, twist), angles),
    ];
    if let Some(a) = aero {
        tables.push(("aero.csv", aero_table(a, inertia, period_s), forces));
    }
    for (name, (header, rows), format) in tables {
        let path = dir.join(name);
        let mut w = csv::Writer::from_path(&path)?;
        w.write_record(&header)?;
        for row in rows {
            w.write_record(row.iter().map(format))?;
        }
        w.flush()?;
        files.push(path);
    }
    let json_path = dir.join("summary.json");
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(summary).map_err(std::io::Error::other)? + "\n",
    )?;
    files.push(json_path);
    Ok(files)
}
