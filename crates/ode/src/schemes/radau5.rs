//! Radau IIA of order 5 (three stages, stiffly accurate, A- and L-stable), with the constants of the
//! transformed Newton iteration of Hairer's RADAU5 (Hairer and Wanner, *Solving ODEs II*, §IV.8, (8.16)–(8.20)
//! and Table 5.6 of §IV.5 for the tableau; the numerical T, T⁻¹ are those printed in `radau5.f`).
//!
//! A⁻¹ has one real eigenvalue γ and a complex pair α ± iβ; with T⁻¹A⁻¹T = diag(γ, [[α, −β], [β, α]])
//! the 3n-dimensional Newton system splits into one real and one complex n-dimensional system.
// The constants are printed to 20 digits as in radau5.f; they round to the nearest f64.
#![allow(clippy::excessive_precision)]

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::ButcherTableau;

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: "radau5",
    family: Family::ImplicitRungeKutta,
    order: 5,
    adaptive: true,
    symplectic: false,
    summary: "Radau IIA of order 5, three stages, L-stable: Hairer's RADAU5",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Radau5,
};

/// √6.
fn sq6() -> f64 {
    6f64.sqrt()
}

/// Nodes c = ((4 − √6)/10, (4 + √6)/10, 1).
pub fn nodes() -> [f64; 3] {
    [(4.0 - sq6()) / 10.0, (4.0 + sq6()) / 10.0, 1.0]
}

/// The Runge–Kutta matrix A (row-major); its last row is b (stiffly accurate).
pub fn a() -> [[f64; 3]; 3] {
    let s = sq6();
    [
        [
            (88.0 - 7.0 * s) / 360.0,
            (296.0 - 169.0 * s) / 1800.0,
            (-2.0 + 3.0 * s) / 225.0,
        ],
        [
            (296.0 + 169.0 * s) / 1800.0,
            (88.0 + 7.0 * s) / 360.0,
            (-2.0 - 3.0 * s) / 225.0,
        ],
        [(16.0 - s) / 36.0, (16.0 + s) / 36.0, 1.0 / 9.0],
    ]
}

/// The eigenvalues of A⁻¹: (γ, α, β) with γ real and α ± iβ the complex pair (closed forms of `radau5.f`).
pub fn eigenvalues() -> (f64, f64, f64) {
    let (c81, c9) = (81f64.cbrt(), 9f64.cbrt());
    // Eigenvalues of A: the real one and the complex pair, then inverted.
    let gamma = 30.0 / (6.0 + c81 - c9);
    let alph = (12.0 - c81 + c9) / 60.0;
    let beta = (c81 + c9) * 3f64.sqrt() / 60.0;
    let cno = alph * alph + beta * beta;
    (gamma, alph / cno, beta / cno)
}

/// The transformation T (row-major), columns: the real eigenvector, then the real and imaginary parts of
/// the complex one.
pub const T: [[f64; 3]; 3] = [
    [
        9.1232394870892942792e-02,
        -0.14125529502095420843,
        -3.0029194105147424492e-02,
    ],
    [
        0.24171793270710701896,
        0.20412935229379993199,
        0.38294211275726193779,
    ],
    [0.96604818261509293619, 1.0, 0.0],
];

/// T⁻¹ (row-major).
pub const TI: [[f64; 3]; 3] = [
    [
        4.3255798900631553510,
        0.33919925181580986954,
        0.54177053993587487119,
    ],
    [
        -4.1787185915519047273,
        -0.32768282076106238708,
        0.47662355450055045196,
    ],
    [
        -0.50287263494578687595,
        2.5719269498556054292,
        -0.59603920482822492497,
    ],
];

/// The weights of the embedded error estimate (Hairer's DD1, DD2, DD3 of `radau5.f`): err is
/// (γ/h − J)⁻¹ (f(t, y) + Σ ddᵢ Zᵢ / h).
pub fn error_weights() -> [f64; 3] {
    let s = sq6();
    [-(13.0 + 7.0 * s) / 3.0, (-13.0 + 7.0 * s) / 3.0, -1.0 / 3.0]
}

/// The Butcher tableau (for the stability function and the order conditions; allocates).
pub fn tableau() -> ButcherTableau {
    let a = a();
    ButcherTableau::new(
        "radau5",
        5,
        a.iter().map(|r| r.to_vec()).collect(),
        a[2].to_vec(),
        nodes().to_vec(),
    )
    .expect("the Radau IIA tableau is well formed")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inv3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let (a, b) = ((j + 1) % 3, (j + 2) % 3);
                let (c, d) = ((i + 1) % 3, (i + 2) % 3);
                r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
            }
        }
        r
    }

    fn mul(x: [[f64; 3]; 3], y: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut r = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                r[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        r
    }

    #[test]
    fn t_block_diagonalises_a_inverse() {
        let (g, al, be) = eigenvalues();
        let lam = mul(mul(TI, inv3(a())), T);
        let want = [[g, 0.0, 0.0], [0.0, al, -be], [0.0, be, al]];
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (lam[i][j] - want[i][j]).abs() < 1e-12 * g,
                    "T⁻¹A⁻¹T[{i}][{j}] = {}, want {}",
                    lam[i][j],
                    want[i][j]
                );
            }
        }
        let id = mul(TI, T);
        for (i, row) in id.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((v - e).abs() < 1e-14, "T⁻¹T[{i}][{j}] = {v}");
            }
        }
    }

    #[test]
    fn tableau_has_order_five_and_is_stiffly_accurate() {
        let t = tableau();
        assert_eq!(&t.b[..], &a()[2][..]);
        // Row sums are the nodes, and the quadrature is exact up to degree 4 (order 5 needs B(5)).
        let c = nodes();
        for (i, row) in a().iter().enumerate() {
            assert!((row.iter().sum::<f64>() - c[i]).abs() < 1e-15);
        }
        for k in 1..=5 {
            let q: f64 = (0..3).map(|i| a()[2][i] * c[i].powi(k - 1)).sum();
            assert!((q - 1.0 / f64::from(k)).abs() < 1e-14, "B({k}): {q}");
        }
    }
}
