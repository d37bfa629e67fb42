//! `lagrange check` as JSON: both derivations compared, positive definiteness,
//! dimensions and a hand derivation step by step (shared by the CLI and the
//! Python package).

use mech::verify::{FindingKind, Status, StepKind, StepResult};
use serde_json::{json, Value};

/// Does everything hold: both derivations agree (M symmetric where it must
/// be), M positive definite at every sampled state, the dimensions consistent,
/// every step of the hand derivation equal? (`lagrange check` exits 0 then.)
pub fn all_hold(
    file: &model::ModelFile,
    r: &mech::CheckReport,
    pd: Option<Definite>,
    derived_dims: &[mech::dimensions::DerivedDimensionProblem],
    hand: Option<&(model::HandFile, Vec<StepResult>)>,
) -> bool {
    let definite = pd.is_none_or(|p| p.positive == p.checked);
    let dims_hold = file.dimensions.problems.is_empty() && derived_dims.is_empty();
    let hand_holds = hand.is_none_or(|(h, results)| {
        h.dimensions.problems.is_empty()
            && results
                .iter()
                .all(|x| matches!(x.status, Status::Equal { .. }))
    });
    r.passed() && definite && dims_hold && hand_holds
}

/// The sampled positive definiteness of M (see `sim::definiteness`).
#[derive(Clone, Copy, Debug)]
pub struct Definite {
    /// States where M passed a Cholesky factorization.
    pub positive: usize,
    /// States where M was finite.
    pub checked: usize,
    /// States where M was undefined.
    pub undefined: usize,
}

/// What a step is, in the model's names: "position rod", "dL/dX_dot".
pub fn step_name(model: &mech::Model, k: &StepKind) -> String {
    let q = |i: usize| model.cx.symbol(model.coordinates[i].symbol).name.clone();
    let order = |o: &[usize]| o.iter().map(|&i| q(i)).collect::<Vec<_>>().join(", ");
    match k {
        StepKind::Position(b) => format!("position {}", model.bodies[*b].name),
        StepKind::Velocity(b) => format!("velocity {}", model.bodies[*b].name),
        StepKind::Acceleration(b) => format!("acceleration {}", model.bodies[*b].name),
        StepKind::BodyKineticEnergy(b) => format!("T {}", model.bodies[*b].name),
        StepKind::KineticEnergy => "T".into(),
        StepKind::ElementPotential(e) => format!("V {}", model.elements[*e].kind()),
        StepKind::PotentialEnergy => "V".into(),
        StepKind::Lagrangian => "L".into(),
        StepKind::Momentum(i) => format!("dL/d{}_dot", q(*i)),
        StepKind::MomentumRate(i) => format!("d/dt dL/d{}_dot", q(*i)),
        StepKind::CoordinateDerivative(i) => format!("dL/d{}", q(*i)),
        StepKind::Normal(f) => format!("N {}", model.joints[model.frictions[*f].joint].name),
        StepKind::Reaction(j) => format!("reaction {}", model.joints[*j].name),
        StepKind::GeneralizedForce(i) => format!("Q {}", q(*i)),
        StepKind::Equation(i) => format!("equation {}", q(*i)),
        StepKind::MassMatrix(o) => format!("M ({})", order(o)),
        StepKind::Forcing(o) => format!("f ({})", order(o)),
    }
}

/// A finding's kind in words.
pub fn kind_name(k: FindingKind) -> &'static str {
    match k {
        FindingKind::Sign => "sign",
        FindingKind::NumericFactor => "numeric factor",
        FindingKind::TrigSwap => "sin for cos",
        FindingKind::Factor => "factor",
        FindingKind::Missing => "missing term",
        FindingKind::Extra => "extra term",
        FindingKind::Dimension => "dimension",
        FindingKind::Other => "other",
    }
}

/// Line and column (1-based, in characters) of a byte offset.
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// The whole check as `lagrange check --format json` writes it.
pub fn json(
    file: &model::ModelFile,
    r: &mech::CheckReport,
    pd: Option<Definite>,
    derived_dims: &[mech::dimensions::DerivedDimensionProblem],
    hand: Option<&(model::HandFile, Vec<StepResult>)>,
    passed: bool,
) -> Value {
    let text = file.text.clone();
    let cx = &file.model.cx;
    let equations: Vec<Value> = r
        .equations
        .iter()
        .map(|e| {
            json!({
                "coordinate": e.coordinate,
                "agrees": e.agrees,
                "difference": cx.to_plain(e.difference),
            })
        })
        .collect();
    let problem = |text: &str, p: &model::DimensionProblem| {
        let (line, column) = line_column(text, p.span.start);
        json!({"line": line, "column": column, "message": p.message, "text": &text[p.span.clone()]})
    };
    let dims: Vec<Value> = file
        .dimensions
        .problems
        .iter()
        .map(|p| problem(&text, p))
        .collect();
    let derived: Vec<Value> = derived_dims
        .iter()
        .map(|p| json!({"what": p.what, "problem": p.problem}))
        .collect();
    let given = hand.map(|(h, results)| {
        let steps: Vec<Value> = results
            .iter()
            .map(|res| {
                let step = &h.steps[res.step];
                let (status, follows, first, rearranged) = match &res.status {
                    Status::Equal { rearranged } => ("equal", None, false, rearranged.clone()),
                    Status::FollowsFrom { line } => ("follows", Some(*line), false, None),
                    Status::Differs { first } => ("differs", None, *first, None),
                };
                let findings: Vec<Value> = res
                    .findings
                    .iter()
                    .map(|f| {
                        let at = f.given.as_ref().and_then(|g| g.1.clone());
                        json!({
                            "part": f.part,
                            "kind": kind_name(f.kind),
                            "note": f.note,
                            "given": f.given.as_ref().map(|g| cx.to_plain(g.0)),
                            "expected": f.expected.map(|e| cx.to_plain(e)),
                            "text": at.as_ref().map(|sp| &h.text[sp.clone()]),
                            "column": at.map(|sp| line_column(&h.text, sp.start).1),
                        })
                    })
                    .collect();
                json!({
                    "line": step.line,
                    "step": step_name(&file.model, &step.kind),
                    "status": status,
                    "first_departure": first,
                    "follows_from": follows,
                    "rearranged": rearranged,
                    "given": res.given.iter().map(|&e| cx.to_plain(e)).collect::<Vec<_>>(),
                    "correct": res.correct.iter().map(|&e| cx.to_plain(e)).collect::<Vec<_>>(),
                    "difference": res.difference.iter().map(|&e| cx.to_plain(e)).collect::<Vec<_>>(),
                    "findings": findings,
                })
            })
            .collect();
        let hd: Vec<Value> = h.dimensions.problems.iter().map(|p| problem(&h.text, p)).collect();
        json!({"file": h.file, "steps": steps, "dimensions": hd, "unknown_dimensions": h.dimensions.unknown})
    });
    json!({
        "model": file.model.name,
        "passed": passed,
        "equations": equations,
        "mass_matrix_symmetric": r.symmetric,
        "positive_definite": pd.map(|p| json!({"positive": p.positive, "checked": p.checked, "undefined": p.undefined})),
        "dimensions": dims,
        "derivation_dimensions": derived,
        "unknown_dimensions": file.dimensions.unknown,
        "given": given,
    })
}
