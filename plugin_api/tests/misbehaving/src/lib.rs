//! A plugin whose strategies fail on purpose: the negative tests of `towsteer-plugin-api`
//! (`plugin_api/tests/it/loading.rs`) check that each failure reaches the host as a clear error and that the
//! host keeps running.

use towsteer_plugin_api::export::{Factory, ParameterDef, Params, StrategyDef};
use towsteer_plugin_api::{Objective, PluginError, Sampler, Sense, StabilitySample};

/// Panics in `sample`.
struct Panicking;

impl Sampler for Panicking {
    fn sample(&self, n: usize, _: usize, _: u64, _: &mut [f64]) -> Result<(), PluginError> {
        panic!("deliberate panic in sample (n = {n})");
    }
}

/// Returns coordinates outside [0, 1).
struct OutOfRange;

impl Sampler for OutOfRange {
    fn sample(&self, _: usize, _: usize, _: u64, out: &mut [f64]) -> Result<(), PluginError> {
        out.fill(1.5);
        Ok(())
    }
}

/// Returns an error from `evaluate`.
struct Failing;

impl Objective for Failing {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("nothing".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        nominal: &StabilitySample,
        _: &[StabilitySample],
        _: &mut [f64],
    ) -> Result<(), PluginError> {
        Err(PluginError::Strategy {
            strategy: "failing-objective".into(),
            message: format!(
                "deliberate failure at instability speed {}",
                nominal.instability_speed
            ),
        })
    }
}

/// Returns success without writing its output.
struct Lazy;

impl Sampler for Lazy {
    fn sample(&self, _: usize, _: usize, _: u64, _: &mut [f64]) -> Result<(), PluginError> {
        Ok(())
    }
}

/// An objective that writes `value` into its first `written` outputs of `count` and leaves the
/// rest alone.
struct Sloppy {
    count: usize,
    written: usize,
    value: f64,
}

impl Objective for Sloppy {
    fn values(&self) -> Vec<(String, Sense)> {
        (0..self.count)
            .map(|i| (format!("v{i}"), Sense::Maximise))
            .collect()
    }

    fn evaluate(
        &self,
        _: &StabilitySample,
        _: &[StabilitySample],
        out: &mut [f64],
    ) -> Result<(), PluginError> {
        for v in out.iter_mut().take(self.written) {
            *v = self.value;
        }
        Ok(())
    }
}

/// Crashes the process in `sample`: a write to an unmapped address (SIGSEGV).
struct Segfaulting;

impl Sampler for Segfaulting {
    fn sample(&self, _: usize, _: usize, _: u64, _: &mut [f64]) -> Result<(), PluginError> {
        // An aligned, non-null address in the never-mapped first page, so that the write is a
        // real invalid access (not a debug-assertion abort).
        let p = 16usize as *mut u64;
        // SAFETY: none; this is the deliberate crash.
        unsafe { p.write_volatile(1) };
        Ok(())
    }
}

/// Never returns from `evaluate` (it sleeps in its loop, to spare the CPU of the test machine).
struct Looping;

impl Objective for Looping {
    fn values(&self) -> Vec<(String, Sense)> {
        vec![("forever".into(), Sense::Maximise)]
    }

    fn evaluate(
        &self,
        _: &StabilitySample,
        _: &[StabilitySample],
        _: &mut [f64],
    ) -> Result<(), PluginError> {
        loop {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    }
}

fn segfaulting(_: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(Segfaulting))
}

fn looping(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(Looping))
}

fn lazy(_: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(Lazy))
}

fn nan_objective(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(Sloppy {
        count: 2,
        written: 2,
        value: f64::NAN,
    }))
}

fn half_written_objective(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(Sloppy {
        count: 3,
        written: 1,
        value: 1.0,
    }))
}

fn many_values_objective(_: &Params) -> Result<Box<dyn Objective>, String> {
    Ok(Box::new(Sloppy {
        count: 100_000,
        written: 0,
        value: 0.0,
    }))
}

fn panicking(_: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(Panicking))
}

fn out_of_range(_: &Params) -> Result<Box<dyn Sampler>, String> {
    Ok(Box::new(OutOfRange))
}

fn panicking_create(p: &Params) -> Result<Box<dyn Sampler>, String> {
    panic!("deliberate panic in create (mode = {:?})", p.get("mode"));
}

fn failing(p: &Params) -> Result<Box<dyn Objective>, String> {
    if p.str("mode")? == "refuse" {
        return Err("mode=refuse: deliberate refusal to create".into());
    }
    Ok(Box::new(Failing))
}

static STRATEGIES: &[StrategyDef] = &[
    StrategyDef {
        name: "segfault-sampler",
        description: "Crashes the process (SIGSEGV) when sampling.",
        parameters: &[],
        factory: Factory::Sampler(segfaulting),
    },
    StrategyDef {
        name: "looping-objective",
        description: "Never returns from evaluate.",
        parameters: &[],
        factory: Factory::Objective(looping),
    },
    StrategyDef {
        name: "lazy-sampler",
        description: "Returns success without writing its output.",
        parameters: &[],
        factory: Factory::Sampler(lazy),
    },
    StrategyDef {
        name: "nan-objective",
        description: "Returns NaN values.",
        parameters: &[],
        factory: Factory::Objective(nan_objective),
    },
    StrategyDef {
        name: "half-written-objective",
        description: "Writes the first of its three values only.",
        parameters: &[],
        factory: Factory::Objective(half_written_objective),
    },
    StrategyDef {
        name: "many-values-objective",
        description: "Declares 100000 objective values.",
        parameters: &[],
        factory: Factory::Objective(many_values_objective),
    },
    StrategyDef {
        name: "panicking-sampler",
        description: "Panics when sampling.",
        parameters: &[],
        factory: Factory::Sampler(panicking),
    },
    StrategyDef {
        name: "panicking-create",
        description: "Panics when created.",
        parameters: &[ParameterDef {
            name: "mode",
            default: Some("any"),
            description: "Ignored.",
        }],
        factory: Factory::Sampler(panicking_create),
    },
    StrategyDef {
        name: "out-of-range-sampler",
        description: "Returns coordinates outside [0, 1).",
        parameters: &[],
        factory: Factory::Sampler(out_of_range),
    },
    StrategyDef {
        name: "failing-objective",
        description: "Returns an error when evaluated (or when created with mode=refuse).",
        parameters: &[ParameterDef {
            name: "mode",
            default: Some("evaluate"),
            description: "evaluate: fail in evaluate; refuse: fail in create.",
        }],
        factory: Factory::Objective(failing),
    },
];

towsteer_plugin_api::export_plugin!(name: "towsteer-misbehaving-plugin", strategies: STRATEGIES);
