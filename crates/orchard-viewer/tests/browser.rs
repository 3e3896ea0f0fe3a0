//! The viewer in a real browser: headless Chromium (Debian's `chromium`) opens the page from the
//! crate's loopback server and is driven over the DevTools protocol. The test waits for the
//! marker the page sets after its first frame, fails on any JavaScript exception or console
//! error, checks the page's forward kinematics against the Rust FK (`forward_kinematics_reference`,
//! the unoptimised implementation) through the sliders, takes a screenshot and checks that the
//! hand, the object and the force arrows are on it in their colours.
//!
//! Without Chromium the test says so loudly and passes, unless `ORCHARD_REQUIRE_BROWSER=1`
//! (set by `.ci/run`, which installs Chromium), where a missing browser fails it.
//! `ORCHARD_SCREENSHOT_DIR=DIR` keeps the screenshots.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use orchard_kinematics::{forward_kinematics_reference, KinematicsData};
use orchard_model::builtin::orchard_hand;
use orchard_model::ActuatorVector;
use orchard_object::builtin_object;
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::plan::PlanOptions;
use orchard_viewer::{page_html, view_scene, Server, ViewContent, ViewRequest, ViewerScene};
use serde_json::{json, Value};
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("ORCHARD_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// Chromium, or `None` after a loud message when it is missing and not required.
fn browser_or_skip(test: &str) -> Option<PathBuf> {
    match chromium() {
        Some(p) => Some(p),
        None if std::env::var("ORCHARD_REQUIRE_BROWSER").as_deref() == Ok("1") => {
            panic!("ORCHARD_REQUIRE_BROWSER=1 but no chromium (install Debian's `chromium`)")
        }
        None => {
            eprintln!(
                "\n*** {test}: SKIPPED: no chromium found (apt-get install chromium, or set \
                 ORCHARD_CHROMIUM); .ci/run installs it and sets ORCHARD_REQUIRE_BROWSER=1 ***\n"
            );
            None
        }
    }
}

/// A headless Chromium with its DevTools endpoint; killed on drop.
struct Browser {
    child: Child,
    port: u16,
    _profile: TempDir,
}

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Browser {
    fn launch(exe: &Path) -> Browser {
        let profile = std::env::temp_dir().join(format!(
            "orchard-viewer-chromium-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::create_dir_all(&profile).unwrap();
        let mut child = Command::new(exe)
            .args([
                "--headless",
                "--no-sandbox",
                // WebGL on the CPU: Chromium's SwiftShader through ANGLE.
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--no-first-run",
                "--no-default-browser-check",
                "--window-size=1280,800",
                "--hide-scrollbars",
                "--remote-debugging-address=127.0.0.1",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start chromium");
        // The DevTools port is printed on stderr; keep draining stderr afterwards.
        let stderr = child.stderr.take().unwrap();
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(rest) = line.split("DevTools listening on ws://127.0.0.1:").nth(1) {
                    let port: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
                    let _ = tx.send(port.parse::<u16>().unwrap());
                }
            }
        });
        let port = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("chromium printed no DevTools endpoint within 60 s");
        Browser {
            child,
            port,
            _profile: TempDir(profile),
        }
    }

    /// A DevTools session on the browser's first page.
    fn page(&self) -> Cdp {
        let list: Value =
            serde_json::from_str(&http_get(self.port, "/json/list").1).expect("/json/list");
        let url = list
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .and_then(|t| t["webSocketDebuggerUrl"].as_str())
            .expect("a page target")
            .to_string();
        let (mut ws, _) = tungstenite::connect(url).expect("DevTools WebSocket");
        if let MaybeTlsStream::Plain(s) = ws.get_mut() {
            s.set_read_timeout(Some(Duration::from_millis(200)))
                .unwrap();
        }
        Cdp {
            ws,
            next_id: 1,
            problems: Vec::new(),
        }
    }
}

/// `GET path` from `127.0.0.1:port`: (status line, body). The body is read by its
/// Content-Length (Chromium's DevTools server keeps the connection open).
fn http_get(port: u16, path: &str) -> (String, String) {
    let s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(
        &s,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut reader = BufReader::new(&s);
    let mut status = String::new();
    reader.read_line(&mut status).unwrap();
    let mut length = None;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some((k, v)) = line.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = Some(v.trim().parse::<usize>().unwrap());
            }
        }
    }
    let mut body = vec![0; length.expect("a Content-Length")];
    reader.read_exact(&mut body).unwrap();
    (
        status.trim_end().to_string(),
        String::from_utf8(body).unwrap(),
    )
}

/// A minimal DevTools-protocol client: commands by id, events scanned for errors.
struct Cdp {
    ws: WebSocket<MaybeTlsStream<TcpStream>>,
    next_id: u64,
    /// JavaScript exceptions, console errors and error log entries seen so far.
    problems: Vec<String>,
}

impl Cdp {
    fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        let msg = json!({"id": id, "method": method, "params": params});
        self.ws.send(Message::text(msg.to_string())).unwrap();
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            assert!(
                Instant::now() < deadline,
                "no answer to {method} within 60 s"
            );
            let msg = match self.ws.read() {
                Ok(m) => m,
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    continue
                }
                Err(e) => panic!("DevTools connection: {e}"),
            };
            let Message::Text(text) = msg else { continue };
            let v: Value = serde_json::from_str(text.as_str()).unwrap();
            if v["id"] == id {
                if let Some(e) = v.get("error") {
                    panic!("{method}: {e}");
                }
                return v["result"].clone();
            }
            self.note_event(&v);
        }
    }

    fn note_event(&mut self, v: &Value) {
        let p = &v["params"];
        match v["method"].as_str() {
            Some("Runtime.exceptionThrown") => self.problems.push(format!(
                "exception: {}",
                p["exceptionDetails"]["exception"]["description"]
                    .as_str()
                    .unwrap_or(&p["exceptionDetails"]["text"].to_string())
            )),
            Some("Runtime.consoleAPICalled")
                if matches!(p["type"].as_str(), Some("error") | Some("assert")) =>
            {
                self.problems
                    .push(format!("console.{}: {}", p["type"], p["args"]))
            }
            Some("Log.entryAdded") if p["entry"]["level"] == "error" => self
                .problems
                .push(format!("log error: {}", p["entry"]["text"])),
            _ => {}
        }
    }

    /// The value of a JavaScript expression (JSON-serialisable).
    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        );
        if let Some(e) = r.get("exceptionDetails") {
            panic!("{expression}: {e}");
        }
        r["result"]["value"].clone()
    }

    fn wait_for(&mut self, expression: &str, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        while self.eval(expression) != Value::Bool(true) {
            assert!(
                Instant::now() < deadline,
                "`{expression}` not true within {timeout:?}; problems: {:?}",
                self.problems
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn screenshot(&mut self) -> (u32, u32, Vec<u8>) {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}));
        use base64::Engine;
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        let channels = info.color_type.samples();
        assert!(channels >= 3, "{:?}", info.color_type);
        let rgb = buf
            .chunks(channels)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        (info.width, info.height, rgb)
    }
}

/// Serves `scene`'s page on a free loopback port (the thread ends with the test process).
fn serve(scene: &ViewerScene) -> String {
    let server = Server::bind(
        0,
        page_html(scene).unwrap(),
        serde_json::to_string(scene).unwrap(),
    )
    .unwrap();
    let url = server.url().unwrap();
    std::thread::spawn(move || server.serve_forever());
    url
}

/// Opens `url`, waits for the first-frame marker, and returns the session.
fn open(browser: &Browser, url: &str) -> Cdp {
    let mut cdp = browser.page();
    cdp.call("Runtime.enable", json!({}));
    cdp.call("Log.enable", json!({}));
    cdp.call("Page.enable", json!({}));
    cdp.call("Page.navigate", json!({ "url": url }));
    cdp.wait_for(
        "document.documentElement !== null && document.documentElement.dataset.orchardReady === '1'",
        Duration::from_secs(90),
    );
    cdp
}

/// Hue (deg), saturation, value of an 8-bit RGB pixel.
fn hsv(p: &[u8]) -> (f64, f64, f64) {
    let [r, g, b] = [p[0], p[1], p[2]].map(|c| c as f64 / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let h = if d == 0.0 {
        0.0
    } else if max == r {
        60.0 * ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    (h, if max > 0.0 { d / max } else { 0.0 }, max)
}

#[derive(Debug, Default)]
struct ColourCounts {
    hand_blue: usize,
    object_orange: usize,
    arrow_red: usize,
    background: usize,
}

/// Pixels by colour class: the hand's shaded blue (hue 205-232), the translucent object's
/// orange (hue 22-42), the unlit arrow red (within 12 of #e0201c per channel) and the page
/// background (#f7f7f5).
fn count_colours(rgb: &[u8]) -> ColourCounts {
    let mut c = ColourCounts::default();
    for p in rgb.chunks(3) {
        let (h, s, v) = hsv(p);
        let near = |q: [i32; 3], tol: i32| (0..3).all(|i| (p[i] as i32 - q[i]).abs() <= tol);
        if near([0xe0, 0x20, 0x1c], 12) {
            c.arrow_red += 1;
        } else if near([0xf7, 0xf7, 0xf5], 2) {
            c.background += 1;
        } else if s > 0.3 && v > 0.15 && (205.0..=232.0).contains(&h) {
            c.hand_blue += 1;
        } else if s > 0.25 && v > 0.3 && (22.0..=42.0).contains(&h) {
            c.object_orange += 1;
        }
    }
    c
}

fn keep_screenshot(name: &str, w: u32, h: u32, rgb: &[u8]) {
    let Ok(dir) = std::env::var("ORCHARD_SCREENSHOT_DIR") else {
        return;
    };
    let path = Path::new(&dir).join(name);
    let file = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(rgb).unwrap();
    eprintln!("screenshot: {}", path.display());
}

/// Largest translation (m) and quaternion-component difference between the page's link poses
/// and the reference FK at actuator vector `u`.
fn pose_error(page_poses: &Value, u: &[f64]) -> (f64, f64) {
    let model = orchard_hand();
    let q = model.joints_from_actuators(&ActuatorVector::from_vec(u.to_vec()));
    let mut kin = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut kin, &q);
    let poses = page_poses.as_array().unwrap();
    assert_eq!(poses.len(), model.links().len());
    let (mut dt, mut dq) = (0.0f64, 0.0f64);
    for (p, iso) in poses.iter().zip(&kin.hand_from_link) {
        let t = iso.translation.vector;
        for k in 0..3 {
            dt = dt.max((p["t"][k].as_f64().unwrap() - t[k]).abs());
        }
        let r = iso.rotation.quaternion();
        let rq = [r.w, r.i, r.j, r.k];
        let pq: Vec<f64> = (0..4).map(|k| p["q"][k].as_f64().unwrap()).collect();
        let dot: f64 = (0..4).map(|k| pq[k] * rq[k]).sum();
        let sign = if dot < 0.0 { -1.0 } else { 1.0 };
        for k in 0..4 {
            dq = dq.max((pq[k] - sign * rq[k]).abs());
        }
    }
    (dt, dq)
}

fn planned_pinch() -> ViewerScene {
    let model = orchard_hand();
    let options = PlanOptions::default();
    let request = ViewRequest::new(ViewContent::Gesture {
        library: Box::new(GestureLibrary::builtin()),
        gesture: "two_finger_pinch".into(),
        object: Box::new(builtin_object("cherry_tomato_26").unwrap()),
        options: Box::new(options),
    });
    view_scene(&model, &request).unwrap()
}

#[test]
fn a_planned_pinch_renders_in_chromium_with_hand_object_and_arrows_and_the_page_fk_matches_rust() {
    let Some(exe) = browser_or_skip("viewer browser test") else {
        return;
    };
    let scene = planned_pinch();
    assert!(
        scene
            .contacts
            .iter()
            .filter(|c| c.force_h.is_some())
            .count()
            >= 2,
        "the plan has forces to draw: {}",
        scene.title
    );
    let url = serve(&scene);
    let browser = Browser::launch(&exe);
    let mut cdp = open(&browser, &url);

    // The page's own check of its FK against the scene's Rust samples.
    let fk = cdp.eval(
        "[orchardViewer.fkMaxError, orchardViewer.fkMaxQuaternionError, orchardViewer.fkSamples]",
    );
    assert!(fk[2].as_u64().unwrap() >= 5, "{fk}");
    assert!(fk[0].as_f64().unwrap() < 1e-12, "page FK vs Rust: {fk}");
    assert!(fk[1].as_f64().unwrap() < 1e-12, "page FK vs Rust: {fk}");
    let counts = cdp.eval("orchardViewer.counts");
    let with_force = scene
        .contacts
        .iter()
        .filter(|c| c.force_h.is_some())
        .count();
    let with_mu = scene.contacts.iter().filter(|c| c.mu.is_some()).count();
    assert!(with_mu >= 2, "the analysis gave friction coefficients");
    assert_eq!(
        counts["arrows"].as_u64().unwrap() as usize,
        with_force,
        "{counts}"
    );
    assert_eq!(
        counts["cones"].as_u64().unwrap() as usize,
        with_mu,
        "{counts}"
    );

    // First frame: the hand at the plan's configuration.
    let shown = cdp.eval("orchardViewer.linkPoses()");
    let model = orchard_hand();
    let q = orchard_model::JointVector::from_vec(scene.initial_joints.clone());
    let mut kin = KinematicsData::new(&model);
    forward_kinematics_reference(&model, &mut kin, &q);
    for (p, iso) in shown.as_array().unwrap().iter().zip(&kin.hand_from_link) {
        for k in 0..3 {
            let d = (p["t"][k].as_f64().unwrap() - iso.translation.vector[k]).abs();
            assert!(d < 1e-12, "initial pose off by {d} m");
        }
    }

    let (w, h, rgb) = cdp.screenshot();
    keep_screenshot("viewer-pinch.png", w, h, &rgb);
    let c = count_colours(&rgb);
    let total = (w * h) as usize;
    assert!(c.background < total * 95 / 100, "blank page: {c:?}");
    assert!(c.hand_blue > 5000, "hand missing: {c:?}");
    assert!(c.object_orange > 1000, "object missing: {c:?}");
    assert!(c.arrow_red > 40, "arrows missing: {c:?}");

    // The sliders move the hand: at every sample, through the page's input events, the shown
    // link poses are the reference FK's at the coupled joint positions.
    for sample in &scene.fk_check {
        let u = &sample.actuators;
        cdp.eval(&format!("orchardViewer.setActuators({})", json!(u)));
        let (dt, dq) = pose_error(&cdp.eval("orchardViewer.linkPoses()"), u);
        assert!(dt < 1e-12 && dq < 1e-12, "sliders at {u:?}: {dt} m, {dq}");
    }
    // Moving the sliders changed the picture (the hand moved away from the grasp).
    let (_, _, moved) = cdp.screenshot();
    assert_ne!(
        moved, rgb,
        "the screenshot did not change when the sliders moved"
    );

    // Toggling the arrows off removes every arrow pixel.
    cdp.eval("(() => { const b = [...document.querySelectorAll('#toggles input')][2]; b.click(); return b.checked; })()");
    let frames = cdp.eval("orchardViewer.frames").as_u64().unwrap();
    cdp.eval("document.getElementById('reset').click()");
    cdp.wait_for(
        &format!("orchardViewer.frames > {frames}"),
        Duration::from_secs(10),
    );
    let (_, _, no_arrows) = cdp.screenshot();
    let c2 = count_colours(&no_arrows);
    assert_eq!(
        c2.arrow_red, 0,
        "arrows still drawn after toggling off: {c2:?}"
    );
    assert!(c2.hand_blue > 5000 && c2.object_orange > 1000, "{c2:?}");

    // Anything the page logged as an error fails the test (events read while waiting above).
    cdp.eval("1");
    assert!(
        cdp.problems.is_empty(),
        "JavaScript problems: {:#?}",
        cdp.problems
    );
}

#[test]
fn the_hand_at_rest_with_workspace_clouds_renders_without_errors() {
    let Some(exe) = browser_or_skip("viewer browser test (workspaces)") else {
        return;
    };
    let model = orchard_hand();
    let mut request = ViewRequest::new(ViewContent::Rest);
    request.workspace = Some(orchard_kinematics::workspace::WorkspaceOptions {
        sampling: orchard_kinematics::workspace::Sampling::Halton {
            samples_per_finger: 3000,
        },
        fingers: None,
    });
    let scene = view_scene(&model, &request).unwrap();
    let url = serve(&scene);
    let browser = Browser::launch(&exe);
    let mut cdp = open(&browser, &url);
    let counts = cdp.eval("orchardViewer.counts");
    assert_eq!(counts["clouds"].as_u64().unwrap(), 4, "{counts}");
    assert_eq!(counts["contacts"].as_u64().unwrap(), 0, "{counts}");
    let fk = cdp.eval("orchardViewer.fkMaxError");
    assert!(fk.as_f64().unwrap() < 1e-12, "{fk}");
    let (w, h, rgb) = cdp.screenshot();
    keep_screenshot("viewer-rest-workspaces.png", w, h, &rgb);
    let c = count_colours(&rgb);
    assert!(c.hand_blue > 5000, "hand missing: {c:?}");
    // The middle finger's cloud is green (role colour [20, 160, 60]).
    let green = rgb
        .chunks(3)
        .filter(|p| {
            (p[0] as i32 - 20).abs() < 25
                && (p[1] as i32 - 160).abs() < 25
                && (p[2] as i32 - 60).abs() < 25
        })
        .count();
    assert!(green > 100, "middle-finger cloud missing: {green} px");
    cdp.eval("1");
    assert!(
        cdp.problems.is_empty(),
        "JavaScript problems: {:#?}",
        cdp.problems
    );
}
