//! `modelDescription.xml` generated from the variable table, so the two cannot disagree.

use std::collections::BTreeSet;
use std::fmt::Write;

use crate::logger::LOG_CATEGORIES;
use crate::model::{Causality, FmuModel, VarType, Variability};
use crate::variables::{guid, Table};

/// The SI base-unit exponents of the units the models use.
fn base_unit(unit: &str) -> &'static str {
    match unit {
        "m" => r#"<BaseUnit m="1"/>"#,
        "s" => r#"<BaseUnit s="1"/>"#,
        "m/s" => r#"<BaseUnit m="1" s="-1"/>"#,
        "Hz" => r#"<BaseUnit s="-1"/>"#,
        "rad" => r#"<BaseUnit rad="1"/>"#,
        "rad/s" => r#"<BaseUnit rad="1" s="-1"/>"#,
        "1/s" => r#"<BaseUnit s="-1"/>"#,
        "1/s2" => r#"<BaseUnit s="-2"/>"#,
        _ => "",
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Independent => "independent",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// Renders the complete `modelDescription.xml` of `M`.
pub fn model_description<M: FmuModel>() -> String {
    let info = M::info();
    let table = Table::of::<M>();
    let vars = table.variables();
    let mut x = String::new();
    // Writing to a String cannot fail.
    let w = &mut x;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        "<!-- Generated from the variable table in Rust by `cargo xtask model-description`; do not edit. -->"
    );
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="fmi-export {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        esc(info.model_name),
        guid::<M>(),
        esc(info.description),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        w,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        esc(info.model_identifier)
    );
    let units: BTreeSet<&str> = vars
        .iter()
        .filter_map(|v| match v.var_type {
            VarType::Real { unit, .. } => unit,
            _ => None,
        })
        .collect();
    if !units.is_empty() {
        let _ = writeln!(w, "  <UnitDefinitions>");
        for u in &units {
            let _ = writeln!(w, r#"    <Unit name="{}">{}</Unit>"#, esc(u), base_unit(u));
        }
        let _ = writeln!(w, "  </UnitDefinitions>");
    }
    // No TypeDefinitions: an enumeration-valued parameter is declared as an Integer with
    // min/max (its codes in the description), because libcosim and ecos ignore FMI
    // Enumeration variables; the layer still accepts only the listed codes.
    let _ = writeln!(w, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(w, r#"    <Category name="{name}" description="{}"/>"#, esc(description));
    }
    let _ = writeln!(w, "  </LogCategories>");
    let d = info.default_experiment;
    let _ = writeln!(
        w,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        d.start_time, d.stop_time, d.step_size
    );
    let _ = writeln!(w, "  <ModelVariables>");
    for (i, v) in vars.iter().enumerate() {
        let initial = match v.causality {
            Causality::Output => r#" initial="calculated""#,
            _ => "",
        };
        let _ = writeln!(w, "    <!-- {} -->", i + 1);
        let _ = writeln!(
            w,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{initial}>"#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            causality(v.causality),
            variability(v.variability)
        );
        let element = match &v.var_type {
            VarType::Real { start, unit, min, max } => {
                let mut a = String::new();
                if let Some(s) = start {
                    let _ = write!(a, r#" start="{s}""#);
                }
                if let Some(u) = unit {
                    let _ = write!(a, r#" unit="{}""#, esc(u));
                }
                if let Some(m) = min {
                    let _ = write!(a, r#" min="{m}""#);
                }
                if let Some(m) = max {
                    let _ = write!(a, r#" max="{m}""#);
                }
                format!("<Real{a}/>")
            }
            VarType::Integer { start, min, max } => {
                let mut a = String::new();
                if let Some(s) = start {
                    let _ = write!(a, r#" start="{s}""#);
                }
                if let Some(m) = min {
                    let _ = write!(a, r#" min="{m}""#);
                }
                if let Some(m) = max {
                    let _ = write!(a, r#" max="{m}""#);
                }
                format!("<Integer{a}/>")
            }
            VarType::Boolean { start } => match start {
                Some(s) => format!(r#"<Boolean start="{s}"/>"#),
                None => "<Boolean/>".to_string(),
            },
            VarType::Enumeration { type_name, start } => {
                let items = table.enumeration(type_name);
                let lo = items.iter().map(|&(_, v, _)| v).min().unwrap_or(0);
                let hi = items.iter().map(|&(_, v, _)| v).max().unwrap_or(0);
                match start {
                    Some(s) => format!(r#"<Integer start="{s}" min="{lo}" max="{hi}"/>"#),
                    None => format!(r#"<Integer min="{lo}" max="{hi}"/>"#),
                }
            }
        };
        let _ = writeln!(w, "      {element}");
        let _ = writeln!(w, "    </ScalarVariable>");
    }
    let _ = writeln!(w, "  </ModelVariables>");
    let _ = writeln!(w, "  <ModelStructure>");
    let index_of = |vr: u32| {
        vars.iter()
            .position(|v| v.vr == vr)
            .expect("dependency on a declared variable")
            + 1
    };
    let outputs: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        let _ = writeln!(w, "    <Outputs>");
        for &i in &outputs {
            let deps: Vec<String> = vars[i].depends_on.iter().map(|&vr| index_of(vr).to_string()).collect();
            let _ = writeln!(
                w,
                r#"      <Unknown index="{}" dependencies="{}"/>"#,
                i + 1,
                deps.join(" ")
            );
        }
        let _ = writeln!(w, "    </Outputs>");
        let _ = writeln!(w, "    <InitialUnknowns>");
        for &i in &outputs {
            let _ = writeln!(w, r#"      <Unknown index="{}"/>"#, i + 1);
        }
        let _ = writeln!(w, "    </InitialUnknowns>");
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    x
}
