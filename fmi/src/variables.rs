//! The variables of a towsteer FMU: one set, from which every interface (FMI 2.0 and 3.0,
//! Co-Simulation and Model Exchange) declares what it has. Each [`Variable`] says what it is
//! ([`Quantity`]), its value reference, causality, unit, range and, for FMI 3.0 arrays, its
//! dimensions. FMI 2.0 has no arrays: it declares the scalars, and the continuous states and
//! their derivatives of Model Exchange element by element ([`Variable::element`]).

use towsteer_core::settings::limits;
use towsteer_core::Aerodynamics;

use crate::{FmiVersion, FmuResources};

/// fmi2ValueReference / fmi3ValueReference (`unsigned int`).
pub type ValueReference = u32;

/// Causality of a variable (FMI 2.0 section 2.2.7, FMI 3.0 section 2.4.7.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A fixed parameter, set before the end of initialisation.
    Parameter,
    /// A fixed quantity computed from the parameters alone (`calculatedParameter`).
    CalculatedParameter,
    /// An input.
    Input,
    /// An output.
    Output,
    /// A local variable: the continuous states and their derivatives of Model Exchange.
    Local,
    /// The independent variable time (FMI 3.0).
    Independent,
}

/// What a variable is: the instance computes or stores it by this, whatever its value
/// reference or its interface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// `T0_deg`.
    T0,
    /// `T1_deg`.
    T1,
    /// `plyK_deg` (index k = K - 1 of the half stack).
    Ply(usize),
    /// `air_density`.
    AirDensity,
    /// `initial_tip_deflection`.
    InitialTipDeflection,
    /// `airspeed`.
    Airspeed,
    /// `gust_velocity`.
    Gust,
    /// `tip_deflection`.
    TipDeflection,
    /// `tip_twist`.
    TipTwist,
    /// `root_shear`.
    RootShear,
    /// `root_bending_moment`.
    RootBendingMoment,
    /// `root_torque`.
    RootTorque,
    /// `flutter_speed`.
    Flutter,
    /// `divergence_speed`.
    Divergence,
    /// `min_damping_ratio`.
    MinDamping,
    /// `max_growth_rate`.
    MaxGrowth,
    /// `min_steering_radius`.
    MinRadius,
    /// `unconverged_modes_unstable_below`.
    Unconverged,
    /// `all_roots_min_damping_ratio`.
    AllMinDamping,
    /// `all_roots_max_growth_rate`.
    AllMaxGrowth,
    /// `hump_margin`.
    HumpMargin,
    /// `hump_speed`.
    HumpSpeed,
    /// `instability_speed_at_damping_*`, the index into
    /// `towsteer_core::stability::MARGIN_DAMPING_RATIOS`.
    SpeedAtDamping(usize),
    /// `aero_model` (unsteady FMUs only).
    AeroModel,
    /// `time` (FMI 3.0).
    Time,
    /// `state_matrix`: S(V) of the state (FMI 3.0 array, N x N).
    StateMatrix,
    /// `input_matrix`: dx/dt per unit gust velocity (FMI 3.0 array, N x 1).
    InputMatrix,
    /// `natural_frequencies_hz` (FMI 3.0 array, n).
    NaturalFrequencies,
    /// `mode_shapes` at the grid nodes (FMI 3.0 array, n x nodes).
    ModeShapes,
    /// `grid_x` of the nodes (FMI 3.0 array).
    GridX,
    /// `grid_y` of the nodes (FMI 3.0 array).
    GridY,
    /// The generalised coordinates q (Model Exchange states).
    Q,
    /// The generalised velocities q' (Model Exchange states).
    QDot,
    /// der(q) = q'.
    DerQ,
    /// der(q') = q''.
    DerQDot,
}

/// One variable of the FMU: all are Float64 (FMI 2.0 Real).
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// What it is.
    pub quantity: Quantity,
    /// Value reference.
    pub vr: ValueReference,
    /// Name.
    pub name: String,
    /// Causality.
    pub causality: Causality,
    /// Variability: "fixed" (parameters), "continuous" or "discrete".
    pub variability: &'static str,
    /// Unit (one of [`crate::UNITS`]), "" for none.
    pub unit: &'static str,
    /// Description.
    pub description: String,
    /// Start value (parameters and inputs).
    pub start: Option<f64>,
    /// Smallest value the FMU accepts (declared as `min`), if bounded below.
    pub min: Option<f64>,
    /// Largest value the FMU accepts (declared as `max`), if bounded above.
    pub max: Option<f64>,
    /// Nominal value (the continuous states).
    pub nominal: Option<f64>,
    /// FMI 3.0 dimensions of an array variable, empty for a scalar.
    pub dims: Vec<usize>,
    /// For an FMI 2.0 scalar that is one element of a vector quantity (q, q', their
    /// derivatives): its index (0-based).
    pub element: Option<usize>,
    /// The value reference of the state this variable is the derivative of.
    pub derivative_of: Option<ValueReference>,
}

impl Variable {
    /// Number of values: the product of the dimensions (1 for a scalar).
    pub fn len(&self) -> usize {
        self.dims.iter().product()
    }

    /// Whether the variable has no values (an array with a zero dimension).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The `initial` attribute implied by the causality ("" when the attribute is not
    /// written).
    pub fn initial(&self) -> &'static str {
        match self.causality {
            Causality::Parameter => "exact",
            Causality::CalculatedParameter | Causality::Output | Causality::Local => "calculated",
            Causality::Input | Causality::Independent => "",
        }
    }
}

// Value references; the plies follow from `VR_PLY0`.
/// Value reference of `T0_deg`.
pub const VR_T0: u32 = 0;
/// Value reference of `T1_deg`.
pub const VR_T1: u32 = 1;
/// Value reference of `air_density`.
pub const VR_AIR_DENSITY: u32 = 2;
/// Value reference of `initial_tip_deflection`.
pub const VR_W0: u32 = 3;
/// Value reference of `airspeed`.
pub const VR_AIRSPEED: u32 = 4;
/// Value reference of `gust_velocity`.
pub const VR_GUST: u32 = 5;
/// Value reference of `tip_deflection`.
pub const VR_TIP_DEFLECTION: u32 = 6;
/// Value reference of `tip_twist`.
pub const VR_TIP_TWIST: u32 = 7;
/// Value reference of `flutter_speed`.
pub const VR_FLUTTER: u32 = 8;
/// Value reference of `divergence_speed`.
pub const VR_DIVERGENCE: u32 = 9;
/// Value reference of `min_damping_ratio`.
pub const VR_MIN_DAMPING: u32 = 10;
/// Value reference of `max_growth_rate`.
pub const VR_MAX_GROWTH: u32 = 11;
/// Value reference of `min_steering_radius`.
pub const VR_MIN_RADIUS: u32 = 12;
/// Value reference of `unconverged_modes_unstable_below`.
pub const VR_UNCONVERGED: u32 = 13;
/// Value reference of `all_roots_min_damping_ratio`.
pub const VR_ALL_MIN_DAMPING: u32 = 14;
/// Value reference of `all_roots_max_growth_rate`.
pub const VR_ALL_MAX_GROWTH: u32 = 15;
/// Value reference of `hump_margin`.
pub const VR_HUMP_MARGIN: u32 = 16;
/// Value reference of `hump_speed`.
pub const VR_HUMP_SPEED: u32 = 17;
/// Value references of `instability_speed_at_damping_0_005`, `_0_01` and `_0_03`, in the
/// order of `towsteer_core::stability::MARGIN_DAMPING_RATIOS`.
pub const VR_SPEEDS_AT_DAMPING: [u32; 3] = [18, 19, 20];
/// Value reference of `aero_model`, declared only by an FMU exported with the unsteady model
/// (a calculated parameter: 1).
pub const VR_AERO_MODEL: u32 = 21;
/// Value reference of `root_shear`.
pub const VR_ROOT_SHEAR: u32 = 22;
/// Value reference of `root_bending_moment`.
pub const VR_ROOT_BENDING_MOMENT: u32 = 23;
/// Value reference of `root_torque`.
pub const VR_ROOT_TORQUE: u32 = 24;
/// Value reference of `time` (FMI 3.0).
pub const VR_TIME: u32 = 25;
/// Value reference of the array `state_matrix` (FMI 3.0).
pub const VR_STATE_MATRIX: u32 = 26;
/// Value reference of the array `input_matrix` (FMI 3.0).
pub const VR_INPUT_MATRIX: u32 = 27;
/// Value reference of the array `natural_frequencies_hz` (FMI 3.0).
pub const VR_NATURAL_FREQUENCIES: u32 = 28;
/// Value reference of the array `mode_shapes` (FMI 3.0).
pub const VR_MODE_SHAPES: u32 = 29;
/// Value reference of the array `grid_x` (FMI 3.0).
pub const VR_GRID_X: u32 = 30;
/// Value reference of the array `grid_y` (FMI 3.0).
pub const VR_GRID_Y: u32 = 31;
/// Value reference of the state array `q` (FMI 3.0 Model Exchange).
pub const VR_Q: u32 = 32;
/// Value reference of the state array `q_dot` (FMI 3.0 Model Exchange).
pub const VR_QDOT: u32 = 33;
/// Value reference of the array `der(q)` (FMI 3.0 Model Exchange).
pub const VR_DER_Q: u32 = 34;
/// Value reference of the array `der(q_dot)` (FMI 3.0 Model Exchange).
pub const VR_DER_QDOT: u32 = 35;
/// The largest value reference below the plies of an FMU of the quasi-steady model with FMI
/// 2.0 co-simulation (`aero_model` and the FMI 3.0 variables come after it).
pub const VR_LAST: u32 = 24;
/// Value reference of `ply1_deg`; ply k (1-based) has VR_PLY0 + k - 1.
pub const VR_PLY0: u32 = 100;
/// FMI 2.0 Model Exchange: the value reference of `q[1]`; element i (0-based) of q, q',
/// der(q), der(q') has `VR_ELEMENTS0 + FMI2_ELEMENT_STRIDE * part + i`, part 0..4 (past the
/// largest ply value reference, `VR_PLY0 + MAX_PLIES - 1`).
pub const VR_ELEMENTS0: u32 = 10_000;
/// The value-reference stride between the four element blocks of FMI 2.0 Model Exchange.
pub const FMI2_ELEMENT_STRIDE: u32 = 10_000;

/// Spanwise stations of the mode-shape grid (xi = 0, 0.1, .., 1).
pub const GRID_SPAN_STATIONS: usize = 11;
/// Chordwise stations of the mode-shape grid: leading edge, reference axis, trailing edge.
pub const GRID_CHORD_STATIONS: usize = 3;

/// Smallest and largest tow and ply angle (deg) the FMU accepts: those of
/// `towsteer_core::Design::validate`.
pub const ANGLE_RANGE: (f64, f64) = (-360.0, 360.0);

/// The air densities (kg/m^3) the FMU of `res` accepts: the model's setting range
/// (`towsteer_core::settings::limits::AIR_DENSITY`), capped by the mass-ratio bound of its
/// laminate, 4 rho_m h / (pi rho c) >= `limits::MASS_RATIO_MIN` (the ply count and the chord are
/// fixed in an FMU; docs/model.md section 11). The stiffness-ratio bound at the ceiling also
/// involves the design's first natural frequency, so it is checked when the model is built.
pub fn air_density_range(res: &FmuResources) -> (f64, f64) {
    let (min, max) = limits::AIR_DENSITY;
    let s = &res.settings;
    let plies = res.design.plies();
    let mut cap =
        4.0 * s.surface_density(plies) / (std::f64::consts::PI * limits::MASS_RATIO_MIN * s.chord);
    // The largest density whose mass ratio, as the model computes it, passes.
    let passes = |rho: f64| {
        towsteer_core::Settings {
            air_density: rho,
            ..s.clone()
        }
        .mass_ratio(plies)
            >= limits::MASS_RATIO_MIN
    };
    for _ in 0..8 {
        if passes(cap) || !cap.is_finite() {
            break;
        }
        cap = cap.next_down();
    }
    (min, max.min(cap))
}

/// Nominal value of the generalised coordinates q (m): a tip deflection of 1 mm (f_k(1) = 1,
/// so each coordinate is a contribution to the tip deflection).
pub const NOMINAL_Q: f64 = 1e-3;
/// Nominal value of the generalised velocities q' (m/s): 1 mm at about 16 Hz.
pub const NOMINAL_QDOT: f64 = 0.1;

/// The value references an FMU exported with the unsteady model does not declare: the gust
/// input, and the root loads and the input matrix that go with the quasi-steady loads (a gust
/// input and the unsteady loads are not provided yet). Its flutter margins are the
/// finite-state model's (docs/model.md section 12).
pub const VR_NOT_UNSTEADY: [u32; 5] = [
    VR_GUST,
    VR_ROOT_SHEAR,
    VR_ROOT_BENDING_MOMENT,
    VR_ROOT_TORQUE,
    VR_INPUT_MATRIX,
];

/// Number of generalised coordinates n = N M (2M for the chordwise-rigid plate) and of
/// time-response states of `res`.
pub fn sizes(res: &FmuResources) -> (usize, usize) {
    let n = res.settings.dofs();
    (n, res.aero().state_dim(n))
}

/// The variables of the FMU exported with `res`, in the order of its model description: what
/// its interfaces ([`crate::Interfaces`]) declare. Every FMU has the scalar parameters, inputs,
/// outputs and calculated parameters; FMI 3.0 adds `time` and the arrays; Model Exchange adds
/// the continuous states q, q' and their derivatives (FMI 3.0: four arrays; FMI 2.0: one
/// scalar per element). With the unsteady model: without [`VR_NOT_UNSTEADY`], with the
/// calculated parameter `aero_model` (1), and the margins over the roots of the finite-state
/// matrix.
pub fn variables(res: &FmuResources) -> Vec<Variable> {
    let mut out = scalar_variables(res);
    let unsteady = res.aero() == Aerodynamics::Unsteady;
    if unsteady {
        out.retain(|v| !VR_NOT_UNSTEADY.contains(&v.vr));
        for v in &mut out {
            if matches!(
                v.vr,
                VR_MIN_DAMPING | VR_MAX_GROWTH | VR_ALL_MIN_DAMPING | VR_ALL_MAX_GROWTH
            ) {
                v.description = v.description.replace(
                    "roots of S(V)",
                    "roots of the unsteady finite-state matrix (4n roots, the lag roots real)",
                );
            }
            if matches!(v.vr, VR_FLUTTER | VR_DIVERGENCE) {
                v.description += " (unsteady strip theory, finite-state)";
            }
        }
        out.push(scalar(
            Quantity::AeroModel,
            VR_AERO_MODEL,
            "aero_model",
            Causality::CalculatedParameter,
            "fixed",
            "",
            "Aerodynamic model fixed at export: 1 = unsteady (Theodorsen strip theory with R. T. \
             Jones' two lag states per generalised coordinate, docs/model.md section 12; the \
             state has 4n entries for the n generalised coordinates); an FMU of the quasi-steady model does not declare it",
            None,
        ));
    }
    match res.interfaces.fmi_version {
        FmiVersion::Fmi2 => {
            if res.interfaces.model_exchange {
                out.extend(fmi2_states(res));
            }
        }
        FmiVersion::Fmi3 => {
            out.extend(fmi3_arrays(res));
            if res.interfaces.model_exchange {
                out.extend(fmi3_states(res));
            }
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn scalar(
    quantity: Quantity,
    vr: u32,
    name: &str,
    causality: Causality,
    variability: &'static str,
    unit: &'static str,
    description: &str,
    start: Option<f64>,
) -> Variable {
    Variable {
        quantity,
        vr,
        name: name.to_string(),
        causality,
        variability,
        unit,
        description: description.to_string(),
        start,
        min: None,
        max: None,
        nominal: None,
        dims: Vec::new(),
        element: None,
        derivative_of: None,
    }
}

fn ranged(mut v: Variable, (min, max): (Option<f64>, Option<f64>)) -> Variable {
    v.min = min;
    v.max = max;
    v
}

fn scalar_variables(res: &FmuResources) -> Vec<Variable> {
    use Causality::*;
    use Quantity as Q;
    let angles = (Some(ANGLE_RANGE.0), Some(ANGLE_RANGE.1));
    let d = &res.design;
    let mut out = vec![
        ranged(
            scalar(
                Q::T0,
                VR_T0,
                "T0_deg",
                Parameter,
                "fixed",
                "deg",
                "Tow angle at the root T0 (added to every ply angle)",
                Some(d.t0),
            ),
            angles,
        ),
        ranged(
            scalar(
                Q::T1,
                VR_T1,
                "T1_deg",
                Parameter,
                "fixed",
                "deg",
                "Tow angle at the tip T1 (added to every ply angle)",
                Some(d.t1),
            ),
            angles,
        ),
    ];
    for (k, &angle) in d.layup.iter().enumerate() {
        out.push(ranged(
            scalar(
                Q::Ply(k),
                VR_PLY0 + k as u32,
                &format!("ply{}_deg", k + 1),
                Parameter,
                "fixed",
                "deg",
                &format!(
                    "Angle of ply {} of the half stack, counted from the outer ply",
                    k + 1
                ),
                Some(angle),
            ),
            angles,
        ));
    }
    let span = res.settings.span;
    out.extend([
        ranged(
            scalar(Q::AirDensity, VR_AIR_DENSITY, "air_density", Parameter, "fixed", "kg/m3",
                "Air density rho", Some(res.settings.air_density)),
            {
                let (min, max) = air_density_range(res);
                (Some(min), Some(max))
            },
        ),
        ranged(
            scalar(Q::InitialTipDeflection, VR_W0, "initial_tip_deflection", Parameter, "fixed", "m",
                "Tip deflection (positive down) of the static tip-load shape the plate starts from, at rest; at most the span in magnitude",
                Some(res.initial_tip_deflection)),
            (Some(-span), Some(span)),
        ),
        ranged(
            scalar(Q::Airspeed, VR_AIRSPEED, "airspeed", Input, "continuous", "m/s",
                "Airspeed V (held over each communication step in Co-Simulation)", Some(res.airspeed)),
            (Some(0.0), None),
        ),
        scalar(Q::Gust, VR_GUST, "gust_velocity", Input, "continuous", "m/s",
            "Upward vertical gust velocity at the plate (held over each communication step in Co-Simulation)",
            Some(0.0)),
        scalar(Q::TipDeflection, VR_TIP_DEFLECTION, "tip_deflection", Output, "continuous", "m",
            "Tip deflection at the reference axis (mid-chord), positive down", None),
        scalar(Q::TipTwist, VR_TIP_TWIST, "tip_twist", Output, "continuous", "rad",
            "Tip twist, nose up", None),
        scalar(Q::Flutter, VR_FLUTTER, "flutter_speed", CalculatedParameter, "fixed", "m/s",
            "Flutter speed of the design, from the parameters alone (+inf when none below v_max)", None),
        scalar(Q::Divergence, VR_DIVERGENCE, "divergence_speed", CalculatedParameter, "fixed", "m/s",
            "Divergence speed of the design, from the parameters alone (+inf when none below v_max)", None),
        scalar(Q::MinDamping, VR_MIN_DAMPING, "min_damping_ratio", Output, "continuous", "",
            "Smallest damping ratio of the converged oscillatory roots of S(V) at the current airspeed (negative: unstable); converged: frequency at most the in-vacuo natural frequency f_{n/2} of the n = N M modes (2M for the chordwise-rigid plate), the lower half of the Ritz spectrum", None),
        scalar(Q::MaxGrowth, VR_MAX_GROWTH, "max_growth_rate", Output, "continuous", "1/s",
            "Largest real part of the converged roots of S(V) at the current airspeed (positive: unstable; converged as for min_damping_ratio)", None),
        scalar(Q::AllMinDamping, VR_ALL_MIN_DAMPING, "all_roots_min_damping_ratio", Output, "continuous", "",
            "Smallest damping ratio of every oscillatory root of S(V) at the current airspeed, converged or not (the top of the Ritz spectrum is a property of the discretisation)", None),
        scalar(Q::AllMaxGrowth, VR_ALL_MAX_GROWTH, "all_roots_max_growth_rate", Output, "continuous", "1/s",
            "Largest real part of every root of S(V) at the current airspeed, converged or not: the rate a long simulated free response follows", None),
        scalar(Q::MinRadius, VR_MIN_RADIUS, "min_steering_radius", CalculatedParameter, "fixed", "m",
            "Smallest radius of curvature of any fibre of the tow paths (+inf for straight fibres)", None),
        scalar(Q::Unconverged, VR_UNCONVERGED, "unconverged_modes_unstable_below", CalculatedParameter, "fixed", "m/s",
            "When the first instability is in a mode not converged in M (its speed moves by more than 1 % or its frequency by more than 5 %, or it vanishes, with M + 4 terms): that speed, which flutter_speed still reports, and a warning is logged (logStatusWarning); 0 when the instability is converged or there is none", None),
        scalar(Q::HumpMargin, VR_HUMP_MARGIN, "hump_margin", CalculatedParameter, "fixed", "",
            "Hump margin: the least damping ratio to which an oscillatory branch falls back after having risen, below the instability speed (docs/model.md section 6, Flutter margins); below 0.015 (MIL-A-8870C, g = 0.03) a warning is logged (logStatusWarning); 1 when no branch has such a dip", None),
        scalar(Q::HumpSpeed, VR_HUMP_SPEED, "hump_speed", CalculatedParameter, "fixed", "m/s",
            "Airspeed of the hump margin; 0 when no branch has such a dip", None),
    ]);
    for (k, (tag, ratio)) in [("0_005", "0.005"), ("0_01", "0.01"), ("0_03", "0.03")]
        .into_iter()
        .enumerate()
    {
        out.push(scalar(
            Q::SpeedAtDamping(k),
            VR_SPEEDS_AT_DAMPING[k],
            &format!("instability_speed_at_damping_{tag}"),
            CalculatedParameter,
            "fixed",
            "m/s",
            &format!(
                "Instability speed with a required damping ratio of {ratio} (+inf when none below v_max, as flutter_speed)"
            ),
            None,
        ));
    }
    out.extend([
        scalar(Q::RootShear, VR_ROOT_SHEAR, "root_shear", Output, "continuous", "N",
            "Shear force the plate transmits to its root, positive up: the resultant of the distributed lift and inertial loads of the model (force summation, docs/model.md section 13)", None),
        scalar(Q::RootBendingMoment, VR_ROOT_BENDING_MOMENT, "root_bending_moment", Output, "continuous", "N.m",
            "Root bending moment, positive tip up: the moment about the root chord of the distributed lift and inertial loads (force summation, docs/model.md section 13)", None),
        scalar(Q::RootTorque, VR_ROOT_TORQUE, "root_torque", Output, "continuous", "N.m",
            "Root torque about the reference axis (mid-chord), positive nose up: the resultant of the distributed aerodynamic and inertial moments (force summation, docs/model.md section 13)", None),
    ]);
    out
}

/// The state entries' names and units: q then q'.
fn state_parts() -> [(Quantity, &'static str, &'static str, f64, &'static str); 2] {
    [
        (Quantity::Q, "q", "m", NOMINAL_Q, "Generalised coordinate"),
        (
            Quantity::QDot,
            "q_dot",
            "m/s",
            NOMINAL_QDOT,
            "Generalised velocity",
        ),
    ]
}

fn state_description(n: usize) -> String {
    format!(
        "of the Ritz basis (docs/model.md section 4): entries 1..{m} plunge (w = sum q_k f_k(x/s)), \
         {m1}..{n} twist (w = sum q_k f_k(x/s) (y/c - 1/2))",
        m = n / 2,
        m1 = n / 2 + 1
    )
}

fn fmi2_states(res: &FmuResources) -> Vec<Variable> {
    let (n, _) = sizes(res);
    let mut out = Vec::new();
    let base = |part: u32| VR_ELEMENTS0 + FMI2_ELEMENT_STRIDE * part;
    for (part, (quantity, name, unit, nominal, what)) in state_parts().into_iter().enumerate() {
        for i in 0..n {
            let mut v = scalar(
                quantity,
                base(part as u32) + i as u32,
                &format!("{name}[{}]", i + 1),
                Causality::Local,
                "continuous",
                unit,
                &format!("{what} {} {}", i + 1, state_description(n)),
                None,
            );
            v.nominal = Some(nominal);
            v.element = Some(i);
            out.push(v);
        }
    }
    for (part, (quantity, name, unit)) in [
        (Quantity::DerQ, "q", "m/s"),
        (Quantity::DerQDot, "q_dot", "m/s2"),
    ]
    .into_iter()
    .enumerate()
    {
        for i in 0..n {
            let mut v = scalar(
                quantity,
                base(2 + part as u32) + i as u32,
                &format!("der({name}[{}])", i + 1),
                Causality::Local,
                "continuous",
                unit,
                &format!("Time derivative of {name}[{}]", i + 1),
                None,
            );
            v.element = Some(i);
            v.derivative_of = Some(base(part as u32) + i as u32);
            out.push(v);
        }
    }
    out
}

fn array(mut v: Variable, dims: Vec<usize>) -> Variable {
    v.dims = dims;
    v
}

fn fmi3_arrays(res: &FmuResources) -> Vec<Variable> {
    use Causality::*;
    use Quantity as Q;
    let (n, big_n) = sizes(res);
    let nodes = GRID_SPAN_STATIONS * GRID_CHORD_STATIONS;
    let state = match res.aero() {
        Aerodynamics::QuasiSteady => "the state [q; q'] (q the generalised coordinates, paper Eq. 20)",
        Aerodynamics::Unsteady => {
            "the finite-state state [Omega r; r'; Omega y1; Omega y2] in the in-vacuo modal coordinates (docs/model.md section 12)"
        }
    };
    let mut out = vec![
        scalar(Q::Time, VR_TIME, "time", Independent, "continuous", "s", "Simulation time", None),
        array(
            scalar(Q::StateMatrix, VR_STATE_MATRIX, "state_matrix", Output, "continuous", "",
                &format!("State matrix S(V) at the current airspeed of {state}, row-major: d(state)/dt = S(V) state + input_matrix gust_velocity"),
                None),
            vec![big_n, big_n],
        ),
        array(
            scalar(Q::InputMatrix, VR_INPUT_MATRIX, "input_matrix", Output, "continuous", "",
                "Input matrix of the gust at the current airspeed: d(state)/dt per unit upward gust velocity (m/s), [0; -rho V A^-1 G]; the gust is the FMU's only force input",
                None),
            vec![big_n, 1],
        ),
        array(
            scalar(Q::NaturalFrequencies, VR_NATURAL_FREQUENCIES, "natural_frequencies_hz", CalculatedParameter, "fixed", "Hz",
                "In-vacuo natural frequencies of the n = N M Ritz modes (2M for the chordwise-rigid plate), ascending (the lower half is converged)",
                None),
            vec![n],
        ),
        array(
            scalar(Q::ModeShapes, VR_MODE_SHAPES, "mode_shapes", CalculatedParameter, "fixed", "",
                &format!("In-vacuo mode shapes at the {nodes} grid nodes (grid_x, grid_y): row j is the displacement w (positive down) of mode j, scaled to a largest magnitude of 1, that entry positive"),
                None),
            vec![n, nodes],
        ),
        array(
            scalar(Q::GridX, VR_GRID_X, "grid_x", CalculatedParameter, "fixed", "m",
                &format!("Spanwise coordinate of the grid nodes: {GRID_SPAN_STATIONS} stations from the root (x = 0) to the tip, {GRID_CHORD_STATIONS} nodes each"),
                None),
            vec![nodes],
        ),
        array(
            scalar(Q::GridY, VR_GRID_Y, "grid_y", CalculatedParameter, "fixed", "m",
                "Chordwise coordinate of the grid nodes from the leading edge: leading edge, reference axis (mid-chord), trailing edge at each station",
                None),
            vec![nodes],
        ),
    ];
    if res.aero() == Aerodynamics::Unsteady {
        out.retain(|v| !VR_NOT_UNSTEADY.contains(&v.vr));
    }
    out
}

fn fmi3_states(res: &FmuResources) -> Vec<Variable> {
    let (n, _) = sizes(res);
    let mut out = Vec::new();
    for ((quantity, name, unit, nominal, what), vr) in
        state_parts().into_iter().zip([VR_Q, VR_QDOT])
    {
        let mut v = scalar(
            quantity,
            vr,
            name,
            Causality::Local,
            "continuous",
            unit,
            &format!("{what}s {}", state_description(n)),
            None,
        );
        v.nominal = Some(nominal);
        v.dims = vec![n];
        out.push(v);
    }
    for (quantity, vr, of, name, unit) in [
        (Quantity::DerQ, VR_DER_Q, VR_Q, "der(q)", "m/s"),
        (
            Quantity::DerQDot,
            VR_DER_QDOT,
            VR_QDOT,
            "der(q_dot)",
            "m/s2",
        ),
    ] {
        let mut v = scalar(
            quantity,
            vr,
            name,
            Causality::Local,
            "continuous",
            unit,
            &format!("Time derivative of {}", &name[4..name.len() - 1]),
            None,
        );
        v.dims = vec![n];
        v.derivative_of = Some(of);
        out.push(v);
    }
    out
}
