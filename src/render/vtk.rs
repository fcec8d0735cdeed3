//! A frame's geometry as VTK XML PolyData (`.vtp`, ASCII; Kitware, "VTK File Formats", VTK User's
//! Guide 11th ed., ch. 19) and the time series of frames as a ParaView collection (`.pvd`).
//!
//! Cells, in VTK's order: particles as vertices, wake filaments as lines, then the body triangles
//! and the wing elements as polygons. Cell data: `kind` (0 body, 1 wing element, 2 filament,
//! 3 particle), `circulation` (wing elements: ring circulation, filaments: filament circulation,
//! m^2/s), `pressure` (wing elements, Pa) and `particle_strength` (m^3/s); `NaN` where a field
//! does not apply.

use super::geometry::FrameGeometry;
use glam::DVec3;
use std::fmt::Write;

/// A VTK PolyData piece: points, cells (vertices, lines, polygons) and their data arrays, in
/// VTK's cell order (vertices, lines, strips, polygons; no strips are written).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PolyData {
    /// The points.
    pub points: Vec<DVec3>,
    /// Vertex cells (point indices).
    pub verts: Vec<Vec<usize>>,
    /// Line cells.
    pub lines: Vec<Vec<usize>>,
    /// Polygon cells.
    pub polys: Vec<Vec<usize>>,
    /// Integer cell arrays, one value per cell in VTK's order.
    pub cell_ints: Vec<(String, Vec<i32>)>,
    /// Float cell arrays (`NaN` where a value does not apply); the first is the active scalars.
    pub cell_floats: Vec<(String, Vec<f64>)>,
    /// Float point arrays.
    pub point_floats: Vec<(String, Vec<f64>)>,
    /// 3-vector point arrays.
    pub point_vectors: Vec<(String, Vec<DVec3>)>,
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "NaN".to_string()
    }
}

impl PolyData {
    /// Appends a cell of the points `ps` to `section` (0 vertices, 1 lines, 2 polygons).
    pub fn add_cell(&mut self, section: usize, ps: &[DVec3]) {
        let start = self.points.len();
        self.points.extend_from_slice(ps);
        let cell = (start..start + ps.len()).collect();
        match section {
            0 => self.verts.push(cell),
            1 => self.lines.push(cell),
            _ => self.polys.push(cell),
        }
    }

    /// The piece as a `.vtp` document (ASCII).
    pub fn to_xml(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
            self.points.len(),
            self.verts.len(),
            self.lines.len(),
            self.polys.len()
        );
        s.push_str(
            "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        );
        for p in &self.points {
            let _ = writeln!(s, "{:e} {:e} {:e}", p.x, p.y, p.z);
        }
        s.push_str("</DataArray>\n</Points>\n");
        if !self.point_floats.is_empty() || !self.point_vectors.is_empty() {
            s.push_str("<PointData>\n");
            for (name, v) in &self.point_floats {
                let _ = writeln!(
                    s,
                    "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
                );
                s.push_str(&v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" "));
                s.push_str("\n</DataArray>\n");
            }
            for (name, v) in &self.point_vectors {
                let _ = writeln!(
                    s,
                    "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
                );
                s.push_str(
                    &v.iter()
                        .map(|p| format!("{} {} {}", num(p.x), num(p.y), num(p.z)))
                        .collect::<Vec<_>>()
                        .join(" "),
                );
                s.push_str("\n</DataArray>\n");
            }
            s.push_str("</PointData>\n");
        }
        let scalars = self.cell_floats.first().map_or("", |c| c.0.as_str());
        let _ = writeln!(s, "<CellData Scalars=\"{scalars}\">");
        for (name, v) in &self.cell_ints {
            let _ = writeln!(
                s,
                "<DataArray type=\"Int32\" Name=\"{name}\" format=\"ascii\">"
            );
            s.push_str(
                &v.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" "),
            );
            s.push_str("\n</DataArray>\n");
        }
        for (name, v) in &self.cell_floats {
            let _ = writeln!(
                s,
                "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
            );
            s.push_str(&v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" "));
            s.push_str("\n</DataArray>\n");
        }
        s.push_str("</CellData>\n");
        let none: Vec<Vec<usize>> = Vec::new();
        for (tag, list) in [
            ("Verts", &self.verts),
            ("Lines", &self.lines),
            ("Strips", &none),
            ("Polys", &self.polys),
        ] {
            let _ = writeln!(s, "<{tag}>");
            let conn: Vec<String> = list.iter().flatten().map(|i| i.to_string()).collect();
            let mut offsets = Vec::with_capacity(list.len());
            let mut end = 0;
            for c in list {
                end += c.len();
                offsets.push(end.to_string());
            }
            let _ = writeln!(
                s,
                "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n{}\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n{}\n</DataArray>\n</{tag}>",
                conn.join(" "),
                offsets.join(" ")
            );
        }
        s.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
        s
    }
}

/// The frame as a `.vtp` document.
pub fn polydata(g: &FrameGeometry) -> String {
    let mut out = PolyData::default();
    // per cell, in VTK's order: kind, circulation, pressure, particle strength
    let mut data: [Vec<(i32, f64, f64, f64)>; 3] = Default::default();
    let nan = f64::NAN;
    for p in &g.particles {
        out.add_cell(0, &[p.position]);
        data[0].push((3, nan, nan, p.strength));
    }
    for f in &g.filaments {
        out.add_cell(1, &[f.start, f.end]);
        data[1].push((2, f.circulation, nan, nan));
    }
    for t in &g.body_triangles {
        out.add_cell(2, t);
        data[2].push((0, nan, nan, nan));
    }
    for p in &g.panels {
        out.add_cell(2, &p.corners);
        data[2].push((1, p.circulation, p.pressure, nan));
    }
    let all: Vec<&(i32, f64, f64, f64)> = data.iter().flatten().collect();
    out.cell_ints
        .push(("kind".into(), all.iter().map(|d| d.0).collect()));
    out.cell_floats = vec![
        ("circulation".into(), all.iter().map(|d| d.1).collect()),
        ("pressure".into(), all.iter().map(|d| d.2).collect()),
        (
            "particle_strength".into(),
            all.iter().map(|d| d.3).collect(),
        ),
    ];
    out.to_xml()
}

/// A ParaView collection of `(time, file)` pairs.
pub fn collection(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// A measured deforming wing's elements at one instant ([`crate::deform::shape::Snapshot`]) as
/// a `.vtp` document: rod segments as lines, film triangles as polygons; point data
/// `acceleration` (m/s^2, a vector) and `acceleration_magnitude`; cell data `part` (the index of
/// the element's part: 0 the film, then the rods in the description's order).
pub fn wing_snapshot(s: &crate::deform::shape::Snapshot) -> String {
    let mut out = PolyData::default();
    let mut acceleration = Vec::new();
    let mut part = Vec::new();
    for (cell, p) in &s.segments {
        out.add_cell(1, &cell.map(|i| s.points[i]));
        acceleration.extend(cell.map(|i| s.acceleration[i]));
        part.push(*p as i32);
    }
    for (cell, p) in &s.triangles {
        out.add_cell(2, &cell.map(|i| s.points[i]));
        acceleration.extend(cell.map(|i| s.acceleration[i]));
        part.push(*p as i32);
    }
    out.point_floats.push((
        "acceleration_magnitude".into(),
        acceleration.iter().map(|a| a.length()).collect(),
    ));
    out.point_vectors
        .push(("acceleration".into(), acceleration));
    out.cell_ints.push(("part".into(), part));
    out.to_xml()
}
