//! A small SVG line plot: series over the stroke phase, an optional band (mean +- spread), and
//! shaded phase windows; and a heat map of a figure over two parameters. Drawn by `plotters`
//! (its SVG backend; the decision in ARCHITECTURE.md); the round ticks, their labels and the
//! SI prefixes are this module's, shared with the frames' colour bar.

use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// One line.
#[derive(Debug, Clone)]
pub struct Line<'a> {
    /// Legend label.
    pub label: &'a str,
    /// CSS colour.
    pub colour: &'a str,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Dashed.
    pub dashed: bool,
}

/// A plot.
#[derive(Debug, Clone, Default)]
pub struct Plot<'a> {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Lines.
    pub lines: Vec<Line<'a>>,
    /// A band: (x, low, high), drawn under the lines.
    pub band: Vec<(f64, f64, f64)>,
    /// Shaded x intervals with a label.
    pub shaded: Vec<(f64, f64, String)>,
}

/// The round number nearest to `x > 0`: 1, 2 or 5 times a power of ten (Heckbert, "Nice
/// numbers for graph labels", Graphics Gems, 1990, its rounding variant).
fn nice_number(x: f64) -> f64 {
    let exponent = x.log10().floor();
    let fraction = x / 10f64.powf(exponent);
    let nice = if fraction < 1.5 {
        1.0
    } else if fraction < 3.0 {
        2.0
    } else if fraction < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * 10f64.powf(exponent)
}

/// The tick step for an axis from `lo` to `hi` with about `n` intervals: the round number
/// (1, 2 or 5 times a power of ten) nearest to the range over `n`.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> f64 {
    let span = (hi - lo).abs();
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    nice_number(span / n as f64)
}

/// The multiples of `step` within `[lo, hi]`.
pub(crate) fn ticks_within(lo: f64, hi: f64, step: f64) -> impl Iterator<Item = f64> {
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.max(first - 1)).map(move |k| k as f64 * step)
}

/// A tick value with as many decimals as its step needs (so `0.25` and `1500`, not `2.500e-1`).
pub fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-(step.log10().floor())).max(0.0) as usize;
    let text = format!("{v:.decimals$}");
    // -0.0 rounds to "-0": a tick at zero reads 0
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        return text.trim_start_matches('-').to_string();
    }
    text
}

/// The SI prefix that puts values of magnitude up to `largest` between 1 and 1000 (n, µ, m or
/// none; none above 1000 as well): the factor to multiply the values by and the prefixed unit
/// (`unit` is `N`, `N m`, `Pa`, ...).
pub fn prefixed(largest: f64, unit: &str) -> (f64, String) {
    let prefixes = [(1e-9, "n"), (1e-6, "\u{b5}"), (1e-3, "m")];
    for (size, prefix) in prefixes {
        if largest.is_finite() && largest > 0.0 && largest < 1000.0 * size {
            return (1.0 / size, format!("{prefix}{unit}"));
        }
    }
    (1.0, unit.to_string())
}

/// `v` with three significant figures in fixed notation (630, 6.61, 0.0142), as a quantity
/// already scaled by [`prefixed`] reads; non-finite values as Rust prints them.
pub fn three_figures(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let decimals = (2 - v.abs().log10().floor() as i64).clamp(0, 12) as usize;
    format!("{v:.decimals$}")
}

/// A CSS colour as the plots write them (`#rrggbb` or `#rgb`); anything else reads black.
fn css_colour(css: &str) -> RGBColor {
    let hex = css.trim_start_matches('#');
    let channel = |s: &str| u8::from_str_radix(s, 16).ok();
    let parsed = match hex.len() {
        6 => (|| {
            Some((
                channel(&hex[0..2])?,
                channel(&hex[2..4])?,
                channel(&hex[4..6])?,
            ))
        })(),
        3 => (|| {
            let c = |i: usize| channel(&hex[i..i + 1]).map(|v| v * 17);
            Some((c(0)?, c(1)?, c(2)?))
        })(),
        _ => None,
    };
    let (r, g, b) = parsed.unwrap_or((0, 0, 0));
    RGBColor(r, g, b)
}

/// An SVG that says why a plot could not be drawn (plotters failing on a string backend is a
/// bug, but a report is never lost to it).
fn failed_svg(w: u32, h: u32, why: &str) -> String {
    let why = why
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\"><text x=\"10\" y=\"20\">plot not drawn: {why}</text></svg>\n"
    )
}

/// An axis tick as plotters places it: at most six decimals, trailing zeros dropped, and a
/// rounded zero read as 0 (so `0.25`, `1500` and `0`, not `2.5e-1` or `-0`); a magnitude
/// below 0.001 or from a million up in exponent form (`2.5e-5`).
fn axis_label(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        let text = format!("{v:.2e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text.trim_start_matches('-') == "0" {
        return "0".to_string();
    }
    text.to_string()
}

/// The caption's font size: 13 px, smaller for a title too long for the picture's width (a
/// sans-serif character is about 0.55 of its size wide).
fn caption_size(title: &str, area: &SvgArea) -> u32 {
    let width = area.dim_in_pixel().0 as f64 - 16.0;
    let fits = width / (0.55 * title.chars().count().max(1) as f64);
    fits.clamp(8.0, 13.0) as u32
}

/// The finite runs of a line: a NaN (a missing value) breaks it.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|run| !run.is_empty())
        .map(<[_]>::to_vec)
        .collect()
}

type SvgArea<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
type DrawResult = Result<(), Box<dyn std::error::Error>>;
type SvgChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A `w` x `h` SVG document drawn by `draw` on a white page.
fn svg_document(w: f64, h: f64, draw: impl FnOnce(&SvgArea) -> DrawResult) -> String {
    let (w, h) = (w as u32, h as u32);
    let mut out = String::new();
    let drawn = {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(Into::into)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(Into::into))
    };
    match drawn {
        Ok(()) => out,
        Err(e) => failed_svg(w, h, &e.to_string()),
    }
}

/// A chart on `area` over `x` and `y` with its caption and axis labels; `mesh` says whether
/// the value axis gets grid lines.
fn chart<'a, 'b>(
    area: &'a SvgArea<'b>,
    [title, x_label, y_label]: [&str; 3],
    (x, y): ((f64, f64), (f64, f64)),
    mesh: bool,
) -> Result<SvgChart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", caption_size(title, area)))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    let mut axes = chart.configure_mesh();
    axes.disable_x_mesh()
        .bold_line_style(RGBColor(221, 221, 221))
        .light_line_style(TRANSPARENT)
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(7)
        .y_labels(7)
        .x_label_formatter(&|v| axis_label(*v))
        .y_label_formatter(&|v| axis_label(*v))
        .label_style(("sans-serif", 11));
    if !mesh {
        axes.disable_y_mesh();
    }
    axes.draw()?;
    Ok(chart)
}

impl Plot<'_> {
    /// The plot as an SVG document, `w` x `h` pixels, drawn by `plotters`.
    pub fn svg(&self, w: f64, h: f64) -> String {
        svg_document(w, h, |root| self.draw(root))
    }

    fn draw(&self, root: &SvgArea) -> DrawResult {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let labels = [&self.title, &self.x_label, &self.y_label].map(String::as_str);
        let mut chart = chart(root, labels, ((x0, x1), (y0, y1)), true)?;
        let window = RGBColor(244, 199, 161).mix(0.5).filled();
        chart.draw_series(
            self.shaded
                .iter()
                .map(|(a, c, _)| Rectangle::new([(*a, y0), (*c, y1)], window)),
        )?;
        if !self.band.is_empty() {
            let outline: Vec<(f64, f64)> = (self.band.iter().map(|b| (b.0, b.1)))
                .chain(self.band.iter().rev().map(|b| (b.0, b.2)))
                .collect();
            let fill = RGBColor(158, 202, 225).mix(0.5).filled();
            chart.draw_series(std::iter::once(Polygon::new(outline, fill)))?;
        }
        if y0 < 0.0 && y1 > 0.0 {
            let axis = RGBColor(136, 136, 136);
            chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], axis))?;
        }
        for li in &self.lines {
            let style = css_colour(li.colour).stroke_width(2);
            for (k, run) in finite_runs(&li.points).into_iter().enumerate() {
                let series = if li.dashed {
                    chart.draw_series(DashedLineSeries::new(run, 5, 3, style))?
                } else {
                    chart.draw_series(LineSeries::new(run, style))?
                };
                if k == 0 {
                    let dashed = li.dashed;
                    series.label(li.label).legend(move |(x, y)| {
                        let sample = [(x, y), (x + 20, y)];
                        if dashed {
                            DashedPathElement::new(sample, 5, 3, style).into_dyn()
                        } else {
                            PathElement::new(sample, style).into_dyn()
                        }
                    });
                }
            }
        }
        if !self.lines.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(RGBColor(170, 170, 170))
                .label_font(("sans-serif", 11))
                .draw()?;
        }
        Ok(())
    }

    /// The plotted ranges: the data's, the value range padded by 5 % (a flat one widened by one
    /// unit each way), an empty time range taken as 0 to 1.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = self
            .lines
            .iter()
            .flat_map(|li| li.points.iter().map(|p| p.0))
            .chain(self.band.iter().map(|p| p.0));
        let ys = self
            .lines
            .iter()
            .flat_map(|li| li.points.iter().map(|p| p.1))
            .chain(self.band.iter().flat_map(|p| [p.1, p.2]));
        let (x0, x1) = xs
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let (mut y0, mut y1) = ys
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if !(y0.is_finite() && y1.is_finite()) {
            (y0, y1) = (0.0, 0.0);
        }
        if y1.partial_cmp(&y0) != Some(std::cmp::Ordering::Greater) {
            y0 -= 1.0;
            y1 += 1.0;
        }
        let pad = 0.05 * (y1 - y0);
        let x = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
        (x, (y0 - pad, y1 + pad))
    }
}

/// A heat map of a figure over two parameters: cells when the points form a full grid,
/// coloured dots otherwise (a Latin hypercube), with a colour bar. Empty values (failed runs)
/// are drawn grey.
#[derive(Debug, Clone, Default)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Colour-bar label.
    pub value_label: String,
    /// (x, y, value) points.
    pub points: Vec<(f64, f64, f64)>,
}

/// A perceptually ordered blue-green-yellow ramp (five stops of matplotlib's viridis map,
/// van der Walt & Smith 2015), linearly interpolated; `f` in [0, 1].
pub fn viridis(f: f64) -> (u8, u8, u8) {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = f.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let u = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * u).round() as u8;
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if hi > lo {
        (lo, hi)
    } else if lo.is_finite() {
        (lo - 0.5, lo + 0.5)
    } else {
        (0.0, 1.0)
    }
}

fn distinct(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut d: Vec<f64> = v.filter(|x| x.is_finite()).collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

impl HeatMap {
    /// The map as an SVG document, `w` x `h` pixels, drawn by `plotters`: the map on the left,
    /// its colour bar (with the value's ticks) on the right.
    pub fn svg(&self, w: f64, h: f64) -> String {
        svg_document(w, h, |root| self.draw(root))
    }

    fn draw(&self, root: &SvgArea) -> DrawResult {
        let xs = distinct(self.points.iter().map(|p| p.0));
        let ys = distinct(self.points.iter().map(|p| p.1));
        let full_grid = xs.len() * ys.len() == self.points.len() && xs.len() > 1 && ys.len() > 1;
        let (vx0, vx1) = range(self.points.iter().map(|p| p.0));
        let (vy0, vy1) = range(self.points.iter().map(|p| p.1));
        let (v0, v1) = range(self.points.iter().map(|p| p.2));
        // a grid's cells are centred on its values: widen the axes by half a cell
        let (hx, hy) = if full_grid {
            (
                0.5 * (vx1 - vx0) / (xs.len() - 1) as f64,
                0.5 * (vy1 - vy0) / (ys.len() - 1) as f64,
            )
        } else {
            (0.05 * (vx1 - vx0), 0.05 * (vy1 - vy0))
        };
        let (x0, x1, y0, y1) = (vx0 - hx, vx1 + hx, vy0 - hy, vy1 + hy);
        let colour = |v: f64| {
            if v.is_finite() {
                let (r, g, b) = viridis((v - v0) / (v1 - v0));
                RGBColor(r, g, b)
            } else {
                RGBColor(187, 187, 187)
            }
        };
        let (map_area, bar_area) = root.split_horizontally(root.dim_in_pixel().0 as i32 - 110);
        let labels = [&self.title, &self.x_label, &self.y_label].map(String::as_str);
        let mut chart = chart(&map_area, labels, ((x0, x1), (y0, y1)), false)?;
        if full_grid {
            chart.draw_series(self.points.iter().map(|&(x, y, v)| {
                Rectangle::new([(x - hx, y - hy), (x + hx, y + hy)], colour(v).filled())
            }))?;
        } else {
            chart.draw_series(
                self.points
                    .iter()
                    .map(|&(x, y, v)| Circle::new((x, y), 6, colour(v).filled())),
            )?;
        }
        // the colour bar: forty steps of the ramp against the value's own axis
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(30)
            .margin_bottom(44)
            .margin_left(8)
            .y_label_area_size(0)
            .right_y_label_area_size(72)
            .build_cartesian_2d(0.0..1.0, v0..v1)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(&self.value_label)
            .y_labels(7)
            .y_label_formatter(&|v| axis_label(*v))
            .label_style(("sans-serif", 11))
            .draw()?;
        let step = (v1 - v0) / 40.0;
        bar.draw_series((0..40).map(|k| {
            let lo = v0 + k as f64 * step;
            Rectangle::new(
                [(0.0, lo), (1.0, lo + step)],
                colour(lo + 0.5 * step).filled(),
            )
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::{HeatMap, Line, Plot, axis_label, nice_ticks, prefixed, tick_label, ticks_within};

    /// The lines drawn at the lines' width (2 px; the axes and ticks are 1 px).
    fn polylines(svg: &str) -> usize {
        svg.split("<polyline")
            .skip(1)
            .filter(|p| p.contains("stroke-width=\"2\""))
            .count()
    }

    #[test]
    fn a_missing_value_breaks_the_line_and_nothing_panics() {
        let line = |points: Vec<(f64, f64)>, dashed| Line {
            label: "lift",
            colour: "#1f77b4",
            points,
            dashed,
        };
        let whole = Plot {
            lines: vec![line(vec![(0.0, 1.0), (0.5, 2.0), (1.0, 1.5)], false)],
            ..Plot::default()
        };
        let broken = Plot {
            lines: vec![line(
                vec![
                    (0.0, 1.0),
                    (0.25, 1.2),
                    (0.5, f64::NAN),
                    (0.75, 1.4),
                    (1.0, 1.5),
                ],
                false,
            )],
            ..Plot::default()
        };
        // the line and its legend sample; a NaN splits the line in two
        assert_eq!(polylines(&whole.svg(400.0, 300.0)), 2);
        assert_eq!(polylines(&broken.svg(400.0, 300.0)), 3);
        // a dashed line is drawn as its dashes
        let dashed = Plot {
            lines: vec![line(vec![(0.0, 1.0), (1.0, 2.0)], true)],
            ..Plot::default()
        };
        assert!(polylines(&dashed.svg(400.0, 300.0)) > 10);
        // nothing to draw, or nothing finite: an empty frame, not a panic or a NaN coordinate
        for plot in [
            Plot::default(),
            Plot {
                lines: vec![line(vec![(f64::NAN, f64::NAN)], false)],
                ..Plot::default()
            },
        ] {
            let svg = plot.svg(400.0, 300.0);
            assert!(svg.starts_with("<svg") && !svg.contains("NaN"), "{svg}");
        }
        let map = HeatMap {
            points: vec![
                (0.0, 0.0, 1.0),
                (1.0, 0.0, f64::NAN),
                (0.0, 1.0, 2.0),
                (1.0, 1.0, 3.0),
            ],
            ..HeatMap::default()
        };
        let svg = map.svg(640.0, 440.0);
        assert!(
            svg.contains("fill=\"#BBBBBB\"") || svg.contains("#bbbbbb"),
            "the failed cell grey"
        );
    }

    #[test]
    fn axis_labels_read_as_people_write_them() {
        assert_eq!(axis_label(0.25), "0.25");
        assert_eq!(axis_label(1500.0), "1500");
        assert_eq!(axis_label(-0.0), "0");
        assert_eq!(axis_label(0.30000000000000004), "0.3");
        assert_eq!(axis_label(2.5e-4), "2.5e-4");
        assert_eq!(axis_label(-8.0e-4), "-8e-4");
    }

    #[test]
    fn ticks_are_round_numbers_inside_the_range() {
        // a lift of -0.4 to 1.9 mN over the wingbeat: steps of 0.5, ticks -0 .. 1.5
        let step = nice_ticks(-0.4, 1.9, 6);
        assert_eq!(step, 0.5);
        let ticks: Vec<String> = ticks_within(-0.4, 1.9, step)
            .map(|t| tick_label(t, step))
            .collect();
        assert_eq!(ticks, ["0.0", "0.5", "1.0", "1.5"]);
        assert_eq!(nice_ticks(0.0, 3.0, 6), 0.5);
        assert_eq!(nice_ticks(0.0, 1300.0, 6), 200.0);
        assert_eq!(tick_label(-0.0001, 0.1), "0.0");
        assert_eq!(tick_label(1400.0, 200.0), "1400");
    }

    #[test]
    fn forces_get_the_prefix_people_quote() {
        assert_eq!(prefixed(6.382e-3, "N"), (1e3, "mN".to_string()));
        assert_eq!(prefixed(2.0e-5, "N m"), (1e6, "\u{b5}N m".to_string()));
        assert_eq!(prefixed(12.0, "N"), (1.0, "N".to_string()));
        assert_eq!(prefixed(0.0, "N"), (1.0, "N".to_string()));
    }
}
