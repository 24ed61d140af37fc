//! Differential evolution (Storn & Price): rand/1/bin and best/1/bin, with optional jDE
//! self-adaptation of F and CR (Brest et al. 2006), reflection at the bounds, checkpoints.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use towsteer_plugin_api::Sense;

pub use crate::checkpoint::Checkpointing;
use crate::checkpoint::{self, RngState, RunState};
use crate::error::OptimError;
use crate::problem::{costs, no_worse, Problem};

/// The mutation scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeStrategy {
    /// v = x_r1 + F (x_r2 - x_r3).
    Rand1Bin,
    /// v = x_best + F (x_r1 - x_r2).
    Best1Bin,
}

/// What a mutant coordinate outside its bounds becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundHandling {
    /// Mirrored into the box at the violated bound (a uniform draw if still outside).
    Reflect,
    /// A uniform draw in the bounds.
    Random,
}

/// Options of differential evolution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DeOptions {
    /// Population size NP (at least 4).
    pub population: usize,
    /// Generations after the initial population.
    pub generations: usize,
    /// Differential weight F in (0, 2] (initial value under jDE).
    pub f: f64,
    /// Crossover probability CR in [0, 1] (initial value under jDE).
    pub cr: f64,
    /// Mutation scheme.
    pub strategy: DeStrategy,
    /// Bound handling.
    pub bounds: BoundHandling,
    /// Self-adapt F and CR per individual (jDE: tau1 = tau2 = 0.1, F in [0.1, 1]).
    pub jde: bool,
    /// Seed of the run.
    pub seed: u64,
}

impl Default for DeOptions {
    /// The paper's budget: 20 individuals, 20 generations; rand/1/bin with F = 0.7, CR = 0.9.
    fn default() -> Self {
        Self {
            population: 20,
            generations: 20,
            f: 0.7,
            cr: 0.9,
            strategy: DeStrategy::Rand1Bin,
            bounds: BoundHandling::Reflect,
            jde: false,
            seed: 1,
        }
    }
}

impl DeOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), OptimError> {
        if self.population < 4 || self.population > 100_000 {
            return Err(OptimError::option(
                "population",
                self.population,
                "a whole number in 4..=100000 (rand/1 needs three others)",
            ));
        }
        if self.generations > 1_000_000 {
            return Err(OptimError::option(
                "generations",
                self.generations,
                "at most 1000000",
            ));
        }
        if !(self.f > 0.0 && self.f <= 2.0) {
            return Err(OptimError::option("F", self.f, "a number in (0, 2]"));
        }
        if !(0.0..=1.0).contains(&self.cr) {
            return Err(OptimError::option("CR", self.cr, "a number in [0, 1]"));
        }
        Ok(())
    }
}

/// The resumable state of a run after a generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeState {
    /// Caller's description of the problem; a checkpoint only resumes the same problem.
    pub fingerprint: String,
    /// The options of the run.
    pub options: DeOptions,
    /// Generations done.
    pub generation: usize,
    /// Population.
    pub population: Vec<Vec<f64>>,
    /// Objective values of each member (None: could not be evaluated).
    pub values: Vec<Option<Vec<f64>>>,
    /// jDE parameters of each member.
    pub f: Vec<f64>,
    /// jDE parameters of each member.
    pub cr: Vec<f64>,
    /// Points evaluated so far.
    pub evaluations: usize,
    /// Best cost after each generation (index 0: the initial population).
    pub history: Vec<f64>,
    /// The generator.
    pub rng: RngState,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeResult {
    /// The best point.
    pub x: Vec<f64>,
    /// Its objective value (natural sense).
    pub value: f64,
    /// Points evaluated.
    pub evaluations: usize,
    /// Generations done.
    pub generations: usize,
    /// Best objective value (natural sense) after each generation, index 0 the initial one.
    pub history: Vec<f64>,
    /// False when the run was stopped by its observer before the last generation.
    pub finished: bool,
    /// The best point's constraint violation ([`Problem::violation`]): 0 when it is feasible;
    /// positive means no point found meets the constraints.
    pub violation: f64,
}

/// Told after every generation; returns false to stop the run (the checkpoint is written first).
pub trait Observer {
    /// Generation `done` of `total` finished with the best value `best` (natural sense).
    fn generation(&mut self, done: usize, total: usize, best: f64) -> bool;
}

impl<F: FnMut(usize, usize, f64) -> bool> Observer for F {
    fn generation(&mut self, done: usize, total: usize, best: f64) -> bool {
        self(done, total, best)
    }
}

/// `count` (at most 3) distinct indices in 0..n other than `exclude`; an error (never an
/// endless loop) when 0..n does not hold that many.
pub(crate) fn distinct(
    rng: &mut ChaCha8Rng,
    n: usize,
    exclude: usize,
    count: usize,
) -> Result<[usize; 3], OptimError> {
    let others = n - usize::from(exclude < n);
    if count > 3 || others < count {
        return Err(OptimError::option(
            "population",
            n,
            "at least 4 members (a mutant needs three others)",
        ));
    }
    let mut r = [usize::MAX; 3];
    for k in 0..count {
        loop {
            let c = rng.random_range(0..n);
            if c != exclude && !r[..k].contains(&c) {
                r[k] = c;
                break;
            }
        }
    }
    Ok(r)
}

/// Checks a point of a resumed state: `bounds.len()` finite coordinates within the bounds.
pub(crate) fn check_point(x: &[f64], bounds: &[(f64, f64)]) -> Result<(), String> {
    if x.len() != bounds.len() {
        return Err(format!(
            "a point has {} coordinates, the problem has {}",
            x.len(),
            bounds.len()
        ));
    }
    for (j, (&v, &(lo, hi))) in x.iter().zip(bounds).enumerate() {
        if !(v.is_finite() && lo <= v && v <= hi) {
            return Err(format!(
                "coordinate {j} of a point is {v}, outside its bounds [{lo}, {hi}]"
            ));
        }
    }
    Ok(())
}

/// Checks objective values of a resumed state: `n` finite numbers.
pub(crate) fn check_values(v: &[f64], n: usize) -> Result<(), String> {
    if v.len() != n {
        return Err(format!(
            "a point has {} objective values, the problem has {n}",
            v.len()
        ));
    }
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(format!("an objective value is {x}")),
        None => Ok(()),
    }
}

/// Checks a resumed run's generation (at most 1,000,000) and that its evaluation count is the
/// one `generation` generations of `np` make (the initial population counted as one).
pub(crate) fn check_progress(
    np: usize,
    generation: usize,
    evaluations: usize,
) -> Result<(), String> {
    if generation > 1_000_000 {
        return Err(format!("generation {generation} is over 1000000"));
    }
    let expected = generation
        .checked_add(1)
        .and_then(|g| g.checked_mul(np))
        .ok_or_else(|| format!("{generation} generations of {np} overflow the evaluation count"))?;
    if evaluations != expected {
        return Err(format!(
            "evaluations is {evaluations}, but {generation} generations of {np} make {expected}"
        ));
    }
    Ok(())
}

impl DeState {
    /// Checks every field of a resumed state against the run: lengths, bounds, finiteness, the
    /// evaluation count and history implied by the generation.
    fn check(&self, options: &DeOptions, bounds: &[(f64, f64)]) -> Result<(), String> {
        let np = options.population;
        for (what, len) in [
            ("population", self.population.len()),
            ("values", self.values.len()),
            ("f", self.f.len()),
            ("cr", self.cr.len()),
        ] {
            if len != np {
                return Err(format!("{what} has {len} entries, the population is {np}"));
            }
        }
        check_progress(np, self.generation, self.evaluations)?;
        if self.history.len() != self.generation + 1 {
            return Err(format!(
                "history has {} entries, {} generations make {}",
                self.history.len(),
                self.generation,
                self.generation + 1
            ));
        }
        if let Some(h) = self.history.iter().find(|h| !h.is_finite()) {
            return Err(format!("a history entry is {h}"));
        }
        for x in &self.population {
            check_point(x, bounds)?;
        }
        for v in self.values.iter().flatten() {
            check_values(v, 1)?;
        }
        for (&f, &cr) in self.f.iter().zip(&self.cr) {
            if !(f > 0.0 && f <= 2.0 && (0.0..=1.0).contains(&cr)) {
                return Err(format!("F = {f} or CR = {cr} is out of range"));
            }
        }
        Ok(())
    }

    /// The value reported at the end is the best member's: re-evaluates it rather than trust
    /// the file. The inner error says where the two differ; the outer one is a failed
    /// evaluation.
    fn check_best(
        &self,
        problem: &dyn Problem,
        senses: &[Sense],
    ) -> Result<Result<(), String>, OptimError> {
        let c_stored: Vec<f64> = self.values.iter().map(|v| costs(v, senses)[0]).collect();
        let v_stored: Vec<f64> = self
            .population
            .iter()
            .map(|x| problem.violation(x))
            .collect();
        let best = best_index(&c_stored, &v_stored);
        let Some(stored) = &self.values[best] else {
            return Ok(Ok(()));
        };
        let fresh = problem.evaluate(std::slice::from_ref(&self.population[best]))?;
        let same = fresh.first().and_then(|v| v.as_ref()).is_some_and(|v| {
            v.iter()
                .zip(stored)
                .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300))
        });
        if same {
            return Ok(Ok(()));
        }
        Ok(Err(format!(
            "its best design {:?} is recorded with the values {stored:?} but evaluates to {:?}",
            self.population[best],
            fresh.first().cloned().flatten()
        )))
    }
}

impl RunState for DeState {
    type Options = DeOptions;

    fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    fn continues(&self, options: &DeOptions) -> bool {
        DeOptions {
            generations: options.generations,
            ..self.options
        } == *options
    }

    fn rng(&self) -> &RngState {
        &self.rng
    }
}

/// `np` points drawn uniformly in the box.
pub(crate) fn initial_population(
    rng: &mut ChaCha8Rng,
    bounds: &[(f64, f64)],
    np: usize,
) -> Vec<Vec<f64>> {
    (0..np)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| lo + (hi - lo) * rng.random::<f64>())
                .collect()
        })
        .collect()
}

/// The binomial-crossover trial of `x` with the mutant base + F (a - b): coordinate jrand and
/// each other one with probability CR come from the mutant, brought back into the box by
/// `handling`.
pub(crate) fn binomial_trial(
    rng: &mut ChaCha8Rng,
    x: &[f64],
    [base, a, b]: [&[f64]; 3],
    f: f64,
    cr: f64,
    bounds: &[(f64, f64)],
    handling: BoundHandling,
) -> Vec<f64> {
    let jrand = rng.random_range(0..bounds.len());
    let mut u = x.to_vec();
    for (j, &(lo, hi)) in bounds.iter().enumerate() {
        if j == jrand || rng.random::<f64>() < cr {
            let mut v = base[j] + f * (a[j] - b[j]);
            if v < lo || v > hi {
                v = match handling {
                    BoundHandling::Reflect => {
                        let m = if v < lo { 2.0 * lo - v } else { 2.0 * hi - v };
                        if (lo..=hi).contains(&m) {
                            m
                        } else {
                            lo + (hi - lo) * rng.random::<f64>()
                        }
                    }
                    BoundHandling::Random => lo + (hi - lo) * rng.random::<f64>(),
                };
            }
            u[j] = v;
        }
    }
    u
}

/// The best member: the first of the least cost among the feasible ones, or of the least
/// violation when none is feasible.
fn best_index(costs: &[f64], violations: &[f64]) -> usize {
    let mut best = 0;
    for (i, &c) in costs.iter().enumerate() {
        let strictly_better = if violations[i] == 0.0 && violations[best] == 0.0 {
            c < costs[best]
        } else {
            violations[i] < violations[best]
        };
        if strictly_better {
            best = i;
        }
    }
    best
}

fn natural(cost: f64, sense: Sense) -> f64 {
    match sense {
        Sense::Maximise => -cost,
        Sense::Minimise => cost,
    }
}

/// Runs differential evolution on a single-objective `problem`.
pub fn run(
    problem: &dyn Problem,
    options: &DeOptions,
    checkpointing: Option<Checkpointing<'_>>,
    observer: &mut dyn Observer,
) -> Result<DeResult, OptimError> {
    options.validate()?;
    let senses: Vec<Sense> = problem.objectives().iter().map(|o| o.1).collect();
    if senses.len() != 1 {
        return Err(OptimError::option(
            "objectives",
            senses.len(),
            "exactly one objective value for differential evolution (use the Pareto optimiser for several)",
        ));
    }
    let sense = senses[0];
    let bounds = problem.bounds().to_vec();
    let np = options.population;

    let resumed: Option<DeState> = checkpoint::resume(checkpointing, options, |s: &DeState| {
        s.check(options, &bounds)
    })?;
    if let (Some(s), Some(c)) = (&resumed, checkpointing) {
        s.check_best(problem, &senses)?
            .map_err(|e| checkpoint::invalid(c.path, e))?;
    }

    let mut state = match resumed {
        Some(s) => s,
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
            let population = initial_population(&mut rng, &bounds, np);
            let values = problem.evaluate(&population)?;
            let c: Vec<f64> = values.iter().map(|v| costs(v, &senses)[0]).collect();
            let viol: Vec<f64> = population.iter().map(|x| problem.violation(x)).collect();
            let best = c[best_index(&c, &viol)];
            DeState {
                fingerprint: checkpoint::fingerprint(checkpointing),
                options: *options,
                generation: 0,
                population,
                values,
                f: vec![options.f; np],
                cr: vec![options.cr; np],
                evaluations: np,
                history: vec![natural(best, sense)],
                rng: RngState::of(&rng),
            }
        }
    };
    let mut rng = checkpoint::generator(&state, checkpointing)?;
    let mut cost: Vec<f64> = state.values.iter().map(|v| costs(v, &senses)[0]).collect();
    let mut violation: Vec<f64> = state
        .population
        .iter()
        .map(|x| problem.violation(x))
        .collect();
    let mut finished = true;

    while state.generation < options.generations {
        let best = best_index(&cost, &violation);
        let mut trials = Vec::with_capacity(np);
        let mut trial_f = Vec::with_capacity(np);
        let mut trial_cr = Vec::with_capacity(np);
        for i in 0..np {
            let (f, cr) = if options.jde {
                let f = if rng.random::<f64>() < 0.1 {
                    0.1 + 0.9 * rng.random::<f64>()
                } else {
                    state.f[i]
                };
                let cr = if rng.random::<f64>() < 0.1 {
                    rng.random::<f64>()
                } else {
                    state.cr[i]
                };
                (f, cr)
            } else {
                (options.f, options.cr)
            };
            let p = &state.population;
            let r = distinct(&mut rng, np, i, 3)?;
            let (base, a, b) = match options.strategy {
                DeStrategy::Rand1Bin => (r[0], r[1], r[2]),
                DeStrategy::Best1Bin => (best, r[0], r[1]),
            };
            let u = binomial_trial(
                &mut rng,
                &p[i],
                [&p[base], &p[a], &p[b]],
                f,
                cr,
                &bounds,
                options.bounds,
            );
            trials.push(u);
            trial_f.push(f);
            trial_cr.push(cr);
        }
        let values = problem.evaluate(&trials)?;
        state.evaluations = state.evaluations.saturating_add(np);
        for (i, (u, v)) in trials.into_iter().zip(values).enumerate() {
            let c = costs(&v, &senses)[0];
            let w = problem.violation(&u);
            if no_worse(c, w, cost[i], violation[i]) {
                state.population[i] = u;
                state.values[i] = v;
                cost[i] = c;
                violation[i] = w;
                state.f[i] = trial_f[i];
                state.cr[i] = trial_cr[i];
            }
        }
        state.generation += 1;
        let best = cost[best_index(&cost, &violation)];
        state.history.push(natural(best, sense));
        state.rng = RngState::of(&rng);
        checkpoint::save_if(checkpointing, &state)?;
        if !observer.generation(state.generation, options.generations, natural(best, sense)) {
            finished = state.generation >= options.generations;
            break;
        }
    }
    let best = best_index(&cost, &violation);
    Ok(DeResult {
        violation: violation[best],
        x: state.population[best].clone(),
        value: natural(cost[best], sense),
        evaluations: state.evaluations,
        generations: state.generation,
        history: state.history,
        finished,
    })
}
