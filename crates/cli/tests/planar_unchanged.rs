//! The planar examples derive exactly as they did before the mechanics core
//! became spatial: `planar_before_3d/*.json` are the `derive --format json`
//! outputs of the planar-only engine (whose seed cases were checked against the
//! hand derivation of the lecture), kept byte for byte.

mod common;
use common::*;

#[test]
fn planar_examples_derive_the_same_equations_as_before() {
    let dir = format!("{ROOT}/crates/cli/tests/planar_before_3d");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("the saved outputs") {
        let path = e.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let before: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let o = lagrange(&[
            "derive",
            &format!("examples/{name}.lag"),
            "--format",
            "json",
        ]);
        assert_eq!(o.status.code(), Some(0), "{name}");
        let mut now: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        // added since, not part of these equations: a flag and empty lists
        assert_eq!(now["planar"], serde_json::Value::Bool(true), "{name}");
        assert_eq!(now["constraints"], serde_json::json!([]), "{name}");
        assert_eq!(now["normal_forces"], serde_json::json!([]), "{name}");
        for key in ["planar", "constraints", "normal_forces"] {
            now.as_object_mut().unwrap().remove(key);
        }
        // units added to the examples since (dimensionless coefficients: "1")
        let mut before = before;
        for doc in [&mut now, &mut before] {
            for p in doc["parameters"].as_array_mut().unwrap() {
                p.as_object_mut().unwrap().remove("unit");
            }
        }
        assert_eq!(now, before, "{name} derives differently");
        n += 1;
    }
    assert_eq!(n, 7);
}
