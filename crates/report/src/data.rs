//! A document's content for machines: a tree of named values, in the order
//! the schema gives them. Expressions stay expressions ([`Data::Expr`]) until
//! the JSON renderer prints them in the model file's syntax.

use sym::Id;

/// A value of a document's data.
#[derive(Clone, Debug, Default)]
pub enum Data {
    /// Nothing (JSON `null`).
    #[default]
    Null,
    /// True or false.
    Bool(bool),
    /// A count, a line or a column.
    Count(u64),
    /// A number (JSON `null` when not finite).
    Number(f64),
    /// Words or a name.
    Text(String),
    /// An expression, written in the model file's syntax.
    Expr(Id),
    /// A list.
    List(Vec<Data>),
    /// Named values, in order.
    Map(Vec<(String, Data)>),
}

impl Data {
    /// Named values, in the order given.
    ///
    /// ```
    /// let d = report::Data::map([("passed", true.into()), ("model", "p".into())]);
    /// assert!(matches!(d, report::Data::Map(m) if m[1].0 == "model"));
    /// ```
    pub fn map<K: Into<String>>(entries: impl IntoIterator<Item = (K, Data)>) -> Data {
        Data::Map(entries.into_iter().map(|(k, v)| (k.into(), v)).collect())
    }

    /// A list of expressions.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let x = cx.zero();
    /// assert!(matches!(report::Data::exprs(&[x, x]), report::Data::List(l) if l.len() == 2));
    /// ```
    pub fn exprs(v: &[Id]) -> Data {
        Data::List(v.iter().map(|&e| Data::Expr(e)).collect())
    }

    /// Rows of expressions.
    ///
    /// ```
    /// let mut cx = sym::Context::new();
    /// let x = cx.zero();
    /// assert!(matches!(report::Data::expr_rows(&[vec![x]]), report::Data::List(l) if l.len() == 1));
    /// ```
    pub fn expr_rows(rows: &[Vec<Id>]) -> Data {
        Data::List(rows.iter().map(|r| Data::exprs(r)).collect())
    }

    /// Adds `key: value` at the end of a map (nothing for any other value).
    ///
    /// ```
    /// let mut d = report::Data::map::<&str>([]);
    /// d.push("minimal", report::Data::Null);
    /// assert!(matches!(d, report::Data::Map(m) if m.len() == 1));
    /// ```
    pub fn push(&mut self, key: impl Into<String>, value: Data) {
        if let Data::Map(m) = self {
            m.push((key.into(), value));
        }
    }
}

impl From<bool> for Data {
    fn from(b: bool) -> Data {
        Data::Bool(b)
    }
}

impl From<usize> for Data {
    fn from(n: usize) -> Data {
        Data::Count(n as u64)
    }
}

impl From<f64> for Data {
    fn from(x: f64) -> Data {
        Data::Number(x)
    }
}

impl From<&str> for Data {
    fn from(s: &str) -> Data {
        Data::Text(s.to_string())
    }
}

impl From<String> for Data {
    fn from(s: String) -> Data {
        Data::Text(s)
    }
}

impl From<&String> for Data {
    fn from(s: &String) -> Data {
        Data::Text(s.clone())
    }
}

impl<T: Into<Data>> From<Option<T>> for Data {
    fn from(x: Option<T>) -> Data {
        x.map_or(Data::Null, Into::into)
    }
}

impl<T: Into<Data>> From<Vec<T>> for Data {
    fn from(v: Vec<T>) -> Data {
        Data::List(v.into_iter().map(Into::into).collect())
    }
}

impl<T: Into<Data> + Clone> From<&[T]> for Data {
    fn from(v: &[T]) -> Data {
        Data::List(v.iter().cloned().map(Into::into).collect())
    }
}
