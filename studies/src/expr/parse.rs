//! The expression language's parser: a precedence-climbing parser into a flat arena whose nodes come after
//! their operands, so evaluation and differentiation are loops, never recursion (a 10,000-term sum is a chain
//! 10,000 deep, which recursive walks overflow the stack on). Only nesting (parentheses, signs, powers)
//! recurses, and it is bounded by [`MAX_DEPTH`].

use super::ExprError;

/// The longest expression accepted, in bytes (budgeted before anything is parsed).
pub const MAX_LEN: usize = 100_000;
/// The deepest nesting of parentheses, signs and powers accepted.
pub const MAX_DEPTH: usize = 100;

/// Functions of one argument (each variant is the function of that name in [`FUNCTIONS`]).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F1 {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Exp,
    Ln,
    Log10,
    Log2,
    Sqrt,
    Cbrt,
    Abs,
    Sign,
    Floor,
    Ceil,
    Round,
    Trunc,
    Fract,
}

/// Functions of two arguments (`atan2(y, x)`, `min`, `max`).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F2 {
    Atan2,
    Min,
    Max,
}

/// The functions by name (`log` is the natural logarithm and `signum` the same as `sign`: the names the
/// earlier exmex-based parser accepted keep working).
pub const FUNCTIONS: &[(&str, Fun)] = &[
    ("sin", Fun::One(F1::Sin)),
    ("cos", Fun::One(F1::Cos)),
    ("tan", Fun::One(F1::Tan)),
    ("asin", Fun::One(F1::Asin)),
    ("acos", Fun::One(F1::Acos)),
    ("atan", Fun::One(F1::Atan)),
    ("atan2", Fun::Two(F2::Atan2)),
    ("sinh", Fun::One(F1::Sinh)),
    ("cosh", Fun::One(F1::Cosh)),
    ("tanh", Fun::One(F1::Tanh)),
    ("asinh", Fun::One(F1::Asinh)),
    ("acosh", Fun::One(F1::Acosh)),
    ("atanh", Fun::One(F1::Atanh)),
    ("exp", Fun::One(F1::Exp)),
    ("ln", Fun::One(F1::Ln)),
    ("log", Fun::One(F1::Ln)),
    ("log10", Fun::One(F1::Log10)),
    ("log2", Fun::One(F1::Log2)),
    ("sqrt", Fun::One(F1::Sqrt)),
    ("cbrt", Fun::One(F1::Cbrt)),
    ("abs", Fun::One(F1::Abs)),
    ("sign", Fun::One(F1::Sign)),
    ("signum", Fun::One(F1::Sign)),
    ("floor", Fun::One(F1::Floor)),
    ("ceil", Fun::One(F1::Ceil)),
    ("round", Fun::One(F1::Round)),
    ("trunc", Fun::One(F1::Trunc)),
    ("fract", Fun::One(F1::Fract)),
    ("min", Fun::Two(F2::Min)),
    ("max", Fun::Two(F2::Max)),
];

/// A function of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fun {
    /// One argument.
    One(F1),
    /// Two arguments, comma-separated.
    Two(F2),
}

/// The constants by name.
pub const CONSTANTS: &[(&str, f64)] = &[
    ("pi", std::f64::consts::PI),
    ("PI", std::f64::consts::PI),
    ("π", std::f64::consts::PI),
    ("e", std::f64::consts::E),
    ("E", std::f64::consts::E),
    ("tau", std::f64::consts::TAU),
    ("TAU", std::f64::consts::TAU),
    ("τ", std::f64::consts::TAU),
];

/// The names an expression cannot give a variable or parameter: `t`, the constants and the functions.
pub fn reserved(name: &str) -> bool {
    name == "t"
        || CONSTANTS.iter().any(|(n, _)| *n == name)
        || FUNCTIONS.iter().any(|(n, _)| *n == name)
}

/// `true` for a name made of letters, digits and `_`, not starting with a digit.
pub fn is_identifier(name: &str) -> bool {
    name.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_alphanumeric() || c == '_')
}

/// One node of the arena; operands are indices of earlier nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Node {
    /// A number.
    Num(f64),
    /// A variable: before resolution the index in [`Parsed::names`], after it a slot of the frame.
    Var(usize),
    /// −a.
    Neg(u32),
    /// a + b.
    Add(u32, u32),
    /// a − b.
    Sub(u32, u32),
    /// a · b.
    Mul(u32, u32),
    /// a / b.
    Div(u32, u32),
    /// a ^ b.
    Pow(u32, u32),
    /// f(a).
    Call1(F1, u32),
    /// f(a, b).
    Call2(F2, u32, u32),
    /// c if a ≤ b else d (the derivative of min and max).
    IfLe(u32, u32, u32, u32),
}

/// A parsed expression: the arena (its root last) and the names it uses, each with its first byte offset.
#[derive(Debug, Clone)]
pub struct Parsed {
    /// Nodes, operands before the nodes using them; the root is the last.
    pub nodes: Vec<Node>,
    /// Variable names in order of first use, with the byte offset of that use.
    pub names: Vec<(String, usize)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Ident(&'a str),
    Op(char),
    Open,
    Close,
    Comma,
    End,
}

/// The length of the numeric literal at the start of `b`, if there is one: digits with at most one dot
/// (`2`, `2.`, `.5`) and an optional exponent that needs digits (`1e6`, `1.5e-3`, `3E+7`; in `2e` the `e`
/// is no exponent).
pub fn number_len(b: &[u8]) -> Option<usize> {
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut i = digits(0);
    if b.get(i) == Some(&b'.') {
        i += 1 + digits(i + 1);
    }
    // A lone "." is no number.
    if i == 0 || (i == 1 && b[0] == b'.') {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let exp = digits(i + 1 + sign);
        if exp > 0 {
            i += 1 + sign + exp;
        }
    }
    Some(i)
}

struct Parser<'a> {
    src: &'a str,
    pos: usize,
    /// The current token and its byte offset.
    tok: Tok<'a>,
    at: usize,
    depth: usize,
    out: Parsed,
}

fn err(at: usize, what: impl Into<String>) -> ExprError {
    ExprError {
        at,
        what: what.into(),
        hint: None,
    }
}

fn describe(t: Tok<'_>, src: &str, at: usize) -> String {
    match t {
        Tok::End => "the end".into(),
        Tok::Num(_) => {
            let n = number_len(&src.as_bytes()[at..]).unwrap_or(1);
            format!("'{}'", &src[at..at + n])
        }
        Tok::Ident(s) => format!("'{s}'"),
        Tok::Op(c) => format!("'{c}'"),
        Tok::Open => "'('".into(),
        Tok::Close => "')'".into(),
        Tok::Comma => "','".into(),
    }
}

impl<'a> Parser<'a> {
    /// Reads the next token into `tok`/`at`.
    fn advance(&mut self) -> Result<(), ExprError> {
        let b = self.src.as_bytes();
        while let Some(c) = self.src[self.pos..].chars().next() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
        self.at = self.pos;
        let Some(c) = self.src[self.pos..].chars().next() else {
            self.tok = Tok::End;
            return Ok(());
        };
        self.tok = if let Some(n) = number_len(&b[self.pos..]) {
            let text = &self.src[self.pos..self.pos + n];
            if b.get(self.pos + n) == Some(&b'.') {
                let more = number_len(&b[self.pos + n + 1..]).unwrap_or(0);
                return Err(err(
                    self.pos,
                    format!(
                        "malformed number '{}'",
                        &self.src[self.pos..self.pos + n + 1 + more]
                    ),
                ));
            }
            let v: f64 = text
                .parse()
                .map_err(|_| err(self.pos, format!("malformed number '{text}'")))?;
            if !v.is_finite() {
                return Err(err(
                    self.pos,
                    format!(
                        "the number '{text}' is outside the range of a double (about ±1.8e308)"
                    ),
                ));
            }
            self.pos += n;
            Tok::Num(v)
        } else if c.is_alphabetic() || c == '_' {
            let s = self.pos;
            while let Some(d) = self.src[self.pos..].chars().next() {
                if d.is_alphanumeric() || d == '_' {
                    self.pos += d.len_utf8();
                } else {
                    break;
                }
            }
            Tok::Ident(&self.src[s..self.pos])
        } else {
            self.pos += c.len_utf8();
            match c {
                '+' | '-' | '*' | '/' | '^' => Tok::Op(c),
                '(' => Tok::Open,
                ')' => Tok::Close,
                ',' => Tok::Comma,
                _ => return Err(err(self.at, format!("unexpected character '{c}'"))),
            }
        };
        Ok(())
    }

    fn push(&mut self, n: Node) -> u32 {
        self.out.nodes.push(n);
        (self.out.nodes.len() - 1) as u32
    }

    /// An operand was expected at the current token.
    fn missing_operand(&self) -> ExprError {
        match self.tok {
            Tok::End => {
                let before = self.src[..self.at].trim_end();
                let last = before
                    .chars()
                    .last()
                    .map_or(String::new(), |c| c.to_string());
                err(
                    self.src.len(),
                    format!("the expression ends after '{last}' without an operand"),
                )
            }
            t => err(
                self.at,
                format!("missing operand before {}", describe(t, self.src, self.at)),
            ),
        }
    }

    /// expression := operand (operator operand)*, with binding powers: `+ -` 1, `* /` 3, unary sign 5, `^` 6
    /// (right-associative, so `-x^2` is −(x²) and `2^3^2` is 2^9).
    fn expr(&mut self, min_bp: u8) -> Result<u32, ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(err(
                self.at,
                format!(
                    "the expression nests deeper than {MAX_DEPTH} levels (parentheses, signs, powers)"
                ),
            ));
        }
        let mut lhs = self.operand()?;
        loop {
            let (op, lbp, rbp) = match self.tok {
                Tok::Op(c @ ('+' | '-')) => (c, 1, 2),
                Tok::Op(c @ ('*' | '/')) => (c, 3, 4),
                Tok::Op('^') => ('^', 6, 5),
                Tok::End | Tok::Close | Tok::Comma => break,
                t => {
                    // Two operands in a row: a name followed by '(' is meant as a call.
                    if t == Tok::Open
                        && let Some(Node::Var(k)) = self.out.nodes.last()
                        && lhs as usize == self.out.nodes.len() - 1
                    {
                        let (name, at) = self.out.names[*k].clone();
                        return Err(err(
                            at,
                            format!(
                                "unknown function '{name}'; the functions are {}",
                                function_names()
                            ),
                        ));
                    }
                    let d = describe(t, self.src, self.at);
                    let eg = if matches!(t, Tok::Ident(_))
                        && matches!(self.out.nodes.last(), Some(Node::Num(_)))
                    {
                        " (write 6*y, not 6y)"
                    } else {
                        ""
                    };
                    return Err(err(self.at, format!("expected an operator before {d}{eg}")));
                }
            };
            if lbp < min_bp {
                break;
            }
            self.advance()?;
            let rhs = self.expr(rbp)?;
            lhs = self.push(match op {
                '+' => Node::Add(lhs, rhs),
                '-' => Node::Sub(lhs, rhs),
                '*' => Node::Mul(lhs, rhs),
                '/' => Node::Div(lhs, rhs),
                _ => Node::Pow(lhs, rhs),
            });
        }
        self.depth -= 1;
        Ok(lhs)
    }

    fn operand(&mut self) -> Result<u32, ExprError> {
        match self.tok {
            Tok::Num(v) => {
                self.advance()?;
                Ok(self.push(Node::Num(v)))
            }
            Tok::Op(c @ ('-' | '+')) => {
                self.advance()?;
                let a = self.expr(5)?;
                Ok(if c == '-' { self.push(Node::Neg(a)) } else { a })
            }
            Tok::Open => {
                let open = self.at;
                self.advance()?;
                let a = self.expr(0)?;
                match self.tok {
                    Tok::Close => self.advance()?,
                    Tok::End => return Err(err(open, "this '(' is never closed")),
                    t => {
                        return Err(err(
                            self.at,
                            format!(
                                "unexpected {} inside parentheses",
                                describe(t, self.src, self.at)
                            ),
                        ));
                    }
                }
                Ok(a)
            }
            Tok::Ident(name) => {
                let at = self.at;
                self.advance()?;
                if let Some((_, f)) = FUNCTIONS.iter().find(|(n, _)| *n == name) {
                    return self.call(name, at, *f);
                }
                if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                    return Ok(self.push(Node::Num(*v)));
                }
                let k = match self.out.names.iter().position(|(n, _)| n == name) {
                    Some(k) => k,
                    None => {
                        self.out.names.push((name.to_string(), at));
                        self.out.names.len() - 1
                    }
                };
                Ok(self.push(Node::Var(k)))
            }
            Tok::Close if self.depth == 1 => Err(err(self.at, "unmatched ')'")),
            _ => Err(self.missing_operand()),
        }
    }

    fn call(&mut self, name: &str, at: usize, f: Fun) -> Result<u32, ExprError> {
        let eg = match f {
            Fun::One(_) => format!("{name}(y)"),
            Fun::Two(_) => format!("{name}(y, 1)"),
        };
        if self.tok != Tok::Open {
            return Err(err(
                at,
                format!("function '{name}' needs its argument in parentheses, e.g. {eg}"),
            ));
        }
        self.advance()?;
        let a = self.expr(0)?;
        let n = self.push_args(name, at, &eg, a, f)?;
        Ok(n)
    }

    fn push_args(
        &mut self,
        name: &str,
        at: usize,
        eg: &str,
        a: u32,
        f: Fun,
    ) -> Result<u32, ExprError> {
        let wrong = |me: &Self| {
            err(
                if me.tok == Tok::End { at } else { me.at },
                format!(
                    "function '{name}' takes {} argument{}, e.g. {eg}",
                    if matches!(f, Fun::One(_)) {
                        "one"
                    } else {
                        "two"
                    },
                    if matches!(f, Fun::One(_)) { "" } else { "s" }
                ),
            )
        };
        let node = match f {
            Fun::One(g) => Node::Call1(g, a),
            Fun::Two(g) => {
                if self.tok != Tok::Comma {
                    return Err(wrong(self));
                }
                self.advance()?;
                let b = self.expr(0)?;
                Node::Call2(g, a, b)
            }
        };
        if self.tok != Tok::Close {
            return Err(wrong(self));
        }
        self.advance()?;
        Ok(self.push(node))
    }
}

/// The function names, for messages.
pub fn function_names() -> String {
    FUNCTIONS
        .iter()
        .map(|(n, _)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parses `src` (budgeted: at most [`MAX_LEN`] bytes, [`MAX_DEPTH`] levels of nesting), in time linear in
/// its length.
pub fn parse(src: &str) -> Result<Parsed, ExprError> {
    if src.len() > MAX_LEN {
        return Err(err(
            MAX_LEN,
            format!(
                "the expression is {} bytes long; at most {MAX_LEN} are accepted",
                src.len()
            ),
        ));
    }
    let mut p = Parser {
        src,
        pos: 0,
        tok: Tok::End,
        at: 0,
        depth: 0,
        out: Parsed {
            nodes: Vec::new(),
            names: Vec::new(),
        },
    };
    p.advance()?;
    if p.tok == Tok::End {
        return Err(err(0, "the expression is empty"));
    }
    p.expr(0)?;
    match p.tok {
        Tok::End => Ok(p.out),
        Tok::Close => Err(err(p.at, "unmatched ')'")),
        t => Err(err(
            p.at,
            format!(
                "unexpected {} outside a function call",
                describe(t, src, p.at)
            ),
        )),
    }
}
