//! The constant-doublet (circulant) path names a graded free edge, whose quarter-panel inset
//! assumes uniform edge panels: measured 1.4-8 % off on rim-clustered disks and caps.

use paramass_bem::mesh::families::{sheet_mesh, Family, Sheet};
use paramass_bem::open_shell::edge_row_grading;
use paramass_bem::problem::{solve, Body, Solution, SolveOptions, DOUBLET_EDGE_GRADING};
use paramass_bem::Mesh;

/// The mesh through the single entry point, default choices, density 1.
fn solve_sheet(mesh: Mesh) -> Solution {
    let o = SolveOptions {
        density: 1.0,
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
    // A rim-clustered polar disk large enough (> 4000 vertices) for the circulant path.
    let big = sheet_mesh(disk, Family::QuadCosine, 9000, 11).unwrap();
    let s = solve_sheet(big);
    let err = s.added_mass.m[0][0] / (8.0 / 3.0) - 1.0;
    println!("{:?} {:?}; lambda11 error {err:+.4}", s.method, s.warnings);
    assert!(s.symmetry.is_some(), "the circulant path was expected");
    assert!(s.warnings.iter().any(|w| w.contains("graded free edge")));
    // The warning is about a real error: this mesh is more than 1 % off.
    assert!(err.abs() > 0.01, "{err}");
}

#[test]
fn a_graded_symmetric_sheet_below_the_limit_goes_to_the_galerkin_sheet() {
    // About 6000 vertices (above the 4000 of the symmetric Galerkin limit, below the 8000 of
    // the graded one), cosine-clustered at the rim: the Galerkin sheet, with its estimate.
    let disk = Sheet::Disk { a: 1.0 };
    let mesh = sheet_mesh(disk, Family::QuadCosine, 5000, 11).unwrap();
    let nv = mesh.vertices.len();
    let s = solve_sheet(mesh);
    let err = s.added_mass.m[0][0] / (8.0 / 3.0) - 1.0;
    println!(
        "{nv} vertices: {:?}, lambda11 error {err:+.5}, {:?}",
        s.method, s.warnings
    );
    assert!(nv > 4000 && nv <= 8000, "{nv}");
    assert!(s.symmetry.is_none());
    assert!(s
        .warnings
        .iter()
        .any(|w| w.contains("solved by the Galerkin sheet instead")));
    let e = s.error_estimate.expect("the Galerkin estimate");
    assert!(err.abs() < 2e-3 && err.abs() <= e[0], "{err} {}", e[0]);
}
