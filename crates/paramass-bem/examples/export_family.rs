//! Writes a mesh of `paramass_bem::mesh::families` as a triangle OBJ (for a peer solver, e.g.
//! `peer/bempp_screen.py`), and optionally times our Galerkin sheet on that identical mesh.
//!
//! `cargo run --release -p paramass-bem --example export_family -- <sheet> <family> <target>
//! <out.obj> [seed=11] [solve]`
//!
//! `sheet`: `disk` (unit disk, plane x = 0), `hemi` (hemispherical cap, sphere radius 1,
//! half-angle 90 degrees) or any name of `families::sheets()` (`cap-90`, `ellipse-2`, ...).
//! `family`: a `Family::name()` (`delaunay`, `frontal`, `tri-uniform`, `delaunay-graded`, ...).
//! Quadrilaterals are split along the diagonal 0-2 so the file holds triangles only.
//! With `solve`, prints one line
//! `OURS <sheet> <family> tris <n> l11 <v> exact <e> err_pct <..> est_pct <..> worst_pct <..>
//! time_s <..> cpu_s <..> reps <..> assembly_s <..> solve_s <..> faceting_s <..>`
//! (six modes, `GalerkinOptions::default()`, density 1, reference point the origin), timed on
//! the triangle mesh written (vertices and triangles as in the OBJ); `REPS=k` times k solves
//! and reports the fastest wall time with its process CPU time.
use std::f64::consts::PI;

use glam::DVec3;
use paramass_bem::galerkin::{error_estimate, solve_galerkin, GalerkinOptions};
use paramass_bem::mesh::families::{exact_diagonal, sheet_mesh, sheets, Family, Sheet};
use paramass_bem::Mesh;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: export_family <sheet> <family> <target> <out.obj> [seed] [solve]");
        std::process::exit(2);
    }
    let sheet = match args[1].as_str() {
        "disk" => Sheet::Disk { a: 1.0 },
        "hemi" => Sheet::Cap {
            r: 1.0,
            alpha: PI / 2.0,
        },
        other => {
            sheets()
                .into_iter()
                .find(|(n, _)| *n == other)
                .unwrap_or_else(|| panic!("unknown sheet {other}"))
                .1
        }
    };
    let family = Family::ALL
        .into_iter()
        .find(|f| f.name() == args[2])
        .unwrap_or_else(|| panic!("unknown family {}", args[2]));
    let target: usize = args[3].parse().expect("target");
    let seed: u64 = args.get(5).and_then(|s| s.parse().ok()).unwrap_or(11);
    let solve = args.iter().skip(5).any(|a| a == "solve");

    let mesh = sheet_mesh(sheet, family, target, seed).expect("family mesh");
    let mut tris: Vec<[usize; 3]> = Vec::new();
    for p in &mesh.panels {
        let n = p.node_slice();
        tris.push([n[0], n[1], n[2]]);
        if n.len() == 4 {
            tris.push([n[0], n[2], n[3]]);
        }
    }
    let mut s = format!(
        "# paramass family mesh: sheet {} family {} target {target} seed {seed}\n",
        args[1], args[2]
    );
    for v in &mesh.vertices {
        s.push_str(&format!("v {:.17e} {:.17e} {:.17e}\n", v.x, v.y, v.z));
    }
    for t in &tris {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    std::fs::write(&args[4], s).expect("write OBJ");
    eprintln!(
        "wrote {} ({} vertices, {} triangles)",
        args[4],
        mesh.vertices.len(),
        tris.len()
    );

    if solve {
        // The identical triangle mesh the peer reads.
        let tri_mesh = Mesh::new(mesh.vertices.clone(), &tris).expect("triangle mesh");
        let exact = exact_diagonal(sheet);
        // REPS (env, default 1) timed solves; the fastest wall time is reported with its
        // process CPU time (user + system, all threads, from /proc/self/stat).
        let reps: usize = std::env::var("REPS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1)
            .max(1);
        let mut best: Option<(f64, f64, _)> = None;
        for _ in 0..reps {
            let c0 = cpu_seconds();
            let t = std::time::Instant::now();
            let sol = solve_galerkin(
                &tri_mesh,
                1.0,
                DVec3::ZERO,
                &GalerkinOptions::default(),
                None,
            )
            .expect("galerkin");
            let dt = t.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - c0;
            if best.as_ref().is_none_or(|b| dt < b.0) {
                best = Some((dt, cpu, sol));
            }
        }
        let (dt, cpu, sol) = best.unwrap();
        let m = &sol.added_mass.m;
        let est = error_estimate(m, &sol.rim.matrix, &sol.faceting);
        let worst = (0..6)
            .filter(|&i| exact[i].abs() > 1e-9)
            .map(|i| (m[i][i] / exact[i] - 1.0).abs())
            .fold(0.0f64, f64::max);
        println!(
            "OURS {} {} tris {} l11 {:.8} exact {:.8} err_pct {:+.4} est_pct {:.4} worst_pct {:.4} time_s {:.3} cpu_s {:.2} reps {} assembly_s {:.3} solve_s {:.3} faceting_s {:.3}",
            args[1],
            args[2],
            sol.triangles,
            m[0][0],
            exact[0],
            100.0 * (m[0][0] / exact[0] - 1.0),
            100.0 * est[0],
            100.0 * worst,
            dt,
            cpu,
            reps,
            sol.assembly_time_s,
            sol.solve_time_s,
            sol.faceting_time_s
        );
    }
}

/// User + system CPU seconds of this process (all threads), from `/proc/self/stat` (0 where
/// that is unavailable; clock ticks taken as 100 per second).
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            // Fields 14 and 15 of stat(5) are utime and stime; `rest` starts at field 3.
            Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
        })
        .unwrap_or(0.0)
}
