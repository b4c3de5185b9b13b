//! Criterion benchmarks of the closed-body solver (release): all six modes of icosahedral
//! spheres of 2000, 3920 (about 4000) and 15680 (about 16000) panels, and dense LU alone.
//! `cargo bench -p paramass-bem --bench sphere`; the 15680-panel case runs only when
//! `PARAMASS_BENCH_LARGE=1` (about 10 samples of several seconds each).
//!
//! Group `latlong_problem_solve`: the latitude-longitude spheres of Capytaine's
//! `mesh_sphere(resolution=(32, 64))` and `(44, 88)` layout (2048 and 3872 panels) through
//! `problem::solve` with its defaults (six modes, both corrections, the error estimate, the
//! symmetry detection: the corrected direct method in harmonics), and the same with the
//! symmetry off (the dense path).

use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;
use paramass_bem::mesh::generate::{icosphere, sphere_latlong};
use paramass_bem::problem::{self, Body, SolveOptions, SymmetryChoice};
use paramass_bem::solve::lu_solve;
use paramass_bem::{solve_closed, Options, SolverChoice};
use std::hint::black_box;
use std::time::Duration;

fn sphere(c: &mut Criterion) {
    let mut g = c.benchmark_group("sphere_six_modes");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    let mut freqs = vec![10, 14];
    if std::env::var("PARAMASS_BENCH_LARGE").is_ok() {
        freqs.push(28);
    }
    for f in freqs {
        let mesh = icosphere(1.0, f).unwrap();
        g.bench_function(format!("{}_panels_auto", mesh.len()), |b| {
            b.iter(|| solve_closed(black_box(&mesh), &Options::default()).unwrap())
        });
        if mesh.len() <= 4000 {
            g.bench_function(format!("{}_panels_lu", mesh.len()), |b| {
                let o = Options {
                    solver: SolverChoice::Lu,
                    ..Default::default()
                };
                b.iter(|| solve_closed(black_box(&mesh), &o).unwrap())
            });
        }
    }
    // The 0.05 % route with no mesh finer than 2000 panels: Richardson from 500 and 2000.
    g.bench_function("richardson_500_2000", |b| {
        b.iter(|| {
            paramass_bem::convergence::study(
                |f| icosphere(1.0, f),
                &[5, 10],
                &Options::default(),
                None,
            )
            .unwrap()
        })
    });
    g.finish();
}

fn latlong(c: &mut Criterion) {
    let mut g = c.benchmark_group("latlong_problem_solve");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for (nt, np) in [(32, 64), (44, 88)] {
        let body = Body::Mesh(sphere_latlong(1.0, nt, np).unwrap());
        let n = nt * np;
        g.bench_function(format!("{n}_panels_harmonics"), |b| {
            b.iter(|| {
                let s = problem::solve(black_box(&body), &SolveOptions::default()).unwrap();
                assert_eq!(s.solver, "circulant-lu");
                s
            })
        });
        let dense = SolveOptions {
            symmetry: SymmetryChoice::None,
            ..Default::default()
        };
        g.bench_function(format!("{n}_panels_dense"), |b| {
            b.iter(|| problem::solve(black_box(&body), &dense).unwrap())
        });
    }
    g.finish();
}

fn lu(c: &mut Criterion) {
    let mut g = c.benchmark_group("dense_lu_six_rhs");
    g.sample_size(10);
    for n in [1000usize, 2000] {
        let a: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                (((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5) / n as f64
                    + if i == j { 1.0 } else { 0.0 }
            })
            .collect();
        let b = Mat::from_fn(n, 6, |i, j| (i + j) as f64);
        g.bench_function(format!("n{n}"), |bch| {
            bch.iter(|| lu_solve(black_box(a.clone()), n, &b).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, sphere, latlong, lu);
criterion_main!(benches);
