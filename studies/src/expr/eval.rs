//! Evaluation and symbolic differentiation of a parsed expression, both one loop over the arena.

use super::parse::{F1, F2, Node};

/// A compiled expression: the arena with variables resolved to slots of a frame (see
/// [`super::ExprProblem`] for the frame's layout).
#[derive(Debug, Clone)]
pub struct Expr {
    nodes: Vec<Node>,
}

impl Expr {
    /// An expression of nodes whose `Var`s are frame slots.
    pub(crate) fn new(nodes: Vec<Node>) -> Self {
        debug_assert!(!nodes.is_empty());
        Expr { nodes }
    }

    /// The number of nodes (what evaluation costs).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Never true: a parsed expression has a root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// `true` when the expression reads frame slot `slot`.
    pub fn uses(&self, slot: usize) -> bool {
        self.nodes.contains(&Node::Var(slot))
    }

    /// The value on `frame`, with `vals` as scratch (resized to the arena; no allocation once it fits).
    /// Domain errors give NaN, as IEEE arithmetic does.
    pub fn eval(&self, frame: &[f64], vals: &mut Vec<f64>) -> f64 {
        if vals.len() < self.nodes.len() {
            vals.resize(self.nodes.len(), 0.0);
        }
        for (i, n) in self.nodes.iter().enumerate() {
            let v = |k: u32| vals[k as usize];
            let x = match *n {
                Node::Num(x) => x,
                Node::Var(s) => frame[s],
                Node::Neg(a) => -v(a),
                Node::Add(a, b) => v(a) + v(b),
                Node::Sub(a, b) => v(a) - v(b),
                Node::Mul(a, b) => v(a) * v(b),
                Node::Div(a, b) => v(a) / v(b),
                Node::Pow(a, b) => v(a).powf(v(b)),
                Node::Call1(f, a) => call1(f, v(a)),
                Node::Call2(f, a, b) => match f {
                    F2::Atan2 => v(a).atan2(v(b)),
                    F2::Min => v(a).min(v(b)),
                    F2::Max => v(a).max(v(b)),
                },
                Node::IfLe(a, b, c, d) => {
                    if v(a) <= v(b) {
                        v(c)
                    } else {
                        v(d)
                    }
                }
            };
            vals[i] = x;
        }
        vals[self.nodes.len() - 1]
    }

    /// ∂/∂(frame slot `slot`), with every other slot held constant (so parameters and t are constants when
    /// differentiating by a state variable); `None` when the derivative is identically zero. Each node adds a
    /// bounded number of nodes, so the result is linear in the expression's size.
    pub fn derivative(&self, slot: usize) -> Option<Expr> {
        let mut out = self.nodes.clone();
        let mut d: Vec<Option<u32>> = Vec::with_capacity(self.nodes.len());
        let push = |out: &mut Vec<Node>, n: Node| {
            out.push(n);
            (out.len() - 1) as u32
        };
        for (i, n) in self.nodes.iter().enumerate() {
            let me = i as u32;
            let di = match *n {
                Node::Num(_) => None,
                Node::Var(s) => (s == slot).then(|| push(&mut out, Node::Num(1.0))),
                Node::Neg(a) => d[a as usize].map(|x| push(&mut out, Node::Neg(x))),
                Node::Add(a, b) => match (d[a as usize], d[b as usize]) {
                    (Some(x), Some(y)) => Some(push(&mut out, Node::Add(x, y))),
                    (x, y) => x.or(y),
                },
                Node::Sub(a, b) => match (d[a as usize], d[b as usize]) {
                    (Some(x), Some(y)) => Some(push(&mut out, Node::Sub(x, y))),
                    (x, None) => x,
                    (None, Some(y)) => Some(push(&mut out, Node::Neg(y))),
                },
                Node::Mul(a, b) => {
                    let l = d[a as usize].map(|x| push(&mut out, Node::Mul(x, b)));
                    let r = d[b as usize].map(|y| push(&mut out, Node::Mul(a, y)));
                    match (l, r) {
                        (Some(l), Some(r)) => Some(push(&mut out, Node::Add(l, r))),
                        (l, r) => l.or(r),
                    }
                }
                Node::Div(a, b) => {
                    let l = d[a as usize].map(|x| push(&mut out, Node::Div(x, b)));
                    let r = d[b as usize].map(|y| {
                        let num = push(&mut out, Node::Mul(a, y));
                        let den = push(&mut out, Node::Mul(b, b));
                        push(&mut out, Node::Div(num, den))
                    });
                    match (l, r) {
                        (Some(l), Some(r)) => Some(push(&mut out, Node::Sub(l, r))),
                        (l, None) => l,
                        (None, Some(r)) => Some(push(&mut out, Node::Neg(r))),
                    }
                }
                Node::Pow(a, b) => match (d[a as usize], d[b as usize]) {
                    (None, None) => None,
                    // A constant exponent: b·a^(b−1)·a′.
                    (Some(x), None) => {
                        let one = push(&mut out, Node::Num(1.0));
                        let bm1 = push(&mut out, Node::Sub(b, one));
                        let p = push(&mut out, Node::Pow(a, bm1));
                        let bp = push(&mut out, Node::Mul(b, p));
                        Some(push(&mut out, Node::Mul(bp, x)))
                    }
                    // a^b·(b′·ln a + b·a′/a).
                    (x, Some(y)) => {
                        let ln = push(&mut out, Node::Call1(F1::Ln, a));
                        let mut s = push(&mut out, Node::Mul(y, ln));
                        if let Some(x) = x {
                            let bx = push(&mut out, Node::Mul(b, x));
                            let q = push(&mut out, Node::Div(bx, a));
                            s = push(&mut out, Node::Add(s, q));
                        }
                        Some(push(&mut out, Node::Mul(me, s)))
                    }
                },
                Node::Call1(f, a) => d[a as usize].and_then(|x| {
                    let g = outer_derivative(&mut out, f, a, me)?;
                    Some(match g {
                        Some(g) => push(&mut out, Node::Mul(g, x)),
                        None => x,
                    })
                }),
                Node::Call2(f, a, b) => {
                    let (da, db) = (d[a as usize], d[b as usize]);
                    if da.is_none() && db.is_none() {
                        None
                    } else {
                        let zero = push(&mut out, Node::Num(0.0));
                        let (x, y) = (da.unwrap_or(zero), db.unwrap_or(zero));
                        Some(match f {
                            F2::Min => push(&mut out, Node::IfLe(a, b, x, y)),
                            F2::Max => push(&mut out, Node::IfLe(a, b, y, x)),
                            // atan2(a, b)′ = (b·a′ − a·b′)/(a² + b²).
                            F2::Atan2 => {
                                let p = push(&mut out, Node::Mul(b, x));
                                let q = push(&mut out, Node::Mul(a, y));
                                let num = push(&mut out, Node::Sub(p, q));
                                let aa = push(&mut out, Node::Mul(a, a));
                                let bb = push(&mut out, Node::Mul(b, b));
                                let den = push(&mut out, Node::Add(aa, bb));
                                push(&mut out, Node::Div(num, den))
                            }
                        })
                    }
                }
                Node::IfLe(a, b, c, e) => {
                    let (dc, de) = (d[c as usize], d[e as usize]);
                    if dc.is_none() && de.is_none() {
                        None
                    } else {
                        let zero = push(&mut out, Node::Num(0.0));
                        Some(push(
                            &mut out,
                            Node::IfLe(a, b, dc.unwrap_or(zero), de.unwrap_or(zero)),
                        ))
                    }
                }
            };
            d.push(di);
        }
        let root = d.last().copied().flatten()?;
        // The derivative's root must be last: a copy of it closes the arena.
        let r = out[root as usize];
        out.push(r);
        Some(Expr { nodes: out })
    }
}

/// f′(a) as a node (`me` is the node f(a)); `Some(None)` when f′ = 1, `None` when f′ = 0 (almost
/// everywhere: the steps sign, floor, ceil, round, trunc).
fn outer_derivative(out: &mut Vec<Node>, f: F1, a: u32, me: u32) -> Option<Option<u32>> {
    let mut push = |n: Node| {
        out.push(n);
        (out.len() - 1) as u32
    };
    let g = match f {
        F1::Sin => push(Node::Call1(F1::Cos, a)),
        F1::Cos => {
            let s = push(Node::Call1(F1::Sin, a));
            push(Node::Neg(s))
        }
        F1::Tan => {
            let one = push(Node::Num(1.0));
            let c = push(Node::Call1(F1::Cos, a));
            let cc = push(Node::Mul(c, c));
            push(Node::Div(one, cc))
        }
        F1::Asin | F1::Acos => {
            let one = push(Node::Num(1.0));
            let aa = push(Node::Mul(a, a));
            let r = push(Node::Sub(one, aa));
            let s = push(Node::Call1(F1::Sqrt, r));
            let q = push(Node::Div(one, s));
            if f == F1::Acos { push(Node::Neg(q)) } else { q }
        }
        F1::Atan | F1::Atanh => {
            let one = push(Node::Num(1.0));
            let aa = push(Node::Mul(a, a));
            let r = push(if f == F1::Atan {
                Node::Add(one, aa)
            } else {
                Node::Sub(one, aa)
            });
            push(Node::Div(one, r))
        }
        F1::Sinh => push(Node::Call1(F1::Cosh, a)),
        F1::Cosh => push(Node::Call1(F1::Sinh, a)),
        F1::Tanh => {
            let one = push(Node::Num(1.0));
            let tt = push(Node::Mul(me, me));
            push(Node::Sub(one, tt))
        }
        F1::Asinh | F1::Acosh => {
            let one = push(Node::Num(1.0));
            let aa = push(Node::Mul(a, a));
            let r = push(if f == F1::Asinh {
                Node::Add(aa, one)
            } else {
                Node::Sub(aa, one)
            });
            let s = push(Node::Call1(F1::Sqrt, r));
            push(Node::Div(one, s))
        }
        F1::Exp => me,
        F1::Ln | F1::Log10 | F1::Log2 => {
            let one = push(Node::Num(1.0));
            let den = match f {
                F1::Ln => a,
                F1::Log10 => {
                    let l = push(Node::Num(std::f64::consts::LN_10));
                    push(Node::Mul(a, l))
                }
                _ => {
                    let l = push(Node::Num(std::f64::consts::LN_2));
                    push(Node::Mul(a, l))
                }
            };
            push(Node::Div(one, den))
        }
        F1::Sqrt => {
            let half = push(Node::Num(0.5));
            push(Node::Div(half, me))
        }
        F1::Cbrt => {
            let three = push(Node::Num(3.0));
            let den = push(Node::Mul(three, a));
            push(Node::Div(me, den))
        }
        F1::Abs => push(Node::Call1(F1::Sign, a)),
        F1::Fract => return Some(None),
        F1::Sign | F1::Floor | F1::Ceil | F1::Round | F1::Trunc => return None,
    };
    Some(Some(g))
}

fn call1(f: F1, x: f64) -> f64 {
    match f {
        F1::Sin => x.sin(),
        F1::Cos => x.cos(),
        F1::Tan => x.tan(),
        F1::Asin => x.asin(),
        F1::Acos => x.acos(),
        F1::Atan => x.atan(),
        F1::Sinh => x.sinh(),
        F1::Cosh => x.cosh(),
        F1::Tanh => x.tanh(),
        F1::Asinh => x.asinh(),
        F1::Acosh => x.acosh(),
        F1::Atanh => x.atanh(),
        F1::Exp => x.exp(),
        F1::Ln => x.ln(),
        F1::Log10 => x.log10(),
        F1::Log2 => x.log2(),
        F1::Sqrt => x.sqrt(),
        F1::Cbrt => x.cbrt(),
        F1::Abs => x.abs(),
        // sign(0) = 0 (f64::signum gives ±1 for ±0).
        F1::Sign => {
            if x == 0.0 {
                0.0
            } else {
                x.signum()
            }
        }
        F1::Floor => x.floor(),
        F1::Ceil => x.ceil(),
        F1::Round => x.round(),
        F1::Trunc => x.trunc(),
        F1::Fract => x.fract(),
    }
}
