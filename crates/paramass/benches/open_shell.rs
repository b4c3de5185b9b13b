//! Open-shell (doublet-sheet) solver timings: the block-circulant solver on a 20-gore canopy of
//! 20 480 panels (all six modes) and the dense solver at about 3 000 panels for comparison; the
//! default path (`paramass_bem::solve`: the Galerkin sheet in harmonics, with its estimate) on
//! the STL of `paramass canopy --gores 20 --stl` and on a 40 960-triangle STL.
//!
//! Run: `cargo bench -p paramass --bench open_shell`. Before the criterion runs the bench
//! prints one timed solve of each case, the memory estimates and the process's peak resident
//! set (VmHWM), for OPEN_SHELL.md.

use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use paramass::canopy::shape::{GoredCanopy, InflatedCanopy};
use paramass_bem::axisym::Spacing;
use paramass_bem::mesh::io::{parse_mesh, write_stl_binary, Format};
use paramass_bem::open_shell::{generate, solve_open, EdgeTreatment};
use paramass_bem::solve::{memory_estimate, GmresOptions, SolverUsed};
use paramass_bem::symmetry::{memory_estimate_symmetric, solve_open_symmetric, CyclicSymmetry};
use paramass_bem::{solve, Body, Mesh, SolveOptions};

const GORES: usize = 20;

/// A vented, bulged 20-gore canopy: 128 meridian elements x 20 gores x 8 panels = 20 480.
fn gored_mesh() -> Mesh {
    let canopy = InflatedCanopy {
        nominal_diameter_m: 10.0,
        dp_over_d0: 0.7,
        height_ratio: 0.8,
        vent_ratio: 0.05,
    };
    let nodes = canopy.meridian(128, Spacing::Uniform).unwrap().nodes;
    let s = GoredCanopy {
        gores: GORES,
        bulge: 0.3,
        panels_per_gore: 8,
    }
    .surface(&nodes)
    .unwrap();
    Mesh::new(s.vertices, &s.panels).unwrap()
}

/// The canopy of `paramass canopy --d0 1 --gores 20 --resolution 30 --stl` (issue 8 item 3):
/// 60 meridian elements x 20 gores x 9 panels = 10 800 quadrilaterals, closed at the apex.
fn cli_canopy_mesh() -> Mesh {
    let canopy = InflatedCanopy {
        nominal_diameter_m: 1.0,
        dp_over_d0: 0.7,
        height_ratio: 0.8,
        vent_ratio: 0.0,
    };
    let nodes = canopy.meridian(60, Spacing::Uniform).unwrap().nodes;
    let s = GoredCanopy {
        gores: GORES,
        bulge: 0.2,
        panels_per_gore: 9,
    }
    .surface(&nodes)
    .unwrap();
    Mesh::new(s.vertices, &s.panels).unwrap()
}

/// A hemispherical cap of 32 x 96 = 3 072 panels.
fn cap_mesh() -> Mesh {
    generate::spherical_cap(1.0, 0.5 * std::f64::consts::PI, 0.0, 32, 96, false).unwrap()
}

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn mib(b: u64) -> f64 {
    b as f64 / 1048576.0
}

fn circulant(mesh: &Mesh, n: usize) -> paramass_bem::AddedMass {
    solve_open_symmetric(
        mesh,
        1.225,
        DVec3::ZERO,
        EdgeTreatment::default(),
        &CyclicSymmetry::about_x(n),
        None,
    )
    .unwrap()
    .added_mass
}

fn dense(mesh: &Mesh) -> paramass_bem::AddedMass {
    solve_open(mesh, 1.225, DVec3::ZERO, EdgeTreatment::default(), None)
        .unwrap()
        .added_mass
}

fn report(gored: &Mesh, cap: &Mesh) {
    let n = gored.len();
    let t = Instant::now();
    let a = circulant(gored, GORES);
    let tg = t.elapsed().as_secs_f64();
    println!(
        "gored canopy: {n} panels, {GORES} sectors of {}: circulant {tg:.2} s, estimate {:.0} MiB \
         (dense LU would need {:.0} MiB), peak RSS so far {:.0} MiB; lambda11 {:.4} kg, \
         lambda22 {:.4} kg, lambda55 {:.4} kg m^2",
        n / GORES,
        mib(memory_estimate_symmetric(n, GORES)),
        mib(memory_estimate(
            n,
            6,
            SolverUsed::Lu,
            &GmresOptions::default()
        )),
        peak_rss_mib(),
        a.get(1, 1),
        a.get(2, 2),
        a.get(5, 5)
    );
    let nc = cap.len();
    let t = Instant::now();
    let c = circulant(cap, 96);
    let tc = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let d = dense(cap);
    let td = t.elapsed().as_secs_f64();
    println!(
        "cap: {nc} panels: circulant (96 sectors) {tc:.3} s, dense {td:.2} s (estimate {:.0} MiB), \
         peak RSS {:.0} MiB, max |difference| {:.2e} of lambda11 {:.4}",
        mib(memory_estimate(nc, 6, SolverUsed::Lu, &GmresOptions::default())),
        peak_rss_mib(),
        c.max_abs_diff(&d),
        d.get(1, 1)
    );
}

fn bench(c: &mut Criterion) {
    let gored = gored_mesh();
    let cap = cap_mesh();
    report(&gored, &cap);
    let mut g = c.benchmark_group("open_shell");
    g.sample_size(10);
    g.bench_function("circulant_20_gores_20480_panels", |b| {
        b.iter(|| circulant(&gored, GORES))
    });
    g.bench_function("circulant_cap_3072_panels", |b| {
        b.iter(|| circulant(&cap, 96))
    });
    g.bench_function("dense_cap_3072_panels", |b| b.iter(|| dense(&cap)));
    // Issue 8 item 3: the CLI's 20-gore canopy STL (21 420 triangles), read, its symmetry
    // detected and solved by the default path (the Galerkin sheet in harmonics) with the
    // error estimate, as `paramass bem --mesh canopy.stl` does.
    let cli_stl = write_stl_binary(&cli_canopy_mesh());
    g.bench_function("stl_cli_canopy_20_gores_read_detect_solve_galerkin", |b| {
        b.iter(|| {
            let m = parse_mesh(&cli_stl, Format::Stl, "canopy.stl").unwrap();
            let s = solve(
                &Body::Mesh(m),
                &SolveOptions {
                    density: 1.225,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(s.symmetry.map(|x| x.order), Some(GORES));
            assert!(s.error_estimate.is_some());
            s.added_mass
        })
    });
    // The larger 20-gore canopy through a binary STL (40 960 triangles), read,
    // its symmetry detected and solved by `paramass_bem::solve`, as `paramass bem --mesh` does.
    let stl = write_stl_binary(&gored);
    g.bench_function("stl_20_gores_40960_triangles_read_detect_solve", |b| {
        b.iter(|| {
            let m = parse_mesh(&stl, Format::Stl, "canopy.stl").unwrap();
            let s = solve(
                &Body::Mesh(m),
                &SolveOptions {
                    density: 1.225,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_eq!(s.symmetry.map(|x| x.order), Some(GORES));
            s.added_mass
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
