//! The metrics an analysis is run on: a run column, or an indicator expression.
//!
//! Grammar (whitespace around the operator is optional):
//!
//! ```text
//! metric     = column | column op threshold
//! column     = letter_or_underscore { letter | digit | "_" | "." }
//! op         = ">=" | ">" | "<=" | "<"
//! threshold  = a finite decimal number, e.g. 0.6, -1, 2.5e-3
//! ```
//!
//! A bare column (`"lltr_max"`, `"wheel_lift"`) is analysed as its values; a boolean column
//! is passed as 0/1 by the caller, which makes it an indicator. A comparison
//! (`"lltr_max >= 0.6"`) is the indicator `1` where it holds and `0` where not, so the
//! indices are those of the probability of exceedance. A non-finite input stays NaN, so a
//! failed run is never counted as "no exceedance".
//!
//! ```
//! use slosh_sampler::analysis::metric::Metric;
//!
//! let m: Metric = "lltr_max >= 0.6".parse()?;
//! assert_eq!(m.column(), "lltr_max");
//! assert_eq!(m.eval(0.7), 1.0);
//! assert_eq!(m.eval(0.5), 0.0);
//! assert!(m.eval(f64::NAN).is_nan());
//! assert!("lltr_max => 0.6".parse::<Metric>().is_err());
//! # Ok::<(), slosh_sampler::analysis::metric::MetricError>(())
//! ```

use std::fmt;
use std::str::FromStr;

/// A comparison operator of an indicator expression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompareOp {
    /// `>=`
    Ge,
    /// `>`
    Gt,
    /// `<=`
    Le,
    /// `<`
    Lt,
}

impl CompareOp {
    fn symbol(self) -> &'static str {
        match self {
            CompareOp::Ge => ">=",
            CompareOp::Gt => ">",
            CompareOp::Le => "<=",
            CompareOp::Lt => "<",
        }
    }

    fn holds(self, x: f64, threshold: f64) -> bool {
        match self {
            CompareOp::Ge => x >= threshold,
            CompareOp::Gt => x > threshold,
            CompareOp::Le => x <= threshold,
            CompareOp::Lt => x < threshold,
        }
    }
}

/// A parsed metric expression (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum Metric {
    /// A run column, analysed as its values.
    Column(String),
    /// The indicator `column op threshold`.
    Compare {
        /// The run column compared.
        column: String,
        /// The operator.
        op: CompareOp,
        /// The threshold (finite).
        threshold: f64,
    },
}

/// A malformed metric expression.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "analysis.metrics: {expr:?}: {message} (at character {position}); expected a run column such as \"lltr_max\" or an indicator such as \"lltr_max >= 0.6\""
)]
pub struct MetricError {
    /// The expression as written.
    pub expr: String,
    /// 0-based character position of the problem.
    pub position: usize,
    /// What is wrong.
    pub message: String,
}

impl Metric {
    /// Parses an expression (same as `str::parse`).
    pub fn parse(expr: &str) -> Result<Metric, MetricError> {
        let err = |position: usize, message: String| MetricError {
            expr: expr.to_string(),
            position,
            message,
        };
        let chars: Vec<char> = expr.chars().collect();
        let mut pos = 0;
        let skip_ws = |pos: &mut usize| {
            while *pos < chars.len() && chars[*pos].is_whitespace() {
                *pos += 1;
            }
        };
        skip_ws(&mut pos);
        if pos == chars.len() {
            return Err(err(pos, "empty expression".into()));
        }
        let start = pos;
        if !(chars[pos].is_ascii_alphabetic() || chars[pos] == '_') {
            return Err(err(
                pos,
                format!(
                    "a column name must start with a letter or '_', found {:?}",
                    chars[pos]
                ),
            ));
        }
        while pos < chars.len()
            && (chars[pos].is_ascii_alphanumeric() || chars[pos] == '_' || chars[pos] == '.')
        {
            pos += 1;
        }
        let column: String = chars[start..pos].iter().collect();
        skip_ws(&mut pos);
        if pos == chars.len() {
            return Ok(Metric::Column(column));
        }
        let op_at = pos;
        let two: String = chars[pos..(pos + 2).min(chars.len())].iter().collect();
        let op = match (two.as_str(), chars[pos]) {
            (">=", _) => {
                pos += 2;
                CompareOp::Ge
            }
            ("<=", _) => {
                pos += 2;
                CompareOp::Le
            }
            ("=>", _) | ("=<", _) | ("==", _) | ("!=", _) | ("<>", _) => {
                return Err(err(
                    op_at,
                    format!("unknown operator {two:?}; use >=, >, <= or <"),
                ));
            }
            (_, '>') => {
                pos += 1;
                CompareOp::Gt
            }
            (_, '<') => {
                pos += 1;
                CompareOp::Lt
            }
            (_, c) => {
                return Err(err(
                    op_at,
                    format!("expected a comparison (>=, >, <=, <) after the column, found {c:?}"),
                ));
            }
        };
        skip_ws(&mut pos);
        let num_at = pos;
        while pos < chars.len() && !chars[pos].is_whitespace() {
            pos += 1;
        }
        let text: String = chars[num_at..pos].iter().collect();
        if text.is_empty() {
            return Err(err(
                num_at,
                format!("expected a number after {:?}", op.symbol()),
            ));
        }
        let numeric = text
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'));
        let threshold = match text.parse::<f64>() {
            Ok(x) if numeric && x.is_finite() => x,
            _ => {
                return Err(err(num_at, format!("{text:?} is not a finite number")));
            }
        };
        skip_ws(&mut pos);
        if pos < chars.len() {
            let rest: String = chars[pos..].iter().collect();
            return Err(err(pos, format!("unexpected {rest:?} after the threshold")));
        }
        Ok(Metric::Compare {
            column,
            op,
            threshold,
        })
    }

    /// The run column the metric reads.
    pub fn column(&self) -> &str {
        match self {
            Metric::Column(c) | Metric::Compare { column: c, .. } => c,
        }
    }

    /// Whether the metric is a comparison (its values are 0 or 1).
    pub fn is_indicator(&self) -> bool {
        matches!(self, Metric::Compare { .. })
    }

    /// The metric's value for a run whose column holds `x`: `x` itself for a column, 1 or 0
    /// for a comparison; NaN when `x` is not finite.
    pub fn eval(&self, x: f64) -> f64 {
        if !x.is_finite() {
            return f64::NAN;
        }
        match self {
            Metric::Column(_) => x,
            Metric::Compare { op, threshold, .. } => {
                if op.holds(x, *threshold) {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// The metric's value for a row, reading its column through `lookup` (NaN when the
    /// column's value is absent, as for a failed run).
    pub fn eval_row(&self, lookup: impl Fn(&str) -> Option<f64>) -> f64 {
        lookup(self.column()).map_or(f64::NAN, |x| self.eval(x))
    }
}

impl FromStr for Metric {
    type Err = MetricError;
    fn from_str(s: &str) -> Result<Metric, MetricError> {
        Metric::parse(s)
    }
}

impl fmt::Display for Metric {
    /// The canonical text: `lltr_max` or `lltr_max >= 0.6`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Metric::Column(c) => f.write_str(c),
            Metric::Compare {
                column,
                op,
                threshold,
            } => write!(f, "{column} {} {threshold}", op.symbol()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_documented_forms() {
        let cases = [
            ("lltr_max >= 0.6", "lltr_max", Some((CompareOp::Ge, 0.6))),
            (
                "lltr_front_max>0.5",
                "lltr_front_max",
                Some((CompareOp::Gt, 0.5)),
            ),
            (
                "  axle_load_min_front <= -1e-3 ",
                "axle_load_min_front",
                Some((CompareOp::Le, -1e-3)),
            ),
            ("x < 2", "x", Some((CompareOp::Lt, 2.0))),
            ("wheel_lift", "wheel_lift", None),
            ("  lltr_max ", "lltr_max", None),
        ];
        for (text, column, cmp) in cases {
            let m = Metric::parse(text).unwrap();
            assert_eq!(m.column(), column, "{text}");
            match (m.clone(), cmp) {
                (Metric::Column(_), None) => assert!(!m.is_indicator()),
                (Metric::Compare { op, threshold, .. }, Some((o, t))) => {
                    assert_eq!((op, threshold), (o, t), "{text}");
                    assert!(m.is_indicator());
                    assert_eq!(Metric::parse(&m.to_string()).unwrap(), m);
                }
                _ => panic!("{text}: parsed as {m:?}"),
            }
        }
    }

    #[test]
    fn comparisons_are_indicators_and_keep_nan() {
        let ge = Metric::parse("y >= 1").unwrap();
        let gt = Metric::parse("y > 1").unwrap();
        let le = Metric::parse("y <= 1").unwrap();
        let lt = Metric::parse("y < 1").unwrap();
        assert_eq!(
            [ge.eval(1.0), gt.eval(1.0), le.eval(1.0), lt.eval(1.0)],
            [1.0, 0.0, 1.0, 0.0]
        );
        assert_eq!(
            [ge.eval(2.0), gt.eval(2.0), le.eval(2.0), lt.eval(2.0)],
            [1.0, 1.0, 0.0, 0.0]
        );
        assert!(ge.eval(f64::NAN).is_nan());
        assert!(ge.eval_row(|_| None).is_nan());
        assert_eq!(ge.eval_row(|c| (c == "y").then_some(3.0)), 1.0);
        assert_eq!(Metric::parse("wheel_lift").unwrap().eval(1.0), 1.0);
    }

    #[test]
    fn malformed_expressions_are_refused_with_a_position() {
        let cases = [
            ("", 0),
            ("   ", 3),
            ("0.6 <= lltr_max", 0),
            ("lltr_max => 0.6", 9),
            ("lltr_max == 0.6", 9),
            ("lltr_max = 0.6", 9),
            ("lltr_max >=", 11),
            ("lltr_max >= abc", 12),
            ("lltr_max >= inf", 12),
            ("lltr_max >= nan", 12),
            ("lltr_max >= 0.6 0.7", 16),
            ("lltr max", 5),
            ("lltr_max >= 0.6)", 12),
        ];
        for (text, position) in cases {
            let e = Metric::parse(text).unwrap_err();
            assert_eq!(e.position, position, "{text}: {e}");
            assert!(e.to_string().contains("analysis.metrics"), "{e}");
        }
    }
}
