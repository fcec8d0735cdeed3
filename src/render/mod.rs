//! Rendering: plots as self-contained SVG (`plot`), and frame dumps of a run (`frames`): the
//! frame's geometry (`geometry`), its triangles and the CPU rasteriser (`raster`), the wgpu
//! offscreen renderer (`gpu`), PNG files (`png_file`) and ParaView's VTK PolyData (`vtk`).

pub mod annotate;
pub mod frames;
pub mod geometry;
pub mod gpu;
pub mod plot;
pub mod png_file;
pub mod raster;
pub mod timeseries;
pub mod vtk;
