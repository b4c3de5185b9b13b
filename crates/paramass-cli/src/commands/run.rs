//! `paramass run DECK.toml`: every engineering method on a deck.

use std::path::PathBuf;

use paramass::engineering::{analyse, EngineeringReport};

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
    let report = analyse(&case).map_err(|e| bad_input(format!("{}: {e}", a.deck.display())))?;
    emit_with_opening(&case, &report, a.json)
}

/// The document `paramass run DECK --json` prints, for a validated case (the Python binding's
/// `paramass.run`).
pub fn run_json(case: &paramass::deck::Case) -> anyhow::Result<serde_json::Value> {
    let report = analyse(case).map_err(|e| bad_input(format!("{}: {e}", case.source)))?;
    Ok(with_opening(case, &report)?.json)
}

type Opening = Result<paramass::opening::LoadsReport, paramass::opening::OpeningError>;

/// A report with its opening-load summary: the JSON document and what the tables need.
struct WithOpening {
    json: serde_json::Value,
    opening: Opening,
    warnings: Vec<paramass::report::Warning>,
}

/// The opening-load summary and the warnings of both, checked finite, and the JSON document.
fn with_opening(case: &paramass::deck::Case, r: &EngineeringReport) -> anyhow::Result<WithOpening> {
    let opening = paramass::opening::opening_loads(case);
    let mut warnings = r.warnings.clone();
    if let Ok(o) = &opening {
        for w in &o.warnings {
            if !warnings.contains(w) {
                warnings.push(w.clone());
            }
        }
    }
    ensure_finite(r)?;
    if let Ok(o) = &opening {
        ensure_finite(o)?;
    }
    let mut v = serde_json::to_value(r)?;
    v["opening_loads"] = match &opening {
        Ok(o) => serde_json::json!({
            "paper_eq2": o.paper_eq2,
            "simulations": o.simulations,
            "comparison": o.comparison.as_ref().map(render::comparison),
            "regime": render::regime(&o.regime),
        }),
        Err(e) => serde_json::json!({ "unavailable": e.to_string() }),
    };
    let json = render::json_with_sentences(v, &warnings, &r.assumptions);
    Ok(WithOpening {
        json,
        opening,
        warnings,
    })
}

/// Prints a report as tables (warnings on stderr) or as JSON, with the opening-load summary
/// (the paper's eq. 2 and the simulated peak riser load; `paramass loads` has every method).
pub fn emit_with_opening(
    case: &paramass::deck::Case,
    r: &EngineeringReport,
    json: bool,
) -> anyhow::Result<()> {
    let WithOpening {
        json: v,
        opening,
        warnings,
    } = with_opening(case, r)?;
    if json {
        return print_json(&v);
    }
    let mut text = render(r, opening.as_ref().ok().map(|o| &o.regime));
    text.push_str(&opening_text(&opening));
    print_out(&text)?;
    for w in &warnings {
        warn(&render::warning(w));
    }
    Ok(())
}

fn opening_text(o: &Opening) -> String {
    let mut out = String::from(
        "\nPeak opening load, the paper's eq. 2 and simulation (paramass loads: every method)\n",
    );
    let o = match o {
        Ok(o) => o,
        Err(e) => {
            out.push_str(&format!("  not available: {e}\n"));
            return out;
        }
    };
    if let Some(p) = &o.paper_eq2 {
        let vs = match (p.paper_value_n, p.relative_difference) {
            (Some(v), Some(d)) => {
                format!(" (paper: {} kN, {:+.2} %)", sig(v / 1000.0, 4), 100.0 * d)
            }
            _ => String::new(),
        };
        out.push_str(&format!(
            "  eq. 2 as the paper uses it = {} kN{vs}\n",
            sig(p.terms.total_n / 1000.0, 4),
        ));
        out.push_str(&format!(
            "    = q CdS {} N + V dM_A/dt {} N + W_V sin(theta) {} N\n",
            sig(p.terms.drag_n, 5),
            sig(p.terms.added_mass_rate_n, 4),
            sig(p.terms.weight_n, 4)
        ));
        out.push_str(&format!(
            "    - {}\n",
            render::load_assumptions(paramass::opening::LoadMethodKind::PaperEq2)
        ));
    }
    for s in &o.simulations {
        let model = if s.two_body {
            "two-body"
        } else {
            "single-body"
        };
        match s.peak_riser_load_n() {
            Some(f) => {
                out.push_str(&format!(
                "  simulated peak riser load ({model}, {}) = {} kN at {} ms after line stretch\n",
                s.method,
                sig(f / 1000.0, 4),
                sig(s.peak_riser_load.map(|p| p.time_s).unwrap_or(0.0) * 1000.0, 4)
            ))
            }
            None => out.push_str(&format!(
                "  simulated peak riser load ({model}, {}): no peak before the run ended ({})\n",
                s.method,
                render::end_reason(s.end_reason)
            )),
        }
    }
    if let Some(c) = &o.comparison {
        out.push_str(&format!("  {}\n", render::comparison(c)));
    }
    out
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map(|v| sig(v, digits)).unwrap_or_else(|| "-".into())
}

/// The human-readable report.
pub fn render(r: &EngineeringReport, regime: Option<&paramass::opening::RegimeReport>) -> String {
    let d = &r.derived;
    let a = &r.atmosphere;
    let mut out = format!("{}\n{}\n\n", r.title, "=".repeat(r.title.chars().count()));
    let mut t = Table::new(["case", "value", "unit"]);
    t.row([
        "canopy type".to_string(),
        r.canopy_type.clone(),
        String::new(),
    ]);
    t.row(["altitude".to_string(), sig(r.altitude_m, 6), "m".into()]);
    t.row([
        "speed at deployment".to_string(),
        sig(r.speed_m_s, 6),
        "m/s".into(),
    ]);
    t.row([
        "path angle below horizontal".to_string(),
        sig(r.path_angle_deg, 4),
        "deg".into(),
    ]);
    t.row([
        "payload mass".to_string(),
        sig(r.payload_mass_kg, 6),
        "kg".into(),
    ]);
    t.row([
        "canopy mass".to_string(),
        sig(r.canopy_mass_kg, 6),
        "kg".into(),
    ]);
    t.row([
        format!("air density ({})", r.atmosphere_name),
        sig(a.density_kg_m3, 5),
        "kg/m^3".into(),
    ]);
    t.row([
        "speed of sound".to_string(),
        opt(a.speed_of_sound_m_s, 5),
        "m/s".into(),
    ]);
    t.row([
        "Mach number".to_string(),
        opt(d.mach_number, 3),
        String::new(),
    ]);
    t.row([
        "nominal diameter D0".to_string(),
        sig(d.nominal_diameter_m, 5),
        "m".into(),
    ]);
    t.row([
        "drag area CdS0".to_string(),
        sig(d.drag_area_m2, 5),
        "m^2".into(),
    ]);
    t.row([
        "dynamic pressure q".to_string(),
        sig(d.dynamic_pressure_pa, 5),
        "Pa".into(),
    ]);
    t.row([
        "steady descent speed V_s".to_string(),
        sig(d.steady_descent_speed_m_s, 4),
        "m/s".into(),
    ]);
    t.row([
        "N_h = (V_i/V_s)^2 (eq. 13)".to_string(),
        sig(d.n_h, 4),
        String::new(),
    ]);
    t.row([
        "full-open filling radius R_cp".to_string(),
        sig(d.full_open_radius_m, 5),
        "m".into(),
    ]);
    t.row([
        "fill time t_f".to_string(),
        opt(d.fill_time_s, 4),
        "s".into(),
    ]);
    t.row([
        "mass ratio R_m".to_string(),
        sig(d.mass_ratio, 3),
        String::new(),
    ]);
    t.row([
        "ballistic parameter A".to_string(),
        opt(d.ballistic_parameter, 4),
        String::new(),
    ]);
    t.row(["Pflanz X1".to_string(), opt(d.pflanz_x1, 4), String::new()]);
    out.push_str(&t.render());
    if let Some(reg) = regime {
        out.push_str(&format!("\nregime: {}\n\n", render::regime(reg)));
    } else {
        out.push('\n');
    }

    out.push_str("Added mass at full inflation\n");
    let mut t = Table::new([
        "method",
        "eqs.",
        "axial kg",
        "% canopy",
        "radial kg",
        "% canopy",
        "lambda55 kg m^2",
    ]);
    for m in &r.methods {
        t.row([
            m.method.to_string(),
            m.method.equations().unwrap_or("").to_string(),
            opt(m.axial_kg, 4),
            opt(m.axial_percent_of_canopy_mass, 3),
            opt(m.radial_kg, 4),
            opt(m.radial_percent_of_canopy_mass, 3),
            opt(m.moment_of_inertia_kg_m2, 4),
        ]);
    }
    out.push_str(&t.render());
    for m in &r.methods {
        out.push_str(&format!("  {}: {}\n", m.method, render::method_note(m)));
        for c in &m.coefficients {
            out.push_str(&format!(
                "    {} = {} ({})\n",
                c.name,
                sig(c.value, 5),
                render::coefficient_source(&c.source)
            ));
        }
    }
    out.push_str("\nPeak opening load, infinite mass\n");
    out.push_str(&format!(
        "  {}\n",
        render::infinite_mass_load(r, "x", "m^2", "  ")
    ));
    out.push_str("\nAssumptions\n");
    for s in &r.assumptions {
        out.push_str(&format!("  - {}\n", render::assumption(s)));
    }
    out
}
