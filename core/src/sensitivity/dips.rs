//! The hump margin's gradient (the envelope theorem at the dip) and the extrema of the branches'
//! damping ratios that the checks of differentiability need (docs/model.md section 14).

use super::roots::{ddamping, from_damping, l1, minus, Ctx, Grad};
use super::{Event, NotDifferentiable, TRUST_RADIUS};
use crate::error::NumericalError;
use crate::stability::{
    converged_bound_hz, eigenpair_near, golden_extremum, sweep, Eigenpair, Hump,
};

/// Intervals of the V-g grid on which the extrema are bracketed (those of the hump margin).
const GRID_INTERVALS: usize = 96;
/// Golden-section steps of the refinement of an extremum (0.618^30 ~ 5e-7 of its bracket).
const GOLDEN_STEPS: usize = 30;
/// Extrema whose damping ratio is farther than this from every reference are not refined.
const WINDOW: f64 = 0.02;

/// A local extremum of a branch's damping ratio zeta_j(V) on (0, V_top].
#[derive(Debug, Clone)]
pub(super) struct Extremum {
    /// The branch's eigenpair there.
    pub(super) pair: Eigenpair,
    /// A minimum (a dip) or a maximum (a peak).
    pub(super) minimum: bool,
    /// Whether the branch is in the converged part of the spectrum (frequency at most
    /// `converged_bound_hz`), as the hump margin's branches are.
    pub(super) converged: bool,
}

impl Extremum {
    pub(super) fn damping_ratio(&self) -> f64 {
        self.pair.damping_ratio()
    }
}

/// The extrema of the oscillatory branches' damping ratios on a grid of 96 intervals over
/// (0, `v_top`] (tracked as [`sweep`] tracks them), refined by golden-section search on the
/// full model, of those whose damping ratio lies within 0.02 of one of `references`.
pub(super) fn extrema(
    ctx: &Ctx,
    v_top: f64,
    references: &[f64],
) -> Result<Vec<Extremum>, NumericalError> {
    let sys = ctx.sys;
    if v_top.is_nan() || v_top <= 0.0 {
        return Ok(Vec::new());
    }
    let h = v_top / GRID_INTERVALS as f64;
    let speeds: Vec<f64> = (1..=GRID_INTERVALS).map(|i| i as f64 * h).collect();
    let points = sweep(sys, &speeds)?;
    let bound = converged_bound_hz(&sys.natural_frequencies_hz());
    let width = points.first().map_or(0, |p| p.modes.len());
    let mut out = Vec::new();
    for b in 0..width {
        let at = |i: usize| points[i].modes[b];
        for i in 1..speeds.len() - 1 {
            let (Some((_, before)), Some((f, here)), Some((_, after))) =
                (at(i - 1), at(i), at(i + 1))
            else {
                continue;
            };
            let minimum = here < before && here <= after;
            let maximum = here > before && here >= after;
            if !(minimum || maximum) || references.iter().all(|r| (here - r).abs() > WINDOW) {
                continue;
            }
            let Ok(p) = eigenpair_near(sys, speeds[i], from_damping(here, f)) else {
                continue;
            };
            let sign = if minimum { 1.0 } else { -1.0 };
            let pair = refine(ctx, &p, speeds[i - 1], speeds[i + 1], sign);
            out.push(Extremum {
                converged: pair.frequency_hz() <= bound,
                pair,
                minimum,
            });
        }
    }
    Ok(out)
}

/// The extremum of the branch through `p` on [a, c] (the least `sign` * zeta), by the
/// golden-section search of the hump margin's grid method, on the full model.
fn refine(ctx: &Ctx, p: &Eigenpair, a: f64, c: f64, sign: f64) -> Eigenpair {
    golden_extremum(p, a, c, sign, GOLDEN_STEPS, &mut |v, sigma| {
        eigenpair_near(ctx.sys, v, sigma).ok()
    })
}

/// d zeta / dp at fixed V of the eigenpair `p`: at an interior extremum of zeta_j(V) this is the
/// derivative of the extreme value (the envelope theorem: dzeta*/dp = dzeta/dp + zeta_V dV*/dp
/// with zeta_V = 0).
pub(super) fn damping_gradient(ctx: &Ctx, p: &Eigenpair) -> Grad {
    ctx.dlambda(p)
        .iter()
        .map(|[a, b]| [ddamping(p.lambda, *a), ddamping(p.lambda, *b)])
        .collect()
}

/// The hump margin's gradient: the envelope theorem at the dip `hump` of the margins (its speed
/// and frequency identify the root; whatever found it), with the checks that within
/// [`TRUST_RADIUS`] of the design, to first order, the dip does not vanish (its minimum merging
/// with the neighbouring maximum), does not leave the speeds where it counts (below
/// `v_inst`, or at most `zeta_req` when it is the instability itself) and no other dip of a
/// converged branch in `extrema` becomes the least.
pub(super) fn hump_gradient(
    ctx: &Ctx,
    hump: &Hump,
    v_inst: Option<(f64, Option<&Grad>)>,
    zeta_req: f64,
    extrema: &[Extremum],
) -> Result<Grad, NotDifferentiable> {
    let v = hump.speed;
    let numerical = |what: &str| NotDifferentiable::Numerical {
        what: format!(
            "{what} at the hump margin's dip ({v} m/s, {} Hz)",
            hump.frequency_hz
        ),
    };
    let p = eigenpair_near(
        ctx.sys,
        v,
        from_damping(hump.damping_ratio, hump.frequency_hz),
    )
    .map_err(|_| numerical("no root"))?;
    if (p.damping_ratio() - hump.damping_ratio).abs() > 1e-9 {
        return Err(numerical("another root"));
    }
    let gradient = damping_gradient(ctx, &p);
    let near = |event: Event, distance: f64| -> Result<(), NotDifferentiable> {
        if distance < TRUST_RADIUS {
            Err(NotDifferentiable::near(event, distance).with_local(&gradient))
        } else {
            Ok(())
        }
    };
    // The shape of zeta(V) about the dip: zeta'' and zeta''' by differences on the branch.
    let dv = 1e-3 * v.max(1.0);
    let at = |k: f64| -> Option<Eigenpair> {
        let w = v + k * dv;
        let q = eigenpair_near(ctx.sys, w, p.lambda + (w - v) * p.dlambda).ok()?;
        ((q.lambda - p.lambda).norm() <= 0.05 * p.lambda.norm()).then_some(q)
    };
    let (Some(m2), Some(m1), Some(p1), Some(p2)) = (at(-2.0), at(-1.0), at(1.0), at(2.0)) else {
        return Err(numerical("the branch cannot be followed"));
    };
    let z = Eigenpair::damping_ratio;
    let (z0, zm1, zp1, zm2, zp2) = (z(&p), z(&m1), z(&p1), z(&m2), z(&p2));
    let second = (zp1 - 2.0 * z0 + zm1) / (dv * dv);
    let third = (zp2 - 2.0 * zp1 + 2.0 * zm1 - zm2) / (2.0 * dv * dv * dv);
    let scale = l1(&gradient).max(1e-300);
    if second <= 0.0 {
        near(Event::FlatDip { speed: v }, 0.0)?;
    }
    // zeta ~ zeta* + zeta''/2 u^2 + zeta'''/6 u^3 rises to a maximum (2/3) zeta''^3 / zeta'''^2
    // above the dip, which vanishes when a design change closes that depth.
    if third != 0.0 {
        let depth = 2.0 / 3.0 * second.powi(3) / (third * third);
        near(Event::FlatDip { speed: v }, depth / (2.0 * scale))?;
    }
    // Where the dip's speed moves: dV*/dp = -(d zeta_V / dp) / zeta''.
    let cross = minus(&damping_gradient(ctx, &p1), &damping_gradient(ctx, &m1));
    let dspeed: Grad = cross
        .iter()
        .map(|[a, b]| [-a / (2.0 * dv * second), -b / (2.0 * dv * second)])
        .collect();
    if let Some((vi, gi)) = v_inst {
        if v < vi {
            let change = l1(&dspeed) + gi.map_or(0.0, |g| l1(g));
            near(
                Event::DipAtInstability {
                    speed: v,
                    instability: vi,
                },
                (vi - v) / change.max(1e-300),
            )?;
        } else {
            near(
                Event::DipAtInstability {
                    speed: v,
                    instability: vi,
                },
                (zeta_req - hump.damping_ratio).abs() / scale,
            )?;
        }
    }
    for e in extrema.iter().filter(|e| e.minimum && e.converged) {
        let same = (e.pair.speed - v).abs() <= 1e-3 * v.max(1.0)
            && (e.pair.frequency_hz() - hump.frequency_hz).abs() <= 1e-3 * hump.frequency_hz;
        let counts = v_inst.is_none_or(|(vi, _)| e.pair.speed < vi);
        if same || !counts {
            continue;
        }
        let gap = e.damping_ratio() - hump.damping_ratio;
        let other = damping_gradient(ctx, &e.pair);
        near(
            Event::DipTie {
                speed: v,
                other_speed: e.pair.speed,
            },
            gap.abs() / l1(&minus(&other, &gradient)).max(1e-300),
        )?;
    }
    Ok(gradient)
}

/// Checks that no branch extremum below the crossing speed `v_cross` comes within
/// [`TRUST_RADIUS`] of the design, to first order, of the damping ratio at which it would
/// become the instability: a dip of a branch to `zeta_req` (or to 0 for a branch below
/// `zeta_req`), or, under a requirement, a peak of a branch rising to it from below (whose fall
/// would then count). Such a knife edge makes the speed jump to the extremum's speed.
pub(super) fn knife_edges(
    ctx: &Ctx,
    v_cross: f64,
    zeta_req: f64,
    extrema: &[Extremum],
) -> Result<(), NotDifferentiable> {
    for e in extrema.iter().filter(|e| e.pair.speed < v_cross) {
        let z = e.damping_ratio();
        let gap = if e.minimum {
            if z > zeta_req {
                z - zeta_req
            } else {
                z
            }
        } else if zeta_req > 0.0 && z < zeta_req {
            zeta_req - z
        } else {
            continue;
        };
        let distance = gap / l1(&damping_gradient(ctx, &e.pair)).max(1e-300);
        if distance < TRUST_RADIUS {
            let event = Event::KnifeEdge {
                speed: e.pair.speed,
                frequency_hz: e.pair.frequency_hz(),
                damping_ratio: z,
                required: zeta_req,
            };
            return Err(NotDifferentiable::near(event, distance));
        }
    }
    Ok(())
}
