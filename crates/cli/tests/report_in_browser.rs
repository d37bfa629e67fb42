//! `lagrange report` pages opened in headless Chromium (driven over its DevTools
//! protocol): no console error, no network request, every equation's MathML laid
//! out, and the animation drawing the mechanism where the simulation put it.
//! `.ci/run` installs Chromium; without it this test says so loudly, and fails
//! under CI.

mod common;
use common::*;

use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

/// A headless browser and one page, spoken to over the DevTools protocol.
struct Browser {
    child: Child,
    socket: WebSocket<MaybeTlsStream<TcpStream>>,
    session: String,
    next_id: u64,
    /// Every event received, in order.
    events: Vec<Value>,
    _profile: tempfile::TempDir,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Browser {
    fn start(program: &str) -> Browser {
        // a browser that dies at start-up (seen under heavy load) is started
        // again, twice at most, before the test fails with what it printed
        let mut printed = Vec::new();
        for _attempt in 0..3 {
            let profile = tempfile::tempdir().unwrap();
            let mut child = Command::new(program)
                .args([
                    "--headless=new",
                    "--no-sandbox",
                    "--disable-gpu",
                    "--disable-dev-shm-usage",
                    "--disable-background-networking",
                    "--disable-component-update",
                    "--disable-sync",
                    "--no-first-run",
                    "--remote-debugging-port=0",
                    "--window-size=1200,900",
                ])
                .arg(format!("--user-data-dir={}", profile.path().display()))
                .arg("about:blank")
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .expect("chromium starts");
            let stderr = child.stderr.take().unwrap();
            let mut lines = BufReader::new(stderr).lines();
            let url = loop {
                match lines.next() {
                    Some(Ok(line)) => match line.find("ws://") {
                        Some(at) => break Some(line[at..].trim().to_string()),
                        None => printed.push(line),
                    },
                    _ => break None,
                }
            };
            let Some(url) = url else {
                let _ = child.kill();
                let _ = child.wait();
                continue;
            };
            return Browser::connect(child, lines, &url, profile);
        }
        panic!("chromium did not print its DevTools address: {printed:?}");
    }

    fn connect(
        child: Child,
        lines: std::io::Lines<BufReader<std::process::ChildStderr>>,
        url: &str,
        profile: tempfile::TempDir,
    ) -> Browser {
        // keep draining stderr so the browser never blocks on it
        std::thread::spawn(move || for _ in lines {});
        let (socket, _) = tungstenite::connect(url).expect("DevTools connection");
        if let MaybeTlsStream::Plain(s) = socket.get_ref() {
            s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        }
        let mut b = Browser {
            child,
            socket,
            session: String::new(),
            next_id: 0,
            events: Vec::new(),
            _profile: profile,
        };
        let target = b.call("Target.createTarget", json!({"url": "about:blank"}), false);
        let target = target["targetId"].as_str().unwrap().to_string();
        let attached = b.call(
            "Target.attachToTarget",
            json!({"targetId": target, "flatten": true}),
            false,
        );
        b.session = attached["sessionId"].as_str().unwrap().to_string();
        for domain in [
            "Runtime.enable",
            "Log.enable",
            "Network.enable",
            "Page.enable",
        ] {
            b.call(domain, json!({}), true);
        }
        b
    }

    /// Sends a command and waits for its answer, keeping the events that come first.
    fn call(&mut self, method: &str, params: Value, in_page: bool) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if in_page {
            msg["sessionId"] = json!(self.session);
        }
        self.socket
            .send(Message::text(msg.to_string()))
            .expect("DevTools send");
        loop {
            let v = self.receive();
            if v["id"] == json!(id) {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
            self.events.push(v);
        }
    }

    fn receive(&mut self) -> Value {
        loop {
            match self.socket.read().expect("DevTools message") {
                Message::Text(t) => return serde_json::from_str(t.as_str()).unwrap(),
                Message::Close(_) => panic!("DevTools closed the connection"),
                _ => {}
            }
        }
    }

    /// Opens `url` and waits for its load event.
    fn open(&mut self, url: &str) {
        self.events.clear();
        self.call("Page.navigate", json!({"url": url}), true);
        let deadline = Instant::now() + Duration::from_secs(30);
        while !self
            .events
            .iter()
            .any(|e| e["method"] == "Page.loadEventFired")
        {
            assert!(Instant::now() < deadline, "{url} did not load");
            let v = self.receive();
            self.events.push(v);
        }
    }

    /// The value of a JavaScript expression in the page.
    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true}),
            true,
        );
        assert!(r.get("exceptionDetails").is_none(), "{expression}: {r}");
        r["result"]["value"].clone()
    }

    /// Console errors, uncaught exceptions and error log entries seen.
    fn errors(&self) -> Vec<String> {
        self.events
            .iter()
            .filter(|e| {
                (e["method"] == "Runtime.consoleAPICalled" && e["params"]["type"] == "error")
                    || e["method"] == "Runtime.exceptionThrown"
                    || (e["method"] == "Log.entryAdded" && e["params"]["entry"]["level"] == "error")
            })
            .map(|e| e.to_string())
            .collect()
    }

    /// Requests other than for the page itself.
    fn requests_besides(&self, page: &str) -> Vec<String> {
        self.events
            .iter()
            .filter(|e| e["method"] == "Network.requestWillBeSent")
            .filter_map(|e| e["params"]["request"]["url"].as_str().map(String::from))
            .filter(|u| u != page)
            .collect()
    }
}

/// Every marker of the page's animation: name, kind and (x, y, z) as drawn.
const MARKERS: &str = r#"Array.from(document.querySelectorAll('#stage [data-marker]')).map(e => ({
    name: e.dataset.name, kind: e.dataset.kind,
    x: Number(e.dataset.x), y: Number(e.dataset.y), z: Number(e.dataset.z),
    cx: Number(e.getAttribute('cx')), cy: Number(e.getAttribute('cy'))}))"#;

/// Each `<math>`: its width and height as laid out.
const MATHS: &str = r#"Array.from(document.querySelectorAll('math')).map(m => {
    const r = m.getBoundingClientRect(); return [r.width, r.height]; })"#;

fn set_slider(b: &mut Browser, frame: usize) {
    b.eval(&format!(
        "(() => {{ const s = document.getElementById('time'); s.value = '{frame}'; \
         s.dispatchEvent(new Event('input')); return s.value; }})()"
    ));
}

/// The samples of `lagrange simulate` for the same run: the independent side.
fn simulated(model: &str, t_end: &str) -> Vec<Vec<f64>> {
    let out = lagrange(&["simulate", model, "--t-end", t_end]);
    assert!(out.status.success(), "{model}: {}", stderr(&out));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// A body's name and where its mass centre is.
type Centre = (String, [f64; 3]);

/// The mass centres at a sample, from the simulator's own compiled program of
/// the body positions (not the report's evaluation of the drawing).
fn centres(model: &str, row: &[f64]) -> Vec<Centre> {
    let text = std::fs::read_to_string(format!("{ROOT}/{model}")).unwrap();
    let mut f = model::read_model(model, &text).unwrap();
    let d = mech::derive(&mut f.model).unwrap();
    let mut system = sim::System::compile(&mut f.model, &d, &sim::Settings::default()).unwrap();
    let n = f.model.coordinates.len();
    let mut out = vec![0.0; 3 * system.body_count()];
    system.body_positions(row[0], &row[1..1 + n], &mut out);
    f.model
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            (
                body.name.clone(),
                [out[3 * b], out[3 * b + 1], out[3 * b + 2]],
            )
        })
        .collect()
}

#[test]
fn every_example_report_renders_offline_and_animates_the_simulated_motion() {
    let Some(program) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is missing under CI: .ci/run installs it"
        );
        eprintln!("SKIPPED: chromium is not installed, so the web reports were not opened");
        return;
    };
    let scratch = tempfile::tempdir().unwrap();
    let mut browser = Browser::start(program);
    let mut examples: Vec<String> = std::fs::read_dir(format!("{ROOT}/examples"))
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let file = p.file_name()?.to_str()?.to_string();
            (p.extension()? == "lag").then(|| format!("examples/{file}"))
        })
        .collect();
    examples.sort();
    assert!(examples.len() >= 17);
    let t_end = "2";
    for model in &examples {
        let name = model
            .trim_start_matches("examples/")
            .trim_end_matches(".lag");
        let page = scratch.path().join(format!("{name}.html"));
        let out = lagrange(&[
            "report",
            model,
            "--t-end",
            t_end,
            "-o",
            page.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{model}: {}", stderr(&out));
        let url = format!("file://{}", page.display());
        browser.open(&url);
        assert_eq!(
            browser.errors(),
            Vec::<String>::new(),
            "{model}: console errors"
        );
        assert_eq!(
            browser.requests_besides(&url),
            Vec::<String>::new(),
            "{model}: network requests"
        );
        // every equation of the derivation is MathML with a size
        let maths = browser.eval(MATHS);
        let maths = maths.as_array().unwrap();
        assert!(maths.len() > 10, "{model}: {} equations", maths.len());
        for (k, m) in maths.iter().enumerate() {
            let (w, h) = (m[0].as_f64().unwrap(), m[1].as_f64().unwrap());
            assert!(w > 0.0 && h > 0.0, "{model}: equation {k} is {w}×{h}");
        }
        let plots = browser.eval("document.querySelectorAll('svg.plot polyline').length");
        assert!(plots.as_u64().unwrap() >= 4, "{model}: plotted lines");
        // the pointer over a plot shows the values there
        let readout = browser.eval(
            "(() => { const svg = document.querySelector('svg.plot'); const r = svg.getBoundingClientRect(); \
             svg.dispatchEvent(new MouseEvent('mousemove', {clientX: r.left + r.width * 0.4, clientY: r.top + 20})); \
             return svg.parentNode.querySelector('.readout').textContent; })()",
        );
        let readout = readout.as_str().unwrap_or_default().to_string();
        assert!(
            readout.starts_with("t = ") && readout.matches(" = ").count() >= 2,
            "{model}: readout `{readout}`"
        );
        // the animation at two slider times draws the bodies where they were
        let rows = simulated(model, t_end);
        let mut before: Option<(Vec<f64>, Vec<Centre>)> = None;
        for frame in [rows.len() / 3, rows.len() - 1] {
            set_slider(&mut browser, frame);
            let markers = browser.eval(MARKERS);
            let markers = markers.as_array().unwrap();
            let expected = centres(model, &rows[frame]);
            for (body, at) in &expected {
                let m = markers
                    .iter()
                    .find(|m| m["name"] == json!(body) && m["kind"] != json!("point"))
                    .unwrap_or_else(|| panic!("{model}: no marker for {body}"));
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let drawn = m[axis].as_f64().unwrap();
                    assert!(
                        (drawn - at[k]).abs() <= 1e-9 * (1.0 + at[k].abs()),
                        "{model}: {body}.{axis} at t = {} drawn {drawn}, simulated {}",
                        rows[frame][0],
                        at[k]
                    );
                }
            }
            let screen: Vec<f64> = markers
                .iter()
                .flat_map(|m| [m["cx"].as_f64().unwrap(), m["cy"].as_f64().unwrap()])
                .collect();
            assert!(
                screen.iter().all(|v| v.is_finite()),
                "{model}: drawn off the page"
            );
            // where the bodies moved, so did the picture
            if let Some((screen_before, expected_before)) = &before {
                let moved = expected_before
                    .iter()
                    .zip(&expected)
                    .any(|((_, a), (_, b))| (0..3).any(|k| (a[k] - b[k]).abs() > 1e-3));
                if moved {
                    assert_ne!(screen_before, &screen, "{model}: the picture did not move");
                }
            }
            before = Some((screen, expected));
        }
    }
}

#[test]
fn the_cart_pendulum_is_drawn_where_the_hand_derivation_puts_it() {
    // an independent check of the drawing itself: r_cart = (X, 0),
    // r_rod = (X + l/2 sin θ, −l/2 cos θ) with l = 0.8 (examples/cart_pendulum.lag)
    let Some(program) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is missing under CI"
        );
        eprintln!("SKIPPED: chromium is not installed");
        return;
    };
    let model = "examples/cart_pendulum.lag";
    let text = std::fs::read_to_string(format!("{ROOT}/{model}")).unwrap();
    assert!(
        text.contains("parameter l = 0.8"),
        "the example's length changed"
    );
    let scratch = tempfile::tempdir().unwrap();
    let page = scratch.path().join("cp.html");
    let out = lagrange(&[
        "report",
        model,
        "--t-end",
        "1.5",
        "-o",
        page.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut browser = Browser::start(program);
    browser.open(&format!("file://{}", page.display()));
    let rows = simulated(model, "1.5");
    for frame in [37, 150] {
        set_slider(&mut browser, frame);
        let markers = browser.eval(MARKERS);
        let (x, theta) = (rows[frame][1], rows[frame][2]);
        let at = |name: &str| {
            let m = markers
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["name"] == json!(name))
                .unwrap()
                .clone();
            (m["x"].as_f64().unwrap(), m["y"].as_f64().unwrap())
        };
        let (cx, cy) = at("cart");
        assert!((cx - x).abs() < 1e-12 && cy.abs() < 1e-12);
        let (rx, ry) = at("rod");
        assert!((rx - (x + 0.4 * theta.sin())).abs() < 1e-12, "{rx}");
        assert!((ry + 0.4 * theta.cos()).abs() < 1e-12, "{ry}");
    }
}
