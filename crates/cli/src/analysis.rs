//! `lagrange linearize` and `lagrange equilibria`: the linearized equations,
//! state space, modes and stability about an operating point; every equilibrium
//! with its stability.

use crate::load::{derive, load, BudgetArgs, Failure};
use crate::outputs::write_output;
use crate::outputs::{check_distinct, plot_format, Role};
use std::process::ExitCode;

/// Options shared by both commands.
#[derive(clap::Args, Clone, Debug)]
pub struct PointArgs {
    /// Override a parameter's value, e.g. `--set k=60` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Hold an input at a constant, e.g. `--input f1=0.5` (repeatable; default: its
    /// definition at t = 0, or 0).
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub input: Vec<String>,
    /// The time at which time-dependent terms are taken.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub time: f64,
}

/// `lagrange linearize` options.
#[derive(clap::Args, Clone, Debug)]
pub struct LinearizeArgs {
    /// The model file.
    pub model: String,
    /// The operating point, e.g. `--about X=0,theta=pi` (coordinates; rates with
    /// `theta_dot=…`); by default the equilibrium nearest the initial configuration.
    #[arg(long, value_name = "Q=VALUE,…", allow_hyphen_values = true)]
    pub about: Option<String>,
    /// An output y = h(q, q̇, u) for C and D, e.g. `--output 'tip=X + l*sin(theta)'`
    /// (repeatable; default: the coordinates).
    #[arg(long, value_name = "[NAME=]EXPR", allow_hyphen_values = true)]
    pub output: Vec<String>,
    #[command(flatten)]
    pub point: PointArgs,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: crate::FormatArg,
    /// Write to this file instead of standard output.
    #[arg(long, short)]
    pub out: Option<String>,
    /// Plot the mode shapes, .png or .svg.
    #[arg(long)]
    pub plot: Option<String>,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// `lagrange equilibria` options.
#[derive(clap::Args, Clone, Debug)]
pub struct EquilibriaArgs {
    /// The model file.
    pub model: String,
    #[command(flatten)]
    pub point: PointArgs,
    /// Search a coordinate over a range, e.g. `--range X=-2:2` (repeatable;
    /// default: an angle over one period, another ten times its scale about its
    /// initial value).
    #[arg(long, value_name = "Q=LOW:HIGH", allow_hyphen_values = true)]
    pub range: Vec<String>,
    /// Starting points of the search.
    #[arg(long, default_value_t = 256)]
    pub starts: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: crate::FormatArg,
    /// Write to this file instead of standard output.
    #[arg(long, short)]
    pub out: Option<String>,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

fn pair<'a>(s: &'a str, flag: &str) -> Result<(&'a str, &'a str), Failure> {
    s.split_once('=')
        .map(|(a, b)| (a.trim(), b.trim()))
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .ok_or_else(|| Failure::Input(format!("{flag} expects NAME=VALUE, got `{s}`")))
}

fn number(s: &str, flag: &str) -> Result<f64, Failure> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Failure::Input(format!("{flag}: `{s}` is not a number")))
}

/// Splits `a=1,b=f(x, y)` at the commas outside parentheses.
fn split_top(s: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in s.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out.into_iter().filter(|x| !x.trim().is_empty()).collect()
}

/// The parameter values (with `--set`) and the point's inputs and time.
fn values_and_point(
    file: &mut model::ModelFile,
    args: &PointArgs,
) -> Result<(std::collections::HashMap<sym::SymId, f64>, analysis::Point), Failure> {
    let mut set = Vec::new();
    for s in &args.set {
        let (k, v) = pair(s, "--set")?;
        set.push((k.to_string(), number(v, "--set")?));
    }
    let mut inputs = Vec::new();
    for s in &args.input {
        let (k, v) = pair(s, "--input")?;
        inputs.push((k.to_string(), v.to_string()));
    }
    Ok(pipeline::operating_point(file, &set, &inputs, args.time)?)
}

fn coordinate_index(model: &mech::Model, name: &str) -> Option<(usize, bool)> {
    model.coordinates.iter().enumerate().find_map(|(i, c)| {
        if model.cx.symbol(c.symbol).name == name {
            Some((i, false))
        } else if model.cx.symbol(c.velocity).name == name {
            Some((i, true))
        } else {
            None
        }
    })
}

fn analysis_failure(file: &model::ModelFile, e: analysis::AnalysisError) -> Failure {
    Failure::Input(format!("{}: {e}", file.file))
}

/// Runs `linearize`.
pub fn linearize(args: LinearizeArgs) -> Result<ExitCode, Failure> {
    let mut file = load(&args.model)?;
    let mut roles = vec![Role {
        what: "the model",
        path: &file.file,
    }];
    if let Some(o) = &args.out {
        roles.push(Role {
            what: "-o",
            path: o,
        });
    }
    if let Some(p) = &args.plot {
        roles.push(Role {
            what: "--plot",
            path: p,
        });
    }
    let model_path = file.file.clone();
    roles[0].path = &model_path;
    check_distinct(&roles)?;
    let plot = args.plot.as_deref().map(plot_format).transpose()?;
    let d = derive(&mut file, args.budget)?;
    analysis::linearizable(&d).map_err(|e| analysis_failure(&file, e))?;
    let (values, mut point) = values_and_point(&mut file, &args.point)?;
    match &args.about {
        Some(about) => {
            for part in split_top(about) {
                let (k, v) = pair(part, "--about")?;
                let (i, rate, e) = file
                    .state_value(k, v)
                    .map_err(|e| Failure::Input(format!("--about: {e}")))?;
                if rate {
                    point.qd[i] = e;
                } else {
                    point.q[i] = e;
                }
            }
        }
        None => {
            // the equilibrium nearest the initial configuration
            let options = analysis::Options {
                ranges: Vec::new(),
                starts: 0,
            };
            let eq = analysis::equilibria(&mut file.model, &d, &point, &values, &options)
                .map_err(|e| analysis_failure(&file, e))?;
            let e = eq.first().ok_or_else(|| {
                Failure::Input(format!(
                    "{}: no equilibrium near the initial configuration; give the operating point with --about",
                    file.file
                ))
            })?;
            point.q = e.exact.clone();
        }
    }
    let mut outputs = Vec::new();
    for (k, o) in args.output.iter().enumerate() {
        let (name, text) = match o.split_once('=') {
            Some((n, t)) if !n.trim().is_empty() && !n.contains(['(', '*', '+']) => {
                (n.trim().to_string(), t)
            }
            _ => (format!("y{}", k + 1), o.as_str()),
        };
        let e = file
            .motion_expression(&format!("--output {name}"), text)
            .map_err(Failure::Input)?;
        outputs.push((name, e));
    }
    let lin = analysis::linearize(&mut file.model, &d, &point, &outputs, &values)
        .map_err(|e| analysis_failure(&file, e))?;
    let modes = analysis::modes(&lin);
    let doc = analysis::linearization_document(&mut file.model, &lin, &modes);
    let text = report::render_document(&mut file.model.cx, &doc, args.format.into());
    write_output(args.out.as_deref(), &text)?;
    if let (Some(path), Some(format)) = (&args.plot, plot) {
        let names: Vec<String> = lin.states[..lin.numeric.mass.len()].to_vec();
        let shapes: Vec<(String, Vec<f64>)> = modes
            .undamped
            .iter()
            .enumerate()
            .map(|(k, m)| {
                (
                    format!("mode {}: {} Hz", k + 1, report::number(m.hertz())),
                    m.shape.clone(),
                )
            })
            .collect();
        crate::plot::mode_shapes(path, format, &names, &shapes)
            .map_err(|e| Failure::Io(format!("cannot draw `{path}`: {e}")))?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `equilibria`.
pub fn equilibria(args: EquilibriaArgs) -> Result<ExitCode, Failure> {
    let mut file = load(&args.model)?;
    if let Some(o) = &args.out {
        crate::outputs::check_output(&file.file.clone(), o)?;
    }
    let d = derive(&mut file, args.budget)?;
    analysis::linearizable(&d).map_err(|e| analysis_failure(&file, e))?;
    let (values, point) = values_and_point(&mut file, &args.point)?;
    let mut ranges = Vec::new();
    for r in &args.range {
        let (k, v) = pair(r, "--range")?;
        let (i, rate) = coordinate_index(&file.model, k)
            .ok_or_else(|| Failure::Input(format!("--range: `{k}` is not a coordinate")))?;
        if rate {
            return Err(Failure::Input(format!(
                "--range: `{k}` is a rate; equilibria are at rest"
            )));
        }
        let (lo, hi) = v
            .split_once(':')
            .ok_or_else(|| Failure::Input(format!("--range expects Q=LOW:HIGH, got `{r}`")))?;
        // in the coordinate's declared unit
        let q = file.model.coordinates[i].symbol;
        let (lo, hi) = (number(lo, "--range")?, number(hi, "--range")?);
        let (lo, hi) = (file.model.in_si(q, lo), file.model.in_si(q, hi));
        if lo >= hi {
            return Err(Failure::Input(format!(
                "--range {k}: LOW must be below HIGH"
            )));
        }
        ranges.push((i, lo, hi));
    }
    let options = analysis::Options {
        ranges,
        starts: args.starts,
    };
    let found = analysis::equilibria(&mut file.model, &d, &point, &values, &options)
        .map_err(|e| analysis_failure(&file, e))?;
    let doc = analysis::equilibria_document(&mut file.model, &found);
    let text = report::render_document(&mut file.model.cx, &doc, args.format.into());
    write_output(args.out.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
