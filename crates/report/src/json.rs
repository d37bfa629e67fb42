//! A document as JSON: its [`Data`](crate::Data), every expression in the model
//! file's syntax, pretty-printed with a final newline.
//!
//! Why the data is a tree of its own beside the sections rather than keys on
//! the displayed items: the JSON of every command is a contract (its schema is
//! `docs/json-schema.md`, its bytes are pinned by tests), and it is not the
//! display. It holds what the display leaves out (the bodies' masses and
//! accelerations, names of multipliers, residuals, the eigenvalues as numbers),
//! its expressions are in display form without the like terms collected that
//! the display collects, and its keys come in an order (per body: position,
//! velocity, acceleration, …) that is not the display's (positions of every
//! body, then velocities). Keys on display items would have to be reordered
//! and supplemented by hidden items until they were such a tree; so each
//! producer writes the tree in its schema's order next to the sections, and
//! this renderer is the one place that turns it into JSON text.

use crate::data::Data;
use crate::document::Document;
use serde_json::{Map, Value};
use sym::Context;

/// The value of `d`, expressions in the model file's syntax.
fn value(cx: &Context, d: &Data) -> Value {
    match d {
        Data::Null => Value::Null,
        Data::Bool(b) => Value::Bool(*b),
        Data::Count(n) => Value::from(*n),
        Data::Number(x) => Value::from(*x),
        Data::Text(s) => Value::String(s.clone()),
        Data::Expr(e) => Value::String(cx.to_plain(*e)),
        Data::List(v) => Value::Array(v.iter().map(|x| value(cx, x)).collect()),
        Data::Map(m) => {
            let mut out = Map::new();
            for (k, v) in m {
                out.insert(k.clone(), value(cx, v));
            }
            Value::Object(out)
        }
    }
}

/// The document's data as a JSON value.
///
/// ```
/// let mut f = model::read_model("p.lag", "coordinate x\nparticle p mass m at (x, 0)\nparameter m").unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let doc = report::document(&mut f.model, &d);
/// let v = report::json_value(&f.model.cx, &doc);
/// assert_eq!(v["mass_matrix"][0][0], "m");
/// ```
pub fn to_value(cx: &Context, doc: &Document) -> Value {
    value(cx, &doc.data)
}

/// The document as JSON text (pretty-printed, ending in a newline).
pub fn json(cx: &Context, doc: &Document) -> String {
    let mut s = serde_json::to_string_pretty(&to_value(cx, doc)).unwrap_or_default();
    s.push('\n');
    s
}
