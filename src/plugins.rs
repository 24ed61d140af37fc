//! `towsteer plugins`: the strategies available to the optimiser, built in or loaded.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use serde_json::{json, Value};
use towsteer_plugin_api::{
    is_plugin_file_name, Isolation, PluginHost, Registry, StrategyInfo, StrategyKind,
};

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
        if let Some(note) = unnamed_libraries(dir) {
            eprintln!("{note}");
        }
    }
    for file in files {
        reg.load_library(file)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    Ok(reg)
}

/// The note on the shared libraries of `dir` that are not named as plugins (and so were not
/// loaded), naming them and the rule; `None` when there are none.
pub fn unnamed_libraries(dir: &std::path::Path) -> Option<String> {
    let suffix = std::env::consts::DLL_SUFFIX;
    let mut skipped: Vec<String> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.ends_with(suffix) && !is_plugin_file_name(n))
        .collect();
    if skipped.is_empty() {
        return None;
    }
    skipped.sort();
    Some(format!(
        "note: --plugin-dir {}: not loaded, as their names are not plugin names: {}. A directory's plugins are the files named libtowsteer_plugin_NAME{suffix} or towsteer_plugin_NAME{suffix}; rename a plugin so, or load it by path with --plugin FILE",
        dir.display(),
        skipped.join(", ")
    ))
}

/// How a strategy and its parameters are given on the command line.
fn usage(s: &StrategyInfo) -> String {
    let flag = match s.kind {
        StrategyKind::Sampler => "--sampler",
        StrategyKind::Objective => "--objective",
    };
    let params: Vec<String> = s
        .parameters
        .iter()
        .map(|p| {
            format!(
                "{}={}",
                p.name,
                p.default.clone().unwrap_or_else(|| "VALUE".into())
            )
        })
        .collect();
    if params.is_empty() {
        format!("{flag} {}", s.name)
    } else {
        format!("{flag} {}:{}", s.name, params.join(","))
    }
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
        "usage": usage(s),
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
    println!(
        "A strategy takes its parameters as NAME:KEY=VALUE,KEY=VALUE (those left out keep their defaults),\ne.g. --objective reliability:required_speed=35 or --sampler monte-carlo:rounds=20.\n"
    );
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
        println!("          use: {}", usage(s));
    }
    Ok(ExitCode::SUCCESS)
}
