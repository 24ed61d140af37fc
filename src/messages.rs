//! Numbers and setting errors as the tool's messages print them: at most six significant
//! digits, and each setting named the way the user gave it (a flag `--v-max`, a key of a
//! settings file, a field of a batch line) instead of the core's field name `v_max`.

use towsteer_core::SettingsError;

/// A number for a message: at most six significant digits, trailing zeros dropped, in
/// scientific notation outside [1e-4, 1e7) (`60.1378`, `150`, `1e300`, `2.2e-308`).
///
/// ```
/// use towsteer_cli::messages::num;
/// assert_eq!(num(60.137_845_123), "60.1378");
/// assert_eq!(num(150.0), "150");
/// assert_eq!(num(1e300), "1e300");
/// assert_eq!(num(-2.5e-6), "-2.5e-6");
/// assert_eq!(num(1_000_000.0), "1000000");
/// assert_eq!(num(f64::NAN), "NaN");
/// ```
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-4..1e7).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        // Rounding can reach the next decade (999999.7 -> 1000000): still at most 7 digits.
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((mantissa, exponent)) => {
                let m = if mantissa.contains('.') {
                    mantissa.trim_end_matches('0').trim_end_matches('.')
                } else {
                    mantissa
                };
                format!("{m}e{exponent}")
            }
            None => s,
        }
    }
}

/// A core setting or design error in the user's terms: `name` turns a core field name
/// (`v_max`, `t0`, `layup`) into the way the user gave it (`--v-max`, `v_max in s.toml line 3`,
/// `"v_max"`); numbers get at most six significant digits.
pub fn settings_error(e: &SettingsError, name: &dyn Fn(&str) -> String) -> String {
    match e {
        SettingsError::NotFinite { field, value } => {
            format!("{} must be a finite number, got {}", name(field), num(*value))
        }
        SettingsError::NotPositive { field, value } => {
            format!("{} must be positive, got {}", name(field), num(*value))
        }
        SettingsError::OutOfRange {
            field,
            value,
            min,
            max,
        } => format!(
            "{} must lie in [{}, {}], got {}",
            name(field),
            num(*min),
            num(*max),
            num(*value)
        ),
        SettingsError::InadmissiblePoisson { nu12, e1, e2 } => format!(
            "{} = {} is not admissible with {} = {} and {} = {}: need nu12^2 < E1/E2",
            name("nu12"),
            num(*nu12),
            name("e1"),
            num(*e1),
            name("e2"),
            num(*e2)
        ),
        SettingsError::PitchDampingNotDissipative {
            value,
            max,
            eccentricity,
            lift_slope,
        } => format!(
            "{} = {} makes the strip aerodynamic damping negative in torsion with {} {} and {} {}: it must lie in [-10, {}) (M_thetadot < -e^2 a0)",
            name("pitch_damping"),
            num(*value),
            name("eccentricity"),
            num(*eccentricity),
            name("lift_slope"),
            num(*lift_slope),
            num(*max)
        ),
        SettingsError::TooThick {
            ratio,
            plies,
            thickness,
            chord,
            max,
        } => format!(
            "the laminate is {} m thick ({plies} plies of {}), {} chords ({} {} m): thickness over chord must be at most {} (thin-plate and thin-aerofoil theory); use fewer or thinner plies or a wider chord",
            num(*thickness),
            name("ply_thickness"),
            num(*ratio),
            name("chord"),
            num(*chord),
            num(*max)
        ),
        SettingsError::TooLight { mu, plies, min } => format!(
            "mass ratio mu = 4 rho_m h / (pi rho c) = {} ({plies} plies) is below {}: quasi-steady strip theory neglects the air's apparent mass, 1/mu of the plate's (the unsteady model takes the same bound, so that both apply to the same plates); use more plies, a denser material ({}), a narrower chord ({}) or thinner air ({})",
            num(*mu),
            num(*min),
            name("density"),
            name("chord"),
            name("air_density")
        ),
        #[allow(unreachable_patterns)]
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_six_significant_digits() {
        for (x, s) in [
            (60.137_845_123_456_7, "60.1378"),
            (0.1, "0.1"),
            (1e-3, "0.001"),
            (1.0 / 3.0, "0.333333"),
            (24_936.123_456, "24936.1"),
            (-360.0, "-360"),
            (1e9, "1e9"),
            (1e300, "1e300"),
            (2.225e-308, "2.225e-308"),
            (123_456_789.0, "1.23457e8"),
            (-0.0, "0"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(num(x), s, "{x:e}");
        }
    }

    #[test]
    fn a_setting_error_names_the_flag() {
        let e = SettingsError::OutOfRange {
            field: "v_max",
            value: 1e300,
            min: 0.1,
            max: 400.0,
        };
        let m = settings_error(&e, &|f| format!("--{}", f.replace('_', "-")));
        assert_eq!(m, "--v-max must lie in [0.1, 400], got 1e300");
    }
}
