//! `towsteer plugins`: the strategies available to the optimiser, built in or loaded.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde_json::{json, Value};
use towsteer_plugin_api::{Registry, StrategyInfo};

use crate::Failure;

/// Arguments of `towsteer plugins`.
#[derive(Debug, Args)]
pub struct PluginsArgs {
    /// Also load every plugin library (*.so) in this directory (repeatable). Directories in
    /// TOWSTEER_PLUGIN_PATH (':'-separated, absolute) are loaded too; the working directory never
    /// is.
    #[arg(long = "plugin-dir")]
    plugin_dir: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The built-ins plus the libraries of `TOWSTEER_PLUGIN_PATH` and of every `--plugin-dir`.
pub fn registry(dirs: &[PathBuf]) -> Result<Registry, Failure> {
    let reg = Registry::with_builtins();
    reg.load_env().map_err(|e| Failure::input(e.to_string()))?;
    for dir in dirs {
        reg.load_dir(dir)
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
    let strategies = registry(&args.plugin_dir)?.strategies();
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
