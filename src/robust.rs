//! `towsteer robust`: the robustness of one design under random tow-angle perturbations (paper
//! Eqs. 22 and 24).

use std::process::ExitCode;

use clap::Args;
use towsteer_optim::study::{RobustReport, RobustnessStudy};

use crate::optimise::{AeroArgs, Lab, PluginArgs, SamplingArgs};
use crate::text::{json, radius};
use crate::{DesignArgs, Failure};

/// Options of `towsteer robust`.
#[derive(Debug, Args)]
pub struct RobustArgs {
    #[command(flatten)]
    design: DesignArgs,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Smallest admissible steering radius (m): the report says whether the nominal design and
    /// how many samples meet it.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    #[command(flatten)]
    plugins: PluginArgs,
    #[command(flatten)]
    aero: AeroArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// `towsteer robust`.
pub fn run(args: &RobustArgs) -> Result<ExitCode, Failure> {
    let (settings, design) = args.design.resolve()?;
    let v_max = settings.v_max;
    let study = RobustnessStudy {
        min_radius: args.min_radius,
        ..RobustnessStudy::new(design, args.sampling.sampling()?)
    };
    let lab = Lab::with_aero(settings, args.plugins.registry()?, args.aero.aero)?;
    let r = study.run(&lab.context())?;
    if args.json {
        println!("{}", json(&r)?);
    } else {
        print!("{}", table(&r, v_max));
    }
    crate::text::warn(&r.margins, "the nominal design");
    Ok(ExitCode::SUCCESS)
}

fn table(r: &RobustReport, v_max: f64) -> String {
    let mut out = format!("T0 / T1     {:.3} / {:.3} deg\n", r.t0, r.t1);
    if r.aero_model.is_some() {
        out += "aero        unsteady (Theodorsen, finite state)\n";
    }
    out += &format!("nominal     {:.3} m/s\n", r.nominal);
    out += &format!("mean        {:.3} m/s  (f_eff, Eq. 22)\n", r.mean);
    out += &format!("min / max   {:.3} / {:.3} m/s\n", r.min, r.max);
    out += &format!("std         {:.4} m/s\n", r.std);
    out += &format!("J           {:.5}  (Eq. 24)\n", r.j);
    out += &format!("steering    {}\n", radius(r.min_steering_radius));
    out += &crate::text::margins(&r.margins, v_max, 12);
    if let Some(c) = &r.min_radius {
        out += &format!(
            "constraint  min radius >= {} m: nominal {}, {} of {} samples meet it\n",
            c.radius,
            if c.nominal_meets {
                "meets it"
            } else {
                "does not meet it"
            },
            c.samples_meeting,
            r.samples
        );
    }
    out += &format!(
        "samples     {} by {}, amplitude +-{} deg, seed {}{}\n",
        r.samples,
        r.sampler,
        r.amplitude,
        r.seed,
        if r.censored > 0 {
            format!(", {} censored at v_max", r.censored)
        } else {
            String::new()
        }
    );
    out
}
