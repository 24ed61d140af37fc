//! `towsteer export-fmu`: writes an FMU of a design, for FMI 2.0 or 3.0 (`--fmi`),
//! Co-Simulation, Model Exchange or both (`--kind`), a zip archive of
//!
//! - `modelDescription.xml` (from `towsteer_fmi::model_description`: the crate `towsteer-fmi`
//!   declares the variables and their value references for this tool and for the library);
//! - `binaries/linux64/towsteer.so` (FMI 2.0) or `binaries/x86_64-linux/towsteer.so` (FMI 3.0):
//!   the shared library `libtowsteer.so` of the `towsteer-capi` crate, which exports the `ts_*`
//!   API, the 44 FMI 2.0 functions and the 75 FMI 3.0 functions, for every kind of FMU;
//! - `resources/model.json`: the design, settings and interfaces, read at instantiation (its
//!   GUID, the FMI 3.0 instantiation token, is a hash of this file and of the library version);
//! - `documentation/index.html`.
//!
//! The tool does not depend on the library's crate; it takes the library from, in this order:
//!
//! 1. `--library PATH`;
//! 2. `libtowsteer.so` next to the executable: cargo puts both in `target/<profile>/`, so
//!    `cargo build --release -p towsteer-capi` followed by `cargo run --release -- export-fmu`
//!    finds it;
//! 3. `../lib/libtowsteer.so` from the executable's directory (an installed `bin/` + `lib/`).
//!
//! Otherwise it stops with an error that names the places it looked and the build command.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use towsteer_core::{Aerodynamics, PlateModel};
use towsteer_fmi::{self as fmi, FmiVersion, FmuResources, Interfaces};
use zip::write::SimpleFileOptions;
use zip::CompressionMethod;

use crate::text::speed;
use crate::{DesignArgs, Failure};

/// The FMI version of `--fmi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FmiArg {
    /// FMI 2.0.
    #[value(name = "2")]
    Two,
    /// FMI 3.0.
    #[value(name = "3")]
    Three,
}

/// The interface types of `--kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum KindArg {
    /// Co-Simulation: the FMU steps itself, exactly.
    Cs,
    /// Model Exchange: the host's solver integrates the continuous states.
    Me,
    /// Both in one FMU.
    Both,
}

/// Arguments of `towsteer export-fmu`.
#[derive(Debug, Args)]
pub struct ExportFmuArgs {
    /// The .fmu file to write (".fmu" is added when the name has no extension; its directory is
    /// created if needed).
    path: PathBuf,
    /// FMI version: 2 (FMI 2.0, the default) or 3 (FMI 3.0, with the state-space matrices,
    /// natural frequencies and mode shapes as arrays).
    #[arg(long, value_enum, default_value = "2")]
    fmi: FmiArg,
    /// Interface type: cs (Co-Simulation, the default), me (Model Exchange: continuous states
    /// q, q' for the host's solver, with directional derivatives) or both.
    #[arg(long, value_enum, default_value = "cs")]
    kind: KindArg,
    #[command(flatten)]
    design: DesignArgs,
    /// The libtowsteer.so to pack (default: the one next to this executable, as `cargo build
    /// --release -p towsteer-capi` puts it, else in ../lib/).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Aerodynamic model of the FMU, fixed at export: quasi-steady (the paper's strip theory,
    /// the default) or unsteady (Theodorsen strip theory in finite-state form, docs/model.md
    /// section 12: 8M states with the lag states; the FMU declares `aero_model` = 1 and has no
    /// gust input and no root loads yet; Co-Simulation only).
    #[arg(long, default_value = "quasi-steady")]
    aero: Aerodynamics,
}

const LIBRARY_NAME: &str = "libtowsteer.so";

/// The candidate locations of the library, in search order.
fn library_candidates() -> Vec<PathBuf> {
    let Ok(exe) = std::env::current_exe() else {
        return Vec::new();
    };
    let Some(dir) = exe.parent() else {
        return Vec::new();
    };
    vec![
        dir.join(LIBRARY_NAME),
        dir.join("..").join("lib").join(LIBRARY_NAME),
    ]
}

/// Whether `bytes` are a 64-bit little-endian ELF shared library: type ET_DYN and, unlike a
/// position-independent executable, no PT_INTERP program header.
fn is_shared_library(bytes: &[u8]) -> bool {
    let u16_at = |o: usize| {
        bytes
            .get(o..o + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
    };
    let u32_at = |o: usize| {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let u64_at = |o: usize| {
        bytes
            .get(o..o + 8)
            .and_then(|b| b.try_into().ok())
            .map(u64::from_le_bytes)
    };
    const ET_DYN: u16 = 3;
    const PT_INTERP: u32 = 3;
    if !bytes.starts_with(b"\x7fELF\x02\x01") || u16_at(16) != Some(ET_DYN) {
        return false;
    }
    let (Some(phoff), Some(phentsize), Some(phnum)) = (u64_at(32), u16_at(54), u16_at(56)) else {
        return false;
    };
    (0..phnum as usize).all(|i| {
        let at = phoff as usize + i * phentsize as usize;
        u32_at(at).is_some_and(|t| t != PT_INTERP)
    })
}

/// The largest library `export-fmu` reads (bytes): libtowsteer.so is a few MB; without a
/// bound, `--library /dev/zero` read until memory ran out.
const MAX_LIBRARY_BYTES: u64 = 1 << 30;

/// Reads the library and checks that it is a shared library naming the FMI functions of the
/// version `fmi` (the Model Exchange ones too when `me`).
fn read_library(path: &Path, fmi: FmiVersion, me: bool) -> Result<Vec<u8>, Failure> {
    let bytes = towsteer_optim::checkpoint::read_bounded(path, MAX_LIBRARY_BYTES)
        .map_err(|e| Failure::input(format!("cannot read --library {}: {e}", path.display())))?;
    let names = |name: &str| {
        let needle = format!("\0{name}\0");
        bytes.windows(needle.len()).any(|w| w == needle.as_bytes())
    };
    let (version, step, me_function) = match fmi {
        FmiVersion::Fmi2 => ("2.0", "fmi2DoStep", "fmi2GetDerivatives"),
        FmiVersion::Fmi3 => ("3.0", "fmi3DoStep", "fmi3GetContinuousStateDerivatives"),
    };
    if !is_shared_library(&bytes) || !names(step) || (me && !names(me_function)) {
        return Err(Failure::input(format!(
            "{} is not a towsteer shared library with the FMI {version} functions{} (expected \
             an ELF libtowsteer.so from `cargo build --release -p towsteer-capi`)",
            path.display(),
            if me { " of Model Exchange" } else { "" }
        )));
    }
    Ok(bytes)
}

fn find_library(
    explicit: Option<&Path>,
    fmi: FmiVersion,
    me: bool,
) -> Result<(PathBuf, Vec<u8>), Failure> {
    if let Some(p) = explicit {
        return Ok((p.to_path_buf(), read_library(p, fmi, me)?));
    }
    let candidates = library_candidates();
    for p in &candidates {
        if p.is_file() {
            return Ok((p.clone(), read_library(p, fmi, me)?));
        }
    }
    let searched: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
    Err(Failure::input(format!(
        "cannot find {LIBRARY_NAME} (searched: {}); build it with `cargo build --release -p \
         towsteer-capi` (it is written next to target/release/towsteer) or pass --library PATH",
        if searched.is_empty() {
            "nothing: the executable's directory is unknown".to_string()
        } else {
            searched.join(", ")
        }
    )))
}

/// Days since 1970-01-01 to (year, month, day), proleptic Gregorian (H. Hinnant's
/// civil_from_days).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// The current UTC time as an xs:dateTime, e.g. 2026-12-14T17:05:00Z.
fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64);
    let (y, m, d) = civil_from_days(secs.div_euclid(86_400));
    let s = secs.rem_euclid(86_400);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        s / 3600,
        s / 60 % 60,
        s % 60
    )
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `documentation/index.html`: what the FMU models, its variables and how it steps.
fn documentation(
    res: &FmuResources,
    flutter: Option<f64>,
    divergence: Option<f64>,
    warning: Option<&str>,
) -> String {
    let d = &res.design;
    let layup: Vec<String> = d.layup.iter().map(|a| format!("{a}")).collect();
    let mut rows = String::new();
    for v in fmi::variables(res) {
        let causality = match v.causality {
            fmi::Causality::Parameter => "parameter (fixed)",
            fmi::Causality::Input => "input",
            fmi::Causality::CalculatedParameter => "calculated parameter (fixed)",
            fmi::Causality::Output => "output",
            fmi::Causality::Local => "continuous state or derivative",
            fmi::Causality::Independent => "independent (time)",
        };
        let shape = if v.dims.is_empty() {
            String::new()
        } else {
            let dims: Vec<String> = v.dims.iter().map(usize::to_string).collect();
            format!(" [{}]", dims.join(" x "))
        };
        rows += &format!(
            "<tr><td><code>{}</code>{shape}</td><td>{}</td><td>{causality}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(&v.name),
            v.vr,
            v.unit,
            v.start.map_or(String::new(), |s| format!("{s}")),
            html_escape(&v.description)
        );
    }
    let v_max = res.settings.v_max;
    let i = res.interfaces;
    let p = match i.fmi_version {
        FmiVersion::Fmi2 => "fmi2",
        FmiVersion::Fmi3 => "fmi3",
    };
    let mut running = String::new();
    if i.co_simulation {
        running += &format!(
            "<h2>Co-Simulation</h2>\n<p>The inputs are held over each communication step and \
             <code>{p}DoStep</code> advances the state by the exact zero-order-hold \
             discretisation of the linear system over that step (one matrix exponential, \
             computed anew whenever the airspeed or the step size changes, so variable \
             communication step sizes are exact too).</p>\n"
        );
    }
    if i.model_exchange {
        running += &format!(
            "<h2>Model Exchange</h2>\n<p>The continuous states are the generalised coordinates \
             and velocities x = [q; q'] of the Ritz basis (<code>{p}GetContinuousStates</code>, \
             nominal values {nq} m and {nv} m/s), and <code>{p}GetDerivatives</code> gives \
             x' = S(V) x + g(V) w<sub>g</sub> of the exact linear system at the current inputs; \
             <code>{p}GetDirectionalDerivative</code> gives its exact partial derivatives. The \
             model has no events: its equations are continuous in the inputs, so an input may \
             change in continuous-time mode (no event indicators, no time events).</p>\n",
            nq = fmi::NOMINAL_Q,
            nv = fmi::NOMINAL_QDOT,
        );
    }
    let warning = warning.map_or(String::new(), |w| {
        format!("<p><strong>{}</strong></p>\n", html_escape(w))
    });
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>towsteer FMU</title></head>
<body>
<h1>towsteer: tow-steered composite plate, {kind}</h1>
<p>A cantilevered, symmetric, variable-angle-tow composite plate (semi-span {span} m, chord
{chord} m) with the layup [{layup}]s, tow angles T0 = {t0} deg at the root and T1 = {t1} deg at
the tip, modelled with {terms} spanwise Rayleigh-Ritz terms and {aero}</p>
<p>Flutter speed {flutter}; divergence speed {divergence} (at the start value of the air
density).</p>
{warning}{running}<p>The plate starts at rest in the static shape of a tip point load that
gives <code>initial_tip_deflection</code>. The root loads are the resultants of the model's
distributed lift and inertial loads (force summation).</p>
<p>The parameters are fixed: set them before <code>{p}ExitInitializationMode</code>. Calls
that break the state machine, unknown value references and non-finite or out-of-range values
return an error status and log the reason (category logStatusError). FMU states can be saved,
restored and serialised. Input and output derivatives, asynchronous steps, intermediate
updates, clocks and event mode in Co-Simulation are not provided.</p>
<h2>Variables</h2>
<table border="1" cellpadding="3">
<tr><th>name</th><th>value reference</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>
{rows}</table>
<p>Generated by towsteer {version}.</p>
</body></html>
"#,
        kind = describe(i),
        span = res.settings.span,
        chord = res.settings.chord,
        layup = layup.join("/"),
        t0 = d.t0,
        t1 = d.t1,
        terms = res.settings.terms,
        aero = match res.aero() {
            Aerodynamics::QuasiSteady => "strip-theory quasi-steady\naerodynamics: A q'' + rho V B q' + (rho V<sup>2</sup> C + E) q = -rho V w<sub>g</sub> G.".to_string(),
            Aerodynamics::Unsteady => format!(
                "Theodorsen's unsteady strip\ntheory in finite-state form (R. T. Jones' two lag states per generalised coordinate;\n{} states: [Omega r; r'; Omega y1; Omega y2] in the in-vacuo modal coordinates r,\ndocs/model.md section 12; <code>aero_model</code> = 1). A gust input and the root loads of\nthis model are not provided yet.",
                Aerodynamics::Unsteady.state_dim(2 * res.settings.terms)
            ),
        },
        flutter = speed(flutter, v_max),
        divergence = speed(divergence, v_max),
        version = env!("CARGO_PKG_VERSION"),
    )
}

fn write_zip(path: &Path, entries: &[(&str, &[u8], u32)]) -> Result<(), Failure> {
    let io = |e: std::io::Error| Failure::run(format!("cannot write {}: {e}", path.display()));
    let zerr =
        |e: zip::result::ZipError| Failure::run(format!("cannot write {}: {e}", path.display()));
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    // Built in memory, then written atomically: a kill mid-write leaves the previous FMU whole.
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, bytes, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .unix_permissions(*mode);
        zip.start_file(*name, options).map_err(zerr)?;
        zip.write_all(bytes).map_err(io)?;
    }
    let bytes = zip.finish().map_err(zerr)?.into_inner();
    towsteer_optim::checkpoint::write_atomic(path, &bytes).map_err(|e| Failure::run(e.to_string()))
}

/// The path to write: `path` itself when it ends in ".fmu", with ".fmu" added when it has no
/// extension, refused with another extension.
fn fmu_path(path: &Path) -> Result<PathBuf, Failure> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("fmu") => Ok(path.to_path_buf()),
        None => {
            let mut p = path.as_os_str().to_owned();
            p.push(".fmu");
            Ok(PathBuf::from(p))
        }
        Some(other) => Err(Failure::input(format!(
            "the FMU's file name {} must end in .fmu, not .{other} (a name without an \
             extension gets .fmu added)",
            path.display()
        ))),
    }
}

/// The interfaces of `--fmi` and `--kind`.
fn interfaces(args: &ExportFmuArgs) -> Interfaces {
    Interfaces {
        fmi_version: match args.fmi {
            FmiArg::Two => FmiVersion::Fmi2,
            FmiArg::Three => FmiVersion::Fmi3,
        },
        co_simulation: args.kind != KindArg::Me,
        model_exchange: args.kind != KindArg::Cs,
    }
}

/// Runs the command.
pub fn run(args: &ExportFmuArgs) -> Result<ExitCode, Failure> {
    let path = fmu_path(&args.path)?;
    let (mut settings, design) = args.design.resolve()?;
    settings.aero = args.aero;
    let interfaces = interfaces(args);
    let res = FmuResources::new(design.clone(), settings.clone()).with_interfaces(interfaces);
    res.validate().map_err(Failure::input)?;
    let (library_path, library) = find_library(
        args.library.as_deref(),
        interfaces.fmi_version,
        interfaces.model_exchange,
    )?;
    let model = PlateModel::new(settings)?;
    let result = model.analyse(&design)?;
    let json = res.to_json();
    let xml = fmi::model_description(&res, &now_utc());
    // Issue 17: a first instability in a mode not converged in M is said, here and in the FMU
    // (the variable unconverged_modes_unstable_below and a logged warning).
    let warning = result.warning();
    if let Some(w) = &warning {
        eprintln!("{w}");
    }
    let html = documentation(
        &res,
        result.flutter.map(|f| f.speed),
        result.divergence_speed,
        warning.as_deref(),
    );
    let platform = match interfaces.fmi_version {
        FmiVersion::Fmi2 => "linux64",
        FmiVersion::Fmi3 => "x86_64-linux",
    };
    let binary = format!("binaries/{platform}/{}.so", fmi::MODEL_IDENTIFIER);
    let resource = format!("resources/{}", fmi::RESOURCE_FILE);
    write_zip(
        &path,
        &[
            ("modelDescription.xml", xml.as_bytes(), 0o644),
            (&binary, &library, 0o755),
            (&resource, json.as_bytes(), 0o644),
            ("documentation/index.html", html.as_bytes(), 0o644),
        ],
    )?;
    println!(
        "wrote {} ({}; guid {}, {} from {})",
        path.display(),
        describe(interfaces),
        fmi::guid(&json),
        binary,
        library_path.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// "FMI 2.0 Co-Simulation", "FMI 3.0 Co-Simulation and Model Exchange", ...
fn describe(i: Interfaces) -> String {
    let version = match i.fmi_version {
        FmiVersion::Fmi2 => "FMI 2.0",
        FmiVersion::Fmi3 => "FMI 3.0",
    };
    let kinds = match (i.co_simulation, i.model_exchange) {
        (true, true) => "Co-Simulation and Model Exchange",
        (false, true) => "Model Exchange",
        _ => "Co-Simulation",
    };
    format!("{version} {kinds}")
}

#[cfg(test)]
mod tests {
    use super::civil_from_days;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_801), (2026, 12, 14));
    }
}
