//! Out-of-process plugins (issue 18, "Plugins contained"): in process, a plugin that segfaults
//! takes the host down and one that loops hangs it. Out of process each is an error naming the
//! plugin, its library and the cause, within the timeout; the child is reaped (no zombie), the
//! host keeps working, and dropping the registry ends its children. The overhead per call is
//! printed by the ignored `overhead_per_call_and_per_study` (BENCHMARKS.md).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::support::{rust_plugin, scratch};
use towsteer_plugin_api::{Isolation, PluginError, PluginHost, Registry, StabilitySample};

fn host() -> PluginHost {
    PluginHost::new(env!("CARGO_BIN_EXE_towsteer-plugin-host"))
}

/// The misbehaving plugin out of process with a short timeout, and its child's process id.
fn misbehaving(timeout: Duration) -> (Registry, PathBuf, u32) {
    let lib = rust_plugin("towsteer-misbehaving-plugin")
        .canonicalize()
        .unwrap();
    let reg = Registry::with_builtins()
        .with_isolation(Isolation::OutOfProcess(host().with_timeout(timeout)));
    reg.load_library(&lib).unwrap();
    let procs = reg.plugin_processes();
    assert_eq!(procs.len(), 1, "{procs:?}");
    assert_eq!(procs[0].0, lib);
    let pid = procs[0].1;
    assert!(alive(pid), "the plugin host {pid} runs");
    (reg, lib, pid)
}

/// Whether process `pid` exists, zombie included (`/proc/PID` stays until it is reaped).
fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

fn host_still_works(reg: &Registry) {
    let lhs = reg.sampler("lhs", &[]).unwrap();
    let mut p = vec![0.0; 10];
    lhs.sample(5, 2, 1, &mut p).unwrap();
    assert!(p.iter().all(|x| (0.0..1.0).contains(x)));
}

#[test]
fn a_plugin_that_segfaults_is_an_error_naming_it_not_a_crash() {
    let (reg, lib, pid) = misbehaving(Duration::from_secs(30));
    let s = reg.sampler("segfault-sampler", &[]).unwrap();
    let mut out = vec![0.0; 8];
    let e = s.sample(4, 2, 0, &mut out).unwrap_err();
    assert!(matches!(e, PluginError::Process { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "plugin 'segfault-sampler' in {} died (signal 11, SIGSEGV) while sampling",
            lib.display()
        )
    );
    assert!(!alive(pid), "the dead plugin host {pid} is reaped");
    // The library's other strategies cannot be used any more, and say why.
    let m = reg
        .objective("failing-objective", &[])
        .err()
        .expect("an error")
        .to_string();
    assert!(
        m.contains("'failing-objective'")
            && m.contains("cannot be called: its process died (signal 11, SIGSEGV) while sampling"),
        "{m}"
    );
    let m = s.sample(4, 2, 0, &mut out).unwrap_err().to_string();
    assert!(m.contains("cannot be called"), "{m}");
    host_still_works(&reg);
}

#[test]
fn a_plugin_that_loops_is_killed_at_the_timeout() {
    let (reg, lib, pid) = misbehaving(Duration::from_millis(1500));
    let o = reg.objective("looping-objective", &[]).unwrap();
    let nominal = StabilitySample::new(Some(40.0), None, 150.0);
    let mut v = [0.0];
    let start = Instant::now();
    let e = o.evaluate(&nominal, &[nominal; 3], &mut v).unwrap_err();
    eprintln!("the looping call returned after {:?}", start.elapsed());
    assert!(matches!(e, PluginError::Process { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        format!(
            "plugin 'looping-objective' in {} did not answer within 1.5 s while evaluating; \
             its process was killed (TOWSTEER_PLUGIN_TIMEOUT sets the limit)",
            lib.display()
        )
    );
    assert!(!alive(pid), "the killed plugin host {pid} is reaped");
    host_still_works(&reg);
}

#[test]
fn a_library_that_fails_out_of_process_fails_as_in_process() {
    // A file that is no library: the child's refusal is the in-process message.
    let dir = scratch("oop-not-a-library");
    let text = dir.join("libtowsteer_plugin_text.so");
    std::fs::write(&text, "not an ELF file").unwrap();
    let m = Registry::new()
        .with_isolation(Isolation::OutOfProcess(host()))
        .load_library(&text)
        .unwrap_err()
        .to_string();
    assert!(m.contains("not a loadable shared library"), "{m}");
    // A host program that does not exist: the error says what to do.
    let m = Registry::new()
        .with_isolation(Isolation::OutOfProcess(PluginHost::new(
            "/nonexistent/towsteer-plugin-host",
        )))
        .load_library(rust_plugin("towsteer-example-plugin"))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("cannot start the plugin host /nonexistent/towsteer-plugin-host")
            && m.contains("TOWSTEER_PLUGIN_HOST"),
        "{m}"
    );
    // A program that is not a plugin host: it ends without a hello.
    let m = Registry::new()
        .with_isolation(Isolation::OutOfProcess(PluginHost::new("/bin/true")))
        .load_library(rust_plugin("towsteer-example-plugin"))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("its plugin host /bin/true exited (code 0) while loading the library"),
        "{m}"
    );
}

#[test]
fn what_a_plugin_prints_on_stdout_does_not_garble_the_protocol() {
    let dir = scratch("oop-chatty");
    let lib = dir.join("libchatty.so");
    crate::support::compile_c_plugin("plugin_api/tests/c/bad_plugin.c", &["CHATTY"], &lib);
    let reg = Registry::new().with_isolation(Isolation::OutOfProcess(host()));
    reg.load_library(&lib).unwrap();
    let s = reg.sampler("c-failing", &[]).unwrap();
    let mut out = vec![0.0; 8];
    for _ in 0..3 {
        let m = s.sample(4, 2, 99, &mut out).unwrap_err().to_string();
        assert_eq!(
            m,
            "strategy 'c-failing': c-failing refuses: n = 4, dims = 2, seed = 99"
        );
    }
}

#[test]
fn dropping_the_registry_and_its_strategies_ends_the_plugin_processes() {
    let reg = Registry::with_builtins().with_isolation(Isolation::OutOfProcess(host()));
    reg.load_library(rust_plugin("towsteer-example-plugin"))
        .unwrap();
    reg.load_library(rust_plugin("towsteer-misbehaving-plugin"))
        .unwrap();
    let pids: Vec<u32> = reg.plugin_processes().iter().map(|p| p.1).collect();
    assert_eq!(pids.len(), 2);
    assert!(pids.iter().all(|&p| alive(p)));
    let s = reg.sampler("example-lhs", &[]).unwrap();
    drop(reg);
    // The sampler keeps its library's process.
    let mut out = vec![0.0; 8];
    s.sample(4, 2, 3, &mut out).unwrap();
    assert!(alive(pids[0]));
    assert!(!alive(pids[1]), "the unused library's process ended");
    drop(s);
    assert!(!alive(pids[0]), "no process left, no zombie");
}

/// Not a test of speed (nothing is asserted): prints what a call and a study cost out of process
/// against in process, for BENCHMARKS.md. Run with
/// `cargo test -p towsteer-plugin-api --test it overhead -- --ignored --nocapture`.
#[test]
#[ignore]
fn overhead_per_call_and_per_study() {
    let lib = rust_plugin("towsteer-example-plugin");
    let nominal = StabilitySample::new(Some(40.5), Some(46.4), 150.0);
    let samples: Vec<StabilitySample> = (0..100)
        .map(|k| StabilitySample::new(Some(38.0 + 0.03 * k as f64), None, 150.0))
        .collect();
    let median = |mut t: Vec<f64>| {
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    for (how, isolation) in [
        ("in process", Isolation::InProcess),
        ("out of process", Isolation::OutOfProcess(host())),
    ] {
        let (mut setup, mut teardown) = (Vec::new(), Vec::new());
        for _ in 0..20 {
            let reg = Registry::new().with_isolation(isolation.clone());
            let t = Instant::now();
            reg.load_library(&lib).unwrap();
            let s = reg.sampler("example-lhs", &[]).unwrap();
            let o = reg.objective("example-mean-effective", &[]).unwrap();
            setup.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            drop((s, o, reg));
            teardown.push(t.elapsed().as_secs_f64());
        }
        let reg = Registry::new().with_isolation(isolation.clone());
        reg.load_library(&lib).unwrap();
        let s = reg.sampler("example-lhs", &[]).unwrap();
        let o = reg.objective("example-mean-effective", &[]).unwrap();
        let time = |reps: usize, f: &mut dyn FnMut()| {
            let mut t = Vec::new();
            for _ in 0..reps {
                let start = Instant::now();
                f();
                t.push(start.elapsed().as_secs_f64());
            }
            median(t)
        };
        let mut out = vec![0.0; 200];
        let sample = time(2000, &mut || s.sample(100, 2, 7, &mut out).unwrap());
        let mut tiny = vec![0.0; 2];
        let sample1 = time(2000, &mut || s.sample(1, 2, 7, &mut tiny).unwrap());
        let mut v = [0.0];
        let eval = time(2000, &mut || {
            o.evaluate(&nominal, &samples, &mut v).unwrap()
        });
        let eval0 = time(2000, &mut || o.evaluate(&nominal, &[], &mut v).unwrap());
        println!(
            "{how:>15}: load + create {:8.1} us, drop {:8.1} us; sample 100x2 {:6.2} us, \
             1x2 {:6.2} us; evaluate 100 samples {:6.2} us, 0 samples {:6.2} us",
            1e6 * median(setup),
            1e6 * median(teardown),
            1e6 * sample,
            1e6 * sample1,
            1e6 * eval,
            1e6 * eval0
        );
    }
}
