//! Frames as PNG files (8-bit RGBA) through the `png` crate, and read back for comparisons.

use super::raster::Image;
use std::path::Path;

/// Writes an image as an 8-bit RGBA PNG.
pub fn write(path: &Path, image: &Image) -> std::io::Result<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, image.width, image.height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(std::io::Error::other)?;
    w.write_image_data(&image.rgba)
        .map_err(std::io::Error::other)?;
    w.finish().map_err(std::io::Error::other)
}

/// Why a PNG could not be read: the file and the problem.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct PngReadError {
    /// The file.
    pub path: std::path::PathBuf,
    /// What went wrong.
    pub problem: PngProblem,
}

/// What went wrong reading a PNG.
#[derive(Debug, thiserror::Error)]
pub enum PngProblem {
    /// The file does not open.
    #[error("{0}")]
    Open(std::io::Error),
    /// Its header is not a PNG's.
    #[error("not a PNG: {0}")]
    NotPng(png::DecodingError),
    /// Its image would not fit in memory.
    #[error("image too large")]
    TooLarge,
    /// Its data do not decode.
    #[error("{0}")]
    Decode(png::DecodingError),
    /// It is not 8-bit RGBA (the colour type and depth found).
    #[error("expected 8-bit RGBA, found {0}")]
    Layout(String),
}

/// Reads an 8-bit RGBA PNG (what [`write()`] writes); other layouts are an error naming the file.
pub fn read(path: &Path) -> Result<Image, PngReadError> {
    let at = |problem| PngReadError {
        path: path.to_path_buf(),
        problem,
    };
    let file = std::fs::File::open(path).map_err(|e| at(PngProblem::Open(e)))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| at(PngProblem::NotPng(e)))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| at(PngProblem::TooLarge))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| at(PngProblem::Decode(e)))?;
    if info.color_type != png::ColorType::Rgba || info.bit_depth != png::BitDepth::Eight {
        return Err(at(PngProblem::Layout(format!(
            "{:?} at {:?}",
            info.color_type, info.bit_depth
        ))));
    }
    buf.truncate(info.buffer_size());
    Ok(Image {
        width: info.width,
        height: info.height,
        rgba: buf,
    })
}
