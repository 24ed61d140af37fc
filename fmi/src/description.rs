//! `modelDescription.xml` of a towsteer FMU, FMI 2.0 (section 2.2 of the standard) or 3.0
//! (section 2.4), for Co-Simulation, Model Exchange or both, from the one set of
//! [`variables`].

use towsteer_core::Aerodynamics;

use crate::variables::*;
use crate::{guid, FmiVersion, FmuResources, LOG_CATEGORIES, MODEL_IDENTIFIER};

/// Units of the variables: (name, SI base-unit exponents kg, m, s, rad, factor).
pub const UNITS: &[(&str, [i32; 4], f64)] = &[
    ("m", [0, 1, 0, 0], 1.0),
    ("rad", [0, 0, 0, 1], 1.0),
    ("deg", [0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ("m/s", [0, 1, -1, 0], 1.0),
    ("m/s2", [0, 1, -2, 0], 1.0),
    ("kg/m3", [1, -3, 0, 0], 1.0),
    ("1/s", [0, 0, -1, 0], 1.0),
    ("Hz", [0, 0, -1, 0], 1.0),
    ("s", [0, 0, 1, 0], 1.0),
    ("N", [1, 1, -2, 0], 1.0),
    ("N.m", [1, 2, -2, 0], 1.0),
];

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The `modelDescription.xml` of the FMU exported with `res` (its interfaces say which FMI
/// version and interface types) and the GUID / instantiation token `guid(&res.to_json())`.
pub fn model_description(res: &FmuResources, generation_date: &str) -> String {
    let vars = variables(res);
    let mut x = String::new();
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += &root(res, generation_date);
    x += &interface_elements(res);
    x += &unit_definitions(&vars);
    x += "  <LogCategories>\n";
    for (name, what) in LOG_CATEGORIES {
        x += &format!("    <Category name=\"{name}\" description=\"{what}\"/>\n");
    }
    x += "  </LogCategories>\n";
    x += "  <DefaultExperiment startTime=\"0\" stopTime=\"2\" stepSize=\"0.001\"/>\n";
    x += &match res.interfaces.fmi_version {
        FmiVersion::Fmi2 => fmi2_variables(&vars) + &fmi2_structure(res, &vars),
        FmiVersion::Fmi3 => fmi3_variables(&vars) + &fmi3_structure(res, &vars),
    };
    x += "</fmiModelDescription>\n";
    x
}

fn root(res: &FmuResources, generation_date: &str) -> String {
    let guid = guid(&res.to_json());
    let d = &res.design;
    let layup: Vec<String> = d.layup.iter().map(|a| format!("{a}")).collect();
    let aero = match res.aero() {
        Aerodynamics::QuasiSteady => "strip aerodynamics".to_string(),
        Aerodynamics::Unsteady => format!(
            "unsteady strip aerodynamics (aero_model = 1: Theodorsen, finite-state with \
             R. T. Jones' two lag states per coordinate, {} states)",
            Aerodynamics::Unsteady.state_dim(res.settings.dofs())
        ),
    };
    let (version, token, extra) = match res.interfaces.fmi_version {
        FmiVersion::Fmi2 => ("2.0", "guid", " numberOfEventIndicators=\"0\""),
        FmiVersion::Fmi3 => ("3.0", "instantiationToken", ""),
    };
    format!(
        "<fmiModelDescription fmiVersion=\"{version}\" modelName=\"towsteer\" {token}=\"{guid}\"\n  \
         description=\"Cantilevered tow-steered composite plate [{}]s, T0 = {} deg, T1 = {} deg \
         ({}): Rayleigh-Ritz structure, {aero}, exact zero-order-hold time response\"\n  \
         generationTool=\"towsteer {}\" generationDateAndTime=\"{}\"\n  \
         variableNamingConvention=\"flat\"{extra}>\n",
        layup.join("/"),
        d.t0,
        d.t1,
        crate::discretisation(&res.settings),
        env!("CARGO_PKG_VERSION"),
        xml_escape(generation_date),
    )
}

fn interface_elements(res: &FmuResources) -> String {
    let i = &res.interfaces;
    let mut x = String::new();
    match i.fmi_version {
        FmiVersion::Fmi2 => {
            if i.model_exchange {
                x += &format!(
                    "  <ModelExchange modelIdentifier=\"{MODEL_IDENTIFIER}\" \
                     completedIntegratorStepNotNeeded=\"true\" \
                     canBeInstantiatedOnlyOncePerProcess=\"false\" \
                     canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
                     canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>\n"
                );
            }
            if i.co_simulation {
                x += &format!(
                    "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" \
                     canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
                     maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" \
                     canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
                     canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
                     providesDirectionalDerivative=\"false\"/>\n"
                );
            }
        }
        FmiVersion::Fmi3 => {
            if i.model_exchange {
                x += &format!(
                    "  <ModelExchange modelIdentifier=\"{MODEL_IDENTIFIER}\" \
                     needsCompletedIntegratorStep=\"false\" providesEvaluateDiscreteStates=\"false\" \
                     canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
                     canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
                     providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\"/>\n"
                );
            }
            if i.co_simulation {
                x += &format!(
                    "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" \
                     canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" \
                     providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"false\" \
                     canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" \
                     canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
                     canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\"/>\n"
                );
            }
        }
    }
    x
}

fn unit_definitions(vars: &[Variable]) -> String {
    let mut x = "  <UnitDefinitions>\n".to_string();
    for (name, [kg, m, s, rad], factor) in UNITS {
        if !vars.iter().any(|v| v.unit == *name) {
            continue;
        }
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                base += &format!(" {sym}=\"{e}\"");
            }
        }
        if *factor != 1.0 {
            base += &format!(" factor=\"{factor:e}\"");
        }
        x += &format!("    <Unit name=\"{name}\"><BaseUnit{base}/></Unit>\n");
    }
    x + "  </UnitDefinitions>\n"
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The attributes unit, min, max, nominal and start of `v`.
fn value_attributes(v: &Variable) -> String {
    let mut x = String::new();
    if !v.unit.is_empty() {
        x += &format!(" unit=\"{}\"", v.unit);
    }
    if let Some(m) = v.min {
        x += &format!(" min=\"{m:e}\"");
    }
    if let Some(m) = v.max {
        x += &format!(" max=\"{m:e}\"");
    }
    if let Some(m) = v.nominal {
        x += &format!(" nominal=\"{m:e}\"");
    }
    if let Some(s) = v.start {
        x += &format!(" start=\"{s}\"");
    }
    x
}

fn initial_attribute(v: &Variable) -> String {
    match v.initial() {
        "" => String::new(),
        i => format!(" initial=\"{i}\""),
    }
}

fn fmi2_variables(vars: &[Variable]) -> String {
    let mut x = "  <ModelVariables>\n".to_string();
    for (i, v) in vars.iter().enumerate() {
        let derivative = v.derivative_of.map_or(String::new(), |of| {
            format!(" derivative=\"{}\"", index_of(vars, of))
        });
        x += &format!(
            "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" \
             description=\"{}\" causality=\"{}\" variability=\"{}\"{}>\n      <Real{}{derivative}/>\n    \
             </ScalarVariable>\n",
            i + 1,
            v.name,
            v.vr,
            xml_escape(&v.description),
            causality_name(v.causality),
            v.variability,
            initial_attribute(v),
            value_attributes(v),
        );
    }
    x + "  </ModelVariables>\n"
}

/// The 1-based position of the variable with value reference `vr` in `vars` (FMI 2.0 indices).
fn index_of(vars: &[Variable], vr: u32) -> usize {
    vars.iter().position(|v| v.vr == vr).map_or(0, |i| i + 1)
}

/// The knowns an unknown depends on: (value references, kind), empty when it depends on none
/// of them. `states` are the value references of q and q' (FMI 2.0: every element).
fn dependencies(v: &Variable, vars: &[Variable]) -> (Vec<u32>, &'static str) {
    let of = |q: &[Quantity]| -> Vec<u32> {
        vars.iter()
            .filter(|w| q.contains(&w.quantity))
            .map(|w| w.vr)
            .collect()
    };
    let inputs = of(&[Quantity::Airspeed, Quantity::Gust]);
    let airspeed = of(&[Quantity::Airspeed]);
    let states = of(&[Quantity::Q, Quantity::QDot]);
    let all = || [states.clone(), inputs.clone()].concat();
    match v.quantity {
        Quantity::TipDeflection | Quantity::TipTwist => (of(&[Quantity::Q]), "fixed"),
        Quantity::RootShear | Quantity::RootBendingMoment | Quantity::RootTorque => {
            (all(), "dependent")
        }
        Quantity::MinDamping
        | Quantity::MaxGrowth
        | Quantity::AllMinDamping
        | Quantity::AllMaxGrowth
        | Quantity::StateMatrix
        | Quantity::InputMatrix => (airspeed, "dependent"),
        Quantity::DerQ => match v.element {
            // FMI 2.0: der(q[i]) = q_dot[i].
            Some(i) => (
                vars.iter()
                    .filter(|w| w.quantity == Quantity::QDot && w.element == Some(i))
                    .map(|w| w.vr)
                    .collect(),
                "constant",
            ),
            None => (of(&[Quantity::QDot]), "constant"),
        },
        Quantity::DerQDot => (all(), "dependent"),
        _ => (Vec::new(), "dependent"),
    }
}

fn fmi2_structure(res: &FmuResources, vars: &[Variable]) -> String {
    let unknown = |i: usize, v: &Variable| {
        let (deps, kind) = dependencies(v, vars);
        let indices: Vec<String> = deps
            .iter()
            .map(|&d| index_of(vars, d).to_string())
            .collect();
        let kinds = vec![kind; deps.len()].join(" ");
        let kinds = if deps.is_empty() {
            String::new()
        } else {
            format!(" dependenciesKind=\"{kinds}\"")
        };
        format!(
            "      <Unknown index=\"{}\" dependencies=\"{}\"{kinds}/>\n",
            i + 1,
            indices.join(" ")
        )
    };
    let mut x = "  <ModelStructure>\n    <Outputs>\n".to_string();
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            x += &unknown(i, v);
        }
    }
    x += "    </Outputs>\n";
    if res.interfaces.model_exchange {
        x += "    <Derivatives>\n";
        for (i, v) in vars.iter().enumerate() {
            if v.derivative_of.is_some() {
                x += &unknown(i, v);
            }
        }
        x += "    </Derivatives>\n";
    }
    // FMI 2.0 section 2.2.8: the initial unknowns are the outputs, the calculated parameters
    // and the continuous states and derivatives with initial="calculated", in index order.
    x += "    <InitialUnknowns>\n";
    for (i, v) in vars.iter().enumerate() {
        if matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter | Causality::Local
        ) {
            x += &format!("      <Unknown index=\"{}\"/>\n", i + 1);
        }
    }
    x + "    </InitialUnknowns>\n  </ModelStructure>\n"
}

fn fmi3_variables(vars: &[Variable]) -> String {
    let mut x = "  <ModelVariables>\n".to_string();
    for v in vars {
        let derivative = v
            .derivative_of
            .map_or(String::new(), |of| format!(" derivative=\"{of}\""));
        let variability = match v.causality {
            Causality::Independent => String::new(),
            _ => format!(" variability=\"{}\"", v.variability),
        };
        let head = format!(
            "    <Float64 name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\"{variability}{}{}{derivative}",
            xml_escape(&v.name),
            v.vr,
            xml_escape(&v.description),
            causality_name(v.causality),
            initial_attribute(v),
            value_attributes(v),
        );
        if v.dims.is_empty() {
            x += &head;
            x += "/>\n";
        } else {
            x += &head;
            x += ">\n";
            for d in &v.dims {
                x += &format!("      <Dimension start=\"{d}\"/>\n");
            }
            x += "    </Float64>\n";
        }
    }
    x + "  </ModelVariables>\n"
}

fn fmi3_structure(res: &FmuResources, vars: &[Variable]) -> String {
    let unknown = |tag: &str, v: &Variable| {
        let (deps, kind) = dependencies(v, vars);
        let list: Vec<String> = deps.iter().map(u32::to_string).collect();
        let kinds = if deps.is_empty() {
            String::new()
        } else {
            format!(" dependenciesKind=\"{}\"", vec![kind; deps.len()].join(" "))
        };
        format!(
            "    <{tag} valueReference=\"{}\" dependencies=\"{}\"{kinds}/>\n",
            v.vr,
            list.join(" ")
        )
    };
    let mut x = "  <ModelStructure>\n".to_string();
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        x += &unknown("Output", v);
    }
    if res.interfaces.model_exchange {
        for v in vars.iter().filter(|v| v.derivative_of.is_some()) {
            x += &unknown("ContinuousStateDerivative", v);
        }
    }
    // FMI 3.0 section 2.4.8: the initial unknowns are the outputs and the continuous states
    // and derivatives with initial="calculated", and the calculated parameters, in the order of
    // ModelVariables.
    for v in vars.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Output | Causality::CalculatedParameter | Causality::Local
        )
    }) {
        x += &format!("    <InitialUnknown valueReference=\"{}\"/>\n", v.vr);
    }
    x + "  </ModelStructure>\n"
}
