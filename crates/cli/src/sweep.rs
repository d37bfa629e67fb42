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
    let grid = sweep::Grid::new(axes).map_err(|e| Failure::Input(format!("--grid {e}")))?;
    let mut file = crate::load::load(&args.model)?;
    if let Some(o) = &args.out {
        crate::outputs::check_output(&file.file, o)?;
    }
    // one compiled system, the swept parameters its free inputs, shared by every thread
    let request = pipeline::Request {
        free: grid.parameters(&file.model),
        budget: args.budget.budget(),
        ..Default::default()
    };
    let built = pipeline::system(&mut file, &request)?;
    let compiled = built.system.compiled().clone();
    // a name the grid sweeps must be a parameter, a coordinate or a rate
    if let Some(e) = sweep::unknown_name(&compiled, &grid) {
        return Err(Failure::Input(format!("--grid {e}")));
    }
    let states = sweep::state_names(&file.model);
    let names = grid.names();
    let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let p = indicatif::ProgressBar::new(grid.len() as u64);
        p.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweeping [{bar:40}] {pos}/{len} runs {elapsed} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        p
    });
    let started = std::time::Instant::now();
    // rows written in the grid's order as the runs finish: an interrupted or
    // failing sweep keeps every row before
    let mut out = crate::simulate::CsvOut::open(args.out.as_deref())?;
    out.write_rows(sweep::csv_header(&names, &states).as_bytes())
        .map_err(|e| Failure::Io(format!("cannot write the CSV: {e}")))?;
    let (mut written, mut failed) = (0usize, 0usize);
    let streamed = sweep::stream(
        &compiled,
        &grid,
        &opts,
        &|k| {
            if let Some(b) = &bar {
                b.set_position(k as u64);
            }
        },
        &mut |o| {
            failed += usize::from(o.error.is_some());
            written += 1;
            out.write_rows(sweep::csv_row(&o, &names).as_bytes())
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    streamed.map_err(|e| Failure::Io(format!("cannot write the CSV: {e}")))?;
    let wall = started.elapsed().as_secs_f64();
    eprintln!(
        "{} runs ({} failed) in {:.3} s: {:.0} runs/s on {} threads",
        written,
        failed,
        wall,
        written as f64 / wall.max(1e-9),
        sweep::threads()
    );
    Ok(ExitCode::SUCCESS)
}
