//! The comparison rendered at the edge: `compare.csv` (the profile over the stroke),
//! `summary.json` and the terminal's table.

use super::*;
use crate::render::plot::three_figures;

/// `compare.csv`: per channel and phase bin the measured mean and spread, the model and the
/// residual.
fn write_profile_csv(path: &std::path::Path, c: &Comparison) -> std::io::Result<()> {
    let mut w = csv::Writer::from_path(path)?;
    w.write_record([
        "channel",
        "phase",
        "window",
        "measured [SI]",
        "spread [SI]",
        "model [SI]",
        "residual [SI]",
    ])?;
    for ch in &c.channels {
        for b in &ch.profile {
            w.write_record([
                ch.channel.clone(),
                format!("{:.4}", b.phase),
                b.window.to_string(),
                format!("{:.6e}", b.measured),
                format!("{:.6e}", b.spread),
                format!("{:.6e}", b.model),
                format!("{:.6e}", b.residual),
            ])?;
        }
    }
    w.flush()?;
    Ok(())
}

/// Writes `compare.csv` (per channel and phase bin: measured mean and spread, model, residual),
/// `summary.json`, one SVG plot per channel (measured mean with its spread band, model,
/// residual, the worst windows shaded) and a self-contained `report.html` with the tables and
/// the plots, into `dir`.
pub fn write_report(dir: &std::path::Path, c: &Comparison) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    write_profile_csv(&dir.join("compare.csv"), c)?;
    std::fs::write(
        dir.join("summary.json"),
        serde_json::to_string_pretty(c).map_err(std::io::Error::other)? + "\n",
    )?;
    // one plot per channel, and one page with the tables and the plots
    let mut html = String::from(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>flapsim comparison</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}</style></head><body>\n",
    );
    html.push_str(&format!("<h1>Model against measurement</h1><p>period {:.4} s, {} wingbeats compared</p>\n<table><tr><th>channel</th><th>RMS error</th><th>normalised RMS</th><th>kinematics floor</th><th>noise floor</th><th>floor</th><th>correlation</th><th>mean error</th><th>worst windows</th></tr>\n", c.period, c.cycles));
    for ch in &c.channels {
        // the errors in the unit people quote (mN, uN m, Pa), one prefix per channel
        let (k, unit) = crate::render::plot::prefixed(
            ch.rms_error.abs().max(ch.mean_error.abs()),
            channel_unit(&ch.channel),
        );
        html.push_str(&format!("<tr><td>{}</td><td>{} {unit}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{} {unit}</td><td style=\"text-align:left\">{}</td></tr>\n", ch.channel, three_figures(k * ch.rms_error), ch.normalized_rms_error, ch.kinematics_floor, ch.force_noise_floor, ch.floor, ch.correlation, three_figures(k * ch.mean_error), worst_windows(&ch.worst)));
    }
    html.push_str(&format!(
        "</table>\n<p>Kinematics floor: {}. Noise floor: the force measurement's noise, from the residual above the model's band. Floor: both together, the error the true model would leave.</p>\n<p>Kinematics fitted: {}.</p>\n",
        c.floor_note.as_deref().unwrap_or(KINEMATICS_FLOOR_NOTE),
        fitted_kinematics(c)
    ));
    for ch in &c.channels {
        let half = 0.5 / BINS as f64;
        // the channel in the unit people quote (mN, uN m, Pa)
        let unit = channel_unit(&ch.channel);
        let largest = ch
            .profile
            .iter()
            .map(|b| b.measured.abs().max(b.model.abs()))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let (k, unit) = crate::render::plot::prefixed(largest, unit);
        let plot = crate::render::plot::Plot {
            title: format!(
                "{}: model against measurement over the wingbeat",
                ch.channel
            ),
            x_label: format!(
                "phase (from {})",
                c.phase_origin
                    .as_deref()
                    .unwrap_or("the flapping angle's upward mean crossing")
            ),
            y_label: format!("{} [{unit}]", ch.channel),
            lines: vec![
                crate::render::plot::Line {
                    label: "measured (mean; band: +- cycle-to-cycle spread)",
                    colour: "#1f77b4",
                    points: ch
                        .profile
                        .iter()
                        .map(|b| (b.phase, k * b.measured))
                        .collect(),
                    dashed: false,
                },
                crate::render::plot::Line {
                    label: "model (through the instrument)",
                    colour: "#d62728",
                    points: ch.profile.iter().map(|b| (b.phase, k * b.model)).collect(),
                    dashed: false,
                },
                crate::render::plot::Line {
                    label: "residual (model - measured)",
                    colour: "#555",
                    points: ch
                        .profile
                        .iter()
                        .map(|b| (b.phase, k * b.residual))
                        .collect(),
                    dashed: true,
                },
            ],
            band: ch
                .profile
                .iter()
                .map(|b| {
                    (
                        b.phase,
                        k * (b.measured - b.spread),
                        k * (b.measured + b.spread),
                    )
                })
                .collect(),
            shaded: ch
                .worst
                .iter()
                .map(|w| (w.0 - half, w.0 + half, w.1.to_string()))
                .collect(),
        };
        let svg = plot.svg(720.0, 360.0);
        std::fs::write(dir.join(format!("{}.svg", ch.channel)), &svg)?;
        html.push_str(&format!("<h2>{}</h2>\n{svg}", ch.channel));
    }
    html.push_str("<p>Shaded: the three phase windows with the largest residual. Files: compare.csv, summary.json.</p></body></html>\n");
    std::fs::write(dir.join("report.html"), html)
}

/// A channel's SI unit: forces in N, the moment in N m, pressures in Pa.
pub fn channel_unit(channel: &str) -> &'static str {
    match channel {
        "lift" | "drag" | "thrust" => "N",
        "moment" => "N m",
        _ => "Pa",
    }
}

/// The worst windows, each window named once with its phases in order of their residual
/// (`upstroke (phases 0.93, 0.88); downstroke (phase 0.40)`).
fn worst_windows(worst: &[(f64, &str, f64)]) -> String {
    let mut named: Vec<(&str, Vec<f64>)> = Vec::new();
    for (phase, name, _) in worst {
        match named.iter_mut().find(|(n, _)| n == name) {
            Some((_, phases)) => phases.push(*phase),
            None => named.push((*name, vec![*phase])),
        }
    }
    named
        .iter()
        .map(|(name, phases)| {
            let list: Vec<String> = phases.iter().map(|p| format!("{p:.2}")).collect();
            let word = if phases.len() == 1 { "phase" } else { "phases" };
            format!("{name} ({word} {})", list.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The fitted kinematics in words: each coordinate's method, degrees of freedom and residual.
fn fitted_kinematics(c: &Comparison) -> String {
    let fits: Vec<String> = c
        .kinematics_fits
        .iter()
        .map(|f| {
            let (sd, unit) = match f.coordinate {
                "x" | "z" => (1e3 * f.residual_sd, "mm"),
                _ => (f.residual_sd.to_degrees(), "deg"),
            };
            let method = match f.method {
                FitMethod::Fourier => "Fourier",
                _ => "spline",
            };
            format!(
                "{} {method} ({:.0} dof, residual {sd:.2} {unit})",
                f.coordinate, f.effective_dof
            )
        })
        .collect();
    fits.join(", ")
}

/// The comparison as a table.
pub fn table(c: &Comparison) -> String {
    let mut s = format!(
        "period {:.4} s, {} wingbeats compared\n",
        c.period, c.cycles
    );
    s.push_str(&format!(
        "{:<20} {:>12} {:>10} {:>10} {:>10} {:>10} {:>8} {:>12}  worst window\n",
        "channel",
        "RMS error",
        "norm. RMS",
        "kin. floor",
        "noise fl.",
        "floor",
        "corr.",
        "mean error"
    ));
    for ch in &c.channels {
        let worst = ch.worst.first().map_or(String::new(), |w| {
            format!("{} (phase {:.2}, residual {:.3e})", w.1, w.0, w.2)
        });
        s.push_str(&format!(
            "{:<20} {:>12.4e} {:>10.3} {:>10.3} {:>10.3} {:>10.3} {:>8.3} {:>12.4e}  {worst}\n",
            ch.channel,
            ch.rms_error,
            ch.normalized_rms_error,
            ch.kinematics_floor,
            ch.force_noise_floor,
            ch.floor,
            ch.correlation,
            ch.mean_error
        ));
    }
    s.push_str(
        "kin. floor: how far the normalised error moves when the model's kinematics move within \
         their fits' uncertainty; noise fl.: the force measurement's noise (from the residual above \
         the model's band); floor: both together, the error the true model would leave\n",
    );
    s.push_str(&format!("kinematics fitted: {}\n", fitted_kinematics(c)));
    if let Some(e) = &c.run_error {
        s.push_str(&format!("the model stopped early: {e}\n"));
    }
    s
}
