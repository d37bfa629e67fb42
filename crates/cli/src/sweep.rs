//! `lagrange sweep MODEL --grid k=10:100:10 --grid m=1,2 --t-end 10 -o results.csv`:
//! one simulation per combination of the grids' values, in parallel on every
//! core, one CSV row each (failed runs too, with their error).

use crate::load::{BudgetArgs, Failure};
use crate::simulate::{options, Integration};
use std::process::ExitCode;

/// `lagrange sweep` options.
#[derive(clap::Args, Clone, Debug)]
pub struct SweepArgs {
    /// The model file.
    pub model: String,
    /// A swept parameter, coordinate or rate: `k=10:100:10` (low:high:step),
    /// `c=0:1/11` (low:high/count) or `m=1,2` (repeatable; every combination runs).
    #[arg(
        long,
        value_name = "NAME=VALUES",
        required = true,
        allow_hyphen_values = true
    )]
    pub grid: Vec<String>,
    #[command(flatten)]
    pub integration: Integration,
    /// CSV file (default: standard output).
    #[arg(long, short)]
    pub out: Option<String>,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// Runs `lagrange sweep`.
pub fn run(args: SweepArgs) -> Result<ExitCode, Failure> {
    let opts = options(&args.integration)?;
    let axes = args
        .grid
        .iter()
        .map(|g| sweep::Axis::parse(g).map_err(|e| Failure::Input(format!("--grid {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.name == a.name) {
            return Err(Failure::Input(format!(
                "--grid `{}` is given twice",
                a.name
            )));
        }
    }
    let runs = sweep::grid(&axes);
    // the model read and derived once here, for its errors with their places
    let (file, _) = crate::load::derived(&args.model, args.budget)?;
    if let Some(o) = &args.out {
        crate::outputs::check_output(&file.file, o)?;
    }
    let states = sweep::state_names(&file.model);
    let text = file.text.clone();
    let path = file.file.clone();
    let budget = args.budget;
    let build = move || {
        let mut f = model::read_model(&path, &text).map_err(|e| e.one_line())?;
        crate::load::derive(&mut f, budget)
            .map(|d| (f.model, d))
            .map_err(|_| "the derivation failed".to_string())
    };
    let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let p = indicatif::ProgressBar::new(runs.len() as u64);
        p.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweeping [{bar:40}] {pos}/{len} runs {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        p
    });
    let started = std::time::Instant::now();
    let outcomes = sweep::run(&build, &runs, &opts, &|k| {
        if let Some(b) = &bar {
            b.set_position(k as u64);
        }
    })
    .map_err(Failure::Input)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let wall = started.elapsed().as_secs_f64();
    let names: Vec<String> = axes.iter().map(|a| a.name.clone()).collect();
    crate::load::write_output(
        args.out.as_deref(),
        &sweep::to_csv(&outcomes, &names, &states),
    )?;
    let failed = outcomes.iter().filter(|o| o.error.is_some()).count();
    eprintln!(
        "{} runs ({} failed) in {:.3} s: {:.0} runs/s on {} threads",
        outcomes.len(),
        failed,
        wall,
        outcomes.len() as f64 / wall.max(1e-9),
        rayon_threads()
    );
    Ok(ExitCode::SUCCESS)
}

/// The worker threads the sweep ran on.
fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
