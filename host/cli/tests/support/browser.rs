//! A real headless Chromium driven through ChromeDriver (both Debian's packages, which
//! `cargo xtask test` installs where missing), for the console's tests.

use fantoccini::{Client, ClientBuilder, Locator};
use std::net::TcpListener;
use std::os::unix::process::CommandExt as _;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A ChromeDriver process and a browser session through it; both end on drop.
pub struct Browser {
    /// The WebDriver client.
    pub client: Client,
    driver: Child,
}

impl Drop for Browser {
    fn drop(&mut self) {
        // ChromeDriver's browser outlives a killed driver: end the whole process group
        // (the driver and every Chromium process it started), also after a panic.
        let _ = Command::new("kill")
            .args(["-KILL", "--", &format!("-{}", self.driver.id())])
            .status();
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// Where the programs are: Debian's paths, or `CHROMEDRIVER` / `CHROMIUM`.
fn program(var: &str, default: &str) -> String {
    let p = std::env::var(var).unwrap_or_else(|_| default.to_string());
    assert!(
        Command::new(&p).arg("--version").output().is_ok(),
        "{p} is not installed: the console's tests need Debian's chromium and chromium-driver \
         (`cargo xtask test` installs them; or `apt-get install chromium chromium-driver`, or set {var})"
    );
    p
}

impl Browser {
    /// Starts ChromeDriver and a headless Chromium with a 1400×1000 window.
    pub async fn start() -> Browser {
        let driver_bin = program("CHROMEDRIVER", "/usr/bin/chromedriver");
        let chromium = program("CHROMIUM", "/usr/bin/chromium");
        let port = free_port();
        let driver = Command::new(driver_bin)
            .arg(format!("--port={port}"))
            // A process group of its own, which the drop ends whole.
            .process_group(0)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let mut caps = serde_json::Map::new();
        caps.insert(
            "goog:chromeOptions".into(),
            serde_json::json!({
                "binary": chromium,
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                         "--disable-dev-shm-usage", "--window-size=1400,1000"],
            }),
        );
        let url = format!("http://127.0.0.1:{port}");
        let deadline = Instant::now() + Duration::from_secs(30);
        let client = loop {
            let connector = hyper_util::client::legacy::connect::HttpConnector::new();
            match ClientBuilder::new(connector)
                .capabilities(caps.clone())
                .connect(&url)
                .await
            {
                Ok(c) => break c,
                Err(e) => {
                    assert!(Instant::now() < deadline, "no WebDriver session: {e}");
                    tokio::time::sleep(Duration::from_millis(200)).await;
                }
            }
        };
        Browser { client, driver }
    }

    /// Opens the console at `url` and waits until it has read everything.
    pub async fn open(&self, url: &str) {
        self.client.goto(url).await.unwrap();
        self.wait_ready().await;
    }

    /// Waits until the console says it is ready (after a load or reload).
    pub async fn wait_ready(&self) {
        self.wait_for(
            "the console to start",
            "return document.body.dataset.ready === 'true'",
        )
        .await;
    }

    /// Runs `script` (a function body) until it returns true; fails after 60 s with
    /// `what` and the page's notice.
    pub async fn wait_for(&self, what: &str, script: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            if self.eval(script).await == serde_json::Value::Bool(true) {
                return;
            }
            if Instant::now() > deadline {
                let notice = self
                    .eval("return document.getElementById('notice').textContent")
                    .await;
                panic!("waited 60 s for {what}; the page's notice: {notice}");
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    /// The value `script` (a function body) returns.
    pub async fn eval(&self, script: &str) -> serde_json::Value {
        self.client.execute(script, vec![]).await.unwrap()
    }

    /// The value `script` returns with `args` as `arguments`.
    pub async fn eval_with(&self, script: &str, args: Vec<serde_json::Value>) -> serde_json::Value {
        self.client.execute(script, args).await.unwrap()
    }

    /// Clicks the element `css` matches.
    pub async fn click(&self, css: &str) {
        self.find(css)
            .await
            .click()
            .await
            .unwrap_or_else(|e| panic!("clicking `{css}`: {e}"));
    }

    /// The element `css` matches.
    pub async fn find(&self, css: &str) -> fantoccini::elements::Element {
        self.client
            .find(Locator::Css(css))
            .await
            .unwrap_or_else(|e| panic!("no `{css}`: {e}"))
    }

    /// Types `keys` into the element `css` matches (a file input takes a path).
    pub async fn type_into(&self, css: &str, keys: &str) {
        self.find(css)
            .await
            .send_keys(keys)
            .await
            .unwrap_or_else(|e| panic!("typing into `{css}`: {e}"));
    }

    /// Whether the element `css` matches is shown.
    pub async fn shown(&self, css: &str) -> bool {
        self.find(css).await.is_displayed().await.unwrap()
    }

    /// The text of the element `css` matches.
    pub async fn text(&self, css: &str) -> String {
        self.find(css).await.text().await.unwrap()
    }

    /// Writes a screenshot of the page to target/console-screenshots/NAME.png.
    pub async fn screenshot(&self, name: &str) {
        let dir =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/console-screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        let png = self.client.screenshot().await.unwrap();
        std::fs::write(dir.join(format!("{name}.png")), png).unwrap();
    }
}
