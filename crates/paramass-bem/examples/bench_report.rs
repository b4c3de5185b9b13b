//! Prints the timing and accuracy figures of BENCHMARKS.md (release build):
//! `cargo run -p paramass-bem --release --example bench_report [max_panels]`.
use faer::Mat;
use paramass_bem::mesh::generate::icosphere;
use paramass_bem::solve::{lu_solve, memory_estimate, GmresOptions, SolverUsed};
use paramass_bem::*;
use std::f64::consts::PI;
use std::time::Instant;

fn main() {
    let max: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(16000);
    let exact = 2.0 / 3.0 * PI;
    println!("| panels | solver | surge error vs exact | assembly s | solve s | wall s | GMRES it | memory est. MiB |");
    println!("|---|---|---|---|---|---|---|---|");
    for f in [5, 10, 14, 20, 28] {
        let m = icosphere(1.0, f).unwrap();
        if m.len() > max {
            break;
        }
        for solver in [SolverChoice::Lu, SolverChoice::Gmres] {
            if solver == SolverChoice::Lu && m.len() > 8000 {
                continue;
            }
            // BENCHMARKS.md's tables are of the plain method (no corrections).
            let o = Options {
                solver,
                corrections: false,
                ..Default::default()
            };
            let t = Instant::now();
            let s = solve_closed(&m, &o).unwrap();
            let wall = t.elapsed().as_secs_f64();
            println!(
                "| {} | {:?} | {:+.4} % | {:.3} | {:.3} | {:.3} | {} | {:.0} |",
                m.len(),
                s.solver,
                100.0 * (s.added_mass.get(1, 1) / exact - 1.0),
                s.assembly_time_s,
                s.solve_time_s,
                wall,
                s.iterations,
                s.memory_bytes as f64 / 1048576.0
            );
        }
    }
    let t = Instant::now();
    let st = paramass_bem::convergence::study(
        |f| icosphere(1.0, f),
        &[5, 10],
        &Options::default(),
        None,
    )
    .unwrap();
    println!(
        "\nRichardson 500 + 2000 panels: surge error {:+.5} %, wall {:.3} s",
        100.0 * (st.extrapolated.get(1, 1) / exact - 1.0),
        t.elapsed().as_secs_f64()
    );
    println!();
    println!("| n | LU time s | GFLOP/s (2/3 n^3 / t) |");
    println!("|---|---|---|");
    for n in [1000usize, 2000, 4000] {
        let a: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k / n, k % n);
                (((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.5) / n as f64
                    + if i == j { 1.0 } else { 0.0 }
            })
            .collect();
        let b = Mat::from_fn(n, 6, |i, j| (i + j) as f64);
        let t = Instant::now();
        let _x = lu_solve(a, n, &b).unwrap();
        let dt = t.elapsed().as_secs_f64();
        println!(
            "| {n} | {dt:.3} | {:.1} |",
            2.0 / 3.0 * (n as f64).powi(3) / dt / 1e9
        );
    }
    let _ = memory_estimate(16000, 6, SolverUsed::Gmres, &GmresOptions::default());
}
