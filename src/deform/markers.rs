//! The markers CSV: the tracked 3-D positions of the markers on one deforming wing, with the
//! flap angle of the drive's Hall sensor (seed 001, section 2.1).
//!
//! Header: `t [s]` (or `[ms]`), `flap [deg]` (or `[rad]`), then `<marker>_x`, `<marker>_y`,
//! `<marker>_z` for every marker, each in a length unit (`[mm]` or `[m]`). The rig frame: `x`
//! forward (the thrust direction, along the flap axis), `y` from the root to the tip of the
//! measured (left) wing, `z` up (the lift direction); the flap axis is the line along `x` through
//! the wing description's `hinge_m`, and a positive flap angle raises the wing. A marker's three
//! cells may all be empty on a row where the tracking lost it (the fit fills the gap); one or two
//! of them empty is an error, as is an empty time or flap cell.

use crate::measure::{MeasureError, check_increasing, read_table, split_header, units};
use std::path::{Path, PathBuf};

/// One marker's track: positions in metres, `None` where the tracking lost it.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTrack {
    /// The marker's name (the header's prefix before `_x`).
    pub name: String,
    /// Position at each sample of [`MarkerTracks::t`], m, rig frame.
    pub positions: Vec<Option<[f64; 3]>>,
}

impl MarkerTrack {
    /// The samples where the marker was seen: times and positions.
    pub fn seen(&self, t: &[f64]) -> (Vec<f64>, Vec<[f64; 3]>) {
        t.iter()
            .zip(&self.positions)
            .filter_map(|(&t, p)| p.map(|p| (t, p)))
            .unzip()
    }
}

/// A whole markers file in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTracks {
    /// The file.
    pub path: PathBuf,
    /// Sample times, s, strictly increasing.
    pub t: Vec<f64>,
    /// Flap angle of the drive (Hall sensor), rad, at each sample.
    pub flap: Vec<f64>,
    /// The markers in header order.
    pub markers: Vec<MarkerTrack>,
}

impl MarkerTracks {
    /// A marker by name.
    pub fn marker(&self, name: &str) -> Option<&MarkerTrack> {
        self.markers.iter().find(|m| m.name == name)
    }
}

/// What a header column holds.
enum Column {
    Time(f64),
    Flap(f64),
    /// Marker index, coordinate (0, 1, 2), scale to metres.
    Coordinate(usize, usize, f64),
}

/// The columns of a markers file, read from its header.
struct Layout {
    /// What each column holds.
    columns: Vec<Column>,
    /// Each column's name (without its unit), for messages.
    column_names: Vec<String>,
    /// The markers, in header order.
    markers: Vec<String>,
}

/// Reads and checks the header of the markers file `path`: one time, one flap angle and the
/// three coordinates of every marker, each in a unit of its kind.
fn layout(path: &Path, headers: &[String]) -> Result<Layout, MeasureError> {
    let err = |row: Option<usize>, column: Option<&str>, message: String| MeasureError {
        file: path.to_path_buf(),
        row,
        column: column.map(str::to_string),
        message,
    };
    let mut names: Vec<String> = Vec::new();
    let mut seen_axes: Vec<[bool; 3]> = Vec::new();
    let mut columns = Vec::with_capacity(headers.len());
    let mut column_names = Vec::with_capacity(headers.len());
    for h in headers.iter() {
        let (name, unit) = split_header(h).ok_or_else(|| {
            err(
                Some(1),
                Some(h),
                "expected a header `name [unit]`, e.g. `L1_x [mm]`".into(),
            )
        })?;
        let (quantity, scale) = units::unit(&unit).ok_or_else(|| {
            err(
                Some(1),
                Some(h),
                format!("unknown unit `{unit}`; known units: {}", units::KNOWN),
            )
        })?;
        let wanted = |q: units::Quantity, what: &str| {
            if q == quantity {
                Ok(())
            } else {
                Err(err(
                    Some(1),
                    Some(h),
                    format!("`{name}` is {what}, but `{unit}` measures {quantity:?}"),
                ))
            }
        };
        let column = match name.as_str() {
            "t" => {
                wanted(units::Quantity::Time, "a time")?;
                Column::Time(scale)
            }
            "flap" => {
                wanted(units::Quantity::Angle, "an angle")?;
                Column::Flap(scale)
            }
            _ => {
                let (marker, axis) = name
                    .rsplit_once('_')
                    .and_then(|(m, a)| {
                        let axis = ["x", "y", "z"].iter().position(|&x| x == a)?;
                        (!m.is_empty()).then_some((m, axis))
                    })
                    .ok_or_else(|| {
                        err(
                            Some(1),
                            Some(h),
                            format!(
                                "unknown column `{name}`; expected t, flap or <marker>_x, _y, _z"
                            ),
                        )
                    })?;
                wanted(units::Quantity::Length, "a length")?;
                let index = match names.iter().position(|n| n == marker) {
                    Some(i) => i,
                    None => {
                        names.push(marker.to_string());
                        seen_axes.push([false; 3]);
                        names.len() - 1
                    }
                };
                if seen_axes[index][axis] {
                    return Err(err(
                        Some(1),
                        Some(h),
                        format!("column `{name}` appears twice"),
                    ));
                }
                seen_axes[index][axis] = true;
                Column::Coordinate(index, axis, scale)
            }
        };
        columns.push(column);
        column_names.push(name);
    }
    complete(path, &columns, &names, &seen_axes)?;
    Ok(Layout {
        columns,
        column_names,
        markers: names,
    })
}

/// Checks that a header holds one time, one flap angle and every marker's three coordinates.
fn complete(
    path: &Path,
    columns: &[Column],
    names: &[String],
    seen_axes: &[[bool; 3]],
) -> Result<(), MeasureError> {
    let err = |message: String| MeasureError {
        file: path.to_path_buf(),
        row: Some(1),
        column: None,
        message,
    };
    let count = |pred: fn(&Column) -> bool| columns.iter().filter(|c| pred(c)).count();
    if count(|c| matches!(c, Column::Time(_))) != 1 {
        return Err(err("expected exactly one time column `t [s]`".into()));
    }
    if count(|c| matches!(c, Column::Flap(_))) != 1 {
        return Err(err(
            "expected exactly one flap angle column `flap [deg]` (the drive's Hall sensor)".into(),
        ));
    }
    for (name, axes) in names.iter().zip(seen_axes) {
        if let Some(a) = axes.iter().position(|s| !s) {
            return Err(err(format!(
                "marker `{name}` has no `{name}_{}` column; every marker needs _x, _y and _z",
                ["x", "y", "z"][a]
            )));
        }
    }
    if names.is_empty() {
        return Err(err("no marker columns `<marker>_x [mm]`".into()));
    }
    Ok(())
}

/// Reads a markers CSV (module docs for the layout), every problem reported by file, row (the
/// header is row 1) and column.
pub fn read_markers(path: &Path) -> Result<MarkerTracks, MeasureError> {
    let err = |row: Option<usize>, column: Option<&str>, message: String| MeasureError {
        file: path.to_path_buf(),
        row,
        column: column.map(str::to_string),
        message,
    };
    let table = read_table(path)?;
    let Layout {
        columns,
        column_names,
        markers: names,
    } = layout(path, &table.headers)?;
    let mut t = Vec::new();
    let mut flap = Vec::new();
    let mut positions: Vec<Vec<Option<[f64; 3]>>> = vec![Vec::new(); names.len()];
    for (line, record) in &table.rows {
        let line = *line;
        let mut row: Vec<[Option<f64>; 3]> = vec![[None; 3]; names.len()];
        for ((cell, column), h) in record.iter().zip(&columns).zip(&column_names) {
            let cell = cell.trim();
            let value = if cell.is_empty() {
                None
            } else {
                let v: f64 = cell
                    .parse()
                    .map_err(|_| err(Some(line), Some(h), format!("`{cell}` is not a number")))?;
                if !v.is_finite() {
                    return Err(err(
                        Some(line),
                        Some(h),
                        format!(
                            "`{cell}` is not finite; leave the cell empty where a marker was lost"
                        ),
                    ));
                }
                Some(v)
            };
            match *column {
                Column::Time(scale) | Column::Flap(scale) => {
                    let v = value.ok_or_else(|| {
                        err(Some(line), Some(h), "empty cell; expected a number".into())
                    })?;
                    if matches!(column, Column::Time(_)) {
                        t.push(v * scale);
                    } else {
                        flap.push(v * scale);
                    }
                }
                Column::Coordinate(m, axis, scale) => row[m][axis] = value.map(|v| v * scale),
            }
        }
        for (m, cells) in row.iter().enumerate() {
            positions[m].push(match cells {
                [Some(x), Some(y), Some(z)] => Some([*x, *y, *z]),
                [None, None, None] => None,
                _ => {
                    return Err(err(
                        Some(line),
                        Some(&format!("{}_{}", names[m], ["x", "y", "z"][cells.iter().position(Option::is_none).unwrap_or(0)])),
                        format!(
                            "marker `{}` has some of its coordinates on this row but not all; leave all three empty where it was lost",
                            names[m]
                        ),
                    ));
                }
            });
        }
        check_increasing(path, &t, line)?;
    }
    if t.len() < 3 {
        return Err(err(
            None,
            None,
            format!("{} rows; expected at least 3", t.len()),
        ));
    }
    Ok(MarkerTracks {
        path: path.to_path_buf(),
        t,
        flap,
        markers: names
            .into_iter()
            .zip(positions)
            .map(|(name, positions)| MarkerTrack { name, positions })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("flapsim-markers-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn a_file_is_read_into_metres_with_lost_markers_as_gaps() {
        let path = write(
            "ok.csv",
            "t [ms],flap [deg],A_x [mm],A_y [mm],A_z [mm],B_x [m],B_y [m],B_z [m]\n\
             0,10,1,2,3,0.1,0.2,0.3\n\
             5,20,,,,0.1,0.2,0.3\n\
             10,30,4,5,6,0.1,0.2,0.3\n",
        );
        let m = read_markers(&path).unwrap();
        assert_eq!(m.t, vec![0.0, 5e-3, 10e-3]);
        assert!((m.flap[2] - 30f64.to_radians()).abs() < 1e-15);
        let a = m.marker("A").unwrap();
        assert_eq!(a.positions[1], None);
        assert_eq!(a.positions[2], Some([4e-3, 5e-3, 6e-3]));
        assert_eq!(a.seen(&m.t).0, vec![0.0, 10e-3]);
    }

    #[test]
    fn bad_files_are_named_by_row_and_column() {
        let cases = [
            (
                "t [s],A_x [mm],A_y [mm],A_z [mm]\n0,1,2,3\n",
                "flap angle column",
            ),
            (
                "t [s],flap [deg],A_x [mm],A_y [mm]\n0,0,1,2\n",
                "no `A_z` column",
            ),
            (
                "t [s],flap [deg],A_x [deg],A_y [mm],A_z [mm]\n",
                "is a length",
            ),
            (
                "t [s],flap [deg],A_x [mm],A_y [mm],A_z [mm]\n0,0,1,2,3\n1,0,1,,3\n2,0,1,2,3\n",
                "row 3, column `A_y`",
            ),
            (
                "t [s],flap [deg],A_x [mm],A_y [mm],A_z [mm]\n0,0,1,2,3\n0,0,1,2,3\n1,0,1,2,3\n",
                "strictly increasing",
            ),
            (
                "t [s],flap [deg],A_x [mm],A_y [mm],A_z [mm]\n0,,1,2,3\n",
                "row 2, column `flap`",
            ),
            ("t [s],flap [deg],A_w [mm]\n", "unknown column `A_w`"),
        ];
        for (i, (text, expected)) in cases.iter().enumerate() {
            let path = write(&format!("bad{i}.csv"), text);
            let e = read_markers(&path).unwrap_err().to_string();
            assert!(e.contains(expected), "{e}\n  expected: {expected}");
            assert!(e.contains(&format!("bad{i}.csv")), "{e}");
        }
    }
}
