//! Butcher's rooted-tree order conditions, for any order: a method (A, b, c) has order p when
//! Σᵢ bᵢ Φᵢ(t) = 1/γ(t) for every rooted tree t with at most p vertices.
//!
//! The elementary weight of the tree t = [t₁, …, tₘ] (a root with subtrees tₖ) at stage i is
//! Φᵢ(t) = Πₖ Σⱼ aᵢⱼ Φⱼ(tₖ), with Φᵢ(•) = 1 for the single vertex, and its density is
//! γ(t) = |t| Πₖ γ(tₖ) (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.2). The same conditions with
//! weights bᵢ(θ) and right-hand side θ^|t|/γ(t) check a continuous extension at θ.
//!
//! Analysis code: it allocates freely.

/// All rooted trees with at most `max_order` vertices, each as the sorted list of its subtrees' indices in
/// the returned vector (the single vertex is the empty list), ordered by number of vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct Trees {
    /// Children of each tree, as indices into this list (non-decreasing).
    pub children: Vec<Vec<usize>>,
    /// Number of vertices |t| of each tree.
    pub order: Vec<u32>,
    /// Density γ(t).
    pub gamma: Vec<f64>,
}

impl Trees {
    /// Every rooted tree up to `max_order` vertices (1, 1, 2, 4, 9, 20, 48, 115, … of each order).
    pub fn up_to(max_order: u32) -> Self {
        let mut t = Trees {
            children: Vec::new(),
            order: Vec::new(),
            gamma: Vec::new(),
        };
        for n in 1..=max_order {
            // A tree of order n is a root with a multiset of smaller trees of total order n − 1; listing
            // the subtree indices in non-decreasing order makes each multiset appear once.
            let mut found = Vec::new();
            let mut stack = Vec::new();
            multisets(&t, n - 1, 0, &mut stack, &mut found);
            for ch in found {
                let g = n as f64 * ch.iter().map(|&k| t.gamma[k]).product::<f64>();
                t.children.push(ch);
                t.order.push(n);
                t.gamma.push(g);
            }
        }
        t
    }

    /// Number of trees.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// `true` when there is no tree (max_order 0).
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Φᵢ(t) for every tree (rows) and stage i (columns), for the s×s row-major matrix `a`.
    pub fn elementary_weights(&self, a: &[f64], s: usize) -> Vec<Vec<f64>> {
        let mut phi: Vec<Vec<f64>> = Vec::with_capacity(self.len());
        for ch in &self.children {
            let mut v = vec![1.0; s];
            for &k in ch {
                for i in 0..s {
                    let ak: f64 = (0..s).map(|j| a[i * s + j] * phi[k][j]).sum();
                    v[i] *= ak;
                }
            }
            phi.push(v);
        }
        phi
    }
}

fn multisets(t: &Trees, rem: u32, min: usize, stack: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    if rem == 0 {
        out.push(stack.clone());
        return;
    }
    for k in min..t.len() {
        if t.order[k] > rem {
            break;
        }
        stack.push(k);
        multisets(t, rem - t.order[k], k, stack, out);
        stack.pop();
    }
}

/// One order condition's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Index of the tree in [`Trees`].
    pub tree: usize,
    /// Its order |t|.
    pub order: u32,
    /// Σ bᵢ Φᵢ(t) − θ^|t|/γ(t).
    pub residual: f64,
    /// Σ |bᵢ Φᵢ(t)| + θ^|t|/γ(t): the size of the terms, to judge the residual against rounding.
    pub scale: f64,
}

/// The residuals of every condition up to `max_order` for weights `b` (length s) on the matrix `a` (s×s,
/// row-major), at θ (use θ = 1 for the step's weights).
pub fn residuals(a: &[f64], b: &[f64], theta: f64, max_order: u32) -> Vec<Residual> {
    let s = b.len();
    let trees = Trees::up_to(max_order);
    let phi = trees.elementary_weights(a, s);
    (0..trees.len())
        .map(|k| {
            let target = theta.powi(trees.order[k] as i32) / trees.gamma[k];
            let sum: f64 = (0..s).map(|i| b[i] * phi[k][i]).sum();
            let scale: f64 = (0..s).map(|i| (b[i] * phi[k][i]).abs()).sum::<f64>() + target.abs();
            Residual {
                tree: k,
                order: trees.order[k],
                residual: sum - target,
                scale,
            }
        })
        .collect()
}

/// The largest order p ≤ `max_order` such that every condition up to p holds to a relative tolerance `tol`
/// (|residual| ≤ tol · scale).
pub fn satisfied_order(a: &[f64], b: &[f64], theta: f64, max_order: u32, tol: f64) -> u32 {
    let r = residuals(a, b, theta, max_order);
    let mut p = max_order;
    for x in &r {
        if x.residual.abs() > tol * x.scale && x.order - 1 < p {
            p = x.order - 1;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_counts_match_the_known_sequence() {
        let t = Trees::up_to(8);
        let count = |n| t.order.iter().filter(|&&o| o == n).count();
        let got: Vec<usize> = (1..=8).map(count).collect();
        assert_eq!(got, vec![1, 1, 2, 4, 9, 20, 48, 115]);
    }

    #[test]
    fn rk4_has_order_four_exactly() {
        let a = [
            0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ];
        let b = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
        assert_eq!(satisfied_order(&a, &b, 1.0, 6, 1e-14), 4);
        let mut bad = b;
        bad[1] += 1e-9;
        assert_eq!(satisfied_order(&a, &bad, 1.0, 6, 1e-14), 0);
    }
}
