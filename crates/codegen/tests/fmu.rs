//! The FMU's entry points, driven from C with arguments a co-simulation master
//! should never send but may: every call returns, promptly (the driver is
//! stopped by an alarm otherwise), and the ones that make no sense return
//! fmi2Error with a message through the logger, leaving the instance as it was.

mod tools;

use std::process::Command;

/// A rigid rod on a pin, with a spring and a damper on its angle, pushed by an
/// input: every quantity the reader holds to a rule is a parameter.
const ROD: &str = "parameter m = 1.5 unit kg\nparameter I = 0.08 unit kg*m^2\n\
    parameter l = 0.6 unit m\nparameter k = 2 unit N*m/rad\nparameter c = 0.1 unit N*m*s/rad\n\
    input F = 0 unit N*m\ncoordinate th = 0.3 rate 0 unit rad\n\
    body rod mass m inertia I angle th at (l/2*sin(th), -l/2*cos(th))\n\
    joint pivot pin ground rod at (0, 0)\ngravity 9.81\nmoment F on th\n\
    spring stiffness k on th\ndamper coefficient c on th\n";

/// The driver: the FMI 2.0 declarations it calls, a logger keeping the last
/// message, an alarm on every call, and one line per case — its name, the
/// status and the last message.
const DRIVER: &str = r#"
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef void *fmi2Component;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;
fmi2Component fmi2Instantiate(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
void fmi2FreeInstance(fmi2Component);
fmi2Status fmi2SetupExperiment(fmi2Component, int, double, double, int, double);
fmi2Status fmi2EnterInitializationMode(fmi2Component);
fmi2Status fmi2ExitInitializationMode(fmi2Component);
fmi2Status fmi2DoStep(fmi2Component, double, double, int);
fmi2Status fmi2SetReal(fmi2Component, const unsigned *, size_t, const double *);
fmi2Status fmi2GetReal(fmi2Component, const unsigned *, size_t, double *);
fmi2Status fmi2SetTime(fmi2Component, double);
fmi2Status fmi2SetContinuousStates(fmi2Component, const double *, size_t);
fmi2Status fmi2GetDerivatives(fmi2Component, double *, size_t);

static char last[1024];
static void logger(void *env, const char *name, fmi2Status s, const char *category, const char *format, ...)
{
    va_list args;
    (void)env; (void)name; (void)s; (void)category;
    va_start(args, format);
    vsnprintf(last, sizeof last, format, args);
    va_end(args);
}
static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

/* value references: parameters m, I, l, k, c; th, th_dot; their derivatives; F */
enum { VR_M = 0, VR_I = 1, VR_K = 3, VR_C = 4, VR_TH = 5, VR_THD = 6, VR_F = 9 };

static fmi2Component fresh(int type)
{
    fmi2Component c = fmi2Instantiate("rod", type, GUID, "", &callbacks, 0, 1);
    if (!c) { printf("instantiate failed\n"); _exit(3); }
    return c;
}

static fmi2Component ready(int type)
{
    fmi2Component c = fresh(type);
    if (fmi2SetupExperiment(c, 1, 1e-8, 0.0, 0, 0.0) || fmi2EnterInitializationMode(c) || fmi2ExitInitializationMode(c)) {
        printf("setup failed: %s\n", last);
        _exit(3);
    }
    return c;
}

static void report(const char *name, fmi2Status s)
{
    printf("%s|%d|%s\n", name, (int)s, s == fmi2OK ? "" : last);
    fflush(stdout);
    last[0] = 0;
    alarm(60); /* the next call gets its own minute */
}

static double get(fmi2Component c, unsigned vr)
{
    double v = NAN;
    fmi2GetReal(c, &vr, 1, &v);
    return v;
}

static void step(const char *name, double h)
{
    fmi2Component c = ready(1);
    double before = get(c, VR_TH);
    fmi2Status s = fmi2DoStep(c, 0.0, h, 1);
    report(name, s);
    if (s != fmi2OK && get(c, VR_TH) != before) printf("%s-moved|%d|the state moved\n", name, 3);
    fmi2FreeInstance(c);
}

static void tolerance(const char *name, double tol)
{
    fmi2Component c = fresh(1);
    report(name, fmi2SetupExperiment(c, 1, tol, 0.0, 0, 0.0));
    fmi2FreeInstance(c);
}

static void set(const char *name, unsigned vr, double v)
{
    fmi2Component c = ready(1);
    double before = get(c, vr);
    fmi2Status s = fmi2SetReal(c, &vr, 1, &v);
    report(name, s);
    if (s != fmi2OK && get(c, vr) != before) printf("%s-changed|%d|the value changed\n", name, 3);
    fmi2FreeInstance(c);
}

/* a parameter value the model reader refuses, then what the FMU says at
 * each later door */
static void rule(const char *name, unsigned vr, double v)
{
    char label[64];
    fmi2Component c = fresh(1);
    fmi2SetupExperiment(c, 1, 1e-8, 0.0, 0, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2SetReal(c, &vr, 1, &v);
    snprintf(label, sizeof label, "%s-exit", name);
    report(label, fmi2ExitInitializationMode(c));
    snprintf(label, sizeof label, "%s-step", name);
    report(label, fmi2DoStep(c, 0.0, 0.01, 1));
    fmi2FreeInstance(c);
    c = fresh(0); /* Model Exchange: at the derivatives */
    fmi2SetReal(c, &vr, 1, &v);
    double d[2];
    snprintf(label, sizeof label, "%s-derivatives", name);
    report(label, fmi2GetDerivatives(c, d, 2));
    fmi2FreeInstance(c);
}

int main(void)
{
    alarm(60);
    step("step-ok", 0.01);
    step("step-inf", INFINITY);
    step("step-1e300", 1e300);
    step("step-1e6", 1e6);
    step("step-nan", NAN);
    step("step-negative", -0.01);
    step("step-zero", 0.0);
    {
        fmi2Component c = ready(1);
        report("step-at-nan", fmi2DoStep(c, NAN, 0.01, 1));
        report("step-at-1e20", fmi2DoStep(c, 1e20, 1.0, 1));
        fmi2FreeInstance(c);
    }
    tolerance("tolerance-ok", 1e-6);
    tolerance("tolerance-1e10", 1e10);
    tolerance("tolerance-one", 1.0);
    tolerance("tolerance-zero", 0.0);
    tolerance("tolerance-negative", -1e-6);
    tolerance("tolerance-nan", NAN);
    {
        fmi2Component c = fresh(1);
        report("tolerance-undefined", fmi2SetupExperiment(c, 0, NAN, 0.0, 0, 0.0));
        report("start-nan", fmi2SetupExperiment(c, 0, 0.0, NAN, 0, 0.0));
        report("stop-before-start", fmi2SetupExperiment(c, 0, 0.0, 1.0, 1, 0.5));
        fmi2FreeInstance(c);
    }
    set("set-ok", VR_M, 2.0);
    set("set-mass-nan", VR_M, NAN);
    set("set-mass-inf", VR_M, INFINITY);
    set("set-state-nan", VR_TH, NAN);
    set("set-rate-inf", VR_THD, -INFINITY);
    set("set-input-nan", VR_F, NAN);
    {
        fmi2Component c = fresh(0);
        report("time-nan", fmi2SetTime(c, NAN));
        double x[2] = {0.1, NAN};
        report("states-nan", fmi2SetContinuousStates(c, x, 2));
        fmi2FreeInstance(c);
    }
    rule("mass-negative", VR_M, -1.0);
    rule("mass-zero", VR_M, 0.0);
    rule("inertia-negative", VR_I, -0.08);
    rule("inertia-zero", VR_I, 0.0);
    rule("stiffness-negative", VR_K, -5.0);
    rule("damping-negative", VR_C, -0.1);
    return 0;
}
"#;

#[test]
fn fmu_entry_points_refuse_nonsense_and_always_return() {
    let test = "fmu_entry_points_refuse_nonsense_and_always_return";
    let Some(cc) = tools::cc(test) else {
        return;
    };
    let mut f = model::read_model("rod.lag", ROD).unwrap();
    let d = mech::derive(&mut f.model).unwrap();
    let sys = codegen::system(&mut f.model, &d).unwrap();
    let files = codegen::fmu_files(&sys).unwrap();
    let guid = files[0]
        .text
        .split("guid=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .to_string();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sources")).unwrap();
    for file in &files {
        std::fs::write(dir.path().join(&file.name), &file.text).unwrap();
    }
    std::fs::write(dir.path().join("driver.c"), DRIVER).unwrap();
    let out = Command::new(&cc)
        .args(["-std=c99", "-O1", "-D_POSIX_C_SOURCE=200809L"])
        .arg(format!("-DGUID=\"{guid}\""))
        .args([
            "driver.c",
            "sources/fmi2.c",
            "sources/rod.c",
            "-lm",
            "-o",
            "driver",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the driver builds: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(dir.path().join("driver")).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout).into_owned();
    // killed by its alarm, it would have no status code
    assert_eq!(
        run.status.code(),
        Some(0),
        "the driver ran through:\n{text}"
    );
    let cases: Vec<(String, i32, String)> = text
        .lines()
        .map(|l| {
            let mut parts = l.splitn(3, '|');
            let name = parts.next().unwrap().to_string();
            let status = parts.next().and_then(|s| s.parse().ok()).unwrap_or(-1);
            (name, status, parts.next().unwrap_or("").to_string())
        })
        .collect();
    let case = |name: &str| -> (i32, String) {
        let c = cases
            .iter()
            .find(|c| c.0 == name)
            .unwrap_or_else(|| panic!("no case {name}:\n{text}"));
        (c.1, c.2.clone())
    };
    let (ok, error) = (0, 3);
    // nothing moved or changed where it was refused
    for c in &cases {
        assert!(
            !c.0.ends_with("-moved") && !c.0.ends_with("-changed"),
            "{}: {}",
            c.0,
            c.2
        );
    }
    for (name, status, says) in [
        ("step-ok", ok, ""),
        (
            "step-inf",
            error,
            "is not positive and finite (FMI 2.0, 4.2.2)",
        ),
        (
            "step-1e300",
            error,
            "needs more than 100000 integrator steps",
        ),
        ("step-1e6", error, "give shorter communication steps"),
        (
            "step-nan",
            error,
            "the communication step size nan is not positive",
        ),
        (
            "step-negative",
            error,
            "the communication step size -0.01 is not positive",
        ),
        (
            "step-zero",
            error,
            "the communication step size 0 is not positive",
        ),
        (
            "step-at-nan",
            error,
            "the communication point nan is not finite",
        ),
        ("step-at-1e20", error, "ends where it starts"),
        ("tolerance-ok", ok, ""),
        (
            "tolerance-1e10",
            error,
            "the tolerance 1e+10 is not a relative tolerance in (0, 1)",
        ),
        ("tolerance-one", error, "is not a relative tolerance"),
        ("tolerance-zero", error, "is not a relative tolerance"),
        ("tolerance-negative", error, "is not a relative tolerance"),
        ("tolerance-nan", error, "the tolerance nan is not"),
        ("tolerance-undefined", ok, ""),
        ("start-nan", error, "the start time nan is not finite"),
        (
            "stop-before-start",
            error,
            "the stop time 0.5 is before the start time 1",
        ),
        ("set-ok", ok, ""),
        (
            "set-mass-nan",
            error,
            "fmi2SetReal: m = nan: a value must be finite",
        ),
        ("set-mass-inf", error, "fmi2SetReal: m = inf"),
        ("set-state-nan", error, "fmi2SetReal: th = nan"),
        ("set-rate-inf", error, "fmi2SetReal: the rate of th = -inf"),
        ("set-input-nan", error, "fmi2SetReal: F = nan"),
        ("time-nan", error, "fmi2SetTime: the time nan is not finite"),
        ("states-nan", error, "state 1 = nan: a value must be finite"),
    ] {
        let (got, message) = case(name);
        assert_eq!(got, status, "{name}: {message}");
        assert!(message.contains(says), "{name}: `{message}` lacks `{says}`");
    }
    for (rule, says) in [
        (
            "mass-negative",
            "the mass of `rod` must be positive (it is -1 with m = -1)",
        ),
        (
            "mass-zero",
            "the mass of `rod` must be positive (it is 0 with m = 0)",
        ),
        (
            "inertia-negative",
            "the inertia of `rod` must be zero or positive (it is -0.08 with I = -0.08)",
        ),
        (
            "stiffness-negative",
            "a stiffness must be zero or positive (it is -5 with k = -5)",
        ),
        (
            "damping-negative",
            "a damping coefficient must be zero or positive (it is -0.1 with c = -0.1)",
        ),
    ] {
        for door in ["exit", "step", "derivatives"] {
            let (got, message) = case(&format!("{rule}-{door}"));
            assert_eq!(got, error, "{rule} at {door}: {message}");
            assert!(
                message.contains("the parameter values break a rule of the model")
                    && message.contains(says),
                "{rule} at {door}: `{message}`"
            );
        }
    }
    // a rod without rotational inertia is a point mass: allowed
    for door in ["exit", "step", "derivatives"] {
        assert_eq!(case(&format!("inertia-zero-{door}")).0, ok, "{door}");
    }
}
