//! Arithmetic expressions as written in mathematics, for mode shapes (`shape: { expr }`) and
//! `{ expr: … }` scalars of a study: `^` binds tighter than unary minus and groups to the right
//! (`-2^2` is −4, `2^3^2` is 512, `2^-1` is 0.5), `*` `/` and `+` `-` group to the left.
//!
//! It lives at the lowest layer so that a mode shape and a study value read the same grammar.
//! What a reader could take two ways is refused: a product must be written (`2*pi`, not
//! `2pi` or `2(x+1)`), and a function's argument is in parentheses (`sin(x)`, not `sin x`).

use std::fmt;

/// A parsed expression; names are numbered in order of first appearance.
#[derive(Clone, Debug)]
pub struct Expr {
    root: Node,
    names: Vec<String>,
}

#[derive(Clone, Debug)]
enum Node {
    Num(f64),
    Var(usize),
    Neg(Box<Node>),
    Bin(Op, Box<Node>, Box<Node>),
    Call(Function, Box<Node>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// Why an expression does not parse, and at which character (1-based) of it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    /// 1-based character position in the expression text.
    pub at: usize,
    /// What is wrong, and how to write it.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at character {}: {}", self.at, self.message)
    }
}

/// The constants: `pi` (`PI`, `π`), `E` (`e`), `TAU` (`τ`).
const CONSTANTS: [(&str, f64); 7] = [
    ("pi", std::f64::consts::PI),
    ("PI", std::f64::consts::PI),
    ("π", std::f64::consts::PI),
    ("E", std::f64::consts::E),
    ("e", std::f64::consts::E),
    ("TAU", std::f64::consts::TAU),
    ("τ", std::f64::consts::TAU),
];

/// A function of one argument.
type Function = fn(f64) -> f64;

/// The functions of one argument (docs/study-format.md, "Expressions").
const FUNCTIONS: [(&str, Function); 26] = [
    ("abs", f64::abs),
    ("signum", f64::signum),
    ("sqrt", f64::sqrt),
    ("cbrt", f64::cbrt),
    ("exp", f64::exp),
    ("ln", f64::ln),
    ("log", f64::ln),
    ("log2", f64::log2),
    ("log10", f64::log10),
    ("sin", f64::sin),
    ("cos", f64::cos),
    ("tan", f64::tan),
    ("asin", f64::asin),
    ("acos", f64::acos),
    ("atan", f64::atan),
    ("sinh", f64::sinh),
    ("cosh", f64::cosh),
    ("tanh", f64::tanh),
    ("asinh", f64::asinh),
    ("acosh", f64::acosh),
    ("atanh", f64::atanh),
    ("floor", f64::floor),
    ("ceil", f64::ceil),
    ("round", f64::round),
    ("trunc", f64::trunc),
    ("fract", f64::fract),
];

/// Deepest nesting of parentheses and unary signs accepted, and most operators: they bound
/// the depth of the tree, so parsing and evaluating never run out of stack.
const MAX_DEPTH: usize = 64;
const MAX_OPERATORS: usize = 1000;

impl Expr {
    /// Parse `text`.
    pub fn parse(text: &str) -> Result<Expr, ParseError> {
        let mut p = Parser {
            chars: text.chars().collect(),
            pos: 0,
            depth: 0,
            operators: 0,
            names: Vec::new(),
        };
        let root = p.sum()?;
        p.skip_space();
        if let Some(c) = p.peek() {
            return Err(p.error(match c {
                ')' => "this `)` closes no `(`".to_string(),
                c if c.is_alphanumeric() || "_.({".contains(c) => format!(
                    "`{c}` follows a complete value: write the operator (e.g. `2*x`, not `2x`)"
                ),
                _ => format!("`{c}` is not part of an expression (use numbers, names, + - * / ^ and parentheses)"),
            }));
        }
        Ok(Expr {
            root,
            names: p.names,
        })
    }

    /// The names the expression reads (constants and functions excluded), in the order
    /// [`Expr::eval`] takes their values.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The value, given the value of each name in the order of [`Expr::names`].
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.root.eval(values)
    }
}

impl Node {
    fn eval(&self, values: &[f64]) -> f64 {
        match self {
            Node::Num(v) => *v,
            Node::Var(i) => values.get(*i).copied().unwrap_or(f64::NAN),
            Node::Neg(a) => -a.eval(values),
            Node::Call(f, a) => f(a.eval(values)),
            Node::Bin(op, a, b) => {
                let (a, b) = (a.eval(values), b.eval(values));
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => a / b,
                    Op::Pow => a.powf(b),
                }
            }
        }
    }
}

struct Parser {
    chars: Vec<char>,
    pos: usize,
    depth: usize,
    operators: usize,
    names: Vec<String>,
}

impl Parser {
    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }

    fn skip_space(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
    }

    /// The next non-space character, consumed if it is one of `ops`.
    fn eat(&mut self, ops: &[char]) -> Option<char> {
        self.skip_space();
        let c = self.peek().filter(|c| ops.contains(c))?;
        self.pos += 1;
        Some(c)
    }

    /// A binary operator `ops` next, counted against [`MAX_OPERATORS`].
    fn operator(&mut self, ops: &[char]) -> Result<Option<char>, ParseError> {
        let Some(c) = self.eat(ops) else {
            return Ok(None);
        };
        self.operators += 1;
        if self.operators > MAX_OPERATORS {
            return Err(self.error(format!(
                "more than {MAX_OPERATORS} operators: simplify the expression"
            )));
        }
        Ok(Some(c))
    }

    fn error(&self, message: impl Into<String>) -> ParseError {
        ParseError {
            at: self.pos + 1,
            message: message.into(),
        }
    }

    fn deeper(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.error(format!(
                "nested more than {MAX_DEPTH} deep: simplify the expression"
            )));
        }
        Ok(())
    }

    /// sum := product (('+' | '-') product)*
    fn sum(&mut self) -> Result<Node, ParseError> {
        let mut left = self.product()?;
        while let Some(c) = self.operator(&['+', '-'])? {
            let op = if c == '+' { Op::Add } else { Op::Sub };
            left = Node::Bin(op, Box::new(left), Box::new(self.product()?));
        }
        Ok(left)
    }

    /// product := unary (('*' | '/') unary)*
    fn product(&mut self) -> Result<Node, ParseError> {
        let mut left = self.unary()?;
        while let Some(c) = self.operator(&['*', '/'])? {
            let op = if c == '*' { Op::Mul } else { Op::Div };
            left = Node::Bin(op, Box::new(left), Box::new(self.unary()?));
        }
        Ok(left)
    }

    /// unary := ('-' | '+') unary | power — so `-2^2` is −(2^2).
    fn unary(&mut self) -> Result<Node, ParseError> {
        match self.eat(&['-', '+']) {
            Some(c) => {
                self.deeper()?;
                let inner = self.unary()?;
                self.depth -= 1;
                Ok(if c == '-' {
                    Node::Neg(Box::new(inner))
                } else {
                    inner
                })
            }
            None => self.power(),
        }
    }

    /// power := atom ('^' unary)? — right-associative: `2^3^2` is 2^(3^2), `2^-1` is 1/2.
    fn power(&mut self) -> Result<Node, ParseError> {
        let base = self.atom()?;
        if self.operator(&['^'])?.is_none() {
            return Ok(base);
        }
        self.deeper()?;
        let exponent = self.unary()?;
        self.depth -= 1;
        Ok(Node::Bin(Op::Pow, Box::new(base), Box::new(exponent)))
    }

    /// atom := number | name | {dotted.path} | function '(' sum ')' | '(' sum ')'
    fn atom(&mut self) -> Result<Node, ParseError> {
        self.skip_space();
        let Some(c) = self.peek() else {
            return Err(self.error("the expression ends where a value is expected"));
        };
        if c == '(' {
            self.pos += 1;
            let inner = self.parenthesised()?;
            return Ok(inner);
        }
        if c.is_ascii_digit() || c == '.' {
            return self.number();
        }
        if c == '{' {
            let start = self.pos;
            let Some(len) = self.chars[start..].iter().position(|&c| c == '}') else {
                return Err(self.error("this `{` is not closed by `}`"));
            };
            let name: String = self.chars[start..=start + len].iter().collect();
            self.pos = start + len + 1;
            return Ok(self.var(name));
        }
        if c.is_alphabetic() || c == '_' {
            let start = self.pos;
            while self.peek().is_some_and(|c| c.is_alphanumeric() || c == '_') {
                self.pos += 1;
            }
            let name: String = self.chars[start..self.pos].iter().collect();
            if let Some((_, f)) = FUNCTIONS.iter().find(|(n, _)| *n == name) {
                if self.eat(&['(']).is_none() {
                    return Err(self.error(format!(
                        "write the argument of `{name}` in parentheses, e.g. `{name}(x)`"
                    )));
                }
                return Ok(Node::Call(*f, Box::new(self.parenthesised()?)));
            }
            if let Some((_, v)) = CONSTANTS.iter().find(|(n, _)| *n == name) {
                return Ok(Node::Num(*v));
            }
            return Ok(self.var(name));
        }
        Err(self.error(match c {
            ')' => "`)` where a value is expected".to_string(),
            '*' | '/' | '^' => format!("`{c}` needs a value on its left"),
            _ => format!(
                "`{c}` is not part of an expression (use numbers, names, + - * / ^ and parentheses)"
            ),
        }))
    }

    /// After `(`: the inner sum and its `)`.
    fn parenthesised(&mut self) -> Result<Node, ParseError> {
        let open = self.pos;
        self.deeper()?;
        let inner = self.sum()?;
        self.depth -= 1;
        if self.eat(&[')']).is_none() {
            self.skip_space();
            if self.peek().is_none() {
                return Err(ParseError {
                    at: open,
                    message: "this `(` is not closed by `)`".into(),
                });
            }
            return Err(self
                .error("expected `)` or an operator here (a product is written `2*x`, not `2x`)"));
        }
        Ok(inner)
    }

    /// digits [. digits] [(e|E) [+|-] digits], or . digits.
    fn number(&mut self) -> Result<Node, ParseError> {
        let start = self.pos;
        let digits = |p: &mut Parser| {
            let from = p.pos;
            while p.peek().is_some_and(|c| c.is_ascii_digit()) {
                p.pos += 1;
            }
            p.pos > from
        };
        let whole = digits(self);
        let mut frac = false;
        if self.peek() == Some('.') {
            self.pos += 1;
            frac = digits(self);
        }
        if !whole && !frac {
            return Err(self.error("a number needs digits, e.g. `0.5`"));
        }
        if matches!(self.peek(), Some('e' | 'E')) {
            let mark = self.pos;
            self.pos += 1;
            if matches!(self.peek(), Some('+' | '-')) {
                self.pos += 1;
            }
            if !digits(self) {
                // `2e` or `2E` is not a number with an exponent: leave the letter.
                self.pos = mark;
            }
        }
        let text: String = self.chars[start..self.pos].iter().collect();
        text.parse::<f64>().map(Node::Num).map_err(|_| ParseError {
            at: start + 1,
            message: format!("`{text}` is not a number"),
        })
    }

    fn var(&mut self, name: String) -> Node {
        let i = match self.names.iter().position(|n| *n == name) {
            Some(i) => i,
            None => {
                self.names.push(name);
                self.names.len() - 1
            }
        };
        Node::Var(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(text: &str) -> f64 {
        Expr::parse(text)
            .unwrap_or_else(|e| panic!("{text}: {e}"))
            .eval(&[])
    }

    fn with_x(text: &str, x: f64) -> f64 {
        let e = Expr::parse(text).unwrap();
        assert_eq!(e.names(), ["x"], "{text}");
        e.eval(&[x])
    }

    #[test]
    fn power_binds_tighter_than_unary_minus() {
        assert_eq!(value("-2^2"), -4.0);
        assert_eq!(value("80 + -2^2"), 76.0);
        assert_eq!(value("(-2)^2"), 4.0);
        assert_eq!(with_x("-x^2", 3.0), -9.0);
        assert_eq!(value("2^-1"), 0.5);
        assert_eq!(value("2^-1^2"), 0.5);
        assert_eq!(value("- -3"), 3.0);
        assert_eq!(value("2*-3"), -6.0);
    }

    #[test]
    fn power_is_right_associative() {
        assert_eq!(value("2^3^2"), 512.0);
        assert_eq!(value("2^3^2 / 64"), 8.0);
        assert_eq!(value("(2^3)^2"), 64.0);
    }

    #[test]
    fn products_and_sums_group_left() {
        assert_eq!(value("8 / 4 / 2"), 1.0);
        assert_eq!(value("8 - 4 - 2"), 2.0);
        assert_eq!(value("8 / 4 * 2"), 4.0);
        assert_eq!(value("1 + 2 * 3 ^ 2"), 19.0);
        assert_eq!(value("1.5e3 + .5 + 2E-1"), 1500.7);
    }

    #[test]
    fn a_gaussian_bump_decays() {
        let bump = "exp(-((x - 10)/2)^2)";
        assert_eq!(with_x(bump, 10.0), 1.0);
        assert!(with_x(bump, 14.0) < 0.02, "{}", with_x(bump, 14.0));
    }

    #[test]
    fn functions_and_constants() {
        assert_eq!(value("sqrt(16) + abs(-2)"), 6.0);
        assert_eq!(value("sin(pi/2)"), 1.0);
        assert_eq!(value("ln(e)"), 1.0);
        assert_eq!(value("E"), std::f64::consts::E);
        assert_eq!(value("PI + π - 2*pi"), 0.0);
        assert_eq!(value("TAU"), std::f64::consts::TAU);
        assert_eq!(value("-cos(0)^2"), -1.0);
        let e = Expr::parse("2 * {cohorts.c.mass} + v_exp * {cohorts.c.mass}").unwrap();
        assert_eq!(e.names(), ["{cohorts.c.mass}", "v_exp"]);
        assert_eq!(e.eval(&[10.0, 3.0]), 50.0);
    }

    #[test]
    fn the_aberfeldy_shape_keeps_its_value() {
        let src = "0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)";
        let pi = std::f64::consts::PI;
        for x in [0.0, 12.5, 31.881, 63.0] {
            let d: f64 = x - 31.881;
            let want = 0.11867 - 1845.64 / (4.0 * pi * d.powf(2.0) + 513.413 * pi);
            assert_eq!(with_x(src, x).to_bits(), want.to_bits());
        }
    }

    #[test]
    fn ambiguous_or_broken_text_is_refused_with_its_place() {
        for (text, at, says) in [
            ("2pi", 2, "write the operator"),
            ("2(x+1)", 2, "write the operator"),
            ("x y", 3, "write the operator"),
            ("sin x", 5, "in parentheses"),
            ("(1 + 2", 1, "not closed"),
            ("1 + 2)", 6, "closes no"),
            ("1 +", 4, "ends where a value"),
            ("* 2", 1, "needs a value on its left"),
            ("2 # 3", 3, "not part of an expression"),
            ("{a.b", 1, "not closed"),
            ("", 1, "ends where a value"),
        ] {
            let e = Expr::parse(text).unwrap_err();
            assert_eq!(e.at, at, "{text}: {e}");
            assert!(e.message.contains(says), "{text}: {e}");
        }
        let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
        assert!(Expr::parse(&deep).unwrap_err().message.contains("nested"));
        assert!(Expr::parse(&"-".repeat(1000)).is_err());
        let long = vec!["1"; 5000].join("+");
        assert!(
            Expr::parse(&long)
                .unwrap_err()
                .message
                .contains("operators")
        );
    }
}
