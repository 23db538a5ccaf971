//! Mode shapes φ(x): the vertical modal displacement along the walking path, x in m.
//!
//! The thesis fits closed forms to measured shapes (Eq. 44 Aberfeldy, Eq. 45 Złotnicka); FE
//! programs export tables. Every form is turned into a [`ShapeTable`] before solving, so the
//! integrator's inner loop is a linear interpolation whatever the user wrote.

use super::expr::Expr;
use std::fmt;
use std::sync::Arc;

/// A compiled safe expression of `x` (and the constant `pi`), e.g. Eq. 44.
#[derive(Clone)]
pub struct ShapeExpr {
    source: String,
    expr: Box<Expr>,
}

impl fmt::Debug for ShapeExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ShapeExpr({:?})", self.source)
    }
}

impl ShapeExpr {
    /// Parse `source`; the only name allowed is `x` (m), beside the constants.
    pub fn parse(source: &str) -> Result<Self, String> {
        let expr = Expr::parse(source).map_err(|e| format!("cannot parse expression: {e}"))?;
        if let Some(other) = expr.names().iter().find(|n| *n != "x") {
            return Err(format!(
                "unknown name `{other}` in expression (allowed: x, pi, PI, E and functions such as sin, cos, exp, sqrt)"
            ));
        }
        Ok(Self {
            source: source.to_string(),
            expr: Box::new(expr),
        })
    }

    /// The expression text as written.
    pub fn source(&self) -> &str {
        &self.source
    }

    fn eval(&self, x: f64) -> f64 {
        self.expr.eval(&[x])
    }
}

/// A vertical mode shape as the user declared it.
#[derive(Clone, Debug)]
pub enum ModeShape {
    /// Safe expression of x.
    Expr(ShapeExpr),
    /// Σ c_k x^k, coefficients from k = 0.
    Polynomial(Vec<f64>),
    /// sin(n π x / L): n half-waves over a length L (m).
    Sine {
        /// L, m.
        length_m: f64,
        /// n.
        half_waves: u32,
    },
    /// Piecewise-linear through (x, φ) points sorted by x; constant beyond the ends.
    Table(Vec<(f64, f64)>),
    /// `shape(x)` for x ≤ about, `−shape(2·about − x)` beyond: an antisymmetric continuation
    /// (used for Złotnicka's first mode, docs/models.md "Structures").
    Mirror {
        /// The point of antisymmetry, m.
        about_m: f64,
        /// The shape up to `about_m`.
        shape: Box<ModeShape>,
    },
    /// Already sampled (a study tabulates each declared shape once, not per run).
    Sampled(ShapeTable),
}

impl ModeShape {
    /// φ(x). Expressions that fail to evaluate (e.g. sqrt of a negative) give NaN, which the
    /// study validation reports before any run.
    pub fn value(&self, x_m: f64) -> f64 {
        match self {
            ModeShape::Expr(e) => e.eval(x_m),
            ModeShape::Polynomial(c) => c.iter().rev().fold(0.0, |acc, &ck| acc * x_m + ck),
            ModeShape::Sine {
                length_m,
                half_waves,
            } => (f64::from(*half_waves) * std::f64::consts::PI * x_m / length_m).sin(),
            ModeShape::Table(points) => interpolate(points, x_m),
            ModeShape::Mirror { about_m, shape } => {
                if x_m <= *about_m {
                    shape.value(x_m)
                } else {
                    -shape.value(2.0 * about_m - x_m)
                }
            }
            ModeShape::Sampled(t) => t.value(x_m),
        }
    }

    /// Sample the shape on [0, length] every `dx_m` for fast evaluation in the solver.
    pub fn tabulate(&self, length_m: f64, dx_m: f64) -> ShapeTable {
        let n = (length_m / dx_m).ceil().max(1.0) as usize;
        let dx = length_m / n as f64;
        if let ModeShape::Sampled(t) = self
            && t.values.len() == n + 1
            && t.dx_m == dx
        {
            return t.clone();
        }
        let values: Arc<[f64]> = (0..=n).map(|i| self.value(i as f64 * dx)).collect();
        ShapeTable {
            dx_m: dx,
            inv_dx: 1.0 / dx,
            non_finite: values.iter().any(|v| !v.is_finite()),
            max_abs: values.iter().fold(0.0, |m, v| m.max(v.abs())),
            values,
        }
    }
}

fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    match points {
        [] => 0.0,
        [only] => only.1,
        _ => {
            let i = points.partition_point(|p| p.0 <= x);
            if i == 0 {
                points[0].1
            } else if i == points.len() {
                points[i - 1].1
            } else {
                let (x0, y0) = points[i - 1];
                let (x1, y1) = points[i];
                y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            }
        }
    }
}

/// Where a point falls on a [`ShapeTable`]'s grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridPoint {
    /// Off the path (or past the last sample): φ = 0.
    Off,
    /// On the last sample.
    Last,
    /// Between samples i and i + 1, at fraction f of the way.
    Between(usize, f64),
}

/// A mode shape sampled on a uniform grid over [0, L]; zero outside the path, since a
/// pedestrian off the structure loads nothing. Cloning shares the samples.
#[derive(Clone, Debug)]
pub struct ShapeTable {
    dx_m: f64,
    inv_dx: f64,
    /// Whether any sample is NaN or infinite, found once when tabulated: every solve checks
    /// it, and scanning the samples there cost 4–9 % of a one-walker crossing.
    non_finite: bool,
    /// Largest |φ| of the samples, found once when tabulated: the default step rule reads it
    /// for every run.
    max_abs: f64,
    values: Arc<[f64]>,
}

impl ShapeTable {
    /// φ(x) by linear interpolation; 0 outside [0, L].
    #[inline]
    pub fn value(&self, x_m: f64) -> f64 {
        self.value_at(self.locate(x_m))
    }

    /// Where `x_m` falls on the grid, as [`Self::value`] finds it. Tables of one length and
    /// spacing locate every x alike, so a solver looking up several modes at one point
    /// locates once ([`Self::same_grid`]).
    #[inline]
    pub fn locate(&self, x_m: f64) -> GridPoint {
        if x_m < 0.0 {
            return GridPoint::Off;
        }
        let s = x_m * self.inv_dx;
        // Through i64, the same index for any s ≥ 0 (NaN gives 0 either way; an s past 2⁶³
        // saturates off the table): the signed conversions are one instruction each on x86-64
        // where the unsigned ones are sequences, and this lookup runs twice per walker and step.
        let i = s as i64 as usize;
        if i + 1 >= self.values.len() {
            return if i + 1 == self.values.len() && s <= i as f64 {
                GridPoint::Last
            } else {
                GridPoint::Off
            };
        }
        GridPoint::Between(i, s - i as i64 as f64)
    }

    /// φ at a point [`Self::locate`] found (on this table or one on the same grid).
    #[inline]
    pub fn value_at(&self, point: GridPoint) -> f64 {
        match point {
            GridPoint::Off => 0.0,
            GridPoint::Last => self.values[self.values.len() - 1],
            GridPoint::Between(i, f) => self.values[i] + f * (self.values[i + 1] - self.values[i]),
        }
    }

    /// True if `other` has this table's spacing and length, so that [`Self::locate`] finds
    /// every point alike on both.
    pub fn same_grid(&self, other: &ShapeTable) -> bool {
        self.inv_dx.to_bits() == other.inv_dx.to_bits() && self.values.len() == other.values.len()
    }

    /// Grid spacing, m.
    pub fn dx_m(&self) -> f64 {
        self.dx_m
    }

    /// Largest |φ| on the grid, used to check the user's unit-maximum scaling.
    pub fn max_abs(&self) -> f64 {
        self.max_abs
    }

    /// True if any sample is NaN or infinite.
    pub fn has_non_finite(&self) -> bool {
        self.non_finite
    }
}

/// `W` shape tables read side by side, one per lane, for the lanes kernel
/// (`solver::modal::lanes`): each lane's spacing and samples at hand, and one lookup for all
/// lanes.
#[derive(Clone, Copy, Debug)]
pub struct TableLanes<'a, const W: usize> {
    inv_dx: [f64; W],
    values: [&'a [f64]; W],
}

impl ShapeTable {
    /// Lane `l` reads `tables[l]`.
    pub fn lanes<const W: usize>(tables: [&ShapeTable; W]) -> TableLanes<'_, W> {
        TableLanes {
            inv_dx: tables.map(|t| t.inv_dx),
            values: tables.map(|t| &t.values[..]),
        }
    }
}

impl<const W: usize> TableLanes<'_, W> {
    /// [`ShapeTable::value`] of lane `l`'s table at `x_m[l]`, for every lane: per lane the
    /// same operations, with the off-grid and last-sample cases selected instead of branched
    /// to, so that the lanes' arithmetic runs side by side and the bits stay.
    #[inline(always)]
    pub fn values(&self, x_m: &[f64; W]) -> [f64; W] {
        let mut s = [0.0; W];
        for l in 0..W {
            s[l] = x_m[l] * self.inv_dx[l];
        }
        let mut out = [0.0; W];
        for l in 0..W {
            let (v, s) = (self.values[l], s[l]);
            let len = v.len();
            // A table has two samples or more (`tabulate`); a shorter one reads as zero.
            if len < 2 {
                continue;
            }
            let i = s as i64 as usize;
            // Wraps only for x < 0 (a negative s), whose result is dropped below.
            let next = i.wrapping_add(1);
            let j = i.min(len - 2);
            let (a, b) = (v[j], v[j + 1]);
            let between = a + (s - i as i64 as f64) * (b - a);
            let last = if next == len && s <= i as f64 {
                v[len - 1]
            } else {
                0.0
            };
            let on_grid = if next < len { between } else { last };
            out[l] = if x_m[l] < 0.0 { 0.0 } else { on_grid };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 44 (Aberfeldy) peaks at −1.026 at x = 31.881 m (docs/models.md "Structures").
    #[test]
    fn aberfeldy_eq44_minimum() {
        let e = ShapeExpr::parse("0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)").unwrap();
        let s = ModeShape::Expr(e);
        assert!(
            (s.value(31.881) + 1.026).abs() < 1e-3,
            "{}",
            s.value(31.881)
        );
    }

    #[test]
    fn unknown_name_is_rejected() {
        let err = ShapeExpr::parse("sin(k*x)").unwrap_err();
        assert!(err.contains("`k`"), "{err}");
    }

    #[test]
    fn mirror_is_antisymmetric() {
        let s = ModeShape::Mirror {
            about_m: 34.0,
            shape: Box::new(ModeShape::Sine {
                length_m: 68.0,
                half_waves: 2,
            }),
        };
        for x in [3.0, 10.0, 20.0, 33.0] {
            assert!((s.value(x) + s.value(68.0 - x)).abs() < 1e-12);
        }
    }

    #[test]
    fn table_interpolates_and_clamps() {
        let s = ModeShape::Table(vec![(0.0, 0.0), (17.0, 1.0), (34.0, 0.0)]);
        assert!((s.value(8.5) - 0.5).abs() < 1e-12);
        assert_eq!(s.value(-1.0), 0.0);
        assert_eq!(s.value(40.0), 0.0);
    }

    /// The finiteness found when tabulating is the samples' (a pole at a grid point is
    /// caught), and a re-tabulated table keeps it.
    #[test]
    fn tabulated_finiteness_is_the_samples() {
        let pole = ModeShape::Expr(ShapeExpr::parse("1/(x-1)").unwrap()).tabulate(2.0, 0.5);
        assert!(pole.has_non_finite());
        assert!(ModeShape::Sampled(pole).tabulate(2.0, 0.5).has_non_finite());
        let sine = ModeShape::Sine {
            length_m: 2.0,
            half_waves: 1,
        };
        assert!(!sine.tabulate(2.0, 0.5).has_non_finite());
    }

    /// The lane lookup gives [`ShapeTable::value`]'s bits everywhere: inside, on and
    /// between samples, at the last sample, just past it, off both ends, at −0, NaN and
    /// infinities, each lane on its own table.
    #[test]
    fn lane_lookup_keeps_the_bits_of_value() {
        let a = ModeShape::Sine {
            length_m: 63.0,
            half_waves: 1,
        }
        .tabulate(63.0, 0.01);
        let b = ModeShape::Table(vec![(0.0, 0.3), (2.0, -1.0), (3.0, 0.7)]).tabulate(3.0, 0.7);
        let last_b = 3.0 / b.dx_m() * b.dx_m();
        let xs = [
            0.0,
            -0.0,
            1.234,
            31.5,
            62.99,
            63.0,
            63.0 + 1e-12,
            -1e-300,
            -1.0,
            -5.0,
            70.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.1,
            2.8,
            last_b,
            2.9999999999,
            3.0,
            1e300,
        ];
        for chunk in xs.chunks(4) {
            for tables in [[&a, &b, &a, &b], [&b, &a, &b, &a]] {
                let x: [f64; 4] = std::array::from_fn(|l| chunk.get(l).copied().unwrap_or(0.5));
                let got = ShapeTable::lanes(tables).values(&x);
                for l in 0..4 {
                    let want = tables[l].value(x[l]);
                    assert_eq!(
                        got[l].to_bits(),
                        want.to_bits(),
                        "x = {:e}: {} against {}",
                        x[l],
                        got[l],
                        want
                    );
                }
            }
        }
    }

    #[test]
    fn tabulated_matches_closed_form() {
        let s = ModeShape::Sine {
            length_m: 63.0,
            half_waves: 1,
        };
        let t = s.tabulate(63.0, 0.01);
        for x in [0.0, 1.234, 31.5, 62.99, 63.0] {
            assert!((t.value(x) - s.value(x)).abs() < 1e-5, "x = {x}");
        }
        assert_eq!(t.value(63.5), 0.0);
        assert_eq!(t.value(-0.1), 0.0);
    }
}
