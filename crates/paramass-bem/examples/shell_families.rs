//! Accuracy of the open-sheet solvers on the mesh families of `paramass_bem::mesh::families`
//! against closed forms (disk, elliptic disks) and the axisymmetric path (spherical caps).
//!
//! `cargo run -p paramass-bem --release --example shell_families -- [target panels] [sheets]
//! [families] [methods]` (comma lists; defaults: 3000, all, all, galerkin).
use glam::DVec3;
use paramass_bem::galerkin::{self, solve_galerkin, Basis, GalerkinOptions};
use paramass_bem::mesh::families::{exact_diagonal, min_angle_deg, sheet_mesh, sheets, Family};
use paramass_bem::open_shell::{solve_open, EdgeTreatment};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let target: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let sheet_sel = args.get(2).cloned().unwrap_or_else(|| "all".into());
    let fam_sel = args.get(3).cloned().unwrap_or_else(|| "all".into());
    let methods = args.get(4).cloned().unwrap_or_else(|| "galerkin".into());
    println!("| sheet | family | panels | min angle | method | l11 | l22 | l33 | l44 | l55 | l66 | worst | time s |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, sheet) in sheets() {
        if sheet_sel != "all" && !sheet_sel.split(',').any(|s| s == name) {
            continue;
        }
        let exact = exact_diagonal(sheet);
        for f in Family::ALL {
            if fam_sel != "all" && !fam_sel.split(',').any(|s| s == f.name()) {
                continue;
            }
            let mesh = sheet_mesh(sheet, f, target, 11).unwrap();
            for m in methods.split(',') {
                let t = std::time::Instant::now();
                let mut extra = String::new();
                let am = match m {
                    "galerkin" | "linear" | "nocorr" | "noface" => {
                        let basis = if m == "linear" {
                            Basis::Linear
                        } else {
                            Basis::EdgeWeighted
                        };
                        let rim_correction = m == "galerkin" || m == "noface";
                        let faceting_correction = m == "galerkin";
                        let s = solve_galerkin(
                            &mesh,
                            1.0,
                            DVec3::ZERO,
                            &GalerkinOptions {
                                basis,
                                rim_correction,
                                faceting_correction,
                                ..Default::default()
                            },
                            None,
                        )
                        .unwrap();
                        if std::env::var("TIMES").is_ok() {
                            extra = format!(
                                " TIMES assembly {:.2} solve {:.2} faceting {:.2} tris {} unknowns {} creases {}",
                                s.assembly_time_s, s.solve_time_s, s.faceting_time_s, s.triangles, s.unknowns, s.measures.crease_edges
                            );
                        }
                        if std::env::var("EST").is_ok() {
                            let d = |i: usize| s.added_mass.m[i][i];
                            let rim: Vec<String> = (0..6)
                                .map(|i| {
                                    format!("{:.3e}", s.rim.matrix[i][i] / d(i).abs().max(1e-300))
                                })
                                .collect();
                            let err: Vec<String> = (0..6)
                                .map(|i| {
                                    if exact[i].abs() > 1e-9 {
                                        format!("{:.3e}", d(i) / exact[i] - 1.0)
                                    } else {
                                        "nan".into()
                                    }
                                })
                                .collect();
                            let fac: Vec<String> = (0..6)
                                .map(|i| {
                                    format!("{:.3e}", s.faceting[i][i] / d(i).abs().max(1e-300))
                                })
                                .collect();
                            let chk: Vec<String> = (0..6)
                                .map(|i| {
                                    format!(
                                        "{:.1e}",
                                        s.faceting_flat_energy[i]
                                            / (d(i) - s.rim.matrix[i][i]).abs().max(1e-300)
                                            - 1.0
                                    )
                                })
                                .collect();
                            let strip: Vec<String> = (0..6)
                                .map(|i| format!("{:.3e}", s.rim.strip[i] / d(i).abs().max(1e-300)))
                                .collect();
                            let est: Vec<String> = galerkin::error_estimate(
                                &s.added_mass.m,
                                &s.rim.matrix,
                                &s.faceting,
                            )
                            .iter()
                            .map(|e| format!("{e:.3e}"))
                            .collect();
                            extra = format!(
                                " ESTV {} STRIP {} FAC {} CHK {} EST {} {} {:.3e} {:.3e} {:.3} {} {}",
                                est.join(","),
                                strip.join(","),
                                fac.join(","),
                                chk.join(","),
                                name,
                                f.name(),
                                s.measures.facet,
                                s.measures.edge_h,
                                s.measures.edge_grading,
                                rim.join(","),
                                err.join(",")
                            );
                        }
                        s.added_mass
                    }
                    _ => {
                        solve_open(&mesh, 1.0, DVec3::ZERO, EdgeTreatment::default(), None)
                            .unwrap()
                            .added_mass
                    }
                };
                let dt = t.elapsed().as_secs_f64();
                let mut cells = Vec::new();
                let mut worst = 0.0f64;
                for (i, &e) in exact.iter().enumerate() {
                    if e.abs() < 1e-9 {
                        cells.push(format!("({:.1e})", am.m[i][i]));
                    } else {
                        let r = am.m[i][i] / e - 1.0;
                        worst = worst.max(r.abs());
                        cells.push(format!("{:+.3} %", 100.0 * r));
                    }
                }
                println!(
                    "| {name} | {} | {} | {:.1} | {m} | {} | {:.3} % | {dt:.2} |{extra}",
                    f.name(),
                    mesh.len(),
                    min_angle_deg(&mesh),
                    cells.join(" | "),
                    100.0 * worst
                );
            }
        }
    }
}
