//! Progress bars on standard error, drawn only when it is a terminal (indicatif hides a bar
//! whose terminal is not attended, so output piped to a file or a program carries none): one bar
//! per optimisation run of a study (its generations), and one over the designs of a large batch
//! evaluated outside such a run (a robustness study's samples, a reproduction's checks).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use indicatif::{ProgressBar, ProgressStyle};
use towsteer_core::{Design, Error, Settings};
use towsteer_optim::study::Progress;
use towsteer_optim::BatchEvaluator;
use towsteer_plugin_api::StabilitySample;

/// A bar of `total` `unit`s labelled `label`.
pub fn bar(total: usize, label: &str, unit: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{msg}} [{{bar:30}}] {{pos}}/{{len}} {unit}, {{elapsed_precise}} elapsed, eta {{eta}}"
    )) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(label.to_string());
    bar
}

/// One bar per optimisation run; while one shows, [`Designs`] shows none.
#[derive(Default)]
pub struct Bars {
    bar: Mutex<Option<ProgressBar>>,
    running: Arc<AtomicBool>,
}

impl Bars {
    /// Whether an optimisation run's bar is showing.
    pub fn running(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.running)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<ProgressBar>> {
        self.bar.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Progress for Bars {
    fn start(&self, label: &str, total: usize) {
        // The runs of the studies count generations; the relaxation of lp-optimise, iterations.
        let unit = if label == "relaxation" {
            "iterations"
        } else {
            "generations"
        };
        *self.lock() = Some(bar(total, label, unit));
        self.running.store(true, Ordering::Relaxed);
    }

    fn advance(&self, done: usize) {
        if let Some(bar) = &*self.lock() {
            bar.set_position(done as u64);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.lock().take() {
            bar.finish_and_clear();
        }
        self.running.store(false, Ordering::Relaxed);
    }
}

/// Designs of a batch from which [`Designs`] shows a bar.
const BAR_DESIGNS: usize = 512;

/// An evaluator that shows a bar over the designs of a large batch evaluated outside an
/// optimisation run, evaluating it in chunks (each design's result is its own, so the results
/// are those of one call, bit for bit).
pub struct Designs {
    inner: Box<dyn BatchEvaluator>,
    running: Arc<AtomicBool>,
}

impl Designs {
    /// `inner` with a bar while `running` (an optimisation run's bar) is not showing.
    pub fn new(inner: Box<dyn BatchEvaluator>, running: Arc<AtomicBool>) -> Self {
        Self { inner, running }
    }
}

impl BatchEvaluator for Designs {
    fn evaluate(&self, designs: &[Design]) -> Vec<Result<StabilitySample, Error>> {
        if designs.len() < BAR_DESIGNS || self.running.load(Ordering::Relaxed) {
            return self.inner.evaluate(designs);
        }
        let bar = bar(designs.len(), "analysing", "designs");
        let chunk = (designs.len() / 50).max(BAR_DESIGNS / 2);
        let mut out = Vec::with_capacity(designs.len());
        for part in designs.chunks(chunk) {
            out.extend(self.inner.evaluate(part));
            bar.inc(part.len() as u64);
        }
        bar.finish_and_clear();
        out
    }

    fn settings(&self) -> &Settings {
        self.inner.settings()
    }
}
