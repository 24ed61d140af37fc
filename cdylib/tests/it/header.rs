//! The committed header include/towsteer.h is what cbindgen generates from src/lib.rs and its
//! modules with cbindgen.toml. Regenerate it with `TOWSTEER_UPDATE_HEADER=1 cargo test -p
//! towsteer-capi --test it header`.

use std::path::Path;

#[test]
fn header_is_up_to_date() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(crate_dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen failed on src/lib.rs");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../include/towsteer.h");
    if std::env::var_os("TOWSTEER_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/towsteer.h is out of date: regenerate it with \
         TOWSTEER_UPDATE_HEADER=1 cargo test -p towsteer-capi --test it header"
    );
}

/// Issue 18: the documentation of each `int` function in the header lists every status code it
/// can return (set_parameter could return TS_ERR_NUMERICAL, which it did not list). The table
/// is what the code of src/exports.rs returns: every function can return TS_ERR_PANIC (the panic
/// boundary), and those that need the model can fail in its deferred rebuild.
#[test]
fn every_function_documents_the_codes_it_returns() {
    let header = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../include/towsteer.h"),
    )
    .unwrap();
    let build = ["TS_ERR_INVALID_VALUE", "TS_ERR_NUMERICAL"];
    let table: &[(&str, &[&str])] = &[
        (
            "ts_model_set_parameter",
            &["TS_ERR_UNKNOWN_NAME", "TS_ERR_INVALID_VALUE"],
        ),
        ("ts_model_get_parameter", &["TS_ERR_UNKNOWN_NAME"]),
        ("ts_model_set_layup", &["TS_ERR_INVALID_VALUE"]),
        ("ts_model_get_layup", &["TS_ERR_BUFFER_TOO_SMALL"]),
        ("ts_model_state_matrix", &["TS_ERR_BUFFER_TOO_SMALL"]),
        (
            "ts_model_matrix",
            &["TS_ERR_UNKNOWN_NAME", "TS_ERR_BUFFER_TOO_SMALL"],
        ),
        ("ts_model_evaluate", &[]),
        ("ts_model_reset", &[]),
        ("ts_model_reset_tip_deflection", &[]),
        ("ts_model_step", &[]),
        ("ts_model_get_output", &["TS_ERR_UNKNOWN_NAME"]),
        ("ts_model_get_state", &["TS_ERR_BUFFER_TOO_SMALL"]),
        ("ts_model_warning", &["TS_ERR_BUFFER_TOO_SMALL"]),
        ("ts_model_gradients", &["TS_ERR_BUFFER_TOO_SMALL"]),
    ];
    let needs_model = [
        "ts_model_state_matrix",
        "ts_model_matrix",
        "ts_model_evaluate",
        "ts_model_reset_tip_deflection",
        "ts_model_step",
        "ts_model_get_output",
        "ts_model_get_state",
        "ts_model_warning",
        "ts_model_gradients",
    ];
    let lines: Vec<&str> = header.lines().collect();
    let mut seen = 0;
    for (i, line) in lines.iter().enumerate() {
        let Some(rest) = line.strip_prefix("int ") else {
            continue;
        };
        let name = rest.split('(').next().unwrap();
        let (_, own) = table
            .iter()
            .find(|(f, _)| *f == name)
            .unwrap_or_else(|| panic!("{name} is not in this test's table"));
        seen += 1;
        let mut doc: Vec<&str> = lines[..i]
            .iter()
            .rev()
            .take_while(|l| l.starts_with("//"))
            .map(|l| l.trim_start_matches('/'))
            .collect();
        doc.reverse();
        let doc = doc.join(" ");
        let mut codes = vec!["TS_OK", "TS_ERR_NULL_POINTER", "TS_ERR_PANIC"];
        codes.extend(own.iter());
        if needs_model.contains(&name) {
            codes.extend(build);
        }
        let returns = doc
            .find("Returns TS_OK")
            .map(|k| &doc[k..])
            .unwrap_or_else(|| panic!("the documentation of {name} has no \"Returns TS_OK\""));
        for code in codes {
            assert!(
                returns.contains(code),
                "the documentation of {name} does not list {code}: {returns}"
            );
        }
    }
    assert_eq!(seen, table.len());
}
