//! Loading plugin libraries: the built-in library equals the static built-ins bit for bit; the
//! C example sampler; and the negative cases (wrong ABI version, wrong table sizes, missing
//! entry symbol, a strategy returning an error, a strategy panicking, bad parameters), each a
//! clear error after which the host keeps working. `Registry::with_builtins()` loads out of
//! process (the `towsteer-plugin-host` of this package); the tests marked so run in process too.

use std::path::PathBuf;

use crate::support::{compile_c_plugin, rust_plugin, scratch};
use towsteer_plugin_api::{
    Isolation, Origin, PluginError, PluginHost, Registry, StabilitySample, StrategyKind,
};

/// The plugin host program of this package.
fn host() -> PluginHost {
    PluginHost::new(env!("CARGO_BIN_EXE_towsteer-plugin-host"))
}

/// A registry of the built-ins for each isolation: out of process, in process.
fn registries() -> [(&'static str, Registry); 2] {
    [
        (
            "out of process",
            Registry::with_builtins().with_isolation(Isolation::OutOfProcess(host())),
        ),
        (
            "in process",
            Registry::with_builtins().with_isolation(Isolation::InProcess),
        ),
    ]
}

fn message(e: PluginError) -> String {
    e.to_string()
}

/// The host still works: a built-in sampler and objective give their values.
fn host_still_works() {
    let reg = Registry::with_builtins();
    let lhs = reg.sampler("lhs", &[]).unwrap();
    let mut p = vec![0.0; 10];
    lhs.sample(5, 2, 1, &mut p).unwrap();
    assert!(p.iter().all(|x| (0.0..1.0).contains(x)));
}

fn c_bad(name: &str, defines: &[&str]) -> PathBuf {
    let dir = scratch(&format!("bad-{name}"));
    let lib = dir.join(format!("lib{name}.so"));
    compile_c_plugin("plugin_api/tests/c/bad_plugin.c", defines, &lib);
    lib
}

fn load_error(lib: &PathBuf) -> String {
    let reg = Registry::with_builtins();
    let before = reg.strategies().len();
    let e = reg
        .load_library(lib)
        .expect_err("the bad library must be refused");
    assert!(matches!(e, PluginError::Load { .. }), "{e:?}");
    assert_eq!(
        reg.strategies().len(),
        before,
        "nothing of a refused library is registered"
    );
    message(e)
}

#[test]
fn the_builtin_library_equals_the_static_builtins_bit_for_bit() {
    let so = rust_plugin("towsteer-builtin-strategies");
    for isolation in [Isolation::OutOfProcess(host()), Isolation::InProcess] {
        builtin_library_bit_for_bit(&so, isolation);
    }
}

fn builtin_library_bit_for_bit(so: &std::path::Path, isolation: Isolation) {
    let loaded = Registry::new().with_isolation(isolation);
    let names = loaded.load_library(so).unwrap();
    let builtin = Registry::with_builtins();
    let (a, b) = (loaded.strategies(), builtin.strategies());
    assert_eq!(names.len(), b.len());
    for (l, s) in a.iter().zip(&b) {
        assert_eq!(
            (l.kind, &l.name, &l.description),
            (s.kind, &s.name, &s.description)
        );
        assert_eq!(l.parameters, s.parameters);
        assert_eq!(s.origin, Origin::Builtin);
        assert_eq!(l.origin, Origin::Library(so.canonicalize().unwrap()));
    }
    let samplers: [(&str, &[(&str, &str)]); 6] = [
        ("monte-carlo", &[]),
        ("monte-carlo", &[("rounds", "8")]),
        ("lhs", &[]),
        ("lhs", &[("jitter", "false")]),
        ("sobol", &[]),
        ("sobol", &[("scramble", "lms")]),
    ];
    for (name, params) in samplers {
        let (x, y) = (
            loaded.sampler(name, params).unwrap(),
            builtin.sampler(name, params).unwrap(),
        );
        for (n, d, seed) in [(16, 3, 0u64), (37, 2, 12345), (1, 5, u64::MAX)] {
            let (mut p, mut q) = (vec![0.0; n * d], vec![0.0; n * d]);
            x.sample(n, d, seed, &mut p).unwrap();
            y.sample(n, d, seed, &mut q).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&p),
                bits(&q),
                "{name} {params:?} n={n} d={d} seed={seed}"
            );
        }
    }
    let nominal = StabilitySample::new(Some(40.5), Some(46.4), 150.0);
    let samples: Vec<StabilitySample> = (0..7)
        .map(|k| StabilitySample::new(Some(38.0 + 0.7 * k as f64), None, 150.0))
        .collect();
    for (name, params) in [
        ("instability-speed", &[][..]),
        ("mean-effective", &[]),
        ("variation", &[]),
        ("reliability", &[("required_speed", "40")]),
        ("mean-and-variation", &[]),
    ] {
        let (x, y) = (
            loaded.objective(name, params).unwrap(),
            builtin.objective(name, params).unwrap(),
        );
        assert_eq!(x.values(), y.values(), "{name}");
        let (mut p, mut q) = (vec![0.0; y.values().len()], vec![0.0; y.values().len()]);
        x.evaluate(&nominal, &samples, &mut p).unwrap();
        y.evaluate(&nominal, &samples, &mut q).unwrap();
        assert_eq!(p, q, "{name}");
    }
}

#[test]
fn wrong_abi_version_is_refused() {
    let m = load_error(&c_bad("version", &["WRONG_VERSION"]));
    assert!(m.contains("plugin ABI version 2, expected 1"), "{m}");
    assert!(
        m.contains("libversion.so"),
        "the message names the file: {m}"
    );
    host_still_works();
}

#[test]
fn wrong_table_sizes_are_refused() {
    let m = load_error(&c_bad("libsize", &["WRONG_LIBRARY_SIZE"]));
    let expected = std::mem::size_of::<towsteer_plugin_api::abi::TspLibrary>();
    assert!(
        m.contains(&format!(
            "TspLibrary table size {} bytes, expected {expected}",
            expected - 8
        )),
        "{m}"
    );
    let m = load_error(&c_bad("stratsize", &["WRONG_STRATEGY_SIZE"]));
    let expected = std::mem::size_of::<towsteer_plugin_api::abi::TspStrategy>();
    assert!(
        m.contains(&format!(
            "strategy 0: TspStrategy table size {} bytes, expected {expected}",
            expected + 8
        )),
        "{m}"
    );
    host_still_works();
}

/// Issue 18: n_strategies was trusted, so an over-claim read tables past the library's array.
#[test]
fn an_over_claimed_strategy_count_is_refused() {
    let m = load_error(&c_bad("hugecount", &["HUGE_COUNT"]));
    assert!(
        m.contains("n_strategies is 1099511627776, more than the 4096 a library may list"),
        "{m}"
    );
    host_still_works();
}

/// Issue 18: plugin outputs were trusted: entries a sampler or objective did not write kept
/// whatever the buffer held, NaN objective values passed, and value_count was unbounded.
#[test]
fn unwritten_and_non_finite_plugin_outputs_are_refused() {
    let lib = rust_plugin("towsteer-misbehaving-plugin");
    for (how, reg) in registries() {
        eprintln!("{how}");
        unwritten_and_non_finite_outputs(&lib, reg);
    }
}

fn unwritten_and_non_finite_outputs(lib: &std::path::Path, reg: Registry) {
    reg.load_library(lib).unwrap();
    let s = reg.sampler("lazy-sampler", &[]).unwrap();
    // A buffer that already holds valid coordinates: they must not pass as the plugin's.
    let mut out = vec![0.5; 6];
    let m = message(s.sample(3, 2, 0, &mut out).unwrap_err());
    assert!(
        m.contains("returned coordinate NaN (unwritten or not a number) (point 0, dimension 0)"),
        "{m}"
    );
    let nominal = StabilitySample::new(Some(40.0), None, 150.0);
    let o = reg.objective("nan-objective", &[]).unwrap();
    let mut v = [0.0; 2];
    let m = message(o.evaluate(&nominal, &[], &mut v).unwrap_err());
    assert!(
        m.contains("returned NaN (unwritten or not a number) for value 'v0'"),
        "{m}"
    );
    let o = reg.objective("half-written-objective", &[]).unwrap();
    let mut v = [7.0; 3];
    let m = message(o.evaluate(&nominal, &[], &mut v).unwrap_err());
    assert!(m.contains("for value 'v1'"), "{m}");
    let m = message(
        reg.objective("many-values-objective", &[])
            .err()
            .expect("an error"),
    );
    assert!(
        m.contains("declares 100000 objective values, more than the 256 allowed"),
        "{m}"
    );
    host_still_works();
}

#[test]
fn missing_entry_symbol_is_refused() {
    let m = load_error(&c_bad("noentry", &["NO_ENTRY"]));
    assert!(m.contains("no entry symbol 'towsteer_plugin_entry'"), "{m}");
    host_still_works();
}

#[test]
fn files_that_are_not_plugins_are_refused() {
    let dir = scratch("not-a-library");
    let text = dir.join("libtext.so");
    std::fs::write(&text, "not an ELF file").unwrap();
    let m = load_error(&text);
    assert!(m.contains("not a loadable shared library"), "{m}");
    let reg = Registry::new();
    let m = message(reg.load_library(dir.join("missing.so")).unwrap_err());
    assert!(m.contains("missing.so") && m.contains("cannot open"), "{m}");
    host_still_works();
}

#[test]
fn a_c_strategy_returning_an_error_gives_its_message() {
    let lib = c_bad("failing", &[]);
    let reg = Registry::with_builtins();
    assert_eq!(reg.load_library(&lib).unwrap(), ["c-failing"]);
    let s = reg.sampler("c-failing", &[]).unwrap();
    let mut out = vec![0.0; 8];
    let m = message(s.sample(4, 2, 99, &mut out).unwrap_err());
    assert_eq!(
        m,
        "strategy 'c-failing': c-failing refuses: n = 4, dims = 2, seed = 99"
    );
    host_still_works();
}

#[test]
fn rust_strategies_that_fail_or_panic_give_clear_errors() {
    let lib = rust_plugin("towsteer-misbehaving-plugin");
    for (how, reg) in registries() {
        eprintln!("{how}");
        failing_and_panicking(&lib, reg);
    }
}

fn failing_and_panicking(lib: &std::path::Path, reg: Registry) {
    reg.load_library(lib).unwrap();

    let s = reg.sampler("panicking-sampler", &[]).unwrap();
    let mut out = vec![0.0; 6];
    for _ in 0..2 {
        // Twice: the instance survives its panic.
        let m = message(s.sample(3, 2, 0, &mut out).unwrap_err());
        assert_eq!(
            m,
            "strategy 'panicking-sampler': panicked: deliberate panic in sample (n = 3)"
        );
    }

    let m = message(
        reg.sampler("panicking-create", &[])
            .err()
            .expect("an error"),
    );
    assert!(
        m.starts_with("strategy 'panicking-create': panicked: deliberate panic in create"),
        "{m}"
    );

    let s = reg.sampler("out-of-range-sampler", &[]).unwrap();
    let m = message(s.sample(3, 2, 0, &mut out).unwrap_err());
    assert!(
        m.contains("returned coordinate 1.5 (point 0, dimension 0) outside [0, 1)"),
        "{m}"
    );

    let o = reg.objective("failing-objective", &[]).unwrap();
    let nominal = StabilitySample::new(Some(40.0), None, 150.0);
    let mut v = [0.0];
    let m = message(o.evaluate(&nominal, &[], &mut v).unwrap_err());
    assert_eq!(
        m,
        "strategy 'failing-objective': deliberate failure at instability speed 40"
    );
    let m = message(
        reg.objective("failing-objective", &[("mode", "refuse")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'failing-objective': mode=refuse: deliberate refusal to create"
    );

    host_still_works();
    let lhs = reg.sampler("lhs", &[]).unwrap();
    lhs.sample(3, 2, 0, &mut out).unwrap();
}

#[test]
fn bad_parameters_and_names_are_named_in_the_error() {
    let reg = Registry::with_builtins();
    let m = message(
        reg.sampler("lhs", &[("jiter", "true")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'lhs': unknown parameter 'jiter' (expected one of: jitter)"
    );
    let m = message(
        reg.sampler("lhs", &[("jitter", "maybe")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'lhs': parameter jitter=maybe is not a boolean (expected true or false)"
    );
    let m = message(
        reg.sampler("sobol", &[("scramble", "owen")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'sobol': parameter scramble=owen is not one of shift, lms, none"
    );
    let m = message(reg.objective("reliability", &[]).err().expect("an error"));
    assert!(
        m.starts_with("strategy 'reliability': parameter 'required_speed' is required"),
        "{m}"
    );
    let m = message(
        reg.objective("mean-effective", &[("x", "1")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'mean-effective': unknown parameter 'x' (it takes no parameters)"
    );
    let m = message(reg.sampler("halton", &[]).err().expect("an error"));
    assert_eq!(
        m,
        "no sampler strategy named 'halton' (known: monte-carlo, lhs, sobol)"
    );
    let m = message(reg.objective("lhs", &[]).err().expect("an error"));
    assert!(m.starts_with("no objective strategy named 'lhs'"), "{m}");
}

#[test]
fn strategies_keep_their_library_loaded() {
    let lib = rust_plugin("towsteer-example-plugin");
    let s = {
        let reg = Registry::new();
        reg.load_library(&lib).unwrap();
        reg.sampler("example-lhs", &[]).unwrap()
        // The registry, and with it its reference to the library, is dropped here.
    };
    let mut out = vec![0.0; 8];
    s.sample(4, 2, 3, &mut out).unwrap();
    assert!(out.iter().all(|x| (0.0..1.0).contains(x)));
    // Sampling from several threads at once through one instance.
    std::thread::scope(|scope| {
        for seed in 0..4 {
            let s = &s;
            scope.spawn(move || {
                let mut o = vec![0.0; 20];
                s.sample(10, 2, seed, &mut o).unwrap();
            });
        }
    });
}

#[test]
fn plugin_directories_and_the_plugin_path() {
    let lib = rust_plugin("towsteer-example-plugin");
    let dir = scratch("plugin-dir");
    let plugin = dir.join("libtowsteer_plugin_example.so");
    std::fs::copy(&lib, &plugin).unwrap();
    std::fs::write(dir.join("README.txt"), "not a plugin, not loaded").unwrap();
    // Issue 18: every *.so of a plugin directory was opened (its initialisers run), and one that
    // is not a plugin failed the whole directory. Only libtowsteer_plugin_*.so and
    // towsteer_plugin_*.so are opened now: these would fail if they were.
    for stray in [
        "libstray.so",
        "libtowsteer_plugin_.so",
        "libtowsteer_plugin_x.so.1",
        "towsteer_plugin_y.txt",
    ] {
        std::fs::write(dir.join(stray), "not an ELF file").unwrap();
    }
    // Not even a library that is a plugin, under another name.
    std::fs::copy(&lib, dir.join("libexample.so")).unwrap();
    let reg = Registry::with_builtins();
    assert_eq!(reg.load_dir(&dir).unwrap(), std::slice::from_ref(&plugin));
    let ours: Vec<_> = reg
        .strategies()
        .into_iter()
        .filter(|s| s.origin != Origin::Builtin)
        .map(|s| (s.kind, s.name))
        .collect();
    assert_eq!(
        ours,
        [
            (StrategyKind::Sampler, "example-lhs".to_string()),
            (
                StrategyKind::Objective,
                "example-mean-effective".to_string()
            )
        ]
    );
    // The same names twice are refused.
    let m = message(reg.load_library(&plugin).unwrap_err());
    assert!(
        m.contains("sampler 'example-lhs' is already registered"),
        "{m}"
    );

    let m = message(reg.load_dir(dir.join("nope")).unwrap_err());
    assert!(
        m.contains("nope") && m.contains("cannot read plugin directory"),
        "{m}"
    );

    // Named explicitly, a library is loaded whatever its name.
    let reg = Registry::new();
    assert_eq!(
        reg.load_library(dir.join("libexample.so")).unwrap(),
        ["example-lhs", "example-mean-effective"]
    );
    // A bare towsteer_plugin_*.so (no lib prefix) is a plugin file too.
    let dir2 = scratch("plugin-dir-bare");
    std::fs::copy(&lib, dir2.join("towsteer_plugin_example.so")).unwrap();
    assert_eq!(Registry::new().load_dir(&dir2).unwrap().len(), 1);

    // The plugin path: empty entries skipped, relative ones refused.
    let reg = Registry::new();
    let list = format!("::{}:", dir.display());
    assert_eq!(reg.load_plugin_path(&list).unwrap().len(), 1);
    let m = message(Registry::new().load_plugin_path("plugins").unwrap_err());
    assert!(
        m.contains("must be absolute directories, got 'plugins'"),
        "{m}"
    );
}

/// The radical inverse of i in base b (the definition of the Halton sequence's coordinates).
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut x, mut f) = (0.0, 1.0 / b as f64);
    while i > 0 {
        x += (i % b) as f64 * f;
        i /= b;
        f /= b as f64;
    }
    x
}

#[test]
fn the_c_example_sampler_builds_loads_and_samples() {
    let dir = scratch("plugin-c");
    let lib = dir.join("libtowsteer_plugin_halton.so");
    compile_c_plugin("examples/plugin-c/halton_plugin.c", &[], &lib);
    let reg = Registry::with_builtins();
    assert_eq!(reg.load_library(&lib).unwrap(), ["halton"]);
    let info = reg
        .strategies()
        .into_iter()
        .find(|s| s.name == "halton")
        .unwrap();
    assert_eq!(info.kind, StrategyKind::Sampler);
    assert_eq!(info.parameters.len(), 2);
    assert_eq!(info.parameters[0].default.as_deref(), Some("0"));

    // Unrotated, from index 1: the Halton points in bases 2, 3, 5 (0.5 1/3 0.2; 0.25 2/3 0.4...).
    let plain = reg
        .sampler("halton", &[("rotate", "false"), ("skip", "1")])
        .unwrap();
    let (n, d) = (50, 3);
    let mut p = vec![0.0; n * d];
    plain.sample(n, d, 0, &mut p).unwrap();
    for i in 0..n {
        for (j, b) in [2u64, 3, 5].into_iter().enumerate() {
            let expected = radical_inverse(i as u64 + 1, b);
            assert!((p[i * d + j] - expected).abs() < 1e-15, "point {i} dim {j}");
        }
    }
    assert_eq!(&p[..3], &[0.5, 1.0 / 3.0, 0.2]);

    // Rotated: deterministic in the seed, different for another seed, in [0, 1).
    let rotated = reg.sampler("halton", &[]).unwrap();
    let (mut a, mut b, mut c) = (vec![0.0; n * d], vec![0.0; n * d], vec![0.0; n * d]);
    rotated.sample(n, d, 5, &mut a).unwrap();
    rotated.sample(n, d, 5, &mut b).unwrap();
    rotated.sample(n, d, 6, &mut c).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);

    // Its own errors reach the host.
    let mut big = vec![0.0; 17];
    let m = message(rotated.sample(1, 17, 0, &mut big).unwrap_err());
    assert_eq!(
        m,
        "strategy 'halton': dims = 17 exceeds the 16 primes of this sampler"
    );
    let m = message(
        reg.sampler("halton", &[("skip", "abc")])
            .err()
            .expect("an error"),
    );
    assert_eq!(
        m,
        "strategy 'halton': parameter skip=abc is not a whole number >= 0"
    );
    host_still_works();
}
