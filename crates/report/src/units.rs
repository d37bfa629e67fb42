//! The units of a run's columns, for axis labels and legends (the web page's
//! plots and `simulate --plot` alike).

/// Columns paired with their units (`None` where unknown).
#[derive(Clone, Copy, Debug)]
pub struct ColumnUnits<'a> {
    /// Column names.
    pub columns: &'a [String],
    /// Unit of each column, in the same order.
    pub units: &'a [Option<String>],
}

impl<'a> ColumnUnits<'a> {
    /// The unit of column `name`, where known.
    ///
    /// ```
    /// let columns = ["t".to_string(), "X".to_string()];
    /// let units = [Some("s".to_string()), None];
    /// let u = report::ColumnUnits { columns: &columns, units: &units };
    /// assert_eq!(u.of("t"), Some("s"));
    /// assert_eq!(u.labelled("X"), "X");
    /// assert_eq!(u.shared(&columns), None);
    /// ```
    pub fn of(&self, name: &str) -> Option<&'a str> {
        let i = self.columns.iter().position(|c| c == name)?;
        self.units.get(i)?.as_deref()
    }

    /// The unit every named column has, if they share one.
    pub fn shared(&self, names: &[String]) -> Option<&'a str> {
        let first = self.of(names.first()?)?;
        names
            .iter()
            .all(|n| self.of(n) == Some(first))
            .then_some(first)
    }

    /// `name (unit)`, or the name alone when its unit is unknown.
    pub fn labelled(&self, name: &str) -> String {
        match self.of(name) {
            Some(u) => format!("{name} ({u})"),
            None => name.to_string(),
        }
    }
}
