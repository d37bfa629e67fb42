//! The integration options of a run, each checked on its own, in one place for
//! every client.

use crate::error::Error;

/// Integration options as given (`--t-end`, `--dt-out`, `--rtol`, `--atol`,
/// `--method`; Python's keywords of the same names).
#[derive(Clone, Debug, PartialEq)]
pub struct Integration {
    /// End time.
    pub t_end: f64,
    /// Sample spacing.
    pub dt_out: f64,
    /// Relative tolerance (0 for a purely absolute one).
    pub rtol: f64,
    /// Absolute tolerance (0 for a purely relative one).
    pub atol: f64,
    /// `dopri5`, `dop853`, `ros2`, `radau5`, ….
    pub method: String,
    /// Most steps the run may take (`None`: 10⁸, foreseen from the steps' pace).
    pub max_steps: Option<u64>,
}

impl Default for Integration {
    fn default() -> Self {
        let o = sim::Options::default();
        Integration {
            t_end: o.t_end,
            dt_out: o.dt_out,
            rtol: o.rtol,
            atol: o.atol,
            method: "dopri5".into(),
            max_steps: None,
        }
    }
}

/// Output rows above which a run is warned about (its CSV would be gigabytes).
pub const MANY_ROWS: f64 = 1e7;

impl Integration {
    /// The simulator's options; an [`Error::Invalid`] names the option (by its
    /// keyword: `t_end`, `rtol and atol`).
    ///
    /// ```
    /// let o = pipeline::Integration { t_end: 2.0, ..Default::default() }.options().unwrap();
    /// assert_eq!(o.t_end, 2.0);
    /// let e = pipeline::Integration { t_end: -1.0, ..Default::default() }.options().unwrap_err();
    /// assert_eq!(e.to_string(), "t_end: must be positive, got -1");
    /// ```
    pub fn options(&self) -> Result<sim::Options, Error> {
        let method = sim::Method::from_name(&self.method).ok_or_else(|| {
            Error::invalid(
                "method",
                format!(
                    "unknown method `{}`: use {}",
                    self.method,
                    sim::Method::names().join(", ")
                ),
            )
        })?;
        for (option, v) in [("t_end", self.t_end), ("dt_out", self.dt_out)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(option, format!("must be positive, got {v}")));
            }
        }
        if self.max_steps == Some(0) {
            return Err(Error::invalid("max_steps", "must be at least 1"));
        }
        for (option, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    option,
                    format!("must be zero or positive, got {v}"),
                ));
            }
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err(Error::invalid(
                "rtol and atol",
                "cannot both be zero: give at least one tolerance",
            ));
        }
        Ok(sim::Options {
            t_end: self.t_end,
            dt_out: self.dt_out,
            rtol: self.rtol,
            atol: self.atol,
            method,
            max_steps: self.max_steps,
            ..sim::Options::default()
        })
    }

    /// A note when the method is a poor fit for the tolerances: ROS2 is of
    /// order 2, so at tight ones it takes hundreds of times the steps of
    /// DOPRI5 or Radau IIA 5.
    ///
    /// ```
    /// let ros2 = pipeline::Integration { method: "ros2".into(), ..Default::default() };
    /// assert!(ros2.method_note().unwrap().contains("radau5"));
    /// let loose = pipeline::Integration { rtol: 1e-3, ..ros2.clone() };
    /// assert!(loose.method_note().is_none());
    /// ```
    pub fn method_note(&self) -> Option<String> {
        (self.method == "ros2" && self.rtol < 1e-4).then(|| {
            format!(
                "ros2 is of order 2: at rtol {:e} it takes very many steps (on the constrained examples 100–1000 times dopri5's); radau5 is the stiff method for tight tolerances, ros2 suits rtol of 1e-4 and above",
                self.rtol
            )
        })
    }

    /// Rows the run will write; a warning when they are very many.
    pub fn rows_warning(&self) -> Option<String> {
        let rows = self.t_end / self.dt_out;
        (rows > MANY_ROWS).then(|| {
            format!(
                "t_end {} with dt_out {} asks for {:.2e} rows (about {:.0} GB of CSV); a larger dt_out gives fewer",
                self.t_end,
                self.dt_out,
                rows,
                rows * 25.0 * (1.0 + 2.0) * 8.0 / 1e9
            )
        })
    }
}
