//! `towsteer`: aeroelastic tailoring of tow-steered composite plates from the command line. The
//! tool is the library `towsteer_cli`; this is its entry point.

fn main() -> std::process::ExitCode {
    towsteer_cli::main()
}
