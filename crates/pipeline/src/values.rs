//! The values a run is given — parameters, initial coordinates and rates, input
//! definitions as text — in the form the simulator binds, with every input
//! definition read the way the model file's are (what it may use, its unit).

use crate::error::Error;

/// Values given at run time, as a user writes them (each in its quantity's
/// declared unit): `--set`, `--init`, `--input` on the command line, `set=`,
/// `init=`, `inputs=` in Python.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    /// Parameter values (`k = 60`).
    pub set: Vec<(String, f64)>,
    /// Initial values of coordinates or rates (`theta = 0.6`, `theta_dot = 0`).
    pub init: Vec<(String, f64)>,
    /// Input definitions as expression text (`f1 = 2*sin(3*t)`).
    pub inputs: Vec<(String, String)>,
}

impl Values {
    /// The simulator's settings for `file` (the inputs read against the model's
    /// scope; names and values checked when the system is built).
    ///
    /// ```
    /// let mut f = pipeline::read("m.lag", "coordinate x\ninput u unit kN\nparticle p mass 1 at (x, 0)\nforce (u, 0) on p at (x, 0)").unwrap();
    /// let v = pipeline::Values { inputs: vec![("u".into(), "2*t".into())], ..Default::default() };
    /// let s = v.settings(&mut f).unwrap();
    /// // 2t kN in N
    /// assert_eq!(f.model.cx.to_plain(s.inputs[0].1), "2000*t");
    /// let bad = pipeline::Values { inputs: vec![("u".into(), "x".into())], ..Default::default() };
    /// assert!(bad.settings(&mut f).unwrap_err().to_string().contains("`x` is a coordinate"));
    /// ```
    pub fn settings(&self, file: &mut model::ModelFile) -> Result<sim::Settings, Error> {
        let mut settings = sim::Settings {
            parameters: self.set.clone(),
            initial: self.init.clone(),
            ..Default::default()
        };
        for (name, text) in &self.inputs {
            let e = file
                .input_definition(name, text)
                .map_err(|m| Error::invalid(format!("input {name}"), m))?;
            settings.inputs.push((name.clone(), e));
        }
        Ok(settings)
    }
}

/// A value given at run time for `option` (`--set alpha`, `set`), written as a
/// number or a constant expression (`5*pi/36`), evaluated exactly and rounded
/// once; a name other than `pi` is refused, with its column.
///
/// ```
/// assert_eq!(pipeline::constant("--set alpha", "5*pi/36").unwrap(), 5.0 * std::f64::consts::PI / 36.0);
/// let e = pipeline::constant("--set alpha", "5*k/36").unwrap_err().to_string();
/// assert!(e.starts_with("--set alpha: `5*k/36`: `k` is not a constant (at column 3"), "{e}");
/// ```
pub fn constant(option: &str, text: &str) -> Result<f64, Error> {
    sym::constant_value(text).map_err(|e| {
        let hint = e
            .hint
            .as_deref()
            .map(|h| format!("; {h}"))
            .unwrap_or_default();
        Error::invalid(
            option,
            format!(
                "`{}`: {} (at column {}{hint})",
                text,
                e.message,
                e.column(text)
            ),
        )
    })
}
