//! The build links no system BLAS/LAPACK (issue 12): Cargo.lock has none of the crates that
//! brought it (and its download machinery), and the built binary's dynamic dependencies name no
//! such library.

use std::process::Command;

#[test]
fn the_lock_file_has_no_system_blas_crate_and_no_download_machinery() {
    let lock = include_str!("../../Cargo.lock");
    let names: Vec<&str> = lock
        .lines()
        .filter_map(|l| l.strip_prefix("name = \""))
        .filter_map(|l| l.strip_suffix('"'))
        .collect();
    assert!(
        names.contains(&"clarabel"),
        "Cargo.lock read wrongly: {} names",
        names.len()
    );
    for banned in [
        "openblas-src",
        "openblas-build",
        "netlib-src",
        "intel-mkl-src",
        "blis-src",
        "ureq",
        "rustls",
        "aws-lc-sys",
        "aws-lc-rs",
    ] {
        assert!(!names.contains(&banned), "Cargo.lock pulls {banned}");
    }
}

#[test]
fn the_binary_links_no_blas_lapack_or_gfortran() {
    let out = Command::new("ldd")
        .arg(env!("CARGO_BIN_EXE_towsteer"))
        .output()
        .expect("ldd runs (Debian's libc-bin)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let libs = String::from_utf8_lossy(&out.stdout);
    assert!(
        libs.contains("libc.so"),
        "ldd output not understood: {libs}"
    );
    for banned in [
        "libopenblas",
        "liblapack",
        "libblas",
        "libgfortran",
        "libcblas",
    ] {
        assert!(!libs.contains(banned), "towsteer links {banned}:\n{libs}");
    }
}

/// Issue 14: the default build links no MPI library (the MPI engine is behind the cargo feature
/// `mpi`, which `cargo build --release --features mpi` turns on).
#[cfg(not(feature = "mpi"))]
#[test]
fn the_default_binary_links_no_mpi_library() {
    let out = Command::new("ldd")
        .arg(env!("CARGO_BIN_EXE_towsteer"))
        .output()
        .expect("ldd runs (Debian's libc-bin)");
    let libs = String::from_utf8_lossy(&out.stdout);
    assert!(
        libs.contains("libc.so"),
        "ldd output not understood: {libs}"
    );
    assert!(
        !libs.contains("libmpi"),
        "the default build links MPI:\n{libs}"
    );
}
