//! The gateway's page in a real browser: headless Chromium driven through
//! WebDriver (chromedriver; Debian's chromium and chromium-driver, which
//! .ci/run installs) against the virtual instrument on the test-driven
//! clock. It loads, shows the weight within sigma of the truth, Zero and
//! Tare work (the net then reads 0 g), the rod is drawn; a screenshot
//! goes under target/ for a person to look at.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{Clocked, bin};
use fantoccini::{ClientBuilder, Locator};
use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn the_page_weighs_zeroes_and_tares_in_a_real_browser() {
    let mut dev = Clocked::start(&["--scenario", "weight-sequence"]);
    let mut gw = bin()
        .args([
            "serve",
            "--port",
            &dev.port,
            "--http",
            "127.0.0.1:0",
            "--sics",
            "127.0.0.1:0",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    let mut out = std::io::BufReader::new(gw.stdout.take().unwrap());
    out.read_line(&mut line).unwrap();
    out.read_line(&mut String::new()).unwrap();
    let _gw = Killed(gw);
    let url = line.trim().strip_prefix("http: ").unwrap().to_string();
    dev.wait_request(elastica_proto::kind::STREAM_START);
    let port = free_port();
    let driver = Command::new("chromedriver")
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect(
            "chromedriver is installed (apt-get install chromium chromium-driver; .ci/run does)",
        );
    let _driver = Killed(driver);
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "chromedriver never listened"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let profile = std::env::temp_dir().join(format!("elastica-chromium-{}", std::process::id()));
    let mut caps = serde_json::Map::new();
    caps.insert(
        "goog:chromeOptions".into(),
        serde_json::json!({"args": [
            "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--window-size=1200,1000", format!("--user-data-dir={}", profile.display())
        ]}),
    );
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let c = rt
        .block_on(
            ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
                .capabilities(caps)
                .connect(&format!("http://127.0.0.1:{port}")),
        )
        .expect("a WebDriver session");
    rt.block_on(c.goto(&url)).unwrap();
    let text = |id: &str| -> String {
        rt.block_on(async { c.find(Locator::Id(id)).await?.text().await })
            .unwrap_or_default()
    };
    let click = |id: &str| {
        rt.block_on(async { c.find(Locator::Id(id)).await?.click().await })
            .unwrap()
    };
    // Time runs on while the page waits for what it should show.
    let until = |dev: &mut Clocked, what: &str, ok: &dyn Fn(f64) -> bool| {
        let start = dev.now();
        while !ok(dev.now()) {
            assert!(dev.now() < start + 20.0, "never {what}");
            let t = dev.now() + 0.05;
            dev.run_to(t);
        }
    };
    until(&mut dev, "stable on the empty pan", &|t| {
        t > 1.0 && text("mark") == "stable"
    });
    let w = text("weight");
    let grams: f64 = w
        .trim_end_matches(" g")
        .parse()
        .unwrap_or_else(|_| panic!("{w:?}"));
    let truth = 6.0 / elastica_proto::unit::STANDARD_GRAVITY_MPS2 * 1000.0;
    assert!(
        (grams - truth).abs() <= 0.5 + 3.0 * 0.35,
        "{grams} g against {truth} g"
    );
    click("zero");
    until(&mut dev, "zeroed", &|_| {
        text("message") == "zero: done" && text("weight") == "0 g"
    });
    // 0.2 N placed at 2 s: the page reads 20 g; Tare, and it reads 0 g net.
    until(&mut dev, "20 g on the pan", &|t| {
        t > 2.6 && text("weight") == "20 g" && text("mark") == "stable"
    });
    click("tare-btn");
    until(&mut dev, "tared", &|_| {
        text("message") == "tare: done" && text("weight") == "0 g" && text("kind") == "net"
    });
    assert_eq!(text("tare"), "20 g");
    // The rod is drawn from the model.
    let points = || {
        rt.block_on(c.execute(
            "return document.getElementById('rod').dataset.points",
            vec![],
        ))
        .ok()
        .and_then(|v| v.as_str().map(String::from))
    };
    until(&mut dev, "the rod drawn", &|_| {
        points().as_deref() == Some("200")
    });
    let png = rt.block_on(c.screenshot()).unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("gateway-page.png"), png).unwrap();
    rt.block_on(c.close()).unwrap();
    std::fs::remove_dir_all(&profile).ok();
}
