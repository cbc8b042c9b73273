//! `include/wbc.h` is what cbindgen generates from `src/` (with `cbindgen.toml`): the checked-in
//! header cannot drift from the Rust side. `WBC_BLESS=1 cargo test -p wbc-capi --test header`
//! rewrites it.

use std::path::Path;

#[test]
fn header_is_in_sync_with_the_rust_side() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses src/")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = dir.join("include/wbc.h");
    if std::env::var_os("WBC_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "capi/include/wbc.h is out of date: rerun with WBC_BLESS=1 \
         (cargo test -p wbc-capi --test header) and commit it"
    );
}
