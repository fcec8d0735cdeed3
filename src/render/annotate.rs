//! What a frame says in words: the time in wingbeats at the top left, and a colour bar on the
//! right with the wing elements' quantity, its unit and round tick values. Drawn on the image
//! after either renderer (GPU or CPU), so both carry the same annotation.
//!
//! The glyphs are the public-domain 8x8 bitmap font of the `font8x8` crate (Basic Latin and
//! Latin-1, so `µ` and `²` are there), scaled by whole pixels: no font file, no shaping, which
//! is all a label of a few ASCII words needs.

use super::plot::{nice_ticks, tick_label, ticks_within};
use super::raster::{Colouring, Image, diverging};
use font8x8::UnicodeFonts;

/// The words and the scale a frame is annotated with.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// The wing elements' quantity and unit (`pressure difference [Pa]`).
    pub title: String,
    /// The value at full colour, in the title's unit (the bar runs from `-scale` to `scale`);
    /// `None` where no wing element carries the quantity (strip models): no bar.
    pub scale: Option<f64>,
    /// The frame's time in wingbeats.
    pub wingbeats: f64,
}

impl Legend {
    /// The legend of a frame coloured by `colouring` at `scale` (SI: m²/s or Pa), at time `t_s`
    /// of a flapping at `frequency_hz`.
    pub fn new(colouring: Colouring, scale: Option<f64>, t_s: f64, frequency_hz: f64) -> Self {
        let title = match colouring {
            Colouring::Circulation => "circulation [m\u{b2}/s]",
            Colouring::Pressure => "pressure difference [Pa]",
        };
        Legend {
            title: title.into(),
            scale,
            wingbeats: t_s * frequency_hz,
        }
    }
}

/// Black, for the text and the bar's outline.
const INK: [u8; 3] = [0, 0, 0];

/// The glyph of `c` (a box where the font has none).
fn glyph(c: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .unwrap_or([0xff, 0x81, 0x81, 0x81, 0x81, 0x81, 0x81, 0xff])
}

fn put(image: &mut Image, x: i64, y: i64, rgb: [u8; 3]) {
    if x < 0 || y < 0 || x >= i64::from(image.width) || y >= i64::from(image.height) {
        return;
    }
    let i = 4 * (y as usize * image.width as usize + x as usize);
    image.rgba[i..i + 3].copy_from_slice(&rgb);
    image.rgba[i + 3] = 255;
}

/// Draws `text` with its top-left corner at `(x, y)`, each font pixel `scale` pixels wide;
/// returns the width drawn.
pub fn text(image: &mut Image, x: i64, y: i64, text: &str, scale: i64) -> i64 {
    let mut pen = x;
    for c in text.chars() {
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            put(
                                image,
                                pen + col * scale + dx,
                                y + row as i64 * scale + dy,
                                INK,
                            );
                        }
                    }
                }
            }
        }
        pen += 8 * scale;
    }
    pen - x
}

/// The width `text` takes at `scale`.
fn text_width(text: &str, scale: i64) -> i64 {
    8 * scale * text.chars().count() as i64
}

/// The font's pixel size for an image: 1 up to 400 px high, then one more per 400 px.
fn font_scale(image: &Image) -> i64 {
    1 + i64::from(image.height) / 400
}

/// Annotates `image`: the time at the top left, the colour bar (from `-scale`, blue, to
/// `scale`, red, the map the wing elements are drawn with) on the right with round ticks and
/// the title above it. Nothing is drawn where the image is too small to hold it.
pub fn annotate(image: &mut Image, legend: &Legend) {
    let s = font_scale(image);
    let (w, h) = (i64::from(image.width), i64::from(image.height));
    let line = 10 * s;
    text(
        image,
        4 * s,
        4 * s,
        &format!("t = {:.3} wingbeats", legend.wingbeats),
        s,
    );
    let Some(scale) = legend.scale.filter(|s| s.is_finite() && *s > 0.0) else {
        return;
    };
    let step = nice_ticks(-scale, scale, 4);
    let labels: Vec<(f64, String)> = ticks_within(-scale, scale, step)
        .map(|v| (v, tick_label(v, step)))
        .collect();
    let label_width = labels
        .iter()
        .map(|(_, l)| text_width(l, s))
        .max()
        .unwrap_or(0);
    let bar_width = 12 * s;
    let top = 4 * s + 2 * line;
    let bottom = h - 4 * s - line / 2;
    let right = w - 4 * s - label_width - 4 * s;
    let left = right - bar_width;
    if bottom - top < 4 * line || left < w / 2 {
        return;
    }
    let title_x = (w - 4 * s - text_width(&legend.title, s)).max(0);
    text(image, title_x, 4 * s + line, &legend.title, s);
    let value_at = |y: i64| scale * (1.0 - 2.0 * (y - top) as f64 / (bottom - top) as f64);
    for y in top..=bottom {
        let rgb = diverging(value_at(y), scale);
        for x in left..right {
            put(image, x, y, rgb);
        }
        put(image, left - 1, y, INK);
        put(image, right, y, INK);
    }
    for x in left - 1..=right {
        put(image, x, top - 1, INK);
        put(image, x, bottom + 1, INK);
    }
    for (v, label) in labels {
        let y = top + ((1.0 - v / scale) * 0.5 * (bottom - top) as f64).round() as i64;
        for x in right..right + 3 * s {
            put(image, x, y, INK);
        }
        text(image, right + 4 * s, y - 4 * s, &label, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            rgba: [255, 255, 255, 255].repeat((width * height) as usize),
        }
    }

    fn pixel(image: &Image, x: u32, y: u32) -> [u8; 3] {
        let i = 4 * (y * image.width + x) as usize;
        [image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]]
    }

    #[test]
    fn a_glyph_is_drawn_where_its_bits_are() {
        // 'I' of the font: rows 0x1E and 0x0C; its row 0 has bits 1-4 set
        let mut image = blank(16, 16);
        let width = text(&mut image, 0, 0, "I", 1);
        assert_eq!(width, 8);
        let row0: Vec<bool> = (0..8).map(|x| pixel(&image, x, 0) == INK).collect();
        let bits = font8x8::BASIC_FONTS.get('I').unwrap()[0];
        for (x, inked) in row0.iter().enumerate() {
            assert_eq!(*inked, bits & (1 << x) != 0, "column {x}");
        }
    }

    #[test]
    fn the_bar_runs_red_at_the_top_to_blue_at_the_bottom_with_round_ticks() {
        let mut image = blank(400, 300);
        let legend = Legend::new(Colouring::Pressure, Some(3.7), 0.125, 6.0);
        assert!((legend.wingbeats - 0.75).abs() < 1e-12);
        annotate(&mut image, &legend);
        // find the bar: the column on the right half with the most non-white, non-black pixels
        let coloured = |x: u32| {
            (0..300)
                .filter(|&y| {
                    let p = pixel(&image, x, y);
                    p != [255, 255, 255] && p != INK
                })
                .count()
        };
        let x = (200..400).max_by_key(|&x| coloured(x)).unwrap();
        assert!(coloured(x) > 150, "{}", coloured(x));
        let ys: Vec<u32> = (0..300)
            .filter(|&y| {
                let p = pixel(&image, x, y);
                p != [255, 255, 255] && p != INK
            })
            .collect();
        let (top, bottom) = (
            pixel(&image, x, ys[0]),
            pixel(&image, x, *ys.last().unwrap()),
        );
        assert!(top[0] > top[2], "the top is red: {top:?}");
        assert!(bottom[2] > bottom[0], "the bottom is blue: {bottom:?}");
        // ticks at multiples of 2 (a round step for +-3.7 in about four intervals)
        assert_eq!(nice_ticks(-3.7, 3.7, 4), 2.0);
    }

    #[test]
    fn a_tiny_image_or_a_frame_without_elements_gets_the_time_only() {
        let mut image = blank(16, 16);
        annotate(
            &mut image,
            &Legend::new(Colouring::Circulation, Some(1e-3), 1.0, 6.0),
        );
        let mut image = blank(300, 200);
        annotate(
            &mut image,
            &Legend::new(Colouring::Circulation, None, 1.0, 6.0),
        );
        // the time is written at the top left in both
        assert!((0..16).any(|x| (0..16).any(|y| pixel(&image, x, y) == INK)));
    }
}
