//! Plots of a run's time series, written next to its CSV by `flapsim run`: the balance (or
//! aerodynamic) forces and the pitching moment over the wingbeat, and in free flight the path of
//! the thorax in the vertical plane.

use super::plot::{Line, Plot, prefixed};
use crate::scene::{RunMode, Scene};
use crate::sim::run::Row;
use std::path::Path;

/// Writes `forces.svg`, `moment.svg`, `phase.svg` (the lift over the stroke phase, a line per
/// complete wingbeat) and, in free flight, `path.svg` into `dir`; returns the file names
/// written. Time is in wingbeats (`t f`), so one unit is one stroke cycle.
pub fn write(dir: &Path, scene: &Scene, rows: &[Row]) -> std::io::Result<Vec<String>> {
    if rows.len() < 2 {
        return Ok(Vec::new());
    }
    let f = scene.frequency_hz;
    let series = |g: &dyn Fn(&Row) -> f64| rows.iter().map(|r| (r.t * f, g(r))).collect();
    // forces and moments in the unit people quote for them (mN for a butterfly, uN for a fly)
    let largest = |g: &dyn Fn(&Row) -> f64| rows.iter().map(|r| g(r).abs()).fold(0.0, f64::max);
    let (force_scale, force_unit) = prefixed(largest(&|r| r.lift.abs().max(r.drag.abs())), "N");
    let (moment_scale, moment_unit) = prefixed(largest(&|r| r.moment), "N m");
    let what = match scene.mode {
        RunMode::Tethered => "balance reading",
        RunMode::Free => "aerodynamic force",
    };
    let forces = Plot {
        title: format!("{}: {what}", scene.name),
        x_label: "t f (wingbeats)".into(),
        y_label: format!("force [{force_unit}]"),
        lines: vec![
            Line {
                label: "lift",
                colour: "#1f77b4",
                points: series(&|r| r.lift * force_scale),
                dashed: false,
            },
            Line {
                label: "drag",
                colour: "#d62728",
                points: series(&|r| r.drag * force_scale),
                dashed: true,
            },
        ],
        ..Default::default()
    };
    let moment = Plot {
        title: format!("{}: pitching moment (nose up)", scene.name),
        x_label: "t f (wingbeats)".into(),
        y_label: format!("moment [{moment_unit}]"),
        lines: vec![Line {
            label: "moment",
            colour: "#2ca02c",
            points: series(&|r| r.moment * moment_scale),
            dashed: false,
        }],
        ..Default::default()
    };
    // the lift over the stroke phase, one line per complete wingbeat (the last seven at most,
    // later ones darker), so cycle-to-cycle change and the start-up transient show
    let period = 1.0 / f;
    let end = rows[rows.len() - 1].t;
    let cycles = ((end - rows[0].t) / period + 1e-9).floor() as usize;
    let shades = [
        "#c6dbef", "#9ecae1", "#6baed6", "#4292c6", "#2171b5", "#08519c", "#08306b",
    ];
    let labels: Vec<String> = (0..cycles).map(|c| format!("wingbeat {}", c + 1)).collect();
    let mut phase_lines = Vec::new();
    for c in cycles.saturating_sub(shades.len())..cycles {
        let (t0, t1) = (
            rows[0].t + c as f64 * period,
            rows[0].t + (c + 1) as f64 * period,
        );
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.t >= t0 - 1e-12 && r.t <= t1 + 1e-12)
            .map(|r| ((r.t - t0) / period, r.lift * force_scale))
            .collect();
        let shade = shades[(shades.len() - 1)
            .saturating_sub(cycles - 1 - c)
            .min(shades.len() - 1)];
        phase_lines.push(Line {
            label: &labels[c],
            colour: shade,
            points,
            dashed: false,
        });
    }
    let phase = Plot {
        title: format!("{}: lift over the stroke phase, each wingbeat", scene.name),
        x_label: "phase (t f - wingbeat), 0 = start of the wingbeat".into(),
        y_label: format!("lift [{force_unit}]"),
        lines: phase_lines,
        ..Default::default()
    };
    let mut files = Vec::new();
    let mut plots = vec![("forces.svg", forces), ("moment.svg", moment)];
    if cycles >= 1 {
        plots.push(("phase.svg", phase));
    }
    for (name, plot) in plots {
        std::fs::write(dir.join(name), plot.svg(720.0, 420.0))?;
        files.push(name.to_string());
    }
    if scene.mode == RunMode::Free {
        let (length_scale, length_unit) =
            prefixed(largest(&|r| r.q[0].abs().max(r.q[1].abs())), "m");
        let path = Plot {
            title: format!("{}: flight path of the thorax point", scene.name),
            x_label: format!("x [{length_unit}]"),
            y_label: format!("z [{length_unit}]"),
            lines: vec![Line {
                label: "path",
                colour: "#9467bd",
                points: rows
                    .iter()
                    .map(|r| (r.q[0] * length_scale, r.q[1] * length_scale))
                    .collect(),
                dashed: false,
            }],
            ..Default::default()
        };
        std::fs::write(dir.join("path.svg"), path.svg(720.0, 420.0))?;
        files.push("path.svg".into());
    }
    Ok(files)
}
