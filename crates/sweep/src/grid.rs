//! The grid of a sweep: swept quantities with their values, every combination
//! a run, the last axis varying fastest. Runs are made from their index on
//! demand, so that a grid of millions of runs costs nothing until it runs.

/// Most runs a sweep may have.
pub const MAX_RUNS: usize = 100_000_000;

/// Most values one axis may have.
const MAX_VALUES: usize = 10_000_000;

/// Why a grid cannot be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GridError {
    /// The axis text cannot be read.
    #[error("`{text}`: {problem}")]
    Axis {
        /// The axis as written.
        text: String,
        /// What is wrong.
        problem: String,
    },
    /// A quantity is swept twice.
    #[error("`{0}` is given twice")]
    Repeated(String),
    /// The combinations are too many.
    #[error("{runs} runs are too many (at most {MAX_RUNS}): use fewer values")]
    TooMany {
        /// Their number (saturated).
        runs: usize,
    },
}

/// One swept quantity and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// A parameter, coordinate or rate name.
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

impl Axis {
    /// `name=lo:hi:step` (from lo to hi inclusive, in steps), `name=lo:hi/n` (n
    /// values evenly spaced, ends included) or `name=v1,v2,…`; each value a
    /// number or a constant expression (`pi/4`; in `lo:hi/n` a `hi` with a
    /// division is written in parentheses, `0:(pi/2)/5`).
    ///
    /// ```
    /// let a = sweep::Axis::parse("k=10:30:10").unwrap();
    /// assert_eq!(a.values, vec![10.0, 20.0, 30.0]);
    /// assert_eq!(sweep::Axis::parse("c=0:1/5").unwrap().values, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    /// assert_eq!(sweep::Axis::parse("m=1,2").unwrap().values, vec![1.0, 2.0]);
    /// assert_eq!(sweep::Axis::parse("th=0,pi/2").unwrap().values, vec![0.0, std::f64::consts::FRAC_PI_2]);
    /// assert!(sweep::Axis::parse("k=1:2:0").is_err());
    /// assert!(sweep::Axis::parse("k=1:2:1e-20").unwrap_err().to_string().contains("too many"));
    /// assert!(sweep::Axis::parse("k=1:100/18446744073709551615").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Axis, GridError> {
        let fail = |problem: String| GridError::Axis {
            text: text.to_string(),
            problem,
        };
        let (name, spec) = text.split_once('=').ok_or_else(|| {
            fail("write NAME=LOW:HIGH:STEP, NAME=LOW:HIGH/COUNT or NAME=V1,V2,…".into())
        })?;
        let name = name.trim().to_string();
        if name.is_empty() {
            return Err(fail("the name is missing".into()));
        }
        let number = |s: &str| -> Result<f64, GridError> {
            sym::constant_value(s.trim()).map_err(|e| {
                let hint = e
                    .hint
                    .as_deref()
                    .map(|h| format!("; {h}"))
                    .unwrap_or_default();
                let column = e.column(s.trim());
                fail(format!(
                    "`{}`: {} (at column {column}{hint})",
                    s.trim(),
                    e.message
                ))
            })
        };
        let values = if let Some((lo, rest)) = spec.split_once(':') {
            let lo = number(lo)?;
            if let Some((hi, count)) =
                split_outside_parentheses(rest, '/').filter(|_| !rest.contains(':'))
            {
                let hi = number(hi)?;
                let count: usize = count.trim().parse().ok().filter(|&c| c >= 2).ok_or_else(|| {
                    fail(format!(
                        "the count after `/` is a whole number ≥ 2, not `{}` (a HIGH with a division is written in parentheses: 0:(pi/2)/5)",
                        count.trim()
                    ))
                })?;
                if count > MAX_VALUES {
                    return Err(fail(format!(
                        "{count} values are too many (at most {MAX_VALUES})"
                    )));
                }
                (0..count)
                    .map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64)
                    .collect()
            } else {
                let (hi, step) = rest
                    .split_once(':')
                    .ok_or_else(|| fail("a range is LOW:HIGH:STEP or LOW:HIGH/COUNT".into()))?;
                let (hi, step) = (number(hi)?, number(step)?);
                if step <= 0.0 || hi < lo {
                    return Err(fail(
                        "the step must be positive and HIGH at least LOW".into(),
                    ));
                }
                // counted in floating point first: a tiny step must not overflow
                let count = ((hi - lo) / step * (1.0 + 1e-12)).floor() + 1.0;
                if count.is_nan() || count > MAX_VALUES as f64 {
                    return Err(fail(format!(
                        "{count:.3e} values are too many (at most {MAX_VALUES})"
                    )));
                }
                (0..count as usize).map(|i| lo + step * i as f64).collect()
            }
        } else {
            split_all_outside_parentheses(spec, ',')
                .into_iter()
                .map(number)
                .collect::<Result<Vec<_>, _>>()?
        };
        Ok(Axis { name, values })
    }
}

/// The text before and after the first `sep` outside parentheses.
fn split_outside_parentheses(s: &str, sep: char) -> Option<(&str, &str)> {
    let mut depth = 0i32;
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            c if c == sep && depth == 0 => return Some((&s[..i], &s[i + c.len_utf8()..])),
            _ => {}
        }
    }
    None
}

/// The pieces of `s` between the `sep`s outside parentheses.
fn split_all_outside_parentheses(s: &str, sep: char) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = s;
    while let Some((a, b)) = split_outside_parentheses(rest, sep) {
        out.push(a);
        rest = b;
    }
    out.push(rest);
    out
}

/// Every combination of the axes' values, the last axis varying fastest.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    axes: Vec<Axis>,
    len: usize,
}

impl Grid {
    /// The grid of `axes`; an error when a name repeats or the runs are too many.
    ///
    /// ```
    /// let g = sweep::Grid::new(vec![sweep::Axis::parse("a=1,2").unwrap(), sweep::Axis::parse("b=0,5,9").unwrap()]).unwrap();
    /// assert_eq!(g.len(), 6);
    /// assert_eq!(g.assignments(4), vec![("a".to_string(), 2.0), ("b".to_string(), 5.0)]);
    /// ```
    pub fn new(axes: Vec<Axis>) -> Result<Grid, GridError> {
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.name == a.name) {
                return Err(GridError::Repeated(a.name.clone()));
            }
        }
        let len = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX);
        if len > MAX_RUNS {
            return Err(GridError::TooMany { runs: len });
        }
        Ok(Grid { axes, len })
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No runs (an axis without values).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The swept names, in order.
    pub fn names(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.name.clone()).collect()
    }

    /// The swept names that are parameters of `model` (the ones the compiled
    /// system keeps free).
    pub fn parameters(&self, model: &mech::Model) -> Vec<String> {
        self.axes
            .iter()
            .filter(|a| {
                model
                    .parameters
                    .iter()
                    .any(|p| model.cx.symbol(p.symbol).name == a.name)
            })
            .map(|a| a.name.clone())
            .collect()
    }

    /// The assignments of run `k`.
    pub fn assignments(&self, k: usize) -> Vec<(String, f64)> {
        let mut out = vec![(String::new(), 0.0); self.axes.len()];
        let mut rest = k;
        for (slot, a) in out.iter_mut().zip(&self.axes).rev() {
            let m = a.values.len().max(1);
            *slot = (a.name.clone(), a.values[rest % m]);
            rest /= m;
        }
        out
    }
}

/// What a sweep runs: a number of runs, each a list of assignments.
pub trait Runs: Sync {
    /// Number of runs.
    fn len(&self) -> usize;
    /// No runs at all.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The assignments of run `k`.
    fn assignments(&self, k: usize) -> Vec<(String, f64)>;
    /// Every name some run assigns, each once.
    fn names(&self) -> Vec<String>;
}

impl Runs for Grid {
    fn len(&self) -> usize {
        self.len
    }
    fn assignments(&self, k: usize) -> Vec<(String, f64)> {
        Grid::assignments(self, k)
    }
    fn names(&self) -> Vec<String> {
        Grid::names(self)
    }
}

/// Runs given one by one (Python's `sweep` builds them itself).
impl Runs for Vec<Vec<(String, f64)>> {
    fn len(&self) -> usize {
        <[Vec<(String, f64)>]>::len(self)
    }
    fn assignments(&self, k: usize) -> Vec<(String, f64)> {
        self[k].clone()
    }
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for (n, _) in self.iter().flatten() {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
        names
    }
}
