//! Headless Chromium driven through ChromeDriver (both Debian packages), for console tests.

use std::net::TcpListener;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use fantoccini::{Client, ClientBuilder};

/// A ChromeDriver process and a WebDriver session on it; both end on drop/close.
pub struct Browser {
    pub client: Client,
    driver: Child,
    port: u16,
    _profile: tempfile::TempDir,
}

/// The screen a console test runs on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Screen {
    /// 1200×800.
    Desktop,
    /// 390×844, a phone in the car (touch, mobile viewport).
    Phone,
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

impl Browser {
    pub async fn start() -> Browser {
        Self::start_on(Screen::Desktop).await
    }

    /// A browser with the given screen (a phone emulates its viewport through ChromeDriver).
    pub async fn start_on(screen: Screen) -> Browser {
        let static_pkg = super::repo_root().join("static/pkg/homeward-frontend_bg.wasm");
        assert!(
            static_pkg.exists(),
            "the console is not built ({} missing): run scripts/build-frontend.sh (scripts/test.sh does)",
            static_pkg.display()
        );
        let port = free_port();
        // Its own process group, so that dropping the Browser (also when a test panics) ends
        // Chromium too: killing chromedriver alone leaves the browser running, orphaned.
        let driver = Command::new("chromedriver")
            .process_group(0)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("cannot start chromedriver (Debian package chromium-driver; scripts/setup.sh installs it)");
        let start = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "chromedriver did not listen on {port}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let profile = tempfile::tempdir().unwrap();
        let mut caps = serde_json::Map::new();
        let mut options = serde_json::json!({
            "binary": "/usr/bin/chromium",
            "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--autoplay-policy=no-user-gesture-required",
                "--window-size=1200,800", format!("--user-data-dir={}", profile.path().display()),
            ]
        });
        if screen == Screen::Phone {
            options["mobileEmulation"] = serde_json::json!({
                "deviceMetrics": { "width": 390, "height": 844, "pixelRatio": 2.0, "touch": true }
            });
        }
        caps.insert("goog:chromeOptions".into(), options);
        // A loaded CI machine can keep the page's main thread busy past WebDriver's 30 s default;
        // a stuck page still fails, just later.
        caps.insert("timeouts".into(), serde_json::json!({"script": 120_000}));
        let client = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps)
            .connect(&format!("http://127.0.0.1:{port}"))
            .await
            .expect("cannot open a Chromium session through chromedriver");
        Browser {
            client,
            driver,
            port,
            _profile: profile,
        }
    }

    /// Runs a Chrome DevTools Protocol command through ChromeDriver (geolocation, colour
    /// scheme, permissions: what WebDriver itself cannot set).
    pub async fn cdp(&self, cmd: &str, params: serde_json::Value) -> serde_json::Value {
        let session = self
            .client
            .session_id()
            .await
            .unwrap()
            .expect("a WebDriver session");
        let url = format!(
            "http://127.0.0.1:{}/session/{session}/goog/cdp/execute",
            self.port
        );
        let r = reqwest::Client::new()
            .post(url)
            .json(&serde_json::json!({ "cmd": cmd, "params": params }))
            .send()
            .await
            .unwrap_or_else(|e| panic!("CDP {cmd}: {e}"));
        assert!(r.status().is_success(), "CDP {cmd}: HTTP {}", r.status());
        r.json().await.unwrap()
    }

    /// Puts the browser's Geolocation API at (lat, lon) and lets the page use it.
    pub async fn set_position(&self, origin: &str, lat_deg: f64, lon_deg: f64) {
        self.cdp(
            "Browser.grantPermissions",
            serde_json::json!({ "origin": origin, "permissions": ["geolocation"] }),
        )
        .await;
        self.cdp(
            "Emulation.setGeolocationOverride",
            serde_json::json!({ "latitude": lat_deg, "longitude": lon_deg, "accuracy": 10 }),
        )
        .await;
    }

    /// Makes the page see `prefers-color-scheme: dark` (a night chase) or light.
    pub async fn set_dark(&self, dark: bool) {
        let value = if dark { "dark" } else { "light" };
        self.cdp(
            "Emulation.setEmulatedMedia",
            serde_json::json!({ "features": [{ "name": "prefers-color-scheme", "value": value }] }),
        )
        .await;
    }

    /// Evaluates a JavaScript expression (`return ...;` body) and returns its JSON value.
    pub async fn js(&self, body: &str) -> serde_json::Value {
        self.client
            .execute(body, vec![])
            .await
            .unwrap_or_else(|e| panic!("script failed: {e}\n{body}"))
    }

    /// Waits until the page is still (no CSS transition or animation running, the value of
    /// `body` the same on two reads 100 ms apart) and `ready` accepts it; returns it. After
    /// `secs` panics with the last reading. Leaflet's zoom and pan and the sheet's slide take
    /// their time, longer on a loaded machine: a reading in the middle of one says nothing.
    pub async fn settled(
        &self,
        what: &str,
        secs: u64,
        body: &str,
        ready: impl Fn(&serde_json::Value) -> bool,
    ) -> serde_json::Value {
        let script = format!(
            "const moving = document.getAnimations().filter(a => a.playState === 'running' && \
               a.effect && a.effect.getTiming().iterations !== Infinity).length; \
             const v = (() => {{ {body} }})(); return {{ moving, v }};"
        );
        let start = Instant::now();
        let mut last = serde_json::Value::Null;
        loop {
            let now = self.js(&script).await;
            if now["moving"] == 0 && now["v"] == last["v"] && ready(&now["v"]) {
                return now["v"].clone();
            }
            assert!(
                start.elapsed() < Duration::from_secs(secs),
                "timed out after {secs} s waiting for {what}; last seen: {now}"
            );
            last = now;
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// Clicks the element with this id.
    pub async fn click(&self, id: &str) {
        self.client
            .find(fantoccini::Locator::Id(id))
            .await
            .unwrap_or_else(|e| panic!("no #{id}: {e}"))
            .click()
            .await
            .unwrap_or_else(|e| panic!("cannot click #{id}: {e}"));
    }

    /// Chooses the option of value `value` in the select with this id.
    pub async fn select(&self, id: &str, value: &str) {
        self.client
            .find(fantoccini::Locator::Id(id))
            .await
            .unwrap_or_else(|e| panic!("no #{id}: {e}"))
            .select_by_value(value)
            .await
            .unwrap_or_else(|e| panic!("no option {value} in #{id}: {e}"));
    }

    pub async fn screenshot(&self, name: &str) -> std::path::PathBuf {
        let dir = super::repo_root().join("target/screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, self.client.screenshot().await.unwrap()).unwrap();
        path
    }

    pub async fn close(self) {
        let _ = self.client.clone().close().await;
        // Drop ends chromedriver and the browser.
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        // The whole group: chromedriver and every Chromium process it started.
        let _ = Command::new("kill")
            .args(["-KILL", "--", &format!("-{}", self.driver.id())])
            .status();
        let _ = self.driver.wait();
    }
}
