//! Multi-objective optimisation: GDE3 (Kukkonen & Lampinen 2005), the generalised differential
//! evolution whose selection keeps both parent and trial when neither dominates and truncates
//! by non-dominated sorting and crowding distance (as NSGA-II); the front is the non-dominated
//! set of every point evaluated. Plus the hypervolume of 2-D fronts.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use towsteer_plugin_api::Sense;

use crate::checkpoint::{self, RngState, RunState};
use crate::de::{
    binomial_trial, check_point, check_progress, check_values, distinct, initial_population,
    BoundHandling, Checkpointing, Observer,
};
use crate::error::OptimError;
use crate::problem::{costs, Problem};

/// A population member: the point and its objective values (None: not evaluable).
type Member = (Vec<f64>, Option<Vec<f64>>);

/// Options of GDE3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ParetoOptions {
    /// Population size (at least 4).
    pub population: usize,
    /// Generations after the initial population.
    pub generations: usize,
    /// Differential weight F.
    pub f: f64,
    /// Crossover probability CR.
    pub cr: f64,
    /// Seed of the run.
    pub seed: u64,
}

impl Default for ParetoOptions {
    /// The paper's budget for the robust optimisation: 15 individuals, 15 generations.
    fn default() -> Self {
        Self {
            population: 15,
            generations: 15,
            f: 0.5,
            cr: 0.9,
            seed: 1,
        }
    }
}

/// `a` dominates `b` (costs, minimised): no worse in every objective, better in one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// Constrained domination (Deb 2000): a feasible point (violation 0) dominates every
/// infeasible one, of two infeasible points the smaller violation dominates, and two feasible
/// points compare by [`dominates`].
pub fn constrained_dominates(a: &[f64], viol_a: f64, b: &[f64], viol_b: f64) -> bool {
    match (viol_a > 0.0, viol_b > 0.0) {
        (false, false) => dominates(a, b),
        (false, true) => true,
        (true, false) => false,
        (true, true) => viol_a < viol_b,
    }
}

/// Fast non-dominated sorting (Deb et al. 2002): the indices of each front, best first.
pub fn non_dominated_sort(costs: &[Vec<f64>]) -> Vec<Vec<usize>> {
    non_dominated_sort_constrained(costs, &vec![0.0; costs.len()])
}

/// [`non_dominated_sort`] under [`constrained_dominates`], with each point's violation.
pub fn non_dominated_sort_constrained(costs: &[Vec<f64>], violations: &[f64]) -> Vec<Vec<usize>> {
    let n = costs.len();
    let dom = |i: usize, j: usize| {
        constrained_dominates(&costs[i], violations[i], &costs[j], violations[j])
    };
    let mut dominated_by = vec![0usize; n];
    let mut dominates_list = vec![Vec::new(); n];
    for i in 0..n {
        for j in 0..n {
            if i != j && dom(i, j) {
                dominates_list[i].push(j);
            } else if i != j && dom(j, i) {
                dominated_by[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates_list[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// Crowding distance of each member of one front (infinite at the extremes of any objective).
pub fn crowding_distance(costs: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut dist = vec![0.0; n];
    if n == 0 {
        return dist;
    }
    let m = costs[front[0]].len();
    for k in 0..m {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            costs[front[a]][k]
                .total_cmp(&costs[front[b]][k])
                .then(a.cmp(&b))
        });
        let lo = costs[front[order[0]]][k];
        let hi = costs[front[order[n - 1]]][k];
        dist[order[0]] = f64::INFINITY;
        dist[order[n - 1]] = f64::INFINITY;
        let span = hi - lo;
        if span > 0.0 && span.is_finite() {
            for w in 1..n.saturating_sub(1) {
                let prev = costs[front[order[w - 1]]][k];
                let next = costs[front[order[w + 1]]][k];
                dist[order[w]] += (next - prev) / span;
            }
        }
    }
    dist
}

/// Hypervolume of a 2-D set of costs (minimised) with respect to `reference`: the area
/// dominated by the set and bounded by the reference point. Points not better than the
/// reference in both objectives contribute nothing.
///
/// ```
/// use towsteer_optim::pareto::hypervolume_2d;
/// // Points (1, 3) and (2, 1), reference (4, 4): the union of [1,4]x[3,4] (area 3) and
/// // [2,4]x[1,4] (area 6) minus their overlap [2,4]x[3,4] (area 2).
/// assert_eq!(hypervolume_2d(&[[1.0, 3.0], [2.0, 1.0]], [4.0, 4.0]), 7.0);
/// ```
pub fn hypervolume_2d(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut p: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|q| q[0] < reference[0] && q[1] < reference[1])
        .collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut y_best = reference[1];
    for q in p {
        if q[1] < y_best {
            area += (reference[0] - q[0]) * (y_best - q[1]);
            y_best = q[1];
        }
    }
    area
}

/// One member of a front.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    /// The point (design variables).
    pub x: Vec<f64>,
    /// Its objective values (natural sense).
    pub values: Vec<f64>,
    /// Crowding distance within the front (infinite at the extremes; null in JSON).
    pub crowding: f64,
}

/// Name and sense of one objective value.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectiveInfo {
    /// Name of the value.
    pub name: String,
    /// Maximised (true) or minimised (false).
    pub maximise: bool,
}

/// The outcome of a multi-objective run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoResult {
    /// The objective values: name and whether it is maximised.
    pub objectives: Vec<ObjectiveInfo>,
    /// The non-dominated set of every point evaluated, sorted by the first objective.
    pub front: Vec<FrontPoint>,
    /// Points evaluated.
    pub evaluations: usize,
    /// Generations done.
    pub generations: usize,
    /// False when stopped by the observer before the last generation.
    pub finished: bool,
    /// When no point met the constraints (an empty front): the final population's member of
    /// least violation, for the report of an infeasible problem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub least_violating: Option<Vec<f64>>,
}

/// The resumable state of a GDE3 run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoState {
    /// Caller's description of the problem.
    pub fingerprint: String,
    /// The options of the run.
    pub options: ParetoOptions,
    /// Generations done.
    pub generation: usize,
    /// Population and the values of its members.
    pub population: Vec<Member>,
    /// The non-dominated set of every point evaluated so far (values in natural sense).
    pub archive: Vec<(Vec<f64>, Vec<f64>)>,
    /// Points evaluated.
    pub evaluations: usize,
    /// The generator.
    pub rng: RngState,
}

impl ParetoState {
    /// Checks every field of a resumed state against the run: the population size, every point
    /// within the bounds, finite values of the right count, a mutually non-dominated archive,
    /// the evaluation count implied by the generation.
    fn check(
        &self,
        options: &ParetoOptions,
        bounds: &[(f64, f64)],
        senses: &[Sense],
    ) -> Result<(), String> {
        let np = options.population;
        if self.population.len() != np {
            return Err(format!(
                "the population has {} members, the run has {np}",
                self.population.len()
            ));
        }
        check_progress(np, self.generation, self.evaluations)?;
        for (x, v) in &self.population {
            check_point(x, bounds)?;
            if let Some(v) = v {
                check_values(v, senses.len())?;
            }
        }
        if self.archive.len() > self.evaluations {
            return Err(format!(
                "the archive has {} points, more than the {} evaluated",
                self.archive.len(),
                self.evaluations
            ));
        }
        for (x, v) in &self.archive {
            check_point(x, bounds)?;
            check_values(v, senses.len())?;
        }
        let c: Vec<Vec<f64>> = self
            .archive
            .iter()
            .map(|a| costs(&Some(a.1.clone()), senses))
            .collect();
        for (i, a) in c.iter().enumerate() {
            if let Some(j) = c.iter().position(|b| dominates(b, a)) {
                return Err(format!(
                    "archive point {j} dominates archive point {i}: it is not a front"
                ));
            }
        }
        Ok(())
    }
}

impl RunState for ParetoState {
    type Options = ParetoOptions;

    fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    fn continues(&self, options: &ParetoOptions) -> bool {
        ParetoOptions {
            generations: options.generations,
            ..self.options
        } == *options
    }

    fn rng(&self) -> &RngState {
        &self.rng
    }
}

fn truncate(
    pop: Vec<(Vec<f64>, Option<Vec<f64>>)>,
    problem: &dyn Problem,
    senses: &[Sense],
    np: usize,
) -> Vec<(Vec<f64>, Option<Vec<f64>>)> {
    if pop.len() <= np {
        return pop;
    }
    let c: Vec<Vec<f64>> = pop.iter().map(|p| costs(&p.1, senses)).collect();
    let viol: Vec<f64> = pop.iter().map(|p| problem.violation(&p.0)).collect();
    let mut keep = Vec::with_capacity(np);
    for front in non_dominated_sort_constrained(&c, &viol) {
        if keep.len() + front.len() <= np {
            keep.extend(front);
        } else {
            let d = crowding_distance(&c, &front);
            let mut order: Vec<usize> = (0..front.len()).collect();
            order.sort_by(|&a, &b| d[b].total_cmp(&d[a]).then(front[a].cmp(&front[b])));
            keep.extend(order.into_iter().take(np - keep.len()).map(|k| front[k]));
            break;
        }
    }
    keep.sort_unstable();
    let mut pop: Vec<Option<Member>> = pop.into_iter().map(Some).collect();
    keep.into_iter().filter_map(|i| pop[i].take()).collect()
}

/// Adds a point to a non-dominated archive: dropped if a member dominates it or has the same
/// values, otherwise added and the members it dominates removed.
fn archive_insert(
    archive: &mut Vec<(Vec<f64>, Vec<f64>)>,
    x: Vec<f64>,
    v: Vec<f64>,
    senses: &[Sense],
) {
    let c = costs(&Some(v.clone()), senses);
    if c.iter().any(|x| !x.is_finite()) {
        return;
    }
    let mut dominated = false;
    archive.retain(|(_, w)| {
        let cw = costs(&Some(w.clone()), senses);
        if dominated || dominates(&cw, &c) || cw == c {
            dominated = true;
            return true;
        }
        !dominates(&c, &cw)
    });
    if !dominated {
        archive.push((x, v));
    }
}

/// The non-dominated set of `archive`, sorted by the first objective, with crowding distances.
pub fn front_of(archive: &[(Vec<f64>, Vec<f64>)], senses: &[Sense]) -> Vec<FrontPoint> {
    let c: Vec<Vec<f64>> = archive
        .iter()
        .map(|a| costs(&Some(a.1.clone()), senses))
        .collect();
    let Some(first) = non_dominated_sort(&c).into_iter().next() else {
        return Vec::new();
    };
    // Drop duplicates (the same values twice).
    let mut unique: Vec<usize> = Vec::new();
    for i in first {
        if !unique.iter().any(|&j| c[j] == c[i]) {
            unique.push(i);
        }
    }
    let d = crowding_distance(&c, &unique);
    let mut front: Vec<FrontPoint> = unique
        .iter()
        .zip(d)
        .map(|(&i, crowding)| FrontPoint {
            x: archive[i].0.clone(),
            values: archive[i].1.clone(),
            crowding,
        })
        .collect();
    front.sort_by(|a, b| a.values[0].total_cmp(&b.values[0]));
    front
}

/// Runs GDE3 on `problem` (rand/1/bin trials, reflection at the bounds).
pub fn run(
    problem: &dyn Problem,
    options: &ParetoOptions,
    checkpointing: Option<Checkpointing<'_>>,
    observer: &mut dyn Observer,
) -> Result<ParetoResult, OptimError> {
    if options.population < 4 || options.population > 100_000 {
        return Err(OptimError::option(
            "population",
            options.population,
            "a whole number in 4..=100000",
        ));
    }
    if !(options.f > 0.0 && options.f <= 2.0) {
        return Err(OptimError::option("F", options.f, "a number in (0, 2]"));
    }
    if !(0.0..=1.0).contains(&options.cr) {
        return Err(OptimError::option("CR", options.cr, "a number in [0, 1]"));
    }
    let objectives = problem.objectives();
    let senses: Vec<Sense> = objectives.iter().map(|o| o.1).collect();
    let bounds = problem.bounds().to_vec();
    let np = options.population;

    let resumed: Option<ParetoState> =
        checkpoint::resume(checkpointing, options, |s: &ParetoState| {
            s.check(options, &bounds, &senses)
        })?;
    let mut state = match resumed {
        Some(s) => s,
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
            let xs = initial_population(&mut rng, &bounds, np);
            let values = problem.evaluate(&xs)?;
            let mut archive = Vec::new();
            for (x, v) in xs.iter().zip(&values) {
                if let Some(v) = v.as_ref().filter(|_| problem.violation(x) == 0.0) {
                    archive_insert(&mut archive, x.clone(), v.clone(), &senses);
                }
            }
            ParetoState {
                fingerprint: checkpoint::fingerprint(checkpointing),
                options: *options,
                generation: 0,
                population: xs.into_iter().zip(values).collect(),
                archive,
                evaluations: np,
                rng: RngState::of(&rng),
            }
        }
    };
    let mut rng = checkpoint::generator(&state, checkpointing)?;
    let mut finished = true;
    while state.generation < options.generations {
        let n = state.population.len();
        let mut trials = Vec::with_capacity(n);
        for i in 0..n {
            let p = &state.population;
            let r = distinct(&mut rng, n, i, 3)?;
            let u = binomial_trial(
                &mut rng,
                &p[i].0,
                [&p[r[0]].0, &p[r[1]].0, &p[r[2]].0],
                options.f,
                options.cr,
                &bounds,
                BoundHandling::Reflect,
            );
            trials.push(u);
        }
        let values = problem.evaluate(&trials)?;
        state.evaluations = state.evaluations.saturating_add(n);
        let mut next = Vec::with_capacity(2 * n);
        let mut extra = Vec::new();
        for (i, (u, v)) in trials.into_iter().zip(values).enumerate() {
            let (wu, wx) = (
                problem.violation(&u),
                problem.violation(&state.population[i].0),
            );
            if let Some(v) = v.as_ref().filter(|_| wu == 0.0) {
                archive_insert(&mut state.archive, u.clone(), v.clone(), &senses);
            }
            let cu = costs(&v, &senses);
            let cx = costs(&state.population[i].1, &senses);
            // GDE3's selection under constrained domination: the trial replaces its parent
            // when it is no worse (feasible and weakly better, or less infeasible), the parent
            // stays when it dominates, and both go on otherwise.
            let trial_no_worse = if wu == 0.0 && wx == 0.0 {
                cu.iter().zip(&cx).all(|(a, b)| a <= b)
            } else {
                wu <= wx
            };
            if trial_no_worse {
                next.push((u, v));
            } else if constrained_dominates(&cx, wx, &cu, wu) {
                next.push(state.population[i].clone());
            } else {
                next.push(state.population[i].clone());
                extra.push((u, v));
            }
        }
        next.extend(extra);
        state.population = truncate(next, problem, &senses, np);
        state.generation += 1;
        state.rng = RngState::of(&rng);
        checkpoint::save_if(checkpointing, &state)?;
        let front_size = state.archive.len() as f64;
        if !observer.generation(state.generation, options.generations, front_size) {
            finished = state.generation >= options.generations;
            break;
        }
    }
    let front = front_of(&state.archive, &senses);
    // Violations are cached by the problem, so this costs no analysis of its own.
    let least_violating = front.is_empty().then(|| {
        state
            .population
            .iter()
            .map(|m| (problem.violation(&m.0), &m.0))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, x)| x.clone())
    });
    Ok(ParetoResult {
        front,
        least_violating: least_violating.flatten(),
        objectives: objectives
            .into_iter()
            .map(|(name, s)| ObjectiveInfo {
                name,
                maximise: s == Sense::Maximise,
            })
            .collect(),
        evaluations: state.evaluations,
        generations: state.generation,
        finished,
    })
}
