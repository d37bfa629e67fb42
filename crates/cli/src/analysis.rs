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

/// A number or a constant expression (`pi/2`).
fn number(s: &str, flag: &str) -> Result<f64, Failure> {
    Ok(pipeline::constant(flag, s)?)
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

/// The operating point's values (`--set`, `--input`, `--time`), as given.
fn point_request(args: &PointArgs) -> Result<pipeline::PointRequest, Failure> {
    let mut set = Vec::new();
    for s in &args.set {
        let (k, v) = pair(s, "--set")?;
        set.push((k.to_string(), number(v, &format!("--set {k}"))?));
    }
    let mut inputs = Vec::new();
    for s in &args.input {
        let (k, v) = pair(s, "--input")?;
        inputs.push((k.to_string(), v.to_string()));
    }
    Ok(pipeline::PointRequest {
        set,
        inputs,
        time: args.time,
    })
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
    let at = point_request(&args.point)?;
    let about = match &args.about {
        Some(about) => Some(
            split_top(about)
                .into_iter()
                .map(|part| pair(part, "--about").map(|(k, v)| (k.to_string(), v.to_string())))
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let mut outputs = Vec::new();
    for (k, o) in args.output.iter().enumerate() {
        let (name, text) = match o.split_once('=') {
            Some((n, t)) if !n.trim().is_empty() && !n.contains(['(', '*', '+']) => {
                (n.trim().to_string(), t.to_string())
            }
            _ => (format!("y{}", k + 1), o.clone()),
        };
        outputs.push((name, text));
    }
    let pipeline::Linearized {
        linearization: lin,
        modes,
    } = pipeline::linearization(&mut file, &d, &at, about.as_deref(), &outputs)?;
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
    let at = point_request(&args.point)?;
    let mut ranges = Vec::new();
    for r in &args.range {
        let (k, v) = pair(r, "--range")?;
        let (lo, hi) = v
            .split_once(':')
            .ok_or_else(|| Failure::Input(format!("--range expects Q=LOW:HIGH, got `{r}`")))?;
        let flag = format!("--range {k}");
        ranges.push((k.to_string(), number(lo, &flag)?, number(hi, &flag)?));
    }
    let found = pipeline::equilibria(&mut file, &d, &at, &ranges, args.starts)?;
    let doc = analysis::equilibria_document(&mut file.model, &found);
    let text = report::render_document(&mut file.model.cx, &doc, args.format.into());
    write_output(args.out.as_deref(), &text)?;
    Ok(ExitCode::SUCCESS)
}
