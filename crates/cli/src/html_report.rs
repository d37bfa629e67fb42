//! `lagrange report MODEL [simulate options] -o report.html`: one self-contained
//! web page with the derivation, the plots and the mechanism moving. The run
//! behind it ([`motion`]) is shared with `animate`.

use crate::load::{load, BudgetArgs, Failure};
use crate::outputs::check_output;
use crate::simulate::{options, Integration, PlotRows, Values};
use std::process::ExitCode;

/// What `report` and `animate` run: the model with `simulate`'s options.
#[derive(clap::Args)]
pub struct Run {
    /// The model file.
    pub model: String,
    #[command(flatten)]
    pub integration: Integration,
    #[command(flatten)]
    pub values: Values,
    #[command(flatten)]
    pub budget: BudgetArgs,
}

/// Command-line options of `report`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub run: Run,
    /// The HTML file to write.
    #[arg(long, short)]
    pub out: String,
}

/// A simulated run, ready to be shown.
pub struct Motion {
    /// The model, derived.
    pub file: model::ModelFile,
    /// Its derivation.
    pub derivation: mech::Derivation,
    /// What to draw.
    pub drawing: report::Drawing,
    /// The samples, the drawing's places at each, and what the plots need.
    pub simulation: report::html::Simulation,
}

/// Loads, derives and simulates the model as `simulate` would, and places the
/// drawing at every sample kept (at most about 20 000, evenly thinned).
/// `out` is checked against the model's path before any work.
pub fn motion(run: &Run, out: &str) -> Result<Motion, Failure> {
    let options = options(&run.integration)?;
    let mut file = load(&run.model)?;
    check_output(&file.file, out)?;
    // the same system `simulate` builds (a long tree runs on the sweeps)
    let request = run.values.request(run.budget)?;
    let built = pipeline::system(&mut file, &request)?;
    let mut system = built.system;
    let d = match built.derivation {
        Some(d) => d,
        // the page shows what was derived: the energies of a tree run without
        // Lagrange's equations
        None => pipeline::derive_as(&mut file, &request.budget, pipeline::Derivation::Energies)?,
    };
    let settings = request.values.settings(&mut file)?;
    let mut rows = PlotRows::new();
    let result = sim::simulate(&mut system, &options, &mut rows);
    let (summary, failure) = match result {
        Ok(s) => (s, None),
        Err(f) => (f.summary, Some(f.error.to_string())),
    };
    let drawing = report::Drawing::new(&mut file.model, &settings.parameters, &settings.inputs);
    let n = file.model.coordinates.len();
    let data = rows.data;
    let frames = data
        .rows
        .iter()
        .map(|r| drawing.positions(&file.model.cx, r[0], &r[1..1 + n]))
        .collect();
    let events = summary
        .events
        .iter()
        .map(|e| (e.t, format!("{:?} at {}", e.kind, e.joint)))
        .collect();
    let simulation = report::html::Simulation {
        units: crate::columns::units(&file.model, &data.columns),
        columns: data.columns,
        rows: data.rows,
        events,
        frames,
        failure,
        notes: summary.notes.clone(),
        time_dependent: crate::columns::moved_by_time(&file.model),
    };
    Ok(Motion {
        file,
        derivation: d,
        drawing,
        simulation,
    })
}

/// Exit 3 (as `simulate`) when the run failed: the output shows it up to there.
pub fn stopped_early(simulation: &report::html::Simulation) -> ExitCode {
    match &simulation.failure {
        None => ExitCode::SUCCESS,
        Some(f) => {
            eprintln!(
                "error: the simulation stopped early: {f}; what was computed before is shown"
            );
            ExitCode::from(3)
        }
    }
}

/// Runs `report`.
pub fn run(args: Args) -> Result<ExitCode, Failure> {
    let mut m = motion(&args.run, &args.out)?;
    let doc = report::document(&mut m.file.model, &m.derivation);
    let coordinates: Vec<String> = m
        .file
        .model
        .coordinates
        .iter()
        .map(|c| m.file.model.cx.symbol(c.symbol).name.clone())
        .collect();
    let page = report::html::html(
        &m.file.model.cx,
        &doc,
        &m.drawing,
        &m.simulation,
        &coordinates,
    );
    crate::outputs::write_whole(&args.out, page.as_bytes())?;
    eprintln!(
        "wrote `{}`: the derivation, {} samples and the animation",
        args.out,
        m.simulation.rows.len()
    );
    Ok(stopped_early(&m.simulation))
}
