//! `modelDescription.xml` (FMI 2.0 Co-Simulation), written from [`ModelVariables`].

use std::fmt::Write as _;

use iwmsim_core::{Plan, ResolvedScenario, Window};

use super::units::{self, BASE_NAMES};
use super::variables::{Causality, ModelVariables};
use super::{LOG_CATEGORIES, MODEL_IDENTIFIER};
use crate::error::Result;

/// Escapes text for an XML attribute.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' | '\r' | '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// The model description of `resolved`'s FMU (its simulation's `plan`) with its variables and
/// GUID.
pub fn model_description(resolved: &ResolvedScenario, plan: &Plan, vars: &ModelVariables, guid: &str) -> Result<String> {
    let stop = match plan.window {
        Window::Braking | Window::Acceleration { .. } => plan.t_max,
        Window::Cruise { duration: Some(d), .. } => d.min(plan.t_max),
        Window::Cruise { .. } => plan.t_max,
    };
    let step = resolved.simulation.output_interval;
    let version = env!("CARGO_PKG_VERSION");
    let mut x = String::new();
    let w = &mut x;
    // Writing into a String cannot fail.
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" description="{}" version="{version}" generationTool="iwmsim {version}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        xml_escape(&format!("iwmsim {}: {}", super::model_kind(resolved), resolved.name)),
        xml_escape(&format!(
            "In-wheel-motor EV {} (longitudinal-vertical dynamics, switched reluctance motor with UEMF), after 'Study of Longitudinal-Vertical Dynamics for In-Wheel Motor-Driven Electric Vehicles'. {}",
            super::model_kind(resolved),
            resolved.description
        )),
    );
    let _ = writeln!(
        w,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#
    );
    let _ = writeln!(w, "  <UnitDefinitions>");
    for name in vars.units() {
        let base = units::parse(name)?;
        let mut attrs = String::new();
        for (b, e) in BASE_NAMES.iter().zip(base.exponents) {
            if e != 0 {
                let _ = write!(attrs, r#" {b}="{e}""#);
            }
        }
        if base.factor != 1.0 {
            let _ = write!(attrs, r#" factor="{:?}""#, base.factor);
        }
        let _ = writeln!(w, r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#, xml_escape(name));
    }
    let _ = writeln!(w, "  </UnitDefinitions>");
    let _ = writeln!(w, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(w, r#"    <Category name="{name}" description="{}"/>"#, xml_escape(description));
    }
    let _ = writeln!(w, "  </LogCategories>");
    let _ = writeln!(w, r#"  <DefaultExperiment startTime="0.0" stopTime="{stop:?}" stepSize="{step:?}"/>"#);
    let _ = writeln!(w, "  <ModelVariables>");
    for v in vars.list() {
        let (causality, initial) = match v.causality {
            Causality::Parameter => ("parameter", Some("exact")),
            Causality::Input => ("input", None),
            Causality::Output => ("output", Some("calculated")),
        };
        let _ = write!(
            w,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{}""#,
            xml_escape(&v.name),
            v.value_reference,
            xml_escape(&v.description),
            v.variability.as_str(),
        );
        if let Some(initial) = initial {
            let _ = write!(w, r#" initial="{initial}""#);
        }
        let _ = write!(w, "><{}", v.base.as_str());
        if let Some(start) = &v.start {
            let _ = write!(w, r#" start="{}""#, xml_escape(&start.to_xml()));
        }
        if let Some(unit) = v.unit {
            let _ = write!(w, r#" unit="{}""#, xml_escape(unit));
        }
        if let Some(min) = v.min {
            let _ = write!(w, r#" min="{}""#, bound(v.base, min));
        }
        if let Some(max) = v.max {
            let _ = write!(w, r#" max="{}""#, bound(v.base, max));
        }
        let _ = writeln!(w, "/></ScalarVariable>");
    }
    let _ = writeln!(w, "  </ModelVariables>");
    let _ = writeln!(w, "  <ModelStructure>");
    let outputs: Vec<usize> =
        vars.list().iter().enumerate().filter(|(_, v)| v.causality == Causality::Output).map(|(i, _)| i + 1).collect();
    for section in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(w, "    <{section}>");
        for index in &outputs {
            let _ = writeln!(w, r#"      <Unknown index="{index}"/>"#);
        }
        let _ = writeln!(w, "    </{section}>");
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    Ok(x)
}

/// A `min`/`max` attribute: an integer as an integer.
fn bound(base: super::variables::BaseType, x: f64) -> String {
    match base {
        super::variables::BaseType::Integer => format!("{}", x as i64),
        _ => format!("{x:?}"),
    }
}
