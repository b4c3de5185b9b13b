//! `paramass loads DECK.toml`: every opening-load method side by side.

use std::path::PathBuf;

use paramass::opening::{opening_loads, LoadMethodKind, LoadsReport};

use crate::output::{bad_input, ensure_finite, print_json, print_out, sig, warn, Table};
use crate::render;

#[derive(clap::Args)]
pub struct Args {
    /// The TOML input deck
    pub deck: PathBuf,
    /// Print one JSON document on stdout instead of tables
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let case = paramass::deck::load(&a.deck).map_err(bad_input)?;
    let report = report(&case)?;
    if a.json {
        return print_json(&json(&report)?);
    }
    print_out(&render_report(&report))?;
    for w in &report.warnings {
        warn(&render::warning(w));
    }
    Ok(())
}

/// The document `paramass loads DECK --json` prints, for a validated case (the Python
/// binding's `paramass.loads`).
pub fn loads_json(case: &paramass::deck::Case) -> anyhow::Result<serde_json::Value> {
    json(&report(case)?)
}

fn report(case: &paramass::deck::Case) -> anyhow::Result<LoadsReport> {
    let report = opening_loads(case).map_err(|e| match e {
        paramass::opening::OpeningError::Simulation { .. } => anyhow::anyhow!(e),
        _ => bad_input(e),
    })?;
    ensure_finite(&report)?;
    Ok(report)
}

fn json(report: &LoadsReport) -> anyhow::Result<serde_json::Value> {
    let mut v = serde_json::to_value(report)?;
    v["regime_statement"] = render::regime(&report.regime).into();
    v["comparison"] = report.comparison.as_ref().map(render::comparison).into();
    Ok(render::json_with_sentences(
        v,
        &report.warnings,
        &report.assumptions,
    ))
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map(|v| sig(v * scale, digits))
        .unwrap_or_else(|| "-".into())
}

/// The human-readable report.
pub fn render_report(r: &LoadsReport) -> String {
    let mut out = format!("{}\n{}\n\n", r.title, "=".repeat(r.title.chars().count()));
    let reg = &r.regime;
    out.push_str(&format!(
        "q_s = {} Pa, CdS0 = {} m^2, t_f = {} s, R_m = {}, A = {}, X1 = {}, G = {}\nregime: {}\n\nAll times from line stretch.\n\n",
        sig(r.dynamic_pressure_pa, 5),
        sig(r.drag_area_m2, 4),
        opt(r.fill_time_s, 1.0, 4),
        sig(reg.mass_ratio, 3),
        opt(reg.ballistic_parameter, 1.0, 4),
        opt(reg.pflanz_x1, 1.0, 4),
        opt(reg.gravity_parameter, 1.0, 3),
        render::regime(reg)
    ));
    let two_body = r.simulations.iter().any(|s| s.two_body);
    let mut t = Table::new(["method", "peak load kN", "time of peak ms", "formula"]);
    for m in &r.methods {
        let peak = match (m.peak_load_n, m.missing.first()) {
            (Some(f), _) => format!("{}{}", sig(f / 1e3, 4), if m.flagged { " (!)" } else { "" }),
            (None, Some(field)) => format!("needs {field}"),
            (None, None) => "no peak (!)".into(),
        };
        t.row([
            render::load_method_name(m.kind),
            peak,
            if m.peak_load_n.is_some() {
                opt(m.time_of_peak_s, 1e3, 4)
            } else {
                "-".into()
            },
            render::load_formula(m.kind, two_body).to_string(),
        ]);
    }
    out.push_str(&t.render());
    if r.methods
        .iter()
        .any(|m| m.flagged || (m.peak_load_n.is_none() && m.missing.is_empty()))
    {
        out.push_str("(!) see the warnings\n");
    }
    out.push_str("\nAssumptions of each method\n");
    for m in &r.methods {
        if matches!(m.kind, LoadMethodKind::Simulation(_)) {
            continue;
        }
        out.push_str(&format!(
            "  - {}: {}\n",
            render::load_method_name(m.kind),
            render::load_assumptions(m.kind)
        ));
    }
    out.push_str(&format!(
        "  - simulations: {}\n",
        if two_body {
            "two bodies on an elastic riser, DOPRI5 with located events; peaks located where dF/dt = 0 on the dense output"
        } else {
            "single point mass, DOPRI5 with located events; peaks located where dF/dt = 0 on the dense output"
        }
    ));
    if let Some(p) = &r.paper_eq2 {
        let vs = match (p.paper_value_n, p.relative_difference) {
            (Some(v), Some(d)) => {
                format!(" (paper: {} kN, {:+.2} %)", sig(v / 1000.0, 4), 100.0 * d)
            }
            _ => String::new(),
        };
        out.push_str(&format!(
            "\nPaper's eq. 2 as the paper uses it: {} kN{vs}\n",
            sig(p.terms.total_n / 1000.0, 4),
        ));
        out.push_str(&format!(
            "  = q CdS {} N + inertia {} N + V dM_A/dt {} N (dM_A/dt = {} kg/s) + W_V sin(theta) {} N\n",
            sig(p.terms.drag_n, 5),
            sig(p.terms.inertia_n, 3),
            sig(p.terms.added_mass_rate_n, 4),
            sig(p.terms.added_mass_rate_kg_s, 4),
            sig(p.terms.weight_n, 4)
        ));
        out.push_str(&format!(
            "  M_A = {} kg axial (filling-radius method), t_f = {} s, V = {} m/s\n",
            sig(p.added_mass_kg, 4),
            sig(p.fill_time_s, 5),
            sig(p.speed_m_s, 5)
        ));
    }
    if let Some(c) = &r.comparison {
        out.push_str(&format!("\n{}\n", render::comparison(c)));
    }
    out.push_str("\nAssumptions\n");
    for s in &r.assumptions {
        out.push_str(&format!("  - {}\n", render::assumption(s)));
    }
    out
}
