//! `lagrange`: derive, check and simulate the equations of motion of planar
//! mechanical systems described in model files.
//!
//! Exit codes: 0 success; 1 `check` found a disagreement; 2 bad input (a model
//! file error, an unknown option value, a missing parameter value); 3 the
//! simulation failed (the rows computed so far are kept).

mod analysis;
mod animate;
mod check;
mod columns;
mod derive;
mod export;
mod given;
mod html_report;
mod load;
mod outputs;
mod plot;
mod signals;
mod simulate;
mod sweep;

use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "lagrange",
    version,
    about = "Equations of motion by Lagrange's equations: derived, checked, simulated"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum FormatArg {
    Text,
    Latex,
    Markdown,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
enum CheckFormat {
    Text,
    Json,
    Markdown,
    Latex,
}

#[derive(Subcommand)]
enum Command {
    /// Derive the equations of motion step by step.
    Derive {
        /// The model file (`.lag`; the extension may be left out).
        model: String,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: FormatArg,
        /// Write to this file instead of standard output.
        #[arg(long, short)]
        out: Option<String>,
        /// With constraints: also derive the minimal equations, the dependent
        /// coordinates' rates and accelerations eliminated and the multipliers
        /// gone; the independent coordinates are chosen (see --independent).
        #[arg(long)]
        eliminate: bool,
        /// The independent coordinates of the minimal equations, comma-separated
        /// (implies --eliminate), e.g. `--independent th2`.
        #[arg(long, value_name = "COORDINATES")]
        independent: Option<String>,
        /// Also Hamilton's side: the momenta p = ∂L/∂q̇, H by the Legendre
        /// transform, Hamilton's equations and the conserved quantities with
        /// their reasons.
        #[arg(long)]
        hamiltonian: bool,
        /// Routh's reduction for these cyclic coordinates, comma-separated
        /// (`--routh phi,psi`): the Routhian, the reduced equations and the
        /// effective potential, with the conserved quantities.
        #[arg(long, value_name = "COORDINATES")]
        routh: Option<String>,
        #[command(flatten)]
        budget: load::BudgetArgs,
    },
    /// Derive the equations a second, independent way (Newton–Euler) and compare.
    Check {
        /// The model file.
        model: String,
        /// Random states at which M is tested for positive definiteness.
        #[arg(long, default_value_t = 32)]
        samples: usize,
        /// Replace a body's inertia in the Newton–Euler path only (`BODY=EXPR`), to
        /// see the checker catch a wrong model.
        #[arg(long, hide = true)]
        perturb_inertia: Option<String>,
        /// Scale one element's loads in the Newton–Euler path only (`INDEX=FACTOR`).
        #[arg(long, hide = true)]
        perturb_element: Option<String>,
        /// A derivation written by hand (docs/hand-format.md) to check step by step.
        #[arg(long, value_name = "HAND")]
        given: Option<String>,
        /// Output format: text, json (for scripts), markdown or latex (reports).
        #[arg(long, value_enum, default_value = "text")]
        format: CheckFormat,
        #[command(flatten)]
        budget: load::BudgetArgs,
    },
    /// Linearize about an operating point: M₀, C₀, K₀, B₀, the state space A, B,
    /// C, D, the natural frequencies and mode shapes, and the stability.
    Linearize(analysis::LinearizeArgs),
    /// Find the equilibria (q̇ = 0, q̈ = 0, inputs held) and their stability.
    Equilibria(analysis::EquilibriaArgs),
    /// Write a self-contained module (C, Rust, Python, Julia or MATLAB) that
    /// evaluates M, f, the right-hand side, its Jacobians, the reactions and the
    /// energies, with a usage example.
    Codegen(export::CodegenArgs),
    /// Write an FMI 2.0 FMU (Model Exchange and Co-Simulation, Linux x86-64).
    Fmu(export::FmuArgs),
    /// Write the model file of a generated example system.
    Example {
        /// Which family: `chain` (an N-link pendulum on a spring-mounted cart).
        family: String,
        /// Number of links of the chain.
        #[arg(long, default_value_t = 1)]
        links: usize,
        /// Write to this file instead of standard output.
        #[arg(long, short)]
        out: Option<String>,
    },
    /// Integrate the equations of motion; write CSV rows and plots.
    Simulate(simulate::Args),
    /// Simulate every combination of parameter and initial values, in parallel;
    /// one CSV row per run.
    Sweep(sweep::SweepArgs),
    /// Write one self-contained web page: the derivation (MathML), the plots (SVG)
    /// and the mechanism moving, with play, speed and a time slider.
    Report(html_report::Args),
    /// Write the mechanism's motion as an animated GIF.
    Animate(animate::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    signals::install();
    let result = match cli.command {
        Command::Derive {
            model,
            format,
            out,
            eliminate,
            independent,
            hamiltonian,
            routh,
            budget,
        } => derive::run(
            &model,
            format.into(),
            out.as_deref(),
            derive::Minimal {
                wanted: eliminate || independent.is_some(),
                independent,
            },
            derive::Hamilton { hamiltonian, routh },
            budget,
        ),
        Command::Check {
            model,
            samples,
            perturb_inertia,
            perturb_element,
            given,
            format,
            budget,
        } => check::run(
            &model,
            check::CheckArgs {
                samples,
                perturb: &check::Perturb {
                    inertia: perturb_inertia,
                    element: perturb_element,
                },
                given: given.as_deref(),
                format: match format {
                    CheckFormat::Text => check::Format::Text,
                    CheckFormat::Json => check::Format::Json,
                    CheckFormat::Markdown => check::Format::Markdown,
                    CheckFormat::Latex => check::Format::Latex,
                },
            },
            budget,
        ),
        Command::Example { family, links, out } => match family.as_str() {
            "chain" if links >= 1 => {
                outputs::write_output(out.as_deref(), &model::generate::chain(links))
                    .map(|_| ExitCode::SUCCESS)
            }
            "chain" => Err(load::Failure::Input("--links must be at least 1".into())),
            other => Err(load::Failure::Input(format!(
                "unknown example family `{other}`: the families are: chain"
            ))),
        },
        Command::Simulate(args) => simulate::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Report(args) => html_report::run(args),
        Command::Animate(args) => animate::run(args),
        Command::Linearize(args) => analysis::linearize(args),
        Command::Equilibria(args) => analysis::equilibria(args),
        Command::Codegen(args) => export::codegen(args),
        Command::Fmu(args) => export::fmu(args),
    };
    // a signal that arrived ends the command with its status, after the work
    // it interrupted has kept what it wrote and removed what it should
    if let Some(status) = signals::exit_status() {
        if let Err(failure) = result {
            if !matches!(
                failure,
                load::Failure::Pipeline(pipeline::Error::Interrupted)
            ) {
                failure.report();
            }
        }
        eprintln!("interrupted");
        return ExitCode::from(status);
    }
    match result {
        Ok(code) => code,
        Err(failure) => failure.report(),
    }
}

impl From<FormatArg> for report::Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Text => report::Format::Text,
            FormatArg::Latex => report::Format::Latex,
            FormatArg::Markdown => report::Format::Markdown,
            FormatArg::Json => report::Format::Json,
        }
    }
}
