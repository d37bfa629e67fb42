//! FMI 2.0 Functional Mock-up Units (Model Exchange and Co-Simulation) for
//! Linux x86-64: `modelDescription.xml`, the generated C sources with the FMI
//! interface (`fmi2.c`), and the binary compiled from them, zipped.

use crate::{CodegenError, File, Language, System};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::Command;

/// The FMI interface; `@NAME@`, `@UPPER@` and `@GUID@` are filled in.
const FMI2_C: &str = include_str!("fmi2.c");

/// A unit by its dimension: a named SI unit where there is one, else base
/// units with powers (`kg*m^2`, `rad/s`); `None` when dimensionless.
fn unit_name(d: &sym::Dimension) -> Option<(String, [i32; 7], bool)> {
    let (e, angle) = d.integer_exponents()?;
    if e == [0; 7] {
        return angle.then(|| ("rad".into(), e, true));
    }
    let named = [
        ("N", [1, 1, -2, 0, 0, 0, 0]),
        ("J", [1, 2, -2, 0, 0, 0, 0]),
        ("W", [1, 2, -3, 0, 0, 0, 0]),
        ("Pa", [1, -1, -2, 0, 0, 0, 0]),
    ];
    if !angle {
        if let Some((n, _)) = named.iter().find(|(_, x)| *x == e) {
            return Some((n.to_string(), e, false));
        }
    }
    let base = ["kg", "m", "s", "A", "K", "mol", "cd"];
    let power = |b: &str, k: i32| {
        if k == 1 {
            b.to_string()
        } else {
            format!("{b}^{k}")
        }
    };
    let mut num: Vec<String> = Vec::new();
    if angle {
        num.push("rad".into());
    }
    num.extend(
        base.iter()
            .zip(e)
            .filter(|(_, k)| *k > 0)
            .map(|(b, k)| power(b, k)),
    );
    let den: Vec<String> = base
        .iter()
        .zip(e)
        .filter(|(_, k)| *k < 0)
        .map(|(b, k)| power(b, -k))
        .collect();
    let mut s = if num.is_empty() {
        "1".to_string()
    } else {
        num.join("*")
    };
    if !den.is_empty() {
        s.push('/');
        s.push_str(&den.join("/"));
    }
    Some((s, e, angle))
}

/// XML text with `&`, `<`, `>` and `"` escaped.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A GUID from a 128-bit FNV-1a hash of `text`: the same model gives the same GUID.
fn guid(text: &str) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

/// One scalar variable of the model description.
struct Variable {
    name: String,
    causality: &'static str,
    variability: &'static str,
    initial: Option<&'static str>,
    start: Option<f64>,
    derivative_of: Option<usize>,
    unit: Option<sym::Dimension>,
    description: String,
}

/// The variables in value-reference order: parameters, q, q̇, der(q), der(q̇),
/// inputs, T, V, reactions (the order `fmi2.c` assumes).
fn variables(sys: &System) -> Vec<Variable> {
    let n = sys.n();
    let mut v = Vec::new();
    for p in &sys.parameters {
        v.push(Variable {
            name: p.name.clone(),
            causality: "parameter",
            variability: "fixed",
            initial: None,
            start: Some(p.value),
            derivative_of: None,
            unit: p.dimension,
            description: "parameter".into(),
        });
    }
    let per_second = |d: Option<sym::Dimension>| d.map(|d| d.over(sym::Dimension::time()));
    for i in 0..2 * n {
        let (name, unit) = if i < n {
            (sys.coordinates[i].clone(), sys.coordinate_dimensions[i])
        } else {
            (
                sys.velocities[i - n].clone(),
                per_second(sys.coordinate_dimensions[i - n]),
            )
        };
        v.push(Variable {
            name,
            causality: "output",
            variability: "continuous",
            initial: Some("exact"),
            start: Some(sys.initial[i]),
            derivative_of: None,
            unit,
            description: if i < n { "coordinate" } else { "rate" }.into(),
        });
    }
    let states = sys.parameters.len();
    for i in 0..2 * n {
        let state = &v[states + i];
        let unit = per_second(state.unit);
        v.push(Variable {
            name: format!("der({})", state.name),
            causality: "local",
            variability: "continuous",
            initial: None,
            start: None,
            derivative_of: Some(states + i + 1),
            unit,
            description: String::new(),
        });
    }
    for u in &sys.inputs {
        v.push(Variable {
            name: u.name.clone(),
            causality: "input",
            variability: "continuous",
            initial: None,
            start: Some(0.0),
            derivative_of: None,
            unit: u.dimension,
            description: "input".into(),
        });
    }
    let names = [("kinetic_energy", "T"), ("potential_energy", "V")];
    for (name, what) in names {
        v.push(Variable {
            name: name.into(),
            causality: "output",
            variability: "continuous",
            initial: Some("calculated"),
            start: None,
            derivative_of: None,
            unit: Some(sym::Dimension::energy()),
            description: what.into(),
        });
    }
    for r in crate::lang::reaction_names(sys) {
        v.push(Variable {
            name: r,
            causality: "output",
            variability: "continuous",
            initial: Some("calculated"),
            start: None,
            derivative_of: None,
            unit: Some(sym::Dimension::force()),
            description: "joint reaction on the child body".into(),
        });
    }
    v
}

/// `modelDescription.xml` with the given GUID.
fn model_description(sys: &System, guid: &str) -> String {
    let vars = variables(sys);
    let name = &sys.name;
    let mut units: Vec<(String, [i32; 7], bool)> = Vec::new();
    for var in &vars {
        if let Some(u) = var.unit.as_ref().and_then(unit_name) {
            if !units.iter().any(|x| x.0 == u.0) {
                units.push(u);
            }
        }
    }
    let mut s = String::new();
    let _ = write!(
        s,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{guid}\"\n\
         \x20 description=\"equations of motion derived by lagrange\" generationTool=\"lagrange {version}\"\n\
         \x20 variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n\
         \x20 <ModelExchange modelIdentifier=\"{name}\" canNotUseMemoryManagementFunctions=\"true\"/>\n\
         \x20 <CoSimulation modelIdentifier=\"{name}\" canHandleVariableCommunicationStepSize=\"true\" canNotUseMemoryManagementFunctions=\"true\"/>\n",
        version = env!("CARGO_PKG_VERSION"),
    );
    if !units.is_empty() {
        s.push_str("  <UnitDefinitions>\n");
        let base = ["kg", "m", "s", "A", "K", "mol", "cd"];
        for (u, e, angle) in &units {
            let mut attrs: Vec<String> = base
                .iter()
                .zip(e)
                .filter(|(_, k)| **k != 0)
                .map(|(b, k)| format!("{b}=\"{k}\""))
                .collect();
            if *angle {
                attrs.push("rad=\"1\"".into());
            }
            let _ = writeln!(
                s,
                "    <Unit name=\"{}\"><BaseUnit {}/></Unit>",
                xml(u),
                attrs.join(" ")
            );
        }
        s.push_str("  </UnitDefinitions>\n");
    }
    s.push_str("  <DefaultExperiment startTime=\"0\" stopTime=\"10\" tolerance=\"1e-10\"/>\n");
    s.push_str("  <ModelVariables>\n");
    for (vr, var) in vars.iter().enumerate() {
        let _ = write!(
            s,
            "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" causality=\"{}\" variability=\"{}\"",
            vr + 1,
            xml(&var.name),
            var.causality,
            var.variability
        );
        if let Some(i) = var.initial {
            let _ = write!(s, " initial=\"{i}\"");
        }
        if !var.description.is_empty() {
            let _ = write!(s, " description=\"{}\"", xml(&var.description));
        }
        s.push_str(">\n      <Real");
        if let Some(d) = var.derivative_of {
            let _ = write!(s, " derivative=\"{d}\"");
        }
        if let Some(v) = var.start {
            let _ = write!(s, " start=\"{v:?}\"");
        }
        if let Some((u, _, _)) = var.unit.as_ref().and_then(unit_name) {
            let _ = write!(s, " unit=\"{}\"", xml(&u));
        }
        s.push_str("/>\n    </ScalarVariable>\n");
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let index = |pred: &dyn Fn(&Variable) -> bool| -> Vec<usize> {
        vars.iter()
            .enumerate()
            .filter(|(_, v)| pred(v))
            .map(|(i, _)| i + 1)
            .collect()
    };
    for i in index(&|v| v.causality == "output") {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </Outputs>\n    <Derivatives>\n");
    for i in index(&|v| v.derivative_of.is_some()) {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </Derivatives>\n    <InitialUnknowns>\n");
    for i in index(&|v| v.derivative_of.is_some() || v.initial == Some("calculated")) {
        let _ = writeln!(s, "      <Unknown index=\"{i}\"/>");
    }
    s.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

/// `s` as a C string literal.
fn c_string(s: &str) -> String {
    let mut out = String::from('"');
    for c in s.chars() {
        match c {
            '"' | '\\' | '?' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_ascii_graphic() || c == ' ' => out.push(c),
            c => {
                let mut buf = [0u8; 4];
                for b in c.encode_utf8(&mut buf).bytes() {
                    out.push_str(&format!("\\{b:03o}"));
                }
            }
        }
    }
    out.push('"');
    out
}

/// The rules of the parameters' values as `fmi2.c` checks them: their count,
/// what each says, whether each is strict, the parameters each depends on
/// (indices, each list ended by -1) and `lg_rules(p, out)` computing each
/// one's quantity.
fn rules_c(sys: &System) -> Result<String, CodegenError> {
    let mut text: Vec<String> = sys.rules.iter().map(|r| c_string(&r.description)).collect();
    text.push("NULL".into());
    let mut strict: Vec<&str> = sys
        .rules
        .iter()
        .map(|r| if r.strict { "1" } else { "0" })
        .collect();
    strict.push("0");
    let mut uses: Vec<String> = Vec::new();
    let mut first: Vec<String> = Vec::new();
    for r in &sys.rules {
        first.push(uses.len().to_string());
        uses.extend(r.parameters.iter().map(|j| j.to_string()));
        uses.push("-1".into());
    }
    first.push(uses.len().to_string());
    uses.push("-1".into());
    Ok(format!(
        "#define NRULES {}\n\
         static const char *const lg_rule_text[NRULES + 1] = {{{}}};\n\
         static const int lg_rule_strict[NRULES + 1] = {{{}}};\n\
         static const int lg_rule_first[NRULES + 1] = {{{}}};\n\
         static const int lg_rule_uses[] = {{{}}};\n{}",
        sys.rules.len(),
        text.join(", "),
        strict.join(", "),
        first.join(", "),
        uses.join(", "),
        crate::lang::c::parameter_function(sys, "lg_rules", &sys.rule_values)?
    ))
}

/// The files of the FMU but its binary: `modelDescription.xml` first, then the
/// sources (under `sources/`).
///
/// ```
/// let text = "parameter m = 1 unit kg\ncoordinate x = 1 unit m\nparticle p mass m at (x, 0)\n";
/// let mut f = model::read_model("free.lag", text).unwrap();
/// let d = mech::derive(&mut f.model).unwrap();
/// let sys = codegen::system(&mut f.model, &d).unwrap();
/// let files = codegen::fmu_files(&sys).unwrap();
/// assert!(files[0].text.contains(r#"<ScalarVariable name="x_dot" valueReference="2""#));
/// assert!(files.iter().any(|f| f.name == "sources/fmi2.c"));
/// ```
pub fn fmu_files(sys: &System) -> Result<Vec<File>, CodegenError> {
    let placeholder = model_description(sys, "{00000000-0000-0000-0000-000000000000}");
    let mut sources = crate::emit(sys, Language::C)?;
    sources.retain(|f| f.name != "example.c");
    let rules = rules_c(sys)?;
    let mut all_text = placeholder.clone() + &rules;
    for f in &sources {
        all_text.push_str(&f.text);
    }
    let guid = guid(&all_text);
    let fmi = FMI2_C
        .replace("@RULES@", &rules)
        .replace("@NAME@", &sys.name)
        .replace("@UPPER@", &sys.name.to_ascii_uppercase())
        .replace("@GUID@", &guid);
    let mut files = vec![File {
        name: "modelDescription.xml".into(),
        text: model_description(sys, &guid),
    }];
    for f in sources {
        files.push(File {
            name: format!("sources/{}", f.name),
            text: f.text,
        });
    }
    files.push(File {
        name: "sources/fmi2.c".into(),
        text: fmi,
    });
    Ok(files)
}

/// Builds the FMU: compiles the sources with `cc` in `work` (a private
/// directory the caller provides and removes) and returns the zip archive's
/// bytes. `interrupt`, once set, kills the compiler: [`CodegenError::Interrupted`].
pub fn build_fmu(
    sys: &System,
    cc: &str,
    work: &Path,
    interrupt: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Vec<u8>, CodegenError> {
    let files = fmu_files(sys)?;
    let build = |e: String| CodegenError::Build(e);
    // `work` must exist: a directory removed under us (an interrupt) is not made again
    let sources = work.join("sources");
    std::fs::create_dir(&sources).map_err(|e| build(format!("{}: {e}", sources.display())))?;
    for f in &files {
        let path = work.join(&f.name);
        std::fs::write(&path, &f.text).map_err(|e| build(format!("{}: {e}", path.display())))?;
    }
    let binary = work.join(format!("{}.so", sys.name));
    let mut command = Command::new(cc);
    command
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-std=c99"])
        .arg(work.join("sources/fmi2.c"))
        .arg(work.join(format!("sources/{}.c", sys.name)))
        .arg("-lm")
        .arg("-o")
        .arg(&binary);
    let out = sim::run_compiler(&mut command, interrupt).map_err(|e| match e {
        sim::CompilerRunError::Interrupted => CodegenError::Interrupted,
        other => build(format!("cannot run the C compiler `{cc}`: {other}")),
    })?;
    if !out.status.success() {
        return Err(build(format!(
            "the C compiler `{cc}` failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    let so = std::fs::read(&binary).map_err(|e| build(format!("{}: {e}", binary.display())))?;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let zerr = |e: zip::result::ZipError| build(format!("writing the archive: {e}"));
    for f in &files {
        zip.start_file(f.name.as_str(), options).map_err(zerr)?;
        zip.write_all(f.text.as_bytes())
            .map_err(|e| build(format!("writing the archive: {e}")))?;
    }
    zip.start_file(format!("binaries/linux64/{}.so", sys.name), options)
        .map_err(zerr)?;
    zip.write_all(&so)
        .map_err(|e| build(format!("writing the archive: {e}")))?;
    let cursor = zip.finish().map_err(zerr)?;
    Ok(cursor.into_inner())
}
