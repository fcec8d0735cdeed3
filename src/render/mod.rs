//! Rendering: plots as self-contained SVG (the comparison's phase profiles). Frames of bodies and
//! wakes (issue 7) are not built yet.

pub mod plot;
