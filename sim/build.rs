//! Makes the programs that use wbc-sim find libmujoco at run time, wherever the clone lives.
//!
//! mujoco-rs links `libmujoco.so` from `MUJOCO_DYNAMIC_LINK_DIR` (an absolute path that
//! `.cargo/config.toml` sets to `<repo>/.deps/mujoco/lib`), but the library's own name
//! (`libmujoco.so.3.17.0`) must also be found when a program starts. Two ways, both needed:
//!
//! * an rpath on this package's own tests, examples and binaries (a link argument reaches only
//!   the package whose build script emits it), so they run even outside cargo;
//! * a link-search folder inside the target directory holding a link to the library: cargo puts
//!   such folders on `LD_LIBRARY_PATH` when `cargo test` / `cargo run` start any program of the
//!   workspace, so the tests of the packages that depend on wbc-sim (the root `wbc`) run too.

use std::env;
use std::path::{Path, PathBuf};

const VAR: &str = "MUJOCO_DYNAMIC_LINK_DIR";
const SONAME: &str = "libmujoco.so.3.17.0";

fn main() {
    println!("cargo::rerun-if-env-changed={VAR}");
    println!("cargo::rerun-if-changed=build.rs");
    let target_os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let dir = match env::var(VAR) {
        Ok(d) => PathBuf::from(d),
        Err(_) => {
            println!(
                "cargo::warning={VAR} is not set: run scripts/setup.sh and build inside the \
                 repository (its .cargo/config.toml sets it)"
            );
            return;
        }
    };
    if target_os != "linux" {
        return;
    }
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", dir.display());

    let lib = dir.join(SONAME);
    println!("cargo::rerun-if-changed={}", lib.display());
    let Ok(real) = lib.canonicalize() else {
        println!(
            "cargo::warning={} not found: run scripts/setup.sh",
            lib.display()
        );
        return;
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("mujoco-lib");
    std::fs::create_dir_all(&out).expect("create OUT_DIR/mujoco-lib");
    relink(&out.join(SONAME), &real);
    println!("cargo::rustc-link-search=native={}", out.display());
}

/// Points `link` at `target`, replacing an older link.
fn relink(link: &Path, target: &Path) {
    if std::fs::read_link(link).ok().as_deref() == Some(target) {
        return;
    }
    let _ = std::fs::remove_file(link);
    #[cfg(unix)]
    std::os::unix::fs::symlink(target, link).expect("symlink libmujoco into OUT_DIR");
    #[cfg(not(unix))]
    std::fs::copy(target, link)
        .map(drop)
        .expect("copy libmujoco into OUT_DIR");
}
