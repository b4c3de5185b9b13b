//! # paramass-bem
//!
//! Potential flow around rigid bodies in an unbounded ideal (inviscid, incompressible) fluid at
//! rest at infinity. This crate knows meshes, panel kernels, boundary-element formulations,
//! solvers and the 6x6 added-mass matrix; it knows nothing about parachutes.
//!
//! Units are SI throughout. The 6x6 order is (surge, sway, heave, roll, pitch, yaw) about a
//! reference point, in the mesh's own axes.

pub mod added_mass;
pub mod axisym;

pub use added_mass::{AddedMass, MatrixCheck};
pub mod formulation;
pub mod kernel;
pub mod mesh;
pub mod solve;

pub use formulation::{solve_closed, BemError, Formulation, Options};
pub use mesh::{Mesh, MeshError, MeshReport, Panel};
pub use problem::{
    solve, Body, FormulationChoice, Method, MirrorPlaneReport, Solution, SolveOptions,
    SymmetryChoice, SymmetryUsed,
};
pub use solve::SolverChoice;
pub mod convergence;
pub mod galerkin;
pub mod open_shell;
pub mod problem;
pub mod symmetry;
