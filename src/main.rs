//! The `flapsim` command. See `flapsim --help`.

mod cli;

use clap::Parser;

fn main() {
    quiet_display_probe();
    let parsed = cli::Cli::parse();
    // the main thread is one of the pool's workers: the runs' parallel loops start on it and
    // share their work with the other workers, instead of being handed to the pool while this
    // thread sleeps on each one (a wake-up and a sleep per loop, hundreds of loops a run)
    let _ = rayon::ThreadPoolBuilder::new()
        .use_current_thread()
        .build_global();
    if let Err(f) = cli::execute(parsed) {
        eprintln!("error: {:#}", f.error);
        std::process::exit(f.code);
    }
}

/// Gives the process a runtime directory when it has none, so that probing the GPU adapters on a
/// machine without a display is silent: without one, the Wayland client library that the Vulkan
/// loader pulls in prints `error: XDG_RUNTIME_DIR is invalid or not set in the environment.`
/// on every probe (twice on a plain `flapsim run` of a vortex scene), though nothing failed.
fn quiet_display_probe() {
    let missing =
        std::env::var_os("XDG_RUNTIME_DIR").is_none_or(|dir| !std::path::Path::new(&dir).is_dir());
    if missing {
        // SAFETY: called first thing in `main`, before any thread is started (the argument
        // parser and the rayon pool come after), so nothing reads the environment concurrently.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir()) };
    }
}
