//! Option values of the command line as clap `ValueEnum`s (clap lists and checks them), each
//! converted into the library's own type; the library stays free of clap.

use clap::ValueEnum;
use flapsim::induced::Backend;
use flapsim::render::frames::RendererChoice;
use flapsim::render::raster::Colouring;

/// `--backend`: where induced velocities are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// A hardware GPU when present, else the fast CPU path.
    Auto,
    /// A hardware GPU (an error if there is none).
    Gpu,
    /// wgpu's software adapter (lavapipe).
    GpuSoftware,
    /// The fast CPU path (SIMD, f32).
    Cpu,
    /// The f64 reference kernels on the CPU (slow; the ground truth).
    CpuReference,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Gpu => Backend::Gpu,
            BackendArg::GpuSoftware => Backend::GpuSoftware,
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::CpuReference => Backend::CpuReference,
        }
    }
}

/// `--view`: the camera of a frame dump (orthographic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ViewArg {
    /// From above, behind and to the side.
    Oblique,
    /// From the side.
    Side,
    /// From above.
    Top,
    /// From the front.
    Front,
    /// From behind.
    Rear,
}

impl ViewArg {
    /// The view's name in `flapsim::render::raster::VIEWS`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            ViewArg::Oblique => "oblique",
            ViewArg::Side => "side",
            ViewArg::Top => "top",
            ViewArg::Front => "front",
            ViewArg::Rear => "rear",
        }
    }
}

/// `--colour`: what colours the wing elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColourArg {
    /// Ring circulation.
    Circulation,
    /// Pressure difference across the wing.
    Pressure,
}

impl From<ColourArg> for Colouring {
    fn from(c: ColourArg) -> Self {
        match c {
            ColourArg::Circulation => Colouring::Circulation,
            ColourArg::Pressure => Colouring::Pressure,
        }
    }
}

/// `--renderer`: what draws the PNG frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RendererArg {
    /// A hardware GPU when present, else the CPU rasteriser.
    Auto,
    /// A hardware GPU (an error if there is none).
    Gpu,
    /// wgpu's software adapter (lavapipe).
    GpuSoftware,
    /// The CPU rasteriser.
    Cpu,
}

impl From<RendererArg> for RendererChoice {
    fn from(r: RendererArg) -> Self {
        match r {
            RendererArg::Auto => RendererChoice::Auto,
            RendererArg::Gpu => RendererChoice::Gpu,
            RendererArg::GpuSoftware => RendererChoice::GpuSoftware,
            RendererArg::Cpu => RendererChoice::Cpu,
        }
    }
}

/// `--size WIDTHxHEIGHT` in pixels (the range is checked where the frames are drawn).
pub(super) fn parse_size(s: &str) -> Result<(u32, u32), String> {
    s.split_once('x')
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .ok_or_else(|| format!("expected WIDTHxHEIGHT in pixels, e.g. 800x600; got `{s}`"))
}
