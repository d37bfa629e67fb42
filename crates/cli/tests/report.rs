//! `lagrange report` and `lagrange animate` as a user runs them: what they write,
//! and what they refuse before doing any work.

mod common;
use common::*;

#[test]
fn animate_writes_a_gif_whose_frames_show_the_motion() {
    let dir = tempfile::tempdir().unwrap();
    let gif_path = dir.path().join("motion.gif");
    let out = lagrange(&[
        "animate",
        "examples/double_pendulum.lag",
        "--t-end",
        "2",
        "--fps",
        "10",
        "-o",
        gif_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let file = std::fs::File::open(&gif_path).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(file).expect("a GIF");
    let (w, h) = (decoder.width(), decoder.height());
    assert_eq!((w, h), (480, 320));
    let mut frames: Vec<Vec<u8>> = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (w, h), "whole frames");
        frames.push(frame.buffer.to_vec());
    }
    // 2 s at 10 frames per second, both ends included
    assert_eq!(frames.len(), 21);
    for pair in frames.windows(2) {
        assert_ne!(pair[0], pair[1], "consecutive frames are the same picture");
    }
    // something is drawn: not a blank page
    let dark = frames[0]
        .chunks(4)
        .filter(|p| p[0] < 100 && p[1] < 100)
        .count();
    assert!(dark > 100, "{dark} dark pixels");
}

#[test]
fn report_and_animate_refuse_bad_outputs_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("m.lag");
    std::fs::copy(format!("{ROOT}/examples/cart_pendulum.lag"), &model).unwrap();
    let before = std::fs::read(&model).unwrap();
    let m = model.to_str().unwrap();
    let runs: [&[&str]; 3] = [
        &["report", m, "--t-end", "1", "-o", m],
        &["animate", m, "--t-end", "1", "-o", m],
        &["animate", m, "--t-end", "1", "-o", "motion.mp4"],
    ];
    for args in runs {
        let out = lagrange(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("error"), "{args:?}: {}", stderr(&out));
    }
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "the model was overwritten"
    );
    let missing = dir.path().join("no/such/dir/r.html");
    let out = lagrange(&["report", m, "--t-end", "1", "-o", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

#[test]
fn the_page_is_self_contained_and_shows_every_step() {
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("r.html");
    let out = lagrange(&[
        "report",
        "examples/cart_pendulum_coulomb.lag",
        "--t-end",
        "3",
        "-o",
        page.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(&page).unwrap();
    // nothing to fetch: no external resource, and a policy that forbids any
    assert!(html.contains("default-src 'none'"));
    for external in ["src=", "<link", "@import", "url("] {
        assert!(!html.contains(external), "`{external}` in the page");
    }
    // the same sections as the text report, in order
    let text = lagrange(&["derive", "examples/cart_pendulum_coulomb.lag"]);
    let text = String::from_utf8(text.stdout).unwrap();
    let mut at = 0;
    let headings: Vec<&str> = {
        let lines: Vec<&str> = text.lines().collect();
        lines
            .windows(2)
            .filter(|w| w[1].starts_with('─'))
            .map(|w| w[0])
            .collect()
    };
    assert!(headings.len() >= 8, "{headings:?}");
    for h in headings {
        let tag = format!("<h3>{h}</h3>");
        let i = html[at..]
            .find(&tag)
            .unwrap_or_else(|| panic!("`{h}` missing or out of order"));
        at += i;
    }
    // friction events are marked on the plots, stick/slip modes plotted
    assert!(html.contains("class=\"event\""), "no event markers");
    assert!(html.contains("Friction modes"));
    assert!(html.contains("Energy balance residual"));
}

#[test]
fn a_failed_run_is_shown_up_to_the_failure_and_exits_3() {
    // M = 9 m x⁴ vanishes at x = 0, where the spring drives the particle
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("singular.lag");
    std::fs::write(
        &model,
        "coordinate x = 1 rate 0\nparameter m = 1\nparticle p mass m at (x^3, 0)\nspring stiffness 1 on x\n",
    )
    .unwrap();
    let page = dir.path().join("r.html");
    let gif_path = dir.path().join("r.gif");
    for (command, out) in [("report", &page), ("animate", &gif_path)] {
        let o = lagrange(&[
            command,
            model.to_str().unwrap(),
            "--t-end",
            "3",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(3), "{command}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("stopped early"),
            "{command}: {}",
            stderr(&o)
        );
        assert!(out.exists(), "{command} wrote nothing");
    }
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("class=\"failure\">The simulation stopped early"));
}

#[test]
fn the_page_of_a_long_chain_shows_its_energies_and_says_why_no_equations() {
    // a 30-link chain runs on the recursive sweeps without Lagrange's
    // equations: the page must show what was derived, not fail on what was not
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("chain30.lag");
    std::fs::write(&model, model::generate::chain(30)).unwrap();
    let page = dir.path().join("chain.html");
    let out = lagrange(&[
        "report",
        model.to_str().unwrap(),
        "--t-end",
        "0.2",
        "-o",
        page.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.contains("Lagrange&#x27;s equations were not derived")
            || html.contains("Lagrange's equations were not derived"),
        "no explanation on the page"
    );
    assert!(html.contains("Potential energy"), "V is not shown");
    let gif = dir.path().join("chain.gif");
    let out = lagrange(&[
        "animate",
        model.to_str().unwrap(),
        "--t-end",
        "0.2",
        "--fps",
        "5",
        "-o",
        gif.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn the_impact_examples_pages_show_the_impact_law_and_mark_the_impacts() {
    let dir = tempfile::tempdir().unwrap();
    for (example, t_end, contact, zeno) in [
        ("bouncing_ball", "5", "floor", true),
        ("pendulum_wall", "3", "wall", false),
        ("rimless_wheel", "4", "ground1", false),
    ] {
        let page = dir.path().join(format!("{example}.html"));
        let out = lagrange(&[
            "report",
            &format!("examples/{example}.lag"),
            "--t-end",
            t_end,
            "-o",
            page.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{example}: {}", stderr(&out));
        let html = std::fs::read_to_string(&page).unwrap();
        // the derivation's impact law, step by step
        assert!(html.contains("<h3>Contacts and impacts</h3>"), "{example}");
        for step in [
            "The momentum jump",
            "Newton's restitution law",
            "The kinetic energy lost",
        ] {
            assert!(html.contains(step), "{example}: no `{step}`");
        }
        // the run's contacts plotted, each impact marked as an event
        for plot in ["Contact gaps", "Impulses at impacts", "Contact modes"] {
            assert!(html.contains(plot), "{example}: no plot `{plot}`");
        }
        assert!(
            !html.contains("Friction modes"),
            "{example}: contact modes as friction's"
        );
        assert!(
            html.contains("class=\"event\""),
            "{example}: no event markers"
        );
        assert!(
            html.contains(&format!("Impact at {contact}")),
            "{example}: no impact marked"
        );
        assert_eq!(
            html.contains(&format!("Zeno at {contact}")),
            zeno,
            "{example}"
        );
        // the surface each point strikes is drawn (the ball's floor is a gap,
        // y >= 0, with no point to draw it under)
        assert_eq!(
            html.contains("\"kind\":\"surface\""),
            example != "bouncing_ball",
            "{example}: the surfaces drawn"
        );
        // and the run's note that the accumulation ended in resting contact
        assert_eq!(
            html.contains("(Zeno), ended in resting contact"),
            zeno,
            "{example}"
        );
    }
}
