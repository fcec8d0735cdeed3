//! A progress bar on stderr, drawn only on a terminal and only once a run has lasted a second.

use std::io::{IsTerminal, Write};
use std::time::Instant;

/// Progress of one run.
pub(crate) struct Progress {
    enabled: bool,
    start: Instant,
    last_draw: Option<Instant>,
    drawn: bool,
}

impl Progress {
    /// A bar that draws when `wanted` and stderr is a terminal.
    pub(crate) fn new(wanted: bool) -> Self {
        Self {
            enabled: wanted && std::io::stderr().is_terminal(),
            start: Instant::now(),
            last_draw: None,
            drawn: false,
        }
    }

    /// Reports the fraction done.
    pub(crate) fn update(&mut self, fraction: f64) {
        self.update_with(fraction, "");
    }

    /// Reports the fraction done with a note after the bar (`12/40 runs, 1 failed`).
    pub(crate) fn update_with(&mut self, fraction: f64, note: &str) {
        if !self.enabled || self.start.elapsed().as_secs_f64() < 1.0 {
            return;
        }
        if self
            .last_draw
            .is_some_and(|t| t.elapsed().as_millis() < 100)
        {
            return;
        }
        self.last_draw = Some(Instant::now());
        let width = 40;
        let done = ((fraction.clamp(0.0, 1.0)) * width as f64) as usize;
        let elapsed = self.start.elapsed().as_secs_f64();
        let left = if fraction > 0.0 {
            elapsed * (1.0 - fraction) / fraction
        } else {
            0.0
        };
        eprint!(
            "\r[{}{}] {:5.1}%  {note}  {:.0} s left ",
            "#".repeat(done),
            " ".repeat(width - done),
            100.0 * fraction,
            left
        );
        let _ = std::io::stderr().flush();
        self.drawn = true;
    }

    /// Ends the bar's line.
    pub(crate) fn finish(&mut self) {
        if self.drawn {
            eprintln!();
        }
    }
}
