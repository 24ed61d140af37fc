//! `towsteer robust`: the robustness of one design under random tow-angle perturbations (paper
//! Eqs. 22 and 24).

use std::process::ExitCode;

use clap::Args;
use towsteer_optim::study::{RobustReport, RobustnessStudy};

use crate::messages::num;
use crate::optimise::{Lab, PluginArgs, SamplingArgs};
use crate::settings::RunArgs;
use crate::text::{json, radius};
use crate::Failure;

/// Options of `towsteer robust`.
#[derive(Debug, Args)]
pub struct RobustArgs {
    #[command(flatten)]
    settings: RunArgs,
    #[command(flatten)]
    sampling: SamplingArgs,
    /// Smallest admissible steering radius (m): the report says whether the nominal design and
    /// how many samples meet it.
    #[arg(long, allow_hyphen_values = true)]
    min_radius: Option<f64>,
    #[command(flatten)]
    plugins: PluginArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// `towsteer robust`.
pub fn run(args: &RobustArgs) -> Result<ExitCode, Failure> {
    let run = args.settings.run()?;
    let v_max = run.settings.v_max;
    let sampling = args.sampling.sampling()?;
    crate::budget::check(
        &format!("--samples {}", sampling.samples),
        sampling.samples as u64,
        crate::budget::per_design(run.design.layup.len()),
        "a sample with its result",
    )?;
    let study = RobustnessStudy {
        min_radius: args.min_radius,
        ..RobustnessStudy::new(run.design.clone(), sampling)
    };
    let lab = Lab::of(&run, args.plugins.registry()?)?;
    let r = study.run(&lab.context())?;
    if args.json {
        println!("{}", json(&run.record(&r))?);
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
            num(c.radius),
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
        num(r.amplitude),
        r.seed,
        if r.censored > 0 {
            format!(
                ", {} censored at the ceiling --v-max {} m/s",
                r.censored,
                num(v_max)
            )
        } else {
            String::new()
        }
    );
    out
}
