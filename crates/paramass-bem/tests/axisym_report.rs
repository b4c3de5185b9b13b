//! Prints the accuracy table of AXISYM.md (`cargo test --release --test axisym_report --
//! --ignored --nocapture`). Not a test of its own; the asserted versions live in the other files.

use paramass_bem::axisym::{
    solve_closed, solve_extrapolated, solve_sheet, AxisymOptions, Meridian, Spacing,
};
use std::f64::consts::PI;

#[test]
#[ignore]
fn report() {
    let o = AxisymOptions::default();
    println!("| case | n | l11 rel. err | l22 rel. err | l55 |");
    for n in [40, 80, 160, 320] {
        let r = solve_closed(&Meridian::sphere(1.0, n).unwrap(), &o).unwrap();
        let e = 2.0 / 3.0 * PI;
        println!(
            "| sphere closed | {n} | {:.2e} | {:.2e} | {:.1e} |",
            r.l11 / e - 1.0,
            r.l22 / e - 1.0,
            r.l55
        );
    }
    for n in [16, 32, 64, 128] {
        let r = solve_sheet(&Meridian::disk(1.0, n, Spacing::EDGE).unwrap(), &o).unwrap();
        println!(
            "| disk Graded(4) | {n} | {:.2e} | {:.1e} | {:.2e} |",
            r.l11 / (8.0 / 3.0) - 1.0,
            r.l22,
            r.l55 / (16.0 / 45.0) - 1.0
        );
    }
    for n in [16, 32, 64, 128] {
        let r = solve_sheet(&Meridian::disk(1.0, n, Spacing::Cosine).unwrap(), &o).unwrap();
        println!(
            "| disk Cosine | {n} | {:.2e} | {:.1e} | {:.2e} |",
            r.l11 / (8.0 / 3.0) - 1.0,
            r.l22,
            r.l55 / (16.0 / 45.0) - 1.0
        );
    }
    let hemi = |n| Meridian::spherical_cap(1.0, PI / 2.0, 0.0, n, Spacing::EDGE);
    // About the apex, x = 1 (the rim lies in x = 0).
    let apex = AxisymOptions {
        reference_x: 1.0,
        ..o
    };
    for n in [16, 32, 64, 128, 256, 512] {
        let r = solve_sheet(&hemi(n).unwrap(), &apex).unwrap();
        println!(
            "| hemisphere (apex ref) | {n} | {:.10} | {:.10} | {:.10} | l26 {:.10}",
            r.l11, r.l22, r.l55, r.l26
        );
    }
    for n in [32, 64, 128, 256] {
        let x = solve_extrapolated(hemi, n, 3.0, &apex).unwrap().estimate;
        println!(
            "| hemisphere Richardson {n}/{} | {:.10} | {:.10} | {:.10} | l26 {:.10}",
            2 * n,
            x.l11,
            x.l22,
            x.l55,
            x.l26
        );
    }
    for &(a, b) in &[(2.0, 1.0), (5.0, 1.0), (0.5, 1.0), (0.2, 1.0)] {
        for n in [80, 160, 320] {
            let r = solve_closed(&Meridian::spheroid(a, b, n).unwrap(), &o).unwrap();
            println!(
                "| spheroid {a}/{b} | {n} | {:.10} | {:.10} | {:.10} |",
                r.l11, r.l22, r.l55
            );
        }
    }
}
