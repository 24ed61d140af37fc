//! Gradients of the flutter speed (a crossing of the margin m = Re lambda + zeta |lambda| = 0)
//! and of the divergence speed (det(E + rho V^2 C) = 0), with the checks that no point where
//! they are not differentiable lies near the design (docs/model.md section 14).

use super::roots::{
    ddamping, dmargin, from_damping, l1, margin, minus, null_vectors, scaled, Ctx, Grad, C64,
};
use super::{Event, NotDifferentiable, TRUST_RADIUS};
use crate::eig;
use crate::stability::{eigenpair_near, Eigenpair, FlutterPoint};

/// A flutter point with its gradient.
#[derive(Debug, Clone)]
pub(super) struct Crossing {
    /// The flutter speed (m/s).
    pub(super) speed: f64,
    /// dV/dp.
    pub(super) gradient: Grad,
}

/// The flutter point `f` of an analysis at required damping ratio `zeta_req` with its
/// gradient dV/dp = -(dm/dp) / (dm/dV), the root recomputed on the full model by
/// Rayleigh-quotient iteration at the reported speed and frequency. Not differentiable when,
/// to first order, within [`TRUST_RADIUS`] of the design the branch turns back from the boundary
/// (a tangency: the crossing disappears or the hump it tops sinks below it), another root
/// reaches the boundary first, or the crossing passes the ceiling `v_max`.
pub(super) fn crossing(
    ctx: &Ctx,
    f: FlutterPoint,
    zeta_req: f64,
    v_max: f64,
) -> Result<Crossing, NotDifferentiable> {
    let v = f.speed;
    // The branch crosses at zeta_req, or at 0 when it never rose above zeta_req.
    let criteria: &[f64] = if zeta_req > 0.0 {
        &[zeta_req, 0.0]
    } else {
        &[0.0]
    };
    let mut best: Option<(f64, f64, Eigenpair)> = None;
    for &zeta in criteria {
        let Ok(p) = eigenpair_near(ctx.sys, v, from_damping(zeta, f.frequency_hz)) else {
            continue;
        };
        let off = margin(p.lambda, zeta).abs() / p.lambda.norm();
        if best.as_ref().is_none_or(|b| off < b.0) {
            best = Some((off, zeta, p));
        }
    }
    let Some((_, zeta, p)) = best.filter(|b| b.0 <= 1e-7) else {
        if zeta_req > 0.0 {
            return peak(ctx, f, zeta_req, v_max);
        }
        return Err(NotDifferentiable::Numerical {
            what: format!(
                "no root of the full model on the boundary at the flutter point {v} m/s, {} Hz",
                f.frequency_hz
            ),
        });
    };
    let dm_dv = dmargin(p.lambda, p.dlambda, zeta);
    let dm: Grad = ctx
        .dlambda(&p)
        .iter()
        .map(|[a, b]| [dmargin(p.lambda, *a, zeta), dmargin(p.lambda, *b, zeta)])
        .collect();
    if dm_dv <= 0.0 {
        return Err(NotDifferentiable::near(Event::Tangent { speed: v }, 0.0));
    }
    let gradient = scaled(&dm, -1.0 / dm_dv);
    // Tangency: with m(V) ~ m' (V - V0) + m''/2 (V - V0)^2 and m'' < 0 the branch peaks at
    // m'^2 / (2 |m''|) above the boundary; a design change that lowers m by that much removes
    // the crossing (and the speed jumps).
    let dv = 1e-4 * v.max(1.0);
    let slope = |w: f64| -> Option<f64> {
        let q = eigenpair_near(ctx.sys, w, p.lambda + (w - v) * p.dlambda).ok()?;
        ((q.lambda - p.lambda).norm() <= 1e-2 * p.lambda.norm())
            .then(|| dmargin(q.lambda, q.dlambda, zeta))
    };
    if let (Some(up), Some(down)) = (slope(v + dv), slope(v - dv)) {
        let curvature = (up - down) / (2.0 * dv);
        if curvature < 0.0 {
            let distance = dm_dv * dm_dv / (2.0 * -curvature) / l1(&dm).max(1e-300);
            if distance < TRUST_RADIUS {
                let e = NotDifferentiable::near(Event::Tangent { speed: v }, distance);
                return Err(e.with_local(&gradient));
            }
        }
    }
    other_roots(ctx, &p, zeta_req, &gradient).map_err(|e| e.with_local(&gradient))?;
    let distance = (v_max - v) / l1(&gradient).max(1e-300);
    if distance < TRUST_RADIUS {
        let e = NotDifferentiable::near(Event::Ceiling { speed: v, v_max }, distance);
        return Err(e.with_local(&gradient));
    }
    Ok(Crossing { speed: v, gradient })
}

/// The flutter point `f` at required damping ratio `zeta_req` where a branch's damping ratio
/// peaks below the requirement (docs/model.md section 6): the speed V* solves
/// g(V, p) = dzeta/dV = 0, so dV*/dp = -(dg/dp) / (dg/dV). Both are central differences over
/// V = V* +- h (h = 1e-4 V*) of the analytic derivatives dzeta/dV (from dlambda/dV) and dzeta/dp
/// (from dlambda/dp) of the branch followed there by Rayleigh-quotient iteration; their
/// truncation error is O(h^2), about 1e-8 relative. Not differentiable when, to first order,
/// within [`TRUST_RADIUS`] of the design the peak reaches the requirement (the event passes to
/// the fall after it: a kink), another root reaches its boundary first, or the speed passes the
/// ceiling.
fn peak(
    ctx: &Ctx,
    f: FlutterPoint,
    zeta_req: f64,
    v_max: f64,
) -> Result<Crossing, NotDifferentiable> {
    let v = f.speed;
    let numerical = |what: String| NotDifferentiable::Numerical { what };
    // The root at the reported frequency, from the roots of the state matrix.
    let n = ctx.sys.n;
    let s = ctx.sys.state_matrix(v, n);
    let mut a: Vec<f64> = (0..4 * n * n)
        .map(|k| s[(k / (2 * n), k % (2 * n))])
        .collect();
    let mut roots = vec![C64::new(0.0, 0.0); 2 * n];
    let solved = eig::eigenvalues(
        &mut a,
        2 * n,
        &mut roots,
        &mut eig::EigWorkspace::new(2 * n),
    );
    crate::linalg::clear_upper_vector_state();
    if solved.is_err() {
        return Err(numerical(format!("the roots at the flutter speed {v} m/s")));
    }
    let omega = std::f64::consts::TAU * f.frequency_hz;
    let Some(r) = roots
        .iter()
        .filter(|r| r.im > 0.0)
        .min_by(|x, y| (x.im - omega).abs().total_cmp(&(y.im - omega).abs()))
    else {
        return Err(numerical(format!("no oscillatory root at {v} m/s")));
    };
    let p = eigenpair_near(ctx.sys, v, *r)
        .map_err(|e| numerical(format!("the root at the flutter point {v} m/s: {e}")))?;
    let zeta = -p.lambda.re / p.lambda.norm();
    let slope = ddamping(p.lambda, p.dlambda);
    // A peak: below the requirement, its damping ratio stationary along V.
    if zeta > zeta_req * (1.0 + 1e-9) || slope.abs() * v.max(1.0) > 1e-6 * zeta_req {
        return Err(numerical(format!(
            "no root of the full model on the boundary or at a damping peak at the flutter point \
             {v} m/s, {} Hz",
            f.frequency_hz
        )));
    }
    let h = 1e-4 * v.max(1e-3);
    let side = |w: f64| -> Result<(f64, Vec<f64>), NotDifferentiable> {
        let q = eigenpair_near(ctx.sys, w, p.lambda + (w - v) * p.dlambda)
            .map_err(|e| numerical(format!("the damping peak's branch at {w} m/s: {e}")))?;
        if (q.lambda - p.lambda).norm() > 1e-2 * p.lambda.norm() {
            return Err(numerical(format!("the damping peak's branch at {w} m/s")));
        }
        let dz: Vec<f64> = ctx
            .dlambda(&q)
            .iter()
            .flat_map(|[a, b]| [ddamping(q.lambda, *a), ddamping(q.lambda, *b)])
            .collect();
        Ok((ddamping(q.lambda, q.dlambda), dz))
    };
    let ((g_up, dz_up), (g_down, dz_down)) = (side(v + h)?, side(v - h)?);
    let dg_dv = (g_up - g_down) / (2.0 * h);
    if dg_dv >= 0.0 {
        return Err(NotDifferentiable::near(Event::Tangent { speed: v }, 0.0));
    }
    let gradient: Grad = dz_up
        .chunks_exact(2)
        .zip(dz_down.chunks_exact(2))
        .map(|(u, d)| {
            [
                -(u[0] - d[0]) / (2.0 * h) / dg_dv,
                -(u[1] - d[1]) / (2.0 * h) / dg_dv,
            ]
        })
        .collect();
    // The peak's height changes by dzeta/dp (its V is stationary): it meets the requirement
    // after (zeta_req - zeta) / |dzeta/dp|.
    let dz: Grad = ctx
        .dlambda(&p)
        .iter()
        .map(|[a, b]| [ddamping(p.lambda, *a), ddamping(p.lambda, *b)])
        .collect();
    let distance = (zeta_req - zeta) / l1(&dz).max(1e-300);
    if distance < TRUST_RADIUS {
        let event = Event::KnifeEdge {
            speed: v,
            frequency_hz: f.frequency_hz,
            damping_ratio: zeta,
            required: zeta_req,
        };
        return Err(NotDifferentiable::near(event, distance).with_local(&gradient));
    }
    other_roots(ctx, &p, zeta_req, &gradient).map_err(|e| e.with_local(&gradient))?;
    let distance = (v_max - v) / l1(&gradient).max(1e-300);
    if distance < TRUST_RADIUS {
        let e = NotDifferentiable::near(Event::Ceiling { speed: v, v_max }, distance);
        return Err(e.with_local(&gradient));
    }
    Ok(Crossing { speed: v, gradient })
}

/// Checks that no other oscillatory root of the full model at the flutter point `p` reaches the
/// boundary within [`TRUST_RADIUS`] of the design, to first order: a root j with margin m_j < 0
/// and m_j' > 0 crosses at V0 - m_j / m_j' (its criterion: `zeta_req` when its damping ratio
/// is above it, else 0), and the two crossings meet when that gap closes.
fn other_roots(
    ctx: &Ctx,
    p: &Eigenpair,
    zeta_req: f64,
    gradient: &Grad,
) -> Result<(), NotDifferentiable> {
    let sys = ctx.sys;
    let n = sys.n;
    let v = p.speed;
    let s = sys.state_matrix(v, n);
    let mut a: Vec<f64> = (0..4 * n * n)
        .map(|k| s[(k / (2 * n), k % (2 * n))])
        .collect();
    let mut roots = vec![C64::new(0.0, 0.0); 2 * n];
    if eig::eigenvalues(
        &mut a,
        2 * n,
        &mut roots,
        &mut eig::EigWorkspace::new(2 * n),
    )
    .is_err()
    {
        return Err(NotDifferentiable::Numerical {
            what: format!("the roots at the flutter speed {v} m/s"),
        });
    }
    crate::linalg::clear_upper_vector_state();
    for &r in roots.iter().filter(|r| r.im > 0.0) {
        if (r - p.lambda).norm() <= 1e-6 * p.lambda.norm() {
            continue;
        }
        let zeta = if -r.re / r.norm() > zeta_req {
            zeta_req
        } else {
            0.0
        };
        // Far from its boundary (more than 0.02 in damping ratio): it cannot get there within the
        // radius unless its gradient is enormous.
        if margin(r, zeta) < -0.02 * r.norm() {
            continue;
        }
        let Ok(q) = eigenpair_near(sys, v, r) else {
            continue;
        };
        let (mq, dq) = (margin(q.lambda, zeta), dmargin(q.lambda, q.dlambda, zeta));
        if dq <= 0.0 && mq < 0.0 {
            continue;
        }
        let dm: Grad = ctx
            .dlambda(&q)
            .iter()
            .map(|[a, b]| [dmargin(q.lambda, *a, zeta), dmargin(q.lambda, *b, zeta)])
            .collect();
        let (gap, other) = if dq > 0.0 {
            ((-mq / dq).max(0.0), scaled(&dm, -1.0 / dq))
        } else {
            (0.0, dm.clone())
        };
        let distance = gap / l1(&minus(&other, gradient)).max(1e-300);
        if distance < TRUST_RADIUS {
            let event = Event::BranchSwitch {
                speed: v,
                frequency_hz: q.frequency_hz(),
            };
            return Err(NotDifferentiable::near(event, distance));
        }
    }
    Ok(())
}

/// The gradient of the divergence speed `v`: with (E + rho V^2 C) x = 0 and
/// y^H (E + rho V^2 C) = 0, d(V^2)/dp = -(y^H dE/dp x) / (rho y^H C x). Not differentiable when,
/// to first order, another root mu = 1 / (rho V^2) of the divergence problem (real, or a complex
/// pair that would turn real) meets the critical one within [`TRUST_RADIUS`] of the design, or
/// the speed passes the ceiling.
pub(super) fn divergence(ctx: &Ctx, v: f64, v_max: f64) -> Result<Grad, NotDifferentiable> {
    let sys = ctx.sys;
    let n = sys.n;
    let rho = sys.rho;
    let mu1 = 1.0 / (rho * v * v);
    let dmu1 = pencil_root(ctx, C64::new(mu1, 0.0));
    let gradient: Grad = dmu1.iter().map(|[a, b]| [a.re, b.re]).collect();
    // V = (rho mu)^-1/2: dV = -V dmu / (2 mu).
    let gradient = scaled(&gradient, -v / (2.0 * mu1));
    let w = sys.balancing();
    let mut m: Vec<f64> = (0..n * n)
        .map(|k| -sys.c[k] / (w[k / n] * w[k % n]))
        .collect();
    let mut mu = vec![C64::new(0.0, 0.0); n];
    if eig::eigenvalues(&mut m, n, &mut mu, &mut eig::EigWorkspace::new(n)).is_err() {
        return Err(NotDifferentiable::Numerical {
            what: format!("the roots of the divergence problem at {v} m/s"),
        });
    }
    for &other in mu.iter().filter(|z| z.im >= 0.0) {
        let gap = (other - mu1).norm();
        if gap <= 1e-9 * mu1 || gap > 0.5 * mu1 {
            continue;
        }
        let dother = pencil_root(ctx, other);
        let change: f64 = dother
            .iter()
            .zip(&dmu1)
            .map(|(o, c)| {
                (o[0].re - c[0].re).abs()
                    + (o[1].re - c[1].re).abs()
                    + o[0].im.abs()
                    + o[1].im.abs()
            })
            .sum();
        let distance = gap / change.max(1e-300);
        if distance < TRUST_RADIUS {
            let event = Event::DivergenceRoots {
                speed: v,
                other: (other.im == 0.0 && other.re > 0.0).then(|| 1.0 / (rho * other.re).sqrt()),
            };
            return Err(NotDifferentiable::near(event, distance).with_local(&gradient));
        }
    }
    let distance = (v_max - v) / l1(&gradient).max(1e-300);
    if distance < TRUST_RADIUS {
        let e = NotDifferentiable::near(Event::Ceiling { speed: v, v_max }, distance);
        return Err(e.with_local(&gradient));
    }
    Ok(gradient)
}

/// dmu/dp = -mu (y^H dE/dp x) / (y^H E x) per design variable of a root mu of the divergence
/// pencil (Ct + mu Omega^2) r = 0 (mu = 1 / (rho V^2); the modal form of (C + mu E) x = 0),
/// its null vectors by inverse iteration.
fn pencil_root(ctx: &Ctx, mu: C64) -> Vec<[C64; 2]> {
    let sys = ctx.sys;
    let n = sys.n;
    let mut re = sys.c.clone();
    let mut im = vec![0.0; n * n];
    for i in 0..n {
        re[i * n + i] += mu.re * sys.omega2[i];
        im[i * n + i] += mu.im * sys.omega2[i];
    }
    let (x, y) = null_vectors(&re, &im, n);
    let yex: C64 = (0..n).map(|i| y[i].conj() * sys.omega2[i] * x[i]).sum();
    ctx.dd
        .bilinear(&sys.phi, &y, &x)
        .into_iter()
        .map(|[a, b]| [-mu * a / yex, -mu * b / yex])
        .collect()
}
