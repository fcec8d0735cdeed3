//! The `flapsim` command. See `flapsim --help`.

mod cli;

use clap::Parser;

fn main() {
    let parsed = cli::Cli::parse();
    if let Err(f) = cli::execute(parsed) {
        eprintln!("error: {:#}", f.error);
        std::process::exit(f.code);
    }
}
