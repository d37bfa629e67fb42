//! `bench/compare` refuses to run without its peer side and never overwrites
//! RESULTS.md with empty tables.

use std::process::Command;

fn compare(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_compare"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the compare binary runs")
}

#[test]
fn a_missing_peer_side_fails_and_leaves_results_alone() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("RESULTS.md");
    let before = "# Benchmarks\n\n| N | ratio |\n|---|---|\n| 1 | 489× |\n";
    std::fs::write(&results, before).unwrap();
    let out = results.to_str().unwrap();
    // no peer scripts at all
    let o = compare(
        dir.path(),
        &["--peer", "no/such/peer", "--out", out, "--ours", "1"],
    );
    assert_ne!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("the peer side `no/such/peer/bench_one.py` does not exist"),
        "{err}"
    );
    assert!(err.contains("is left as it was"), "{err}");
    assert_eq!(std::fs::read_to_string(&results).unwrap(), before);
    // peer scripts present, but a Python without SymPy/NumPy/SciPy
    let peer = dir.path().join("peer");
    std::fs::create_dir(&peer).unwrap();
    std::fs::write(peer.join("bench_one.py"), "raise SystemExit(1)\n").unwrap();
    let o = compare(
        dir.path(),
        &[
            "--peer",
            peer.to_str().unwrap(),
            "--python",
            "false",
            "--out",
            out,
            "--ours",
            "1",
        ],
    );
    assert_ne!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot import sympy, numpy and scipy"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&results).unwrap(), before);
    assert!(!dir.path().join("RESULTS.md.new").exists());
}
