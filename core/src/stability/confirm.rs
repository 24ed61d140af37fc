//! Confirmation of a scan candidate on the full model: the march to the boundary, the search for
//! a branch's maximum and the Newton iteration on the crossing.

use super::branches::Branch;
use super::hermite::{hermite_maxima, hermite_root};
use super::qep::{Accept, Qep, Workspace};
use super::{Eigenpair, FlutterPoint};
use crate::error::NumericalError;

/// Confirms a candidate of `branch` flagged on the scan step starting at history index `ia`, on
/// the full model: the lowest crossing of m = 0 from below of the followed branch, searching
/// from a point below the boundary up to the speed `window` at most.
pub(super) fn confirm(
    full: &Qep,
    branch: &Branch,
    ia: usize,
    zeta: f64,
    window: f64,
    ws: &mut Workspace,
) -> Result<Option<FlutterPoint>, NumericalError> {
    let below = |p: &Eigenpair| {
        let (m, d) = p.margin(zeta);
        m < 0.0 || (p.speed == 0.0 && m <= 0.0 && d < 0.0)
    };
    // A start below the boundary on the full model: walk back along the scan history.
    let mut ia = ia;
    let side = Accept::SideOf(zeta);
    let mut prev = full.follow_until(branch.history[ia].speed, &branch.history[ia], side, ws)?;
    // Where the march goes on from when it starts at the end of the dip's step.
    let mut after_dip = None;
    if zeta > 0.0 && !below(&prev) && ia + 1 < branch.history.len() {
        // Under a requirement a branch above the boundary at the step's start may dip below it
        // within the step (its damping ratio rising past zeta_req and falling back). A point of
        // the dip below the boundary on the full model, in this order: at the lowest minimum of
        // the scan's interpolant, at the step's end, or by regula falsi towards the minimum.
        let (a, b) = (&branch.history[ia], &branch.history[ia + 1]);
        let low = match dip_bottom(a, b, zeta) {
            Some(v) => {
                let near = if v - a.speed < b.speed - v { a } else { b };
                Some(full.follow_until(v, near, side, ws)?).filter(below)
            }
            None => None,
        };
        let low = match low {
            Some(p) => Some(p),
            None => {
                let end = full.follow_until(b.speed, b, side, ws)?;
                if below(&end) {
                    after_dip = Some(ia + 2);
                    Some(end)
                } else {
                    let mut follow = |v, s: &Eigenpair| full.follow(v, s, ws);
                    extremum(&mut follow, prev.clone(), end, zeta, -1.0)?
                }
            }
        };
        if let Some(p) = low {
            prev = p;
        }
    }
    while !below(&prev) {
        if ia == 0 {
            return Ok(None);
        }
        ia -= 1;
        prev = full.follow_until(branch.history[ia].speed, &branch.history[ia], side, ws)?;
    }
    let h = branch.history[ia + 1].speed - branch.history[ia].speed;
    // March forward: first through the scan's own speeds, then by Newton-limited steps.
    let mut next_index = after_dip.unwrap_or(ia + 1);
    loop {
        let (m, d) = prev.margin(zeta);
        let v = if next_index < branch.history.len() {
            branch.history[next_index].speed
        } else {
            if prev.speed >= window {
                return Ok(None);
            }
            let newton = if d > 0.0 { -m / d } else { h };
            (prev.speed + newton.clamp(h / 16.0, h)).min(window)
        };
        let start = if next_index < branch.history.len() {
            let s = &branch.history[next_index];
            next_index += 1;
            s
        } else {
            &prev
        };
        let p = full.follow_until(v, start, side, ws)?;
        let (mp, dp) = p.margin(zeta);
        if mp >= 0.0 {
            return crossing(&mut |v, s| full.follow(v, s, ws), prev, p, zeta).map(Some);
        }
        let peaks = hermite_maxima(m, d, mp, dp, p.speed - prev.speed);
        if !peaks.is_empty() || (d > 0.0 && dp <= 0.0) {
            // The branch turns on (prev, p): locate its maximum.
            let mut follow = |v, s: &Eigenpair| full.follow(v, s, ws);
            return match extremum(&mut follow, prev.clone(), p, zeta, 1.0)? {
                Some(top) => crossing(&mut follow, prev, top, zeta).map(Some),
                None => Ok(None),
            };
        }
        if dp <= 0.0 && next_index >= branch.history.len() {
            return Ok(None);
        }
        prev = p;
    }
}

/// The speed of the lowest interior minimum of the cubic Hermite interpolant of the margin
/// between the states `a` and `b` of a branch, if it has one.
pub(super) fn dip_bottom(a: &Eigenpair, b: &Eigenpair, zeta: f64) -> Option<f64> {
    let (ma, da) = a.margin(zeta);
    let (mb, db) = b.margin(zeta);
    let h = b.speed - a.speed;
    hermite_maxima(-ma, -da, -mb, -db, h)
        .into_iter()
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(t, _)| a.speed + t * h)
}

/// How a branch is followed on the full model: its state at a speed from a nearby state.
pub(super) type Follow<'f> = dyn FnMut(f64, &Eigenpair) -> Result<Eigenpair, NumericalError> + 'f;

/// The maximum (`sign` = 1) of m on (a, b) with m'(a) > 0 > m'(b), or the minimum (`sign` = -1)
/// with m'(a) < 0 < m'(b), by regula falsi on m', the branch followed by `follow`. Returns the
/// first point found on the far side of the boundary (m >= 0 for a maximum, m < 0 for a
/// minimum), or `None` when the extremum stays on the near side.
pub(super) fn extremum(
    follow: &mut Follow,
    mut a: Eigenpair,
    mut b: Eigenpair,
    zeta: f64,
    sign: f64,
) -> Result<Option<Eigenpair>, NumericalError> {
    // g = sign m, whose maximum is sought; m >= 0 (a maximum) or m < 0 (a minimum) is the far side.
    let g = |p: &Eigenpair| {
        let (m, d) = p.margin(zeta);
        (sign * m, sign * d)
    };
    let beyond = |m: f64| if sign > 0.0 { m >= 0.0 } else { m < 0.0 };
    for _ in 0..80 {
        let (ga, fa) = g(&a);
        let (gb, fb) = g(&b);
        if !(fa > 0.0 && fb < 0.0) {
            return Ok(None);
        }
        let width = b.speed - a.speed;
        // Upper bound of g on [a, b] from the two tangent lines.
        let bound = ga + fa * (gb - ga - fb * width) / (fa - fb);
        if bound < 0.0 || width <= 1e-10 * b.speed.max(1.0) {
            return Ok(None);
        }
        let mut vm = a.speed - fa * width / (fb - fa);
        if !(vm > a.speed + 0.02 * width && vm < b.speed - 0.02 * width) {
            vm = 0.5 * (a.speed + b.speed);
        }
        let start = if vm - a.speed < b.speed - vm { &a } else { &b };
        let p = follow(vm, start)?;
        if beyond(p.margin(zeta).0) {
            return Ok(Some(p));
        }
        if g(&p).1 > 0.0 {
            a = p;
        } else {
            b = p;
        }
    }
    Ok(None)
}

/// Safeguarded Newton iteration for m(V) = 0 between `lo` (m < 0) and `hi` (m >= 0), started
/// from the root of the cubic Hermite interpolant of the bracket, the branch followed by
/// `follow`.
pub(super) fn crossing(
    follow: &mut Follow,
    mut lo: Eigenpair,
    mut hi: Eigenpair,
    zeta: f64,
) -> Result<FlutterPoint, NumericalError> {
    let (ml, dl) = lo.margin(zeta);
    let (mh, dh) = hi.margin(zeta);
    let width = hi.speed - lo.speed;
    let mut v = lo.speed + width * hermite_root(ml, dl, mh, dh, width);
    let mut cur = if v - lo.speed < hi.speed - v {
        lo.clone()
    } else {
        hi.clone()
    };
    for _ in 0..100 {
        let start = [&lo, &hi, &cur]
            .into_iter()
            .min_by(|p, q| (p.speed - v).abs().total_cmp(&(q.speed - v).abs()))
            .expect("three candidates");
        let p = follow(v, start)?;
        let (m, d) = p.margin(zeta);
        if m >= 0.0 {
            hi = p.clone();
        } else {
            lo = p.clone();
        }
        cur = p;
        let width = hi.speed - lo.speed;
        let mut next = cur.speed - m / d;
        if !(next > lo.speed && next < hi.speed && next.is_finite()) {
            let (ml, _) = lo.margin(zeta);
            let (mh, _) = hi.margin(zeta);
            next = lo.speed - ml * width / (mh - ml);
            if !(next > lo.speed + 0.05 * width && next < hi.speed - 0.05 * width) {
                next = 0.5 * (lo.speed + hi.speed);
            }
        }
        let step = (next - cur.speed).abs();
        v = next;
        // Newton converges quadratically: after a step of 1e-6 V the error is ~1e-12 V.
        if step <= 1e-6 * cur.speed.max(1.0) || width <= 1e-11 * hi.speed.max(1.0) {
            break;
        }
    }
    // The frequency at the root, to second order in the last step.
    let omega = cur.lambda.im + (v - cur.speed) * cur.dlambda.im;
    Ok(FlutterPoint {
        speed: v,
        frequency_hz: omega / (2.0 * std::f64::consts::PI),
        mode: usize::MAX,
    })
}
