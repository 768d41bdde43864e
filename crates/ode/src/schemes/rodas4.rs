//! RODAS4: Hairer and Wanner's L-stable, stiffly accurate Rosenbrock method of order 4 with an embedded
//! method of order 3, six stages (two of them only for the embedded estimate and stiff accuracy).
//!
//! Source: E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed. (1996), §VI.4,
//! Table 4.2 ("RODAS"), in the transformed form of §IV.7 (7.17)–(7.18) used by Hairer's `rodas.f`
//! (subroutine ROCOE, METH = 1): stage variables uᵢ with a = αΓ⁻¹, C = diag(γ⁻¹) − Γ⁻¹, m = bᵀΓ⁻¹. The
//! signs of the time-derivative coefficients dᵢ are those of `rodas.f`: d₄ = −0.0362…. Some copies print
//! +0.0362, which is invisible on autonomous problems; measured here on the non-autonomous Riccati equation
//! of the zoo, the observed order is 3.91 with −0.0362 and 1.03 with +0.0362 (`tests/tests/it/rosenbrock.rs`).
#![allow(clippy::excessive_precision)] // the constants are printed to the digits of the source

use super::Scheme;
use super::registry::{Family, SchemeInfo};
use crate::tableau_rosenbrock::RosenbrockTableau;

/// Kebab-case name.
pub const NAME: &str = "rodas4";

/// Order of the solution.
pub const ORDER: u32 = 4;

/// The scheme's entry in the [registry](super::registry).
pub const INFO: SchemeInfo = SchemeInfo {
    name: NAME,
    family: Family::Rosenbrock,
    order: ORDER,
    adaptive: true,
    symplectic: false,
    summary: "RODAS4: L-stable Rosenbrock method of order 4(3), Hairer's rodas.f",
    stiffness_bound: None,
    fast: None,
    build: || Scheme::Rosenbrock(TABLEAU),
};

const A51: f64 = 0.1221224509226641e+01;
const A52: f64 = 0.6019134481288629e+01;
const A53: f64 = 0.1253708332932087e+02;
const A54: f64 = -0.6878860361058950e+00;

/// The coefficients, row-major lower-triangular `a` and `c` (6×6, zero on and above the diagonal).
pub static TABLEAU: RosenbrockTableau = RosenbrockTableau {
    name: NAME,
    order: ORDER,
    embedded_order: 3,
    stages: 6,
    gamma: 0.25,
    #[rustfmt::skip]
    a: &[
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.1544000000000000e+01, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.9466785280815826e+00, 0.2557011698983284e+00, 0.0, 0.0, 0.0, 0.0,
        0.3314825187068521e+01, 0.2896124015972201e+01, 0.9986419139977817e+00, 0.0, 0.0, 0.0,
        A51, A52, A53, A54, 0.0, 0.0,
        A51, A52, A53, A54, 1.0, 0.0,
    ],
    #[rustfmt::skip]
    c: &[
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        -0.5668800000000000e+01, 0.0, 0.0, 0.0, 0.0, 0.0,
        -0.2430093356833875e+01, -0.2063599157091915e+00, 0.0, 0.0, 0.0, 0.0,
        -0.1073529058151375e+00, -0.9594562251023355e+01, -0.2047028614809616e+02, 0.0, 0.0, 0.0,
        0.7496443313967647e+01, -0.1024680431464352e+02, -0.3399990352819905e+02, 0.1170890893206160e+02, 0.0, 0.0,
        0.8083246795921522e+01, -0.7981132988064893e+01, -0.3152159432874371e+02, 0.1631930543123136e+02, -0.6058818238834054e+01, 0.0,
    ],
    nodes: &[0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
    d: &[0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0],
    m: &[A51, A52, A53, A54, 1.0, 1.0],
    m_hat: &[A51, A52, A53, A54, 1.0, 0.0],
    // rodas.f, ROCOE (METH = 1): D21…D25 and D31…D35; the sixth stage does not enter the interpolant.
    #[rustfmt::skip]
    dense: Some(&[
        0.1012623508344586e+02, -0.7487995877610167e+01, -0.3480091861555747e+02, -0.7992771707568823e+01,
        0.1025137723295662e+01, 0.0,
        -0.6762803392801253e+00, 0.6087714651680015e+01, 0.1643084320892478e+02, 0.2476722511418386e+02,
        -0.6594389125716872e+01, 0.0,
    ]),
};
