//! `reproduce/report.md`: every table of the paper beside the numbers of the reproduction, and
//! the summary the command prints.

use std::fmt::Write as _;

use towsteer_optim::study::{
    ChordwiseBending, DesignUnderBoth, Margins, PlateAnswer, Reproduction, ReproductionReport,
    RobustReport, UnsteadySpeeds, AFP_RADIUS, LOOSE_RADIUS, ROBUST_J_CAP,
};

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "none".into(), |v| format!("{v:.2}"))
}

/// A design's instability under the unsteady model: the speed, and the frequency when it is a
/// flutter; "-" when not computed.
fn unsteady(u: Option<&UnsteadySpeeds>) -> String {
    match u {
        None => "-".into(),
        Some(u) => match (u.flutter_speed, u.flutter_frequency_hz, u.divergence_speed) {
            (Some(v), Some(f), _) if v <= u.instability_speed => format!("{v:.2} ({f:.1} Hz)"),
            (_, _, Some(d)) => format!("{d:.2} (divergence)"),
            _ => format!("none below {:.0}", u.instability_speed),
        },
    }
}

pub fn summary(r: &ReproductionReport) -> String {
    let mut s = String::new();
    for c in &r.cases {
        let _ = writeln!(
            s,
            "{}: baseline flutter {} m/s (paper {}); DE optimum T0/T1 = {:.2}/{:.2}: {:.2} m/s (paper {}){}",
            c.case,
            opt(c.baseline.flutter_speed),
            c.baseline.paper_flutter_speed,
            c.optimum.t0,
            c.optimum.t1,
            c.optimum.instability_speed,
            c.paper_optimum_converged.paper_flutter_speed,
            c.extended_optimum.as_ref().map_or(String::new(), |e| format!(
                "; extended search {:.2}/{:.2}: {:.2} m/s",
                e.t0, e.t1, e.instability_speed
            ))
        );
        if let Some(b) = c.damping_requirement.as_ref().and_then(|d| {
            d.budgets.iter().max_by(|a, b| {
                a.damped
                    .instability_speed
                    .total_cmp(&b.damped.instability_speed)
            })
        }) {
            let d = &b.damped_speeds;
            let _ = writeln!(
                s,
                "{}: under zeta >= 0.015 (MIL-A-8870C) the optimum T0/T1 = {:.2}/{:.2} keeps {:.2} m/s ({:.2} at zero damping); the zero-damping optimum keeps {:.2}",
                c.case,
                d.t0,
                d.t1,
                d.at_required_damping,
                d.at_zero_damping,
                b.zero_damping.at_required_damping
            );
        }
        if let Some(p) = &c.robust_pick {
            let _ = writeln!(
                s,
                "{}: robust pick T0/T1 = {:.2}/{:.2}: mean {:.2} m/s, J {:.4} ({} designs on the front)",
                c.case,
                p.t0,
                p.t1,
                p.mean,
                p.j,
                c.front.front.len()
            );
        }
    }
    s
}

fn t3_row(s: &mut String, label: &str, r: &RobustReport, paper: Option<[f64; 4]>) {
    let p = |k: usize, digits: usize| {
        paper.map_or_else(|| "-".to_string(), |p| format!("{:.*}", digits, p[k]))
    };
    let _ = writeln!(
        s,
        "| {label} | {:.2}/{:.2} | {:.2} | {:.2} ({}) | {:.2} ({}) | {:.2} ({}) | {:.4} ({}) | {:.3} |",
        r.t0,
        r.t1,
        r.nominal,
        r.min,
        p(0, 2),
        r.max,
        p(1, 2),
        r.mean,
        p(2, 2),
        r.j,
        p(3, 4),
        r.std
    );
}

pub fn report_md(study: &Reproduction, r: &ReproductionReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# towsteer reproduce: the paper's results\n");
    let _ = writeln!(
        s,
        "Model: docs/model.md sections 1-6 at the default settings (M = {} Ritz terms, {} Gauss points, \
         v_max = {} m/s). Seed {}, {} perturbed samples per design by the `{}` sampler, \
         amplitude +-2 deg on T0 and T1. Paper values in parentheses. The paper's own numbers \
         are less converged (about M = 5-6, docs/model.md section 8) and within 1.5 % of converged ones.\n",
        r.settings.terms, r.settings.gauss_points, r.settings.v_max, r.seed, r.samples, r.sampler
    );
    let _ = writeln!(s, "## Baselines (Figure 5)\n");
    let _ = writeln!(
        s,
        "'Unsteady': the same design under Theodorsen strip theory in R. T. Jones' finite-state \
         form (docs/model.md section 12), instability speed and, for flutter, its frequency; the \
         designs are those of the quasi-steady study.\n"
    );
    let _ = writeln!(
        s,
        "| case | flutter (m/s) | divergence (m/s) | f1..f4 (Hz) | unsteady (m/s) | figure |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- |");
    for c in &r.cases {
        let f: Vec<String> = c
            .baseline
            .natural_frequencies_hz
            .iter()
            .map(|f| format!("{f:.3}"))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} ({}) | {} | {} | {} | fig5_{}_baseline.svg |",
            c.case,
            opt(c.baseline.flutter_speed),
            c.baseline.paper_flutter_speed,
            opt(c.baseline.divergence_speed),
            f.join(", "),
            unsteady(c.unsteady.as_ref().map(|u| &u.baseline)),
            c.case.to_lowercase()
        );
    }
    let _ = writeln!(s, "\n## Deterministic optima (Table 2, Figure 6)\n");
    let _ = writeln!(
        s,
        "Differential evolution rand/1/bin, F = 0.7, CR = 0.9, 20 individuals x 20 generations \
         (the paper's budget), maximising the instability speed min(flutter, divergence) over \
         T0, T1 in [-90, 90] deg. 'Extended': jDE, 40 x 60.\n"
    );
    let _ = writeln!(
        s,
        "| case | baseline (m/s) | paper optimum T0/T1 | paper speed | same design, converged model | same design, unsteady | our optimum T0/T1 | speed (m/s) | improvement | unsteady | extended T0/T1 | speed (m/s) | unsteady |"
    );
    let _ = writeln!(
        s,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for (c, case) in r.cases.iter().zip(&study.cases) {
        let (et, ev) = c
            .extended_optimum
            .as_ref()
            .map_or(("-".into(), "-".into()), |e| {
                (
                    format!("{:.2}/{:.2}", e.t0, e.t1),
                    format!("{:.2}", e.instability_speed),
                )
            });
        let u = c.unsteady.as_ref();
        let _ = writeln!(
            s,
            "| {} | {:.2} ({}) | {}/{} | {} | {:.2} | {} | {:.2}/{:.2} | {:.2} | {:.0} % ({:.0} %) | {} | {} | {} | {} |",
            c.case,
            c.baseline.instability_speed,
            case.baseline,
            case.optimum.0,
            case.optimum.1,
            case.optimum.2,
            c.paper_optimum_converged.instability_speed,
            unsteady(u.map(|u| &u.paper_optimum)),
            c.optimum.t0,
            c.optimum.t1,
            c.optimum.instability_speed,
            100.0 * (c.optimum.instability_speed / c.baseline.instability_speed - 1.0),
            100.0 * (case.optimum.2 / case.baseline - 1.0),
            unsteady(u.map(|u| &u.optimum)),
            et,
            ev,
            unsteady(u.and_then(|u| u.extended_optimum.as_ref()))
        );
    }
    let _ = writeln!(s, "\n## Perturbation study (Table 3, Figure 7)\n");
    let _ = writeln!(
        s,
        "Each design with {} perturbations of T0 and T1, uniform in +-2 deg (all plies alike), \
         seed {}. Instability speeds in m/s; J is Eq. 24.\n",
        r.samples, r.seed
    );
    let _ = writeln!(
        s,
        "| design | T0/T1 | nominal | min | max | mean | J | std |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    for (c, case) in r.cases.iter().zip(&study.cases) {
        t3_row(
            &mut s,
            &format!("{} det. (paper's)", c.case),
            &c.table3_paper_deterministic,
            Some(case.table3_deterministic),
        );
        t3_row(
            &mut s,
            &format!("{} rob. (paper's)", c.case),
            &c.table3_paper_robust,
            Some(case.table3_robust),
        );
        t3_row(
            &mut s,
            &format!("{} det. (ours)", c.case),
            &c.table3_our_optimum,
            None,
        );
    }
    let _ = writeln!(
        s,
        "\nThe paper's J = 0.02488 for its robust C2 design does not fit its own range \
         39.84..40.48 m/s: with a nominal speed anywhere in that range no sample deviates from \
         it by more than 0.64 / 39.84 = 1.6 %, so J < 0.016; only a nominal outside the range \
         of all its perturbed neighbours could give 0.025.\n"
    );
    let _ = writeln!(s, "## Robust Pareto fronts (Figures 8 and 9)\n");
    let _ = writeln!(
        s,
        "GDE3 (F = 0.5, CR = 0.9), 15 individuals x 15 generations, each design with the same {} \
         perturbations; maximise the mean instability speed (Eq. 22), minimise J (Eq. 24). The \
         front is the non-dominated set of every design evaluated. Robust pick: the highest mean \
         with J <= {ROBUST_J_CAP}, re-checked on an independent sample set (seed {}).\n",
        r.samples,
        r.seed.wrapping_add(1000)
    );
    for (c, case) in r.cases.iter().zip(&study.cases) {
        let _ = writeln!(
            s,
            "### {}: {} designs on the front, hypervolume {:.4} (reference: mean 0 m/s, J = 1), {} designs evaluated\n",
            c.case,
            c.front.front.len(),
            c.front.hypervolume,
            c.front.evaluations
        );
        let _ = writeln!(s, "| T0 (deg) | T1 (deg) | mean (m/s) | J |");
        let _ = writeln!(s, "| --- | --- | --- | --- |");
        for m in &c.front.front {
            let _ = writeln!(
                s,
                "| {:.3} | {:.3} | {:.3} | {:.5} |",
                m.t0, m.t1, m.mean, m.j
            );
        }
        match (&c.robust_pick, &c.robust_pick_check) {
            (Some(p), Some(k)) => {
                let _ = writeln!(
                    s,
                    "\nRobust pick T0/T1 = {:.3}/{:.3}: mean {:.2} m/s, J {:.4} on the optimisation's \
                     samples; on the independent samples mean {:.2}, min {:.2}, max {:.2}, J {:.4}. \
                     The paper's robust {} design {}/{}: mean {} m/s, J {} (Table 3). Figure: fig9_{}_robust.svg.\n",
                    p.t0, p.t1, p.mean, p.j, k.mean, k.min, k.max, k.j, c.case,
                    case.robust.0, case.robust.1,
                    case.table3_robust[2], case.table3_robust[3],
                    c.case.to_lowercase()
                );
            }
            _ => {
                let _ = writeln!(s, "\nThe front is empty: no design could be evaluated.\n");
            }
        }
    }
    manufacturable_md(&mut s, r);
    damping_md(&mut s, r);
    chordwise_md(&mut s, r);
    let _ = writeln!(s, "## Cost\n");
    let _ = writeln!(s, "| step | seconds |");
    let _ = writeln!(s, "| --- | --- |");
    for (what, t) in &r.seconds {
        let _ = writeln!(s, "| {what} | {t:.2} |");
    }
    let _ = writeln!(
        s,
        "| total ({} plate analyses, {:.0} per second) | {:.2} |",
        r.analyses,
        r.analyses as f64 / r.total_seconds,
        r.total_seconds
    );
    s
}

/// The manufacturable study: the cost of a fibre-placement limit against the unconstrained
/// optimum, and the robust picks under it.
fn manufacturable_md(s: &mut String, r: &ReproductionReport) {
    let _ = writeln!(s, "## Under a minimum steering radius (fibre placement)\n");
    let _ = writeln!(
        s,
        "The paper ignores how tightly a tow can be steered. A fibre of the linear path turns at \
         d theta/dx = (T1 - T0)/s, with radius R = s / (|T1 - T0| max |cos theta|) \
         (docs/model.md section 3). Below, the optima with the bound R >= R_min as a constraint \
         (feasibility-first jDE, 30 x 40; constrained GDE3 for the fronts); \"active\" means the \
         optimum's radius is within 1 % of the bound (at this budget the search can stop a few \
         per cent short of a binding bound). {AFP_RADIUS} m is a \
         typical automated-fibre-placement limit for 6.35 mm tows (the 25 in minimum turning \
         radius of Blom et al. 2009); {LOOSE_RADIUS} m a looser one. Figure: \
         fig10_radius_trade_off.svg.\n"
    );
    let _ = writeln!(
        s,
        "| case | R_min (m) | T0/T1 (deg) | R of the optimum (m) | active | instability (m/s) | cost vs unconstrained |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- |");
    for c in &r.cases {
        // The unconstrained optimum: the better of the paper-budget and extended searches.
        let best = c
            .extended_optimum
            .as_ref()
            .filter(|e| e.instability_speed > c.optimum.instability_speed)
            .unwrap_or(&c.optimum);
        let free = best.instability_speed;
        let _ = writeln!(
            s,
            "| {} | none | {:.2}/{:.2} | {} | - | {:.2} | - |",
            c.case,
            best.t0,
            best.t1,
            best.min_steering_radius
                .map_or("straight".into(), |r| format!("{r:.3}")),
            free
        );
        for o in &c.manufacturable.trade_off {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2}/{:.2} | {} | {} | {:.2} | {:+.1} % |",
                c.case,
                o.min_radius.unwrap_or(f64::NAN),
                o.t0,
                o.t1,
                o.min_steering_radius
                    .map_or("straight".into(), |r| format!("{r:.3}")),
                if o.min_radius_active == Some(true) {
                    "yes"
                } else {
                    "no"
                },
                o.instability_speed,
                100.0 * (o.instability_speed / free - 1.0)
            );
        }
    }
    let _ = writeln!(
        s,
        "\nRobust picks (highest mean with J <= {ROBUST_J_CAP}) under the bound:\n"
    );
    let _ = writeln!(
        s,
        "| case | R_min (m) | designs on the front | T0/T1 (deg) | mean (m/s) | J |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- |");
    for c in &r.cases {
        for p in &c.manufacturable.robust {
            match &p.pick {
                Some(m) => {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {:.2}/{:.2} | {:.2} | {:.4} |",
                        c.case, p.min_radius, p.front_size, m.t0, m.t1, m.mean, m.j
                    );
                }
                None => {
                    let _ = writeln!(s, "| {} | {} | 0 | - | - | - |", c.case, p.min_radius);
                }
            }
        }
    }
    let _ = writeln!(s);
}

/// The optima under a damping requirement beside those of the paper's zero-damping definition,
/// with their margins.
fn damping_md(s: &mut String, r: &ReproductionReport) {
    let Some(first) = r.cases.iter().find_map(|c| c.damping_requirement.as_ref()) else {
        return;
    };
    let z = first.damping_ratio;
    let _ = writeln!(s, "## Under a damping requirement (flutter margins)\n");
    let _ = writeln!(
        s,
        "The paper's instability speed is where a mode's damping first reaches zero. Maximising \
         it drives the optimisers onto knife edges, where a hump mode just touches the axis \
         below the reported speed (docs/model.md section 6, \"Flutter margins\"). Flutter \
         clearance asks instead for damping: {} ({z} as a damping ratio). Below, \
         at each budget, the optimum of the paper's definition and the optimum of the \
         instability speed at zeta_req = {z}, each analysed under both definitions, with its \
         margins on the zero-damping model: the hump margin (the least damping ratio a branch \
         falls back to below the instability speed; \"none\" when no branch dips) and the \
         instability speed at required damping ratios 0.005 / 0.01 / 0.03.\n",
        first.source
    );
    let _ = writeln!(
        s,
        "| case | budget | optimised for | T0/T1 (deg) | V at zeta = 0 (m/s) | V at zeta = {z} (m/s) | hump margin | V at 0.005 / 0.01 / 0.03 (m/s) |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    let row =
        |s: &mut String, case: &str, budget: &str, what: &str, d: &DesignUnderBoth, m: &Margins| {
            let hump = m.hump_margin.as_ref().map_or("none".into(), |h| {
                format!(
                    "{:.2e} at {:.2} m/s{}",
                    h.damping_ratio,
                    h.speed,
                    if m.hump_margin_warning.is_some() {
                        " (warning)"
                    } else {
                        ""
                    }
                )
            });
            let at: Vec<String> = m.speeds_at_damping.iter().map(|a| opt(a.speed)).collect();
            let _ = writeln!(
                s,
                "| {case} | {budget} | {what} | {:.2}/{:.2} | {:.2} | {:.2} | {hump} | {} |",
                d.t0,
                d.t1,
                d.at_zero_damping,
                d.at_required_damping,
                at.join(" / ")
            );
        };
    for c in &r.cases {
        let Some(d) = &c.damping_requirement else {
            continue;
        };
        let free = std::iter::once(&c.optimum).chain(&c.extended_optimum);
        for (b, free) in d.budgets.iter().zip(free) {
            row(
                s,
                &c.case,
                &b.budget,
                "zeta = 0 (paper)",
                &b.zero_damping,
                &free.margins,
            );
            row(
                s,
                &c.case,
                &b.budget,
                &format!("zeta = {z}"),
                &b.damped_speeds,
                &b.damped.margins,
            );
        }
    }
    let _ = writeln!(s);
}

/// What the chordwise-rigid model costs a designer (docs/model.md section 15).
fn chordwise_md(s: &mut String, r: &ReproductionReport) {
    let Some(c) = &r.chordwise else {
        return;
    };
    let n = c.chord_terms;
    let _ = writeln!(
        s,
        "## What the chordwise-rigid model costs a designer (chordwise bending)\n"
    );
    let _ = writeln!(
        s,
        "The paper's plate is chordwise rigid: w is linear across the chord (N = 2 chordwise \
         terms), so a section cannot take the anticlastic curvature with which a slender strip \
         bends, and +-45-rich laminates are too stiff. With N = {n} chordwise terms the plate's \
         frequencies are converged (within 0.3 % of a full-plate solution) and the strip theory \
         acts on each strip's least-squares heave and pitch (docs/model.md section 15). Each \
         design below on both plates, M = {}; change = N = {n} / N = 2 - 1 of the instability \
         speed. Rerun one row with `towsteer analyse --layup ... --t0 ... --t1 ... \
         --chord-terms {n}`.\n",
        r.settings.terms
    );
    let _ = writeln!(
        s,
        "| design | T0/T1 (deg) | f1-f4, N = 2 (Hz) | f1-f4, N = {n} (Hz) | flutter / divergence, N = 2 (m/s) | flutter / divergence, N = {n} (m/s) | instability N = 2 -> N = {n} (m/s) | change |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- |");
    let freqs = |a: &PlateAnswer| {
        let f: Vec<String> = a.frequencies_hz.iter().map(|f| format!("{f:.2}")).collect();
        f.join(", ")
    };
    let speeds =
        |a: &PlateAnswer| format!("{} / {}", opt(a.flutter_speed), opt(a.divergence_speed));
    for d in &c.designs {
        let change = match (d.rigid.instability_speed, d.flexible.instability_speed) {
            (Some(a), Some(b)) => format!("{:+.1} %", 100.0 * (b / a - 1.0)),
            _ => "-".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {:.2}/{:.2} | {} | {} | {} | {} | {} -> {} | {change} |",
            d.name,
            d.t0,
            d.t1,
            freqs(&d.rigid),
            freqs(&d.flexible),
            speeds(&d.rigid),
            speeds(&d.flexible),
            opt(d.rigid.instability_speed),
            opt(d.flexible.instability_speed),
        );
    }
    slenderness_md(s, c);
    let _ = writeln!(
        s,
        "\nThe paper's deterministic optimisation (DE 20 x 20, the same seed and bounds) rerun on \
         the plate with chordwise bending, N = {n}; each optimum's instability speed on both \
         plates:\n"
    );
    let _ = writeln!(
        s,
        "| case | optimum of | T0/T1 (deg) | V, N = 2 (m/s) | V, N = {n} (m/s) |"
    );
    let _ = writeln!(s, "| --- | --- | --- | --- | --- |");
    for o in &c.optima {
        let (t0, t1) = o.rigid_optimum;
        let (a, b) = o.rigid_optimum_speeds;
        let _ = writeln!(
            s,
            "| {} | N = 2 (the paper's plate) | {t0:.2}/{t1:.2} | {a:.2} | {b:.2} |",
            o.case
        );
        let (a, b) = o.flexible_optimum_speeds;
        let _ = writeln!(
            s,
            "| {} | N = {n} | {:.2}/{:.2} | {a:.2} | {b:.2} |",
            o.case, o.flexible.t0, o.flexible.t1
        );
    }
    let _ = writeln!(s);
}

/// C2's first frequency against the aspect ratio.
fn slenderness_md(s: &mut String, c: &ChordwiseBending) {
    let _ = writeln!(
        s,
        "\nC2 [-45/45/45]s straight: the first natural frequency against the aspect ratio s/c (the \
         chord kept), and the chordwise-rigid error f(N = 2) / f(N = {}) - 1:\n",
        c.chord_terms
    );
    let _ = writeln!(
        s,
        "| s/c | f1, N = 2 (Hz) | f1, N = {} (Hz) | error |",
        c.chord_terms
    );
    let _ = writeln!(s, "| --- | --- | --- | --- |");
    for row in &c.slenderness {
        let _ = writeln!(
            s,
            "| {} | {:.4} | {:.4} | {:+.1} % |",
            row.aspect_ratio,
            row.rigid_hz,
            row.flexible_hz,
            100.0 * (row.rigid_hz / row.flexible_hz - 1.0)
        );
    }
}
