//! The wing as particles (seed 001, section 2.6 and Fig. 8): the film as triangles of mass
//! `area x surface density`, each rod as line segments of mass `length x linear density`, every
//! particle at its element's centroid; the rods' densities scaled by one factor so that the model
//! weighs what the wing weighed (the seed's glue correction: the glue sits evenly on the rods).
//!
//! Elements are made in the material coordinates `(u, v)` of the reference instant
//! ([`super::map`]): the film's outline polygon is triangulated there (ear clipping, the
//! `earcut` crate, a port of mapbox/earcut) and each triangle cut into `s^2` similar ones; the
//! rods run straight in `(u, v)` between their markers. Areas and lengths are those of the
//! mapped reference shape, and they hold for all time (mass is conserved).

use super::map::{SurfaceMap, apply};
use super::wing::{Rod, WingBuild};
use glam::DVec3;

/// Why the wing's mass model cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MassError {
    /// The film's outline does not triangulate (it crosses itself in the reference plane).
    #[error(
        "{file}: the film's outline does not triangulate in the reference plane (does it cross itself?)"
    )]
    Outline {
        /// The wing description.
        file: String,
    },
    /// The film alone outweighs the wing.
    #[error(
        "{file}: the film alone weighs {film_kg:.4e} kg, at least the weighed mass {weighed_kg:.4e} kg; the glue correction scales the rods and cannot make them weigh nothing or less"
    )]
    FilmTooHeavy {
        /// The wing description.
        file: String,
        /// The film's mass, kg.
        film_kg: f64,
        /// The weighed mass, kg.
        weighed_kg: f64,
    },
}

/// What a part is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PartKind {
    /// The film (membrane).
    Film,
    /// A rod.
    Rod,
}

/// One particle: an element's mass at its centroid.
#[derive(Debug, Clone, PartialEq)]
pub struct Particle {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Material coordinates of the centroid, m.
    pub uv: [f64; 2],
    /// The map's marker weights at the centroid.
    pub weights: Vec<f64>,
}

/// The film or one rod as particles.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// `film` or the rod's name.
    pub name: String,
    /// Film or rod.
    pub kind: PartKind,
    /// Its particles (masses after the glue correction).
    pub particles: Vec<Particle>,
    /// Mass as described (rods before the glue correction), kg.
    pub nominal_mass_kg: f64,
    /// Mass in the model, kg.
    pub mass_kg: f64,
    /// Area (film, m^2) or length (rod, m) of the reference shape.
    pub size: f64,
    /// Each marker's share of the part's mass, `sum_i m_i w_ij`, kg: the part's inertial force
    /// is `-sum_j W_j a_j` for marker accelerations `a_j`.
    pub marker_masses: Vec<f64>,
    /// The elements as drawn (film: triangles, rods: segments), as marker weights at their
    /// corners, for frames.
    pub corners: Vec<Vec<Vec<f64>>>,
}

/// The whole wing's mass model.
#[derive(Debug, Clone, PartialEq)]
pub struct WingMasses {
    /// Film first, then the rods in the description's order.
    pub parts: Vec<Part>,
    /// The factor applied to every rod's linear density.
    pub glue_scale: f64,
}

impl WingMasses {
    /// Total mass in the model, kg.
    pub fn mass_kg(&self) -> f64 {
        self.parts.iter().map(|p| p.mass_kg).sum()
    }
}

fn part(
    name: String,
    kind: PartKind,
    elements: Vec<Element>,
    map: &SurfaceMap,
    density: f64,
) -> Part {
    let n = map.centres.len();
    let particles: Vec<Particle> = elements
        .iter()
        .map(|(size, uv, _)| Particle {
            mass_kg: size * density,
            uv: *uv,
            weights: map.weights(*uv),
        })
        .collect();
    let mut marker_masses = vec![0.0; n];
    for p in &particles {
        for (m, w) in marker_masses.iter_mut().zip(&p.weights) {
            *m += p.mass_kg * w;
        }
    }
    let mass: f64 = particles.iter().map(|p| p.mass_kg).sum();
    Part {
        name,
        kind,
        particles,
        nominal_mass_kg: mass,
        mass_kg: mass,
        size: elements.iter().map(|e| e.0).sum(),
        marker_masses,
        corners: elements.into_iter().map(|e| e.2).collect(),
    }
}

/// An element: its size (area or length), its centroid's `(u, v)` and its corners' weights.
type Element = (f64, [f64; 2], Vec<Vec<f64>>);

/// The film's elements: the outline ear-clipped in `(u, v)`, each triangle cut into `s^2`;
/// `at` maps `(u, v)` to the reference shape. `None` when the outline does not triangulate.
fn film_elements(
    build: &WingBuild,
    map: &SurfaceMap,
    at: &dyn Fn([f64; 2]) -> DVec3,
) -> Option<Vec<Element>> {
    let outline: Vec<[f64; 2]> = build.film.outline.iter().map(|&m| map.centres[m]).collect();
    let mut triangles: Vec<usize> = Vec::new();
    earcut::Earcut::new().earcut(outline.iter().copied(), &[] as &[usize], &mut triangles);
    let polygon_area = 0.5
        * outline
            .iter()
            .zip(outline.iter().cycle().skip(1))
            .map(|(a, b)| a[0] * b[1] - a[1] * b[0])
            .sum::<f64>()
            .abs();
    let triangulated: f64 = triangles
        .chunks(3)
        .map(|t| {
            let (a, b, c) = (outline[t[0]], outline[t[1]], outline[t[2]]);
            0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
        })
        .sum();
    if triangles.is_empty() || (triangulated - polygon_area).abs() > 1e-9 * polygon_area {
        return None;
    }
    let s = build.film.subdivisions;
    let lerp = |a: [f64; 2], b: [f64; 2], c: [f64; 2], i: f64, j: f64| {
        let (fi, fj) = (i / s as f64, j / s as f64);
        [
            a[0] + fi * (b[0] - a[0]) + fj * (c[0] - a[0]),
            a[1] + fi * (b[1] - a[1]) + fj * (c[1] - a[1]),
        ]
    };
    let mut film_elements = Vec::new();
    for t in triangles.chunks(3) {
        let (a, b, c) = (outline[t[0]], outline[t[1]], outline[t[2]]);
        for i in 0..s {
            for j in 0..s - i {
                let (i, j) = (i as f64, j as f64);
                let mut small = vec![[
                    lerp(a, b, c, i, j),
                    lerp(a, b, c, i + 1.0, j),
                    lerp(a, b, c, i, j + 1.0),
                ]];
                if i + j + 1.0 < s as f64 {
                    small.push([
                        lerp(a, b, c, i + 1.0, j),
                        lerp(a, b, c, i + 1.0, j + 1.0),
                        lerp(a, b, c, i, j + 1.0),
                    ]);
                }
                for tri in small {
                    let p = tri.map(at);
                    let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                    let centroid = [
                        (tri[0][0] + tri[1][0] + tri[2][0]) / 3.0,
                        (tri[0][1] + tri[1][1] + tri[2][1]) / 3.0,
                    ];
                    film_elements.push((
                        area,
                        centroid,
                        tri.iter().map(|c| map.weights(*c)).collect(),
                    ));
                }
            }
        }
    }
    Some(film_elements)
}

/// Each rod's elements: straight in `(u, v)` between its markers, `segments` a span.
fn rod_elements(rod: &Rod, map: &SurfaceMap, at: &dyn Fn([f64; 2]) -> DVec3) -> Vec<Element> {
    let mut elements = Vec::new();
    for pair in rod.markers.windows(2) {
        let (a, b) = (map.centres[pair[0]], map.centres[pair[1]]);
        for k in 0..rod.segments {
            let f = |x: f64| [a[0] + x * (b[0] - a[0]), a[1] + x * (b[1] - a[1])];
            let (s0, s1) = (
                k as f64 / rod.segments as f64,
                (k + 1) as f64 / rod.segments as f64,
            );
            let length = (at(f(s1)) - at(f(s0))).length();
            elements.push((
                length,
                f(0.5 * (s0 + s1)),
                vec![map.weights(f(s0)), map.weights(f(s1))],
            ));
        }
    }
    elements
}

/// Builds the particles of the film and the rods on `map`, with `reference` the markers'
/// positions at t/T = 0 (in the build's marker order), and applies the glue correction.
pub fn discretise(
    build: &WingBuild,
    map: &SurfaceMap,
    reference: &[DVec3],
) -> Result<WingMasses, MassError> {
    let file = build.path.display().to_string();
    let at = |uv: [f64; 2]| apply(&map.weights(uv), reference);
    let Some(film_elements) = film_elements(build, map, &at) else {
        return Err(MassError::Outline { file });
    };
    let film = part(
        "film".into(),
        PartKind::Film,
        film_elements,
        map,
        build.film.surface_density_kg_m2,
    );
    let rods: Vec<Part> = build
        .rods
        .iter()
        .map(|rod| {
            part(
                rod.name.clone(),
                PartKind::Rod,
                rod_elements(rod, map, &at),
                map,
                rod.linear_density_kg_m,
            )
        })
        .collect();
    let rods_kg: f64 = rods.iter().map(|r| r.mass_kg).sum();
    if film.mass_kg >= build.weighed_mass_kg {
        return Err(MassError::FilmTooHeavy {
            file,
            film_kg: film.mass_kg,
            weighed_kg: build.weighed_mass_kg,
        });
    }
    let glue_scale = (build.weighed_mass_kg - film.mass_kg) / rods_kg;
    let mut parts = vec![film];
    for mut rod in rods {
        for p in &mut rod.particles {
            p.mass_kg *= glue_scale;
        }
        for m in &mut rod.marker_masses {
            *m *= glue_scale;
        }
        rod.mass_kg = rod.particles.iter().map(|p| p.mass_kg).sum();
        parts.push(rod);
    }
    Ok(WingMasses { parts, glue_scale })
}
