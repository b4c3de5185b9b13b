//! The constant-doublet (circulant) path names a graded free edge, whose quarter-panel inset
//! assumes uniform edge panels: measured 1.4-8 % off on rim-clustered disks and caps, and its
//! estimate (the difference from the Galerkin sheet) says so. By default such a symmetric mesh
//! goes to the Galerkin sheet in harmonics, at any size.

use paramass_bem::mesh::families::{sheet_mesh, Family, Sheet};
use paramass_bem::open_shell::edge_row_grading;
use paramass_bem::problem::{
    solve, Body, FormulationChoice, Method, Solution, SolveOptions, DOUBLET_EDGE_GRADING,
};
use paramass_bem::Mesh;

/// The mesh through the single entry point, default choices but the formulation, density 1.
fn solve_sheet(mesh: Mesh, formulation: FormulationChoice) -> Solution {
    let o = SolveOptions {
        density: 1.0,
        formulation,
        ..Default::default()
    };
    solve(&Body::Mesh(mesh), &o).unwrap()
}

#[test]
fn graded_free_edges_are_measured_and_warned_on_the_circulant_path() {
    let disk = Sheet::Disk { a: 1.0 };
    let uniform = sheet_mesh(disk, Family::QuadUniform, 1000, 11).unwrap();
    let cosine = sheet_mesh(disk, Family::QuadCosine, 1000, 11).unwrap();
    let (gu, gc) = (edge_row_grading(&uniform), edge_row_grading(&cosine));
    println!("grading: uniform {gu:.3}, cosine {gc:.3}");
    assert!(gu < 1.2, "{gu}");
    assert!(gc > DOUBLET_EDGE_GRADING, "{gc}");
    // A rim-clustered polar disk on the circulant constant doublets (asked for).
    let big = sheet_mesh(disk, Family::QuadCosine, 9000, 11).unwrap();
    let s = solve_sheet(big, FormulationChoice::OpenConstant);
    let err = s.added_mass.m[0][0] / (8.0 / 3.0) - 1.0;
    println!("{:?} {:?}; lambda11 error {err:+.4}", s.method, s.warnings);
    assert!(s.symmetry.is_some(), "the circulant path was expected");
    assert!(s.warnings.iter().any(|w| w.contains("graded free edge")));
    // The warning is about a real error: this mesh is more than 1 % off. The estimate (the
    // difference from the Galerkin sheet in harmonics plus that one's estimate) covers it,
    // within 5x.
    assert!(err.abs() > 0.01, "{err}");
    let e = s.error_estimate.expect("the constant doublets' estimate");
    println!("estimate {:.4} for {err:+.4}", e[0]);
    assert!(
        e[0] >= err.abs() && e[0] <= 5.0 * err.abs(),
        "{} {err}",
        e[0]
    );
}

#[test]
fn a_large_graded_symmetric_sheet_goes_to_the_galerkin_sheet_in_harmonics() {
    // About 9000 panels, cosine-clustered at the rim: by default the Galerkin sheet in the
    // harmonics of the detected symmetry, with its estimate, instead of the constant doublets'
    // +1.4 % above.
    let disk = Sheet::Disk { a: 1.0 };
    let mesh = sheet_mesh(disk, Family::QuadCosine, 9000, 11).unwrap();
    let s = solve_sheet(mesh, FormulationChoice::Auto);
    let err = s.added_mass.m[0][0] / (8.0 / 3.0) - 1.0;
    let err55 = s.added_mass.m[4][4] / (16.0 / 45.0) - 1.0;
    println!(
        "{:?} {} {:?}: lambda11 error {err:+.5}, lambda55 {err55:+.5}, {:?}",
        s.method, s.solver, s.symmetry, s.warnings
    );
    assert_eq!(s.method, Method::OpenGalerkin);
    assert!(
        s.symmetry.is_some_and(|y| y.order >= 20),
        "{:?}",
        s.symmetry
    );
    let e = s.error_estimate.expect("the Galerkin estimate");
    assert!(err.abs() < 1e-3 && err.abs() <= e[0], "{err} {}", e[0]);
    assert!(
        err55.abs() < 1e-3 && err55.abs() <= e[4],
        "{err55} {}",
        e[4]
    );
}
