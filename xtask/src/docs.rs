//! The documentation generator: one self-contained HTML page
//! (`documentation/index.html` in the FMU) made from the model description
//! and the fixed text of the model's equations.
//!
//! Every piece of text, whether from the XML or written here, goes through
//! [`escape`]; the page has no scripts and loads nothing from outside.

use crate::error::{Context as _, Result};
use crate::model::{ModelDescription, ScalarVariable};
use std::fmt::{self, Write as _};
use std::path::Path;

/// Escapes `text` for HTML element content and double-quoted attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The paragraph that introduces the model.
const INTRODUCTION: &str = "This FMU is a six-degree-of-freedom model of the AMC ROV-IV, a \
low-cost remotely operated vehicle described by Nguyen, \
Malalagama and Ranmuthugala (\u{201c}Design, modelling and simulation of a remotely operated \
vehicle \u{2013} Part 1\u{201d}, Journal of Computer Science and Cybernetics 29(4), 2013). The \
paper's kinematics are completed with Fossen's marine-craft equations of motion (Handbook of \
Marine Craft Hydrodynamics and Motion Control, 2011): rigid-body and added-mass inertia with \
their Coriolis\u{2013}centripetal terms, linear plus quadratic damping and hydrostatic \
restoring forces, all relative to an irrotational ocean current, driven by three \
voltage-controlled thrusters (two horizontal propulsion thrusters and one vertical thruster) \
with a first-order thrust lag. It is an FMI 2.0 Co-Simulation FMU: the inputs are the three \
thruster voltages and the current; the outputs are the position, attitude, velocities and \
delivered thrusts.";

/// One subsection of the equations: a heading, an optional lead-in sentence
/// and the lines of the equations as plain text.
struct EquationBlock {
    heading: &'static str,
    lead: &'static str,
    lines: &'static [&'static str],
}

/// The equations of the model, as plain (Unicode) text.
const EQUATIONS: &[EquationBlock] = &[
    EquationBlock {
        heading: "Frames and states",
        lead: "NED earth-fixed frame; body frame with origin CO (x forward, y starboard, \
               z down). Positions of G, B and the thrusters are relative to CO; the \
               inertia I_x \u{2026} I_yz is about G.",
        lines: &[
            "\u{3b7} = [x, y, z, \u{3c6}, \u{3b8}, \u{3c8}]\u{1d40}    (NED position, Zyx Euler angles)",
            "\u{3bd} = [u, v, w, p, q, r]\u{1d40}    (body-frame velocity over ground)",
        ],
    },
    EquationBlock {
        heading: "Kinematics",
        lead: "The attitude is integrated as a unit quaternion q = [q\u{2080}, \u{3b5}] (no \
               gimbal lock); \u{3c6}, \u{3b8}, \u{3c8} are computed from it.",
        lines: &[
            "\u{3b7}\u{307} = J(\u{3b7}) \u{3bd},    J(\u{3b7}) = diag(R(\u{398}), T(\u{398})),    R = R_z(\u{3c8}) R_y(\u{3b8}) R_x(\u{3c6})",
            "q\u{307} = \u{bd} [ \u{2212}\u{3b5}\u{1d40} ; q\u{2080} I\u{2083} + S(\u{3b5}) ] \u{3c9},    \u{3c9} = [p, q, r]\u{1d40}",
        ],
    },
    EquationBlock {
        heading: "Kinetics relative to the ocean current",
        lead: "v_c = [current_n, current_e, current_d]\u{1d40} is the current in NED; the \
               velocity state is \u{3bd} (over ground), so \u{3bd} stays continuous when the \
               current input changes.",
        lines: &[
            "\u{3bd}_r = \u{3bd} \u{2212} [ R\u{1d40} v_c ; 0 ]",
            "M \u{3bd}\u{307}_r + C_RB(\u{3bd}_r) \u{3bd}_r + C_A(\u{3bd}_r) \u{3bd}_r + D(\u{3bd}_r) \u{3bd}_r + g(\u{3b7}) = \u{3c4}",
            "\u{3bd}\u{307} = \u{3bd}\u{307}_r + [ \u{2212}S(\u{3c9}) R\u{1d40} v_c ; 0 ]",
            "",
            "M = M_RB + M_A,    M_RB = [ m I\u{2083}, \u{2212}m S(r_g) ; m S(r_g), I_o ],    I_o = I_g \u{2212} m S(r_g)\u{b2}",
            "M_A = \u{2212}diag(X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot)",
            "C_RB(\u{3bd}) = [ m S(\u{3bd}\u{2082}), \u{2212}m S(\u{3bd}\u{2082}) S(r_g) ; m S(r_g) S(\u{3bd}\u{2082}), \u{2212}S(I_o \u{3bd}\u{2082}) ]",
            "C_A(\u{3bd}) = [ 0, \u{2212}S(A\u{2081}\u{2081}\u{3bd}\u{2081} + A\u{2081}\u{2082}\u{3bd}\u{2082}) ; \u{2212}S(A\u{2081}\u{2081}\u{3bd}\u{2081} + A\u{2081}\u{2082}\u{3bd}\u{2082}), \u{2212}S(A\u{2082}\u{2081}\u{3bd}\u{2081} + A\u{2082}\u{2082}\u{3bd}\u{2082}) ],    M_A = [ A\u{2081}\u{2081}, A\u{2081}\u{2082} ; A\u{2082}\u{2081}, A\u{2082}\u{2082} ]",
            "D(\u{3bd}_r) = \u{2212}diag(X_u, Y_v, Z_w, K_p, M_q, N_r) \u{2212} diag(X_uu|u_r|, Y_vv|v_r|, Z_ww|w_r|, K_pp|p|, M_qq|q|, N_rr|r|)",
            "g(\u{3b7}) = [ (W\u{2212}B) s\u{3b8},  \u{2212}(W\u{2212}B) c\u{3b8} s\u{3c6},  \u{2212}(W\u{2212}B) c\u{3b8} c\u{3c6},",
            "          \u{2212}(y_g W \u{2212} y_b B) c\u{3b8} c\u{3c6} + (z_g W \u{2212} z_b B) c\u{3b8} s\u{3c6},",
            "          (z_g W \u{2212} z_b B) s\u{3b8} + (x_g W \u{2212} x_b B) c\u{3b8} c\u{3c6},",
            "          \u{2212}(x_g W \u{2212} x_b B) c\u{3b8} s\u{3c6} \u{2212} (y_g W \u{2212} y_b B) s\u{3b8} ]\u{1d40}",
            "W = m g,    B = \u{3c1} g \u{2207}  (\u{2207} = volume),    S(a) b = a \u{d7} b",
        ],
    },
    EquationBlock {
        heading: "Thrusters",
        lead: "Thruster i = 1, 2, 3 sits at r_i = [t{i}_x, t{i}_y, t{i}_z] and pushes along the \
               unit vector d_i = [t{i}_dx, t{i}_dy, t{i}_dz] (body frame); u_i is its voltage \
               command.",
        lines: &[
            "\u{16b}_i = clamp(u_i, \u{2212}u_max,i, +u_max,i)",
            "T_ss,i = k_fwd,i \u{16b}_i  if \u{16b}_i \u{2265} 0,    T_ss,i = k_rev,i \u{16b}_i  if \u{16b}_i < 0",
            "T\u{307}_i = (T_ss,i \u{2212} T_i) / tau_i   when tau_i > 0  (otherwise T_i = T_ss,i)",
            "\u{3c4} = \u{3a3}_i [ T_i d_i ; T_i (r_i \u{d7} d_i) ]",
        ],
    },
];

/// The note on the numerical method.
const INTEGRATION_NOTE: &str = "Each communication step fmi2DoStep(t, \u{394}t) is split into \
n = ceil(\u{394}t / h_max) equal substeps of length h = \u{394}t / n, each integrated with the \
classical fourth-order Runge\u{2013}Kutta method (RK4). The inputs are sampled at the \
communication point and held constant over the whole step (zero-order hold); the FMU does not \
interpolate inputs.";

/// One table of variables: its HTML id, heading and the causalities it shows.
struct Group {
    id: &'static str,
    heading: &'static str,
    wanted: fn(&str) -> bool,
}

/// The variable tables, in page order; "other" is left out when empty.
const GROUPS: [Group; 4] = [
    Group {
        id: "inputs",
        heading: "Inputs",
        wanted: |c| c == "input",
    },
    Group {
        id: "outputs",
        heading: "Outputs",
        wanted: |c| c == "output",
    },
    Group {
        id: "parameters",
        heading: "Parameters",
        wanted: |c| c == "parameter",
    },
    Group {
        id: "other",
        heading: "Other variables",
        wanted: |c| !matches!(c, "input" | "output" | "parameter"),
    },
];

/// The inline style sheet of the page.
const STYLE: &str = "body{font-family:sans-serif;max-width:75em;margin:2em auto;padding:0 1em;\
line-height:1.45;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.92em}\
th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left;vertical-align:top}\
th{background:#eee}td.num{text-align:right;font-family:monospace}\
code,pre{font-family:monospace}pre{background:#f6f6f6;padding:0.75em;overflow-x:auto}";

/// Renders the documentation page of `md`.
pub fn render_html(md: &ModelDescription) -> Result<String> {
    let mut out = String::new();
    write_page(&mut out, md).context(|| "cannot format the documentation page")?;
    Ok(out)
}

/// Reads the model description at `model_description` and writes the page to `out`.
pub fn write_docs(model_description: &Path, out: &Path) -> Result<usize> {
    let md = ModelDescription::read(model_description)?;
    let html = render_html(&md)?;
    crate::write_file(out, html.as_bytes())?;
    Ok(html.len())
}

fn write_page(out: &mut String, md: &ModelDescription) -> fmt::Result {
    let title = format!("{} \u{2014} FMI 2.0 Co-Simulation FMU", md.model_name);
    writeln!(out, "<!DOCTYPE html>")?;
    writeln!(out, "<html lang=\"en\">")?;
    writeln!(out, "<head>")?;
    writeln!(out, "<meta charset=\"utf-8\">")?;
    writeln!(out, "<title>{}</title>", escape(&title))?;
    writeln!(out, "<style>{STYLE}</style>")?;
    writeln!(out, "</head>")?;
    writeln!(out, "<body>")?;
    writeln!(out, "<h1>{}</h1>", escape(&title))?;
    writeln!(out, "<p>{}</p>", escape(INTRODUCTION))?;

    write_facts(out, md)?;

    let vars = &md.model_variables.variables;
    for group in GROUPS {
        let selected: Vec<&ScalarVariable> = vars
            .iter()
            .filter(|v| (group.wanted)(v.causality()))
            .collect();
        if selected.is_empty() && group.id == "other" {
            continue;
        }
        write_variable_table(out, group.id, group.heading, &selected)?;
    }

    writeln!(out, "<h2 id=\"equations\">Equations</h2>")?;
    for block in EQUATIONS {
        writeln!(out, "<h3>{}</h3>", escape(block.heading))?;
        writeln!(out, "<p>{}</p>", escape(&squash_spaces(block.lead)))?;
        writeln!(out, "<pre>{}</pre>", escape(&block.lines.join("\n")))?;
    }
    writeln!(out, "<h2 id=\"integration\">Numerical integration</h2>")?;
    writeln!(out, "<p>{}</p>", escape(INTEGRATION_NOTE))?;
    writeln!(out, "</body>")?;
    writeln!(out, "</html>")
}

/// The table of general facts about the FMU.
fn write_facts(out: &mut String, md: &ModelDescription) -> fmt::Result {
    let mut facts: Vec<(&str, String)> = vec![
        ("Model name", md.model_name.clone()),
        ("FMI version", md.fmi_version.clone()),
        (
            "Model identifier",
            md.model_identifier().unwrap_or_default().to_string(),
        ),
        ("GUID", md.guid.clone()),
    ];
    let optional = [
        ("Description", &md.description),
        ("Version", &md.version),
        ("Author", &md.author),
        ("License", &md.license),
        ("Generation tool", &md.generation_tool),
    ];
    facts.extend(
        optional
            .into_iter()
            .filter_map(|(k, v)| v.as_ref().map(|v| (k, v.clone()))),
    );
    if let Some(de) = &md.default_experiment {
        let parts = [
            ("start", &de.start_time, " s"),
            ("stop", &de.stop_time, " s"),
            ("step", &de.step_size, " s"),
            ("tolerance", &de.tolerance, ""),
        ];
        let text: Vec<String> = parts
            .into_iter()
            .filter_map(|(k, v, unit)| v.as_ref().map(|v| format!("{k} {v}{unit}")))
            .collect();
        if !text.is_empty() {
            facts.push(("Default experiment", text.join(", ")));
        }
    }
    writeln!(out, "<h2 id=\"facts\">Model</h2>")?;
    writeln!(out, "<table>")?;
    for (key, value) in facts {
        writeln!(
            out,
            "<tr><th scope=\"row\">{}</th><td>{}</td></tr>",
            escape(key),
            escape(&value)
        )?;
    }
    writeln!(out, "</table>")
}

fn write_variable_table(
    out: &mut String,
    id: &str,
    heading: &str,
    vars: &[&ScalarVariable],
) -> fmt::Result {
    writeln!(
        out,
        "<h2 id=\"{}\">{} ({})</h2>",
        escape(id),
        escape(heading),
        vars.len()
    )?;
    if vars.is_empty() {
        return writeln!(out, "<p>None.</p>");
    }
    writeln!(out, "<table>")?;
    writeln!(
        out,
        "<thead><tr><th>Name</th><th>Value reference</th><th>Causality</th>\
         <th>Variability</th><th>Unit</th><th>Start</th><th>Description</th></tr></thead>"
    )?;
    writeln!(out, "<tbody>")?;
    for v in vars {
        let element = v.type_element();
        let unit = element.map_or_else(String::new, |(_, e)| {
            match (e.unit.as_deref(), e.display_unit.as_deref()) {
                (Some(u), Some(d)) if d != u => format!("{u} (display: {d})"),
                (Some(u), _) => u.to_owned(),
                (None, _) => e.declared_type.clone().unwrap_or_default(),
            }
        });
        let start = element
            .and_then(|(_, e)| e.start.clone())
            .unwrap_or_default();
        writeln!(
            out,
            "<tr><td><code>{}</code></td><td class=\"num\">{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            escape(&v.name),
            escape(&v.value_reference.to_string()),
            escape(v.causality()),
            escape(v.variability()),
            escape(&unit),
            escape(&start),
            escape(v.description.as_deref().unwrap_or("")),
        )?;
    }
    writeln!(out, "</tbody>")?;
    writeln!(out, "</table>")
}

/// Collapses the runs of spaces left by line continuations in the constants.
fn squash_spaces(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M &amp; &lt;x&gt;" guid="{g}"
    description="d &quot;q&quot;">
  <CoSimulation modelIdentifier="mi"/>
  <DefaultExperiment startTime="0.0" stopTime="3.0"/>
  <ModelVariables>
    <ScalarVariable name="a&lt;b" valueReference="7" causality="input" variability="continuous"
        description="x &lt; y &amp; z">
      <Real unit="m" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="out" valueReference="1" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="201" causality="parameter" variability="fixed">
      <Real start="-2.5"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;

    #[test]
    fn escape_handles_all_special_characters() {
        assert_eq!(
            escape(r#"<a href="x">'&'</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;"
        );
        assert_eq!(escape("η̇ = J(η)ν"), "η̇ = J(η)ν");
    }

    #[test]
    fn page_has_tables_escaped_text_and_equations() {
        let md = ModelDescription::parse(SAMPLE).unwrap();
        let html = render_html(&md).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.contains("<title>M &amp; &lt;x&gt; \u{2014} FMI 2.0"));
        assert!(html.contains("<code>a&lt;b</code>"));
        assert!(html.contains("x &lt; y &amp; z"));
        assert!(html.contains("rad (display: deg)"));
        assert!(html.contains("<h2 id=\"inputs\">Inputs (1)</h2>"));
        assert!(html.contains("<h2 id=\"outputs\">Outputs (1)</h2>"));
        assert!(html.contains("<h2 id=\"parameters\">Parameters (1)</h2>"));
        assert!(!html.contains("id=\"other\""));
        assert!(html.contains("start 0.0 s, stop 3.0 s"));
        assert!(html.contains("ceil(\u{394}t / h_max)"));
        assert!(html.contains("Nguyen, Malalagama and Ranmuthugala"));
        assert!(html.contains("T_ss,i = k_fwd,i"));
        // The "<" of the thruster law is escaped inside <pre>.
        assert!(html.contains("\u{16b}_i &lt; 0"));
        assert!(!html.contains("<script"));
        assert!(!html.contains("http"));
    }

    #[test]
    fn real_model_description_renders() {
        let path = crate::repo_root().join("modelDescription/modelDescription.xml");
        let md = ModelDescription::read(&path).unwrap();
        let html = render_html(&md).unwrap();
        for name in ["<code>u1</code>", "<code>psi</code>", "<code>h_max</code>"] {
            assert!(html.contains(name), "{name} missing");
        }
        // Deterministic: the same input gives the same page.
        assert_eq!(html, render_html(&md).unwrap());
    }
}
