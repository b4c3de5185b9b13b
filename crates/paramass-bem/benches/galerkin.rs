//! Benchmark of the Galerkin doublet sheet (`paramass_bem::galerkin::solve_galerkin`, default
//! options: `sqrt(d)`-weighted linear elements, rim and faceting corrections) on a
//! hemispherical cap (sphere radius 1, half-angle 90 degrees) meshed by the Delaunay family of
//! `paramass_bem::mesh::families` at about 3000 triangles. Numbers recorded in OPEN_SHELL.md.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use paramass_bem::galerkin::{solve_galerkin, GalerkinOptions};
use paramass_bem::mesh::families::{sheet_mesh, Family, Sheet};
use std::f64::consts::PI;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let hemi = Sheet::Cap {
        r: 1.0,
        alpha: PI / 2.0,
    };
    let mesh = sheet_mesh(hemi, Family::Delaunay, 3000, 11).unwrap();
    let o = GalerkinOptions::default();
    c.bench_function(&format!("hemisphere_delaunay_{}", mesh.len()), |b| {
        b.iter(|| black_box(solve_galerkin(&mesh, 1.0, DVec3::ZERO, &o, None).unwrap()))
    });
}

criterion_group! {
    name = galerkin;
    config = Criterion::default().sample_size(10);
    targets = benches
}
criterion_main!(galerkin);
