//! Records the git revision of the source tree for run manifests, and validates every WGSL
//! shader in `shaders/` with naga, so that a shader error breaks `cargo build` (with the file,
//! line and column) instead of surfacing when a GPU first loads it.
use std::process::Command;

/// Parses and validates each `shaders/*.wgsl` (naga's WGSL front end and validator, every
/// capability allowed: which ones a device offers is wgpu's to check at run time).
fn validate_shaders() {
    println!("cargo:rerun-if-changed=shaders");
    let mut files: Vec<_> = std::fs::read_dir("shaders")
        .expect("the shaders folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "wgsl"))
        .collect();
    files.sort();
    for path in files {
        println!("cargo:rerun-if-changed={}", path.display());
        let name = path.display().to_string();
        let src = std::fs::read_to_string(&path).expect("a readable shader");
        let module = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| {
            panic!("{}", e.emit_to_string_with_path(&src, &name));
        });
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&src, &name)));
    }
}

fn main() {
    validate_shaders();
    let rev = Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let dirty = Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .is_some_and(|o| !o.stdout.is_empty());
    println!(
        "cargo:rustc-env=FLAPSIM_GIT_REVISION={rev}{}",
        if dirty { "-dirty" } else { "" }
    );
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/index");
}
