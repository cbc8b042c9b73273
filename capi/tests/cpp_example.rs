//! Builds `examples/control_loop.cpp` with the system C++ compiler against this crate's shared
//! library and runs it on `examples/talos_balance.toml`: 1,000 ticks with live retuning and a
//! program swap, every tick solved, torques finite, the weight carried, zero allocations inside
//! the library in the loop (its counting allocator), bad input answered with a status.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding `libwbc_capi.so` (cargo builds the library's crate types next to the
/// test binary's `deps/`).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let dir = deps.parent().unwrap().to_path_buf();
    assert!(
        dir.join("libwbc_capi.so").exists() || deps.join("libwbc_capi.so").exists(),
        "no libwbc_capi.so in {} or {}",
        dir.display(),
        deps.display()
    );
    if dir.join("libwbc_capi.so").exists() {
        dir
    } else {
        deps.to_path_buf()
    }
}

#[test]
fn cpp_control_loop_runs_a_thousand_ticks_without_allocating() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = crate_dir.parent().unwrap();
    let lib = lib_dir();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("control_loop");
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    let status = Command::new(&cxx)
        .args(["-std=c++17", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(crate_dir.join("include"))
        .arg(crate_dir.join("examples/control_loop.cpp"))
        .arg("-L")
        .arg(&lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lwbc_capi", "-o"])
        .arg(&out)
        .status()
        .expect("a C++ compiler (set CXX)");
    assert!(
        status.success(),
        "{cxx} failed on examples/control_loop.cpp"
    );
    let run = Command::new(&out)
        .arg(root.join("examples/talos_balance.toml"))
        .arg("1000")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    print!("{stdout}");
    eprint!("{}", String::from_utf8_lossy(&run.stderr));
    assert!(run.status.success(), "control_loop failed");
    assert!(stdout.contains(" 0 allocations in the loop"), "{stdout}");
}
