//! The committed header include/towsteer_plugin.h is what cbindgen generates from src/abi.rs
//! (and the StabilitySample record of src/lib.rs) with cbindgen.toml. Regenerate it with
//! `TOWSTEER_UPDATE_HEADER=1 cargo test -p towsteer-plugin-api --test header`.

use std::path::Path;

#[test]
fn plugin_header_is_up_to_date() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(crate_dir.join("src/lib.rs"))
        .with_src(crate_dir.join("src/abi.rs"))
        .generate()
        .expect("cbindgen failed on src/lib.rs and src/abi.rs");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../include/towsteer_plugin.h");
    if std::env::var_os("TOWSTEER_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/towsteer_plugin.h is out of date: regenerate it with \
         TOWSTEER_UPDATE_HEADER=1 cargo test -p towsteer-plugin-api --test header"
    );
}
