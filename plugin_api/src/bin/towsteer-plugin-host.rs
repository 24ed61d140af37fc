//! `towsteer-plugin-host LIBRARY`: runs one plugin library for a `Registry` in another process
//! (the default isolation of `towsteer_plugin_api::Registry`), answering its requests on stdin
//! and stdout. Started by the registry, not by hand.

use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args_os().skip(1);
    match (args.next(), args.next()) {
        (Some(library), None) => towsteer_plugin_api::serve_plugin_host(library.as_ref()),
        _ => {
            eprintln!("usage: towsteer-plugin-host LIBRARY (started by towsteer, not by hand)");
            ExitCode::from(2)
        }
    }
}
