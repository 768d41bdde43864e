//! Unit tests of the factorizations and of conjugate gradients, and of their agreement.

use super::*;

#[test]
fn solves_a_system_that_needs_pivoting() {
    // A zero in the (0, 0) position: LU without pivoting would divide by it.
    let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 1.0, 4.0]; // column-major
    let x_true = [1.0, -2.0, 0.5];
    let mut b = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            b[i] += a[i + 3 * j] * x_true[j];
        }
    }
    let x = solve(&a, &b).unwrap();
    for i in 0..3 {
        assert!((x[i] - x_true[i]).abs() < 1e-14, "{x:?}");
    }
}

#[test]
fn reports_singular_matrices() {
    let a = [1.0, 2.0, 2.0, 4.0];
    assert_eq!(solve(&a, &[1.0, 1.0]), Err(Singular { pivot: 1 }));
    assert!(solve(&[f64::NAN, 0.0, 0.0, 1.0], &[1.0, 1.0]).is_err());
    assert!(solve(&[0.0; 4], &[1.0, 1.0]).is_err());
}

#[test]
fn refactoring_reuses_storage() {
    let mut lu = DenseLu::new(2);
    for k in 1..4 {
        let d = k as f64;
        lu.matrix_mut().copy_from_slice(&[d, 0.0, 0.0, 2.0 * d]);
        lu.factor_in_place().unwrap();
        let mut b = [d, d];
        lu.solve_in_place(&mut b);
        assert_eq!(b, [1.0, 0.5]);
    }
}

#[test]
fn sparse_lu_matches_dense_and_reuses_its_symbolic_analysis() {
    use crate::Pattern;
    // A tridiagonal matrix plus a far corner entry (so the ordering has something to do).
    let n = 30;
    let mut entries = vec![(n - 1, 0), (0, n - 1)];
    for i in 0..n {
        entries.push((i, i));
        if i + 1 < n {
            entries.push((i + 1, i));
            entries.push((i, i + 1));
        }
    }
    let pat = Pattern::from_entries(n, &entries).unwrap();
    let mut sp = SparseLu::new(&pat).unwrap();
    for round in 0..2 {
        let scale = 1.0 + round as f64;
        let mut dense = DenseLu::new(n);
        {
            let v = sp.values_mut();
            for j in 0..n {
                for (k, &i) in pat.col(j).iter().enumerate() {
                    let x = if i == j {
                        4.0 * scale
                    } else {
                        -1.0 - 0.1 * (i + 2 * j) as f64 / n as f64
                    };
                    v[pat.col_ptr()[j] + k] = x;
                    dense.matrix_mut()[i + j * n] = x;
                }
            }
        }
        sp.factor_in_place().unwrap();
        dense.factor_in_place().unwrap();
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let (mut x1, mut x2) = (b.clone(), b.clone());
        sp.solve_in_place(&mut x1).unwrap();
        dense.solve_in_place(&mut x2);
        for i in 0..n {
            assert!(
                (x1[i] - x2[i]).abs() < 1e-13,
                "round {round}, {i}: {} vs {}",
                x1[i],
                x2[i]
            );
        }
    }
}

#[test]
fn structurally_singular_sparse_matrix_is_an_error() {
    use crate::Pattern;
    // Column 1 is empty: no pivot can be found for it.
    let pat = Pattern::from_entries(3, &[(0, 0), (2, 2), (1, 0)]).unwrap();
    let mut sp = SparseLu::new(&pat).unwrap();
    sp.values_mut().copy_from_slice(&[1.0, 2.0, 3.0]);
    assert!(sp.factor_in_place().is_err());
    // Structurally fine, numerically singular: [[1, 1], [1, 1]] fails at the factorization or the
    // solve, never with a silent non-finite answer.
    let mut sp = SparseLu::new(&Pattern::dense(2)).unwrap();
    sp.values_mut().copy_from_slice(&[1.0, 1.0, 1.0, 1.0]);
    let failed = match sp.factor_in_place() {
        Err(_) => true,
        Ok(()) => sp.solve_in_place(&mut [1.0, 2.0]).is_err(),
    };
    assert!(failed);
}

/// A random-ish SPD block matrix on a chain-plus-skip pattern: M + Σ springs' Laplacian blocks.
fn spd_blocks(nb: usize) -> BlockSparse3 {
    let pairs: Vec<(usize, usize)> = (0..nb - 1)
        .map(|i| (i, i + 1))
        .chain((0..nb - 3).map(|i| (i, i + 3)))
        .collect();
    let mut a = BlockSparse3::new(nb, &pairs).unwrap();
    for (k, &(i, j)) in pairs.iter().enumerate() {
        // k uuᵀ for a unit u varying with k: PSD, so the sum plus the diagonal is SPD.
        let t = k as f64 * 0.7;
        let u = [t.cos() * 0.6, t.sin() * 0.6, 0.8];
        let kk = 50.0 + 10.0 * (k % 5) as f64;
        let mut m = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                m[3 * r + c] = kk * u[r] * u[c];
            }
        }
        let (sii, sjj) = (a.diag_slot(i), a.diag_slot(j));
        let (sij, sji) = (a.slot(i, j).unwrap(), a.slot(j, i).unwrap());
        for e in 0..9 {
            a.blocks_mut()[sii][e] += m[e];
            a.blocks_mut()[sjj][e] += m[e];
            a.blocks_mut()[sij][e] -= m[e];
            a.blocks_mut()[sji][e] -= m[e];
        }
    }
    for i in 0..nb {
        let d = a.diag_slot(i);
        for r in 0..3 {
            a.blocks_mut()[d][4 * r] += 1.0;
        }
    }
    a
}

#[test]
fn cholesky_cg_and_dense_lu_agree_on_a_block_spd_system() {
    let nb = 40;
    let a = spd_blocks(nb);
    let n = 3 * nb;
    let b: Vec<f64> = (0..n).map(|i| ((i * 7) as f64).sin()).collect();
    let x_dense = solve(&a.to_dense(), &b).unwrap();
    // y = A x agrees with the dense product.
    let mut y = vec![0.0; n];
    a.mul_vec_into(&x_dense, &mut y);
    for i in 0..n {
        assert!((y[i] - b[i]).abs() < 1e-10, "{i}");
    }
    let (pat, map) = a.scalar_pattern(true);
    let mut chol = SparseCholesky::new(&pat).unwrap();
    a.gather_into(&map, chol.values_mut());
    chol.factor_in_place().unwrap();
    let mut x = b.clone();
    chol.solve_in_place(&mut x);
    let mut cg = BlockJacobiCg::new(nb);
    let mut x_cg = vec![0.0; n];
    let rep = cg.solve(&a, &b, &mut x_cg, 1e-12, 1000).unwrap();
    assert!(rep.iterations > 0 && rep.relative_residual <= 1e-12);
    let (fpat, fmap) = a.scalar_pattern(false);
    let mut lu = SparseLu::new(&fpat).unwrap();
    a.gather_into(&fmap, lu.values_mut());
    lu.factor_in_place().unwrap();
    let mut x_lu = b.clone();
    lu.solve_in_place(&mut x_lu).unwrap();
    let scale = x_dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..n {
        assert!((x[i] - x_dense[i]).abs() < 1e-10 * scale, "cholesky {i}");
        assert!((x_lu[i] - x_dense[i]).abs() < 1e-10 * scale, "lu {i}");
        assert!((x_cg[i] - x_dense[i]).abs() < 1e-8 * scale, "cg {i}");
    }
}

#[test]
fn single_precision_cholesky_preconditions_cg_to_double_precision() {
    let nb = 40;
    let a = spd_blocks(nb);
    let n = 3 * nb;
    let b: Vec<f64> = (0..n).map(|i| ((i * 7) as f64).sin()).collect();
    let x_dense = solve(&a.to_dense(), &b).unwrap();
    let (pat, map) = a.scalar_pattern(true);
    let mut single = SparseCholesky::new(&pat).unwrap().single_precision();
    assert!(single.is_single_precision());
    a.gather_into(&map, single.values_mut());
    single.factor_in_place().unwrap();
    // On its own the f32 factor is accurate only to about f32 rounding times the condition number …
    let mut x32 = b.clone();
    single.solve_in_place(&mut x32);
    let scale = x_dense.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err32 = x32
        .iter()
        .zip(&x_dense)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(err32 > 1e-12 * scale && err32 < 1e-3 * scale, "{err32}");
    // … as CG's preconditioner it gives the double-precision answer in a few iterations.
    let mut cg = BlockJacobiCg::new(nb);
    let mut x = vec![0.0; n];
    let rep = cg
        .solve_preconditioned(&a, &b, &mut x, 1e-13, 10, &mut |r, z| {
            z.copy_from_slice(r);
            single.solve_in_place(z);
        })
        .unwrap();
    assert!(rep.iterations <= 5, "{rep:?}");
    for i in 0..n {
        assert!((x[i] - x_dense[i]).abs() < 1e-11 * scale, "{i}");
    }
}

#[test]
fn indefinite_matrices_are_reported_by_cholesky_and_cg() {
    let nb = 10;
    let mut a = spd_blocks(nb);
    // Flip one diagonal entry far negative: an indefinite symmetric matrix.
    let d = a.diag_slot(4);
    a.blocks_mut()[d][0] = -1e4;
    let (pat, map) = a.scalar_pattern(true);
    let mut chol = SparseCholesky::new(&pat).unwrap();
    a.gather_into(&map, chol.values_mut());
    assert!(chol.factor_in_place().is_err());
    let mut cg = BlockJacobiCg::new(nb);
    let b = vec![1.0; 3 * nb];
    let mut x = vec![0.0; 3 * nb];
    assert!(matches!(
        cg.solve(&a, &b, &mut x, 1e-10, 500),
        Err(CgError::NotPositiveDefinite { .. })
    ));
    assert!(BlockSparse3::new(3, &[(0, 3)]).is_err());
}
