//! Influence integrals of flat polygonal panels for the Rankine kernel.
//!
//! Green's function of the Laplacian in 3-D, `G(x, y) = -1 / (4 pi |x - y|)` (so that
//! `lap G = delta`; docs/physics.md section 3). For a flat panel `P` with unit normal `n` (right-hand
//! rule on the vertex order) this module gives, at a field point `x`:
//!
//! * the **source potential** `S(x) = integral_P G(x, y) dS_y`,
//! * its gradient `grad_x S` (the source-induced velocity, used for the normal velocity
//!   `n_x . grad_x S` of the source formulation),
//! * the **normal-dipole (doublet) potential** `D(x) = integral_P dG/dn_y dS_y
//!   = integral_P (y - x).n / (4 pi |x - y|^3) dS_y = Omega(x) / (4 pi)`, with `Omega` the signed
//!   solid angle subtended by `P` at `x` (positive when `x` is behind the panel, `(y - x).n > 0`).
//!
//! # Exact (near-field) formulas
//! With `z = (x - q_0).n` the height of `x` above the panel plane and, for each edge `k` from
//! vertex `a` to `b` (counter-clockwise about `n`), unit direction `t_k`, in-plane outward normal
//! `m_k = t_k x n`, `s_a = (a - x).t_k`, `s_b = (b - x).t_k`, `r_a = |a - x|`, `r_b = |b - x|`,
//! `d_k = (a - x).m_k` and the edge integral `L_k = integral_edge dl / r = ln((r_b + s_b) / (r_a + s_a))`:
//!
//! * `integral_P dS / r = sum_k d_k L_k + z Omega` (Hess & Smith 1967, sec. 4.3; Newman 1986,
//!   eq. 2.10, written with the solid angle instead of the arctangent sum),
//! * `grad_x integral_P dS / r = Omega n - sum_k L_k m_k` (Newman 1986, eq. 2.12; the tangential
//!   part follows from the divergence theorem on the panel, the normal part is `Omega`),
//! * `Omega = sum over a fan of triangles of 2 atan2(R1.(R2 x R3), R1 R2 R3 + (R1.R2) R3 +
//!   (R1.R3) R2 + (R2.R3) R1)`, `R_i = p_i - x` (van Oosterom & Strackee 1983), exact for any
//!   flat triangle and well-conditioned near the panel.
//!
//! `L_k` is evaluated as `ln((r_a - s_a) / (r_b - s_b))` when `s_a + s_b < 0` (the same value,
//! since `r^2 - s^2` is constant along an edge, without cancellation), and edges whose line
//! passes through `x` (`d_k = 0`, `z = 0`) contribute nothing. On the panel itself (`x` at its
//! centroid) the principal values are used: `D = 0`, and `grad S` has the normal jump handled
//! by the caller (`+1/2` on the fluid side).
//!
//! A slightly non-planar quadrilateral is integrated over its projection onto the mean plane
//! (Hess & Smith 1967) for sources; for doublets the solid angle is taken over the two triangles
//! `(p0, p1, p2)`, `(p0, p2, p3)` of the actual vertices, so that a closed mesh subtends exactly
//! the full solid angle (the discrete Gauss identity `sum_j D_ij = 1/2` holds to round-off).
//!
//! # Far field
//! With `R = |x - c|` (`c` the centroid) and `d` the panel diameter:
//! * `R / d >= FAR_ONE_POINT`: one-point (centroid) rule, `S = -A / (4 pi R)`,
//!   `D = A (c - x).n / (4 pi R^3)`, relative error `O((d/R)^2)`, about `4e-4` at the
//!   threshold and falling as `(d/R)^2`;
//! * `FAR_GAUSS <= R / d < FAR_ONE_POINT`: three-point Gauss rule of degree 2 on each triangle
//!   of a fan (Strang & Fix 1973, table 4.1), relative error `O((d/R)^4)`;
//! * closer: the exact formulas above.
//!
//! Thresholds are in [`FarField`]; the defaults (one point from 10 diameters, Gauss from 2.5)
//! were set by comparing the added mass against all-exact assembly: on a 2000-panel sphere the
//! default changes the surge value by about 1e-5 relative (the discretisation error is 3e-3),
//! moving the Gauss threshold from 3 to 2.5 changes it by 2e-7, while a one-point threshold of
//! 6 diameters would change it by 2e-4.

use crate::mesh::Mesh;
use glam::DVec3;
use std::f64::consts::PI;

const FOUR_PI: f64 = 4.0 * PI;

/// Distance thresholds (in panel diameters) for switching from the exact integrals to cheaper
/// quadrature; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FarField {
    /// `R/d` at and beyond which the one-point centroid rule is used.
    pub one_point: f64,
    /// `R/d` at and beyond which (up to `one_point`) the 3-point Gauss rule is used.
    pub gauss: f64,
}

impl Default for FarField {
    fn default() -> Self {
        FarField {
            one_point: 10.0,
            gauss: 2.5,
        }
    }
}

impl FarField {
    /// Exact integrals everywhere (for tests and references).
    pub const EXACT: FarField = FarField {
        one_point: f64::INFINITY,
        gauss: f64::INFINITY,
    };
}

/// A panel prepared for influence computations.
#[derive(Debug, Clone, Copy)]
pub struct KPanel {
    /// Points projected onto the mean plane (for source integrals).
    pub q: [DVec3; 4],
    /// Actual vertices (for the doublet solid angle).
    pub p: [DVec3; 4],
    /// Number of vertices (3 or 4).
    pub n: usize,
    /// Unit normal.
    pub normal: DVec3,
    /// Centroid.
    pub centroid: DVec3,
    /// Area.
    pub area: f64,
    /// Diameter.
    pub diameter: f64,
    /// Edge unit directions `t_k`.
    t: [DVec3; 4],
    /// In-plane outward edge normals `m_k = t_k x n`.
    m: [DVec3; 4],
    /// Gauss points (3 per fan triangle) and weights.
    gp: [DVec3; 6],
    gw: [f64; 6],
    ng: usize,
}

impl KPanel {
    /// Prepares panel `i` of `mesh`.
    pub fn new(mesh: &Mesh, i: usize) -> KPanel {
        let (p, n) = mesh.panel_points(i);
        let (normal, q, _area, _c, _d) = crate::mesh::polygon_geometry(&p[..n]);
        let panel = &mesh.panels[i];
        let mut k = KPanel::build(
            &p[..n],
            normal,
            q,
            panel.centroid,
            panel.area,
            panel.diameter,
        );
        for tri in 1..n - 1 {
            let (a, b, c) = (q[0], q[tri], q[tri + 1]);
            let at = 0.5 * (b - a).cross(c - a).dot(normal).abs();
            for (l1, l2, l3) in [
                (2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0),
                (1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0),
                (1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0),
            ] {
                k.gp[k.ng] = a * l1 + b * l2 + c * l3;
                k.gw[k.ng] = at / 3.0;
                k.ng += 1;
            }
        }
        k
    }

    /// A panel from its 3 or 4 vertices (not part of a mesh), with the same geometry as
    /// [`KPanel::new`] would give for a mesh panel of these points. Only for the exact
    /// integrals: the Gauss points of the far-field rule are not prepared.
    pub fn from_points(pts: &[DVec3]) -> KPanel {
        let (normal, q, area, centroid, diameter) = crate::mesh::polygon_geometry(pts);
        KPanel::build(pts, normal, q, centroid, area, diameter)
    }

    /// The panel with its edge directions and in-plane edge normals, without Gauss points.
    fn build(
        pts: &[DVec3],
        normal: DVec3,
        q: [DVec3; 4],
        centroid: DVec3,
        area: f64,
        diameter: f64,
    ) -> KPanel {
        let n = pts.len();
        let mut p = [DVec3::ZERO; 4];
        p[..n].copy_from_slice(pts);
        let mut t = [DVec3::ZERO; 4];
        let mut m = [DVec3::ZERO; 4];
        for k in 0..n {
            let e = q[(k + 1) % n] - q[k];
            let l = e.length();
            t[k] = if l > 0.0 { e / l } else { DVec3::ZERO };
            m[k] = t[k].cross(normal);
        }
        KPanel {
            q,
            p,
            n,
            normal,
            centroid,
            area,
            diameter,
            t,
            m,
            gp: [DVec3::ZERO; 6],
            gw: [0.0; 6],
            ng: 0,
        }
    }

    /// All panels of a mesh.
    pub fn all(mesh: &Mesh) -> Vec<KPanel> {
        (0..mesh.len()).map(|i| KPanel::new(mesh, i)).collect()
    }
}

/// Signed solid angle of the triangle `(a, b, c)` seen from `x` (van Oosterom & Strackee 1983),
/// positive when `x` is on the side opposite to the normal `(b - a) x (c - a)`.
#[inline(always)]
pub fn triangle_solid_angle(x: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let r1 = a - x;
    let r2 = b - x;
    let r3 = c - x;
    let l1 = r1.length();
    let l2 = r2.length();
    let l3 = r3.length();
    let num = r1.dot(r2.cross(r3));
    let den = l1 * l2 * l3 + r1.dot(r2) * l3 + r1.dot(r3) * l2 + r2.dot(r3) * l1;
    2.0 * num.atan2(den)
}

/// Exact signed solid angle of the panel's actual vertices (fan triangulation).
#[inline]
fn solid_angle_raw(k: &KPanel, x: DVec3) -> f64 {
    let mut om = triangle_solid_angle(x, k.p[0], k.p[1], k.p[2]);
    if k.n == 4 {
        om += triangle_solid_angle(x, k.p[0], k.p[2], k.p[3]);
    }
    om
}

/// Exact signed solid angle of the projected (mean-plane) panel.
#[inline]
fn solid_angle_projected(k: &KPanel, x: DVec3) -> f64 {
    let mut om = triangle_solid_angle(x, k.q[0], k.q[1], k.q[2]);
    if k.n == 4 {
        om += triangle_solid_angle(x, k.q[0], k.q[2], k.q[3]);
    }
    om
}

/// `(integral dS/r, sum_k L_k m_k, Omega)` over the projected panel, exact.
#[inline]
fn one_over_r_exact(k: &KPanel, x: DVec3) -> (f64, DVec3, f64) {
    let omega = solid_angle_projected(k, x);
    let z = (x - k.q[0]).dot(k.normal);
    let mut sum_dl = 0.0;
    let mut sum_lm = DVec3::ZERO;
    for e in 0..k.n {
        let a = k.q[e];
        let b = k.q[(e + 1) % k.n];
        let ra = a - x;
        let rb = b - x;
        let la = ra.length();
        let lb = rb.length();
        let sa = ra.dot(k.t[e]);
        let sb = rb.dot(k.t[e]);
        let d = ra.dot(k.m[e]);
        // Perpendicular distance to the edge line, squared.
        let perp2 = d * d + z * z;
        let scale = la.max(lb);
        if perp2 <= 1e-24 * scale * scale {
            continue; // x on the edge line: zero contribution to the potential; L_k m_k is
                      // then only needed at a panel's own centroid, never on an edge line.
        }
        let l = if sa + sb >= 0.0 {
            ((lb + sb) / (la + sa)).ln()
        } else {
            ((la - sa) / (lb - sb)).ln()
        };
        sum_dl += d * l;
        sum_lm += l * k.m[e];
    }
    (sum_dl + z * omega, sum_lm, omega)
}

/// Source potential `S = integral_P G dS` at `x` (exact, any `x`).
#[inline]
pub fn source_potential_exact(k: &KPanel, x: DVec3) -> f64 {
    -one_over_r_exact(k, x).0 / FOUR_PI
}

/// Source potential and its gradient with respect to `x` (exact). At the panel's own centroid
/// the gradient's normal part is the limit from the front (fluid) side, `+1/2 n`.
#[inline]
pub fn source_potential_gradient_exact(k: &KPanel, x: DVec3) -> (f64, DVec3) {
    let (i, lm, omega) = one_over_r_exact(k, x);
    // grad (integral 1/r) = Omega n - sum L m;  S = -(1/4pi) integral 1/r.
    (-i / FOUR_PI, -(omega * k.normal - lm) / FOUR_PI)
}

/// Doublet potential `D = integral_P dG/dn_y dS = Omega / (4 pi)` at `x` (exact). Returns 0 at
/// points in the panel's plane inside it only in the limit sense of the caller: do not call it
/// for the panel's own collocation point (use 0, the principal value).
#[inline]
pub fn doublet_potential_exact(k: &KPanel, x: DVec3) -> f64 {
    solid_angle_raw(k, x) / FOUR_PI
}

/// Which rule [`influence`] uses for panel `k` at `x`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Exact closed forms.
    Exact,
    /// 3-point Gauss per fan triangle.
    Gauss,
    /// Centroid.
    OnePoint,
}

/// The rule chosen for the distance ratio `|x - c| / d`.
#[inline]
pub fn rule_for(k: &KPanel, x: DVec3, ff: &FarField) -> Rule {
    let r2 = (x - k.centroid).length_squared();
    let d2 = k.diameter * k.diameter;
    if r2 >= ff.one_point * ff.one_point * d2 {
        Rule::OnePoint
    } else if r2 >= ff.gauss * ff.gauss * d2 {
        Rule::Gauss
    } else {
        Rule::Exact
    }
}

/// Source and doublet potentials `(S, D)` of panel `k` at `x` (not the panel's own centroid),
/// with the far-field rule chosen by distance.
#[inline]
pub fn influence(k: &KPanel, x: DVec3, ff: &FarField) -> (f64, f64) {
    match rule_for(k, x, ff) {
        Rule::OnePoint => {
            let r = k.centroid - x;
            let r2 = r.length_squared();
            let inv = 1.0 / r2.sqrt();
            let s = -k.area * inv / FOUR_PI;
            let d = k.area * r.dot(k.normal) * inv * inv * inv / FOUR_PI;
            (s, d)
        }
        Rule::Gauss => {
            let (mut s, mut d) = (0.0, 0.0);
            for g in 0..k.ng {
                let r = k.gp[g] - x;
                let inv = 1.0 / r.length();
                s += k.gw[g] * inv;
                d += k.gw[g] * r.dot(k.normal) * inv * inv * inv;
            }
            (-s / FOUR_PI, d / FOUR_PI)
        }
        Rule::Exact => (source_potential_exact(k, x), doublet_potential_exact(k, x)),
    }
}

/// Source potential and gradient of panel `k` at `x` (not its own centroid), far-field rule by
/// distance.
#[inline]
pub fn source_influence(k: &KPanel, x: DVec3, ff: &FarField) -> (f64, DVec3) {
    match rule_for(k, x, ff) {
        Rule::OnePoint => {
            let r = k.centroid - x;
            let inv = 1.0 / r.length();
            (
                -k.area * inv / FOUR_PI,
                -k.area * r * inv * inv * inv / FOUR_PI,
            )
        }
        Rule::Gauss => {
            let (mut s, mut g) = (0.0, DVec3::ZERO);
            for i in 0..k.ng {
                let r = k.gp[i] - x;
                let inv = 1.0 / r.length();
                s += k.gw[i] * inv;
                g += k.gw[i] * r * inv * inv * inv;
            }
            (-s / FOUR_PI, -g / FOUR_PI)
        }
        Rule::Exact => source_potential_gradient_exact(k, x),
    }
}

/// Self-influence of a panel at its own centroid: `(S_ii, D_ii)`, with `D_ii = 0` (principal
/// value on a flat panel) and `S_ii` the exact (weakly singular, integrable) value.
#[inline]
pub fn self_influence(k: &KPanel) -> (f64, f64) {
    (source_potential_exact(k, k.centroid), 0.0)
}

/// Structure-of-arrays copy of the far-field data of all panels (centroid, area-weighted
/// normal, area, squared switch distances), for the branch-free one-point sweep over a row.
#[derive(Debug, Clone)]
pub struct FarTable {
    /// Centroid coordinates.
    pub cx: Vec<f64>,
    /// Centroid coordinates.
    pub cy: Vec<f64>,
    /// Centroid coordinates.
    pub cz: Vec<f64>,
    /// `A n` components.
    pub ax: Vec<f64>,
    /// `A n` components.
    pub ay: Vec<f64>,
    /// `A n` components.
    pub az: Vec<f64>,
    /// Areas.
    pub area: Vec<f64>,
    /// `(one_point d)^2`: at and beyond this squared distance the one-point rule is used.
    pub far2: Vec<f64>,
}

impl FarTable {
    /// Builds the table.
    pub fn new(kp: &[KPanel], ff: &FarField) -> FarTable {
        let col = |f: &dyn Fn(&KPanel) -> f64| kp.iter().map(f).collect::<Vec<f64>>();
        FarTable {
            cx: col(&|k| k.centroid.x),
            cy: col(&|k| k.centroid.y),
            cz: col(&|k| k.centroid.z),
            ax: col(&|k| k.area * k.normal.x),
            ay: col(&|k| k.area * k.normal.y),
            az: col(&|k| k.area * k.normal.z),
            area: col(&|k| k.area),
            far2: col(&|k| {
                let v = ff.one_point * k.diameter;
                if v.is_finite() {
                    v * v
                } else {
                    f64::INFINITY
                }
            }),
        }
    }

    /// Number of panels.
    pub fn len(&self) -> usize {
        self.cx.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.cx.is_empty()
    }

    /// Squared distance from `x` to centroid `j`.
    #[inline(always)]
    pub fn dist2(&self, j: usize, x: DVec3) -> f64 {
        let (dx, dy, dz) = (self.cx[j] - x.x, self.cy[j] - x.y, self.cz[j] - x.z);
        dx * dx + dy * dy + dz * dz
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tilted, non-symmetric planar quad.
    fn test_panel() -> KPanel {
        let rot = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.5, 0.9);
        let v: Vec<DVec3> = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.2, -0.1, 0.0),
            DVec3::new(1.0, 0.8, 0.0),
            DVec3::new(-0.2, 0.7, 0.0),
        ]
        .iter()
        .map(|&p| rot * p + DVec3::new(0.3, 0.1, -0.2))
        .collect();
        let m = Mesh::new(v, &[[0, 1, 2, 3]]).unwrap();
        KPanel::new(&m, 0)
    }

    /// Brute-force reference: tensor Gauss-Legendre on each fan triangle (Duffy-collapsed
    /// square), with many points; accurate when x is not too close to the panel.
    fn brute(k: &KPanel, x: DVec3) -> (f64, DVec3, f64) {
        // Gauss-Legendre nodes and weights on [0, 1] (the crate's one generator).
        let (nodes, weights): (Vec<f64>, Vec<f64>) = crate::axisym::numerics::gauss_legendre(64)
            .into_iter()
            .unzip();
        let (mut s, mut g, mut d) = (0.0, DVec3::ZERO, 0.0);
        for tri in 1..k.n - 1 {
            let (a, b, c) = (k.q[0], k.q[tri], k.q[tri + 1]);
            let j2 = (b - a).cross(c - a).length();
            for (u, wu) in nodes.iter().zip(&weights) {
                for (v, wv) in nodes.iter().zip(&weights) {
                    // Duffy map: (u, v) in [0,1]^2 -> a + u (b - a) + u v (c - b).
                    let y = a + (b - a) * *u + (c - b) * (*u * *v);
                    let w = wu * wv * u * j2;
                    let r = y - x;
                    let l = r.length();
                    s += w / l;
                    g += w * r / (l * l * l);
                    d += w * r.dot(k.normal) / (l * l * l);
                }
            }
        }
        (-s / FOUR_PI, -g / FOUR_PI, d / FOUR_PI)
    }

    #[test]
    fn exact_formulas_match_brute_force_quadrature() {
        let k = test_panel();
        let c = k.centroid;
        let pts = [
            c + 0.7 * k.normal,
            c - 0.3 * k.normal + 0.2 * k.t[0],
            c + 2.0 * k.normal + 1.5 * k.m[1],
            c + 0.2 * k.normal + 1.3 * k.m[2],
            c - 0.5 * k.normal - 0.9 * k.m[3] + 0.4 * k.t[3],
            c + DVec3::new(3.0, -2.0, 1.0),
        ];
        for x in pts {
            let (s, g) = source_potential_gradient_exact(&k, x);
            let d = doublet_potential_exact(&k, x);
            let (sb, gb, db) = brute(&k, x);
            assert!((s - sb).abs() < 1e-9 * sb.abs(), "S {s} vs {sb} at {x}");
            assert!((g - gb).length() < 1e-8 * gb.length(), "grad {g} vs {gb}");
            assert!((d - db).abs() < 1e-8 * db.abs().max(1e-3), "D {d} vs {db}");
            // Numerical gradient of the exact potential.
            let h = 1e-6;
            let mut gn = DVec3::ZERO;
            for (axis, e) in [DVec3::X, DVec3::Y, DVec3::Z].iter().enumerate() {
                let dv = (source_potential_exact(&k, x + *e * h)
                    - source_potential_exact(&k, x - *e * h))
                    / (2.0 * h);
                gn[axis] = dv;
            }
            assert!((gn - g).length() < 1e-7 * g.length());
        }
    }

    #[test]
    fn self_potential_of_a_square_is_known() {
        // Unit square, centre: integral dS / r = 4 ln(1 + sqrt 2) * ... For a square of side s,
        // the centre value is 4 s ln(1 + sqrt 2) (e.g. Katz & Plotkin 2001, eq. 10.95 limit).
        let v = vec![
            DVec3::new(-0.5, -0.5, 0.0),
            DVec3::new(0.5, -0.5, 0.0),
            DVec3::new(0.5, 0.5, 0.0),
            DVec3::new(-0.5, 0.5, 0.0),
        ];
        let m = Mesh::new(v, &[[0, 1, 2, 3]]).unwrap();
        let k = KPanel::new(&m, 0);
        let (s, d) = self_influence(&k);
        let expect = -4.0 * (1.0 + 2f64.sqrt()).ln() / FOUR_PI;
        assert!((s - expect).abs() < 1e-14, "{s} vs {expect}");
        assert_eq!(d, 0.0);
        // Limit of the normal gradient from the front side is +1/2 (source jump).
        let (_, g) = source_potential_gradient_exact(&k, DVec3::new(0.01, 0.02, 1e-9));
        assert!((g.z - 0.5).abs() < 1e-6, "{}", g.z);
        let (_, g) = source_potential_gradient_exact(&k, DVec3::new(0.01, 0.02, -1e-9));
        assert!((g.z + 0.5).abs() < 1e-6, "{}", g.z);
    }

    #[test]
    fn far_field_rules_are_accurate_beyond_their_thresholds() {
        let k = test_panel();
        let ff = FarField::default();
        for (ratio, tol) in [(ff.gauss * 1.01, 2e-3), (ff.one_point * 1.01, 4e-3)] {
            for dir in [k.normal, k.m[0], (k.normal + k.m[1]).normalize()] {
                let x = k.centroid + dir * ratio * k.diameter;
                let (s, d) = influence(&k, x, &ff);
                let (se, de) = (
                    source_potential_exact(&k, x),
                    doublet_potential_exact(&k, x),
                );
                assert!((s - se).abs() < tol * se.abs(), "S ratio {ratio}: {s} {se}");
                // The doublet can vanish in-plane: compare with the 1/R^2 scale.
                let scale = k.area / (FOUR_PI * (ratio * k.diameter).powi(2));
                assert!((d - de).abs() < tol * scale, "D ratio {ratio}: {d} {de}");
            }
        }
    }
}
