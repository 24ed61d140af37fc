//! `towsteer plugins`: the strategies available to the optimiser, built in or loaded.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde_json::{json, Value};
use towsteer_plugin_api::{Isolation, PluginHost, Registry, StrategyInfo};

use crate::Failure;

/// Arguments of `towsteer plugins`.
#[derive(Debug, Args)]
pub struct PluginsArgs {
    /// Also load the plugin libraries of this directory (repeatable): the files named
    /// libtowsteer_plugin_*.so or towsteer_plugin_*.so, no other. Directories in
    /// TOWSTEER_PLUGIN_PATH (':'-separated, absolute) are loaded too; the working directory never
    /// is.
    #[arg(long = "plugin-dir")]
    plugin_dir: Vec<PathBuf>,
    /// Also load this plugin library, whatever its name (repeatable).
    #[arg(long = "plugin")]
    plugin: Vec<PathBuf>,
    /// Load plugin libraries into this process instead of one child process per library:
    /// faster calls, but a plugin that crashes or hangs takes towsteer with it.
    #[arg(long)]
    in_process_plugins: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Arguments of the hidden `towsteer plugin-host`: the child process of one plugin library.
#[derive(Debug, Args)]
pub struct PluginHostArgs {
    /// The plugin library.
    library: PathBuf,
}

/// Runs `towsteer plugin-host LIBRARY`, started by towsteer itself for each plugin library.
pub fn run_host(args: &PluginHostArgs) -> Result<ExitCode, Failure> {
    Ok(towsteer_plugin_api::serve_plugin_host(&args.library))
}

/// How plugin libraries run: in a child process each (`towsteer plugin-host LIBRARY`, this
/// executable run again) unless `in_process`.
fn isolation(in_process: bool) -> Result<Isolation, Failure> {
    if in_process {
        return Ok(Isolation::InProcess);
    }
    let exe = std::env::current_exe().map_err(|e| {
        Failure::run(format!(
            "cannot find the towsteer executable to run plugins out of process: {e} (use --in-process-plugins)"
        ))
    })?;
    Ok(Isolation::OutOfProcess(
        PluginHost::new(exe).arg("plugin-host"),
    ))
}

/// The built-ins plus the libraries of `TOWSTEER_PLUGIN_PATH`, of every `--plugin-dir` and every
/// `--plugin`.
pub fn registry(
    dirs: &[PathBuf],
    files: &[PathBuf],
    in_process: bool,
) -> Result<Registry, Failure> {
    let reg = Registry::with_builtins().with_isolation(isolation(in_process)?);
    reg.load_env().map_err(|e| Failure::input(e.to_string()))?;
    for dir in dirs {
        reg.load_dir(dir)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    for file in files {
        reg.load_library(file)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    Ok(reg)
}

fn to_json(s: &StrategyInfo) -> Value {
    json!({
        "kind": s.kind.to_string(),
        "name": s.name,
        "description": s.description,
        "parameters": s.parameters.iter().map(|p| json!({
            "name": p.name,
            "default": p.default,
            "description": p.description,
        })).collect::<Vec<_>>(),
        "origin": s.origin.to_string(),
    })
}

/// Runs `towsteer plugins`.
pub fn run(args: &PluginsArgs) -> Result<ExitCode, Failure> {
    let strategies =
        registry(&args.plugin_dir, &args.plugin, args.in_process_plugins)?.strategies();
    if args.json {
        let all: Vec<Value> = strategies.iter().map(to_json).collect();
        println!("{}", Value::Array(all));
        return Ok(ExitCode::SUCCESS);
    }
    for s in &strategies {
        println!("{:<9} {:<20} {}", s.kind, s.name, s.origin);
        println!("          {}", s.description);
        for p in &s.parameters {
            let default = match &p.default {
                Some(d) => format!("default {d}"),
                None => "required".to_string(),
            };
            println!("          {}=... ({default}): {}", p.name, p.description);
        }
    }
    Ok(ExitCode::SUCCESS)
}
