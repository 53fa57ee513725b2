//! A whole study round in headless Chromium (Debian's `chromium` and `chromium-driver`,
//! driven over WebDriver): two participants open their links, collect and save by clicking
//! (one of them by keyboard), submit; the researcher advances; generation 2 appears for both;
//! the export holds exactly those choices. Screenshots of both pages go to
//! `target/study-screens/`. Without Chromium the test skips loudly; under `CI=true` it fails.

mod common;
use common::study::{admin_token, new_study, Server};
use fantoccini::{Client, ClientBuilder, Locator};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// `name` on `PATH`, if installed.
fn installed(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(name))
            .find(|p| p.is_file())
    })
}

/// chromedriver on a free loopback port; killed when dropped.
struct Driver(Child, u16);

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_driver(exe: &PathBuf) -> Driver {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let child = Command::new(exe)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromedriver");
    for _ in 0..100 {
        if std::net::TcpStream::connect(("127.0.0.1", port)).is_ok() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    Driver(child, port)
}

async fn browser(port: u16, chromium: &std::path::Path) -> Client {
    let caps = serde_json::json!({
        "goog:chromeOptions": {
            "binary": chromium,
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,900", "--hide-scrollbars"],
        }
    });
    let serde_json::Value::Object(caps) = caps else {
        unreachable!()
    };
    ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{port}"))
        .await
        .expect("a WebDriver session in headless Chromium")
}

/// Waits until the page's `#id` text contains `text`.
async fn wait_text(c: &Client, id: &str, text: &str) {
    for _ in 0..600 {
        if let Ok(e) = c.find(Locator::Id(id)).await {
            if e.text().await.unwrap_or_default().contains(text) {
                return;
            }
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let now = match c.find(Locator::Id(id)).await {
        Ok(e) => e.text().await.unwrap_or_default(),
        Err(e) => e.to_string(),
    };
    panic!("#{id} never said {text:?}; it says {now:?}");
}

async fn button(c: &Client, card: usize, which: &str) -> fantoccini::elements::Element {
    c.wait()
        .at_most(Duration::from_secs(30))
        .for_element(Locator::Css(&format!(
            "li[data-card=\"{card}\"] button.{which}"
        )))
        .await
        .unwrap_or_else(|e| panic!("card {card} {which} button: {e}"))
}

fn screens() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/study-screens");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn two_participants_and_the_researcher_run_a_round_in_chromium() {
    let (Some(chromium), Some(driver)) = (installed("chromium"), installed("chromedriver")) else {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "CI=true and no headless browser: install the Debian packages chromium and chromium-driver"
        );
        eprintln!("!!!!!!!! SKIPPED BROWSER TEST: install chromium and chromium-driver (apt-get install chromium chromium-driver)");
        return;
    };
    let Some((dir, tokens)) = new_study("browser", 4, 256, &["ann", "bob"]) else {
        return;
    };
    let admin = admin_token(&dir);
    let server = Server::start(&dir);
    server.wait_for(&format!("/api/p/{}", tokens[0]), 60, |v| {
        v["state"] == "rate"
    });
    let base = format!("http://{}", server.addr);
    let driver = start_driver(&driver);
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let c = browser(driver.1, &chromium).await;
        // Ann, on a laptop-sized window: collect face 1, save face 2, submit.
        c.goto(&format!("{base}/p/{}", tokens[0])).await.unwrap();
        button(&c, 1, "collect").await.click().await.unwrap();
        button(&c, 2, "save").await.click().await.unwrap();
        wait_text(&c, "summary", "2 collected, 1 saved").await;
        c.find(Locator::Id("submit"))
            .await
            .unwrap()
            .click()
            .await
            .unwrap();
        wait_text(&c, "status", "Saved").await;
        // Let the GIFs load before the picture.
        tokio::time::sleep(Duration::from_millis(800)).await;
        std::fs::write(
            screens().join("participant.png"),
            c.screenshot().await.unwrap(),
        )
        .unwrap();
        // Coming back shows what she chose.
        c.refresh().await.unwrap();
        wait_text(&c, "summary", "2 collected, 1 saved (submitted)").await;

        // Bob, on a tablet-sized window, by keyboard: Enter on face 3's collect button.
        c.set_window_size(820, 1180).await.unwrap();
        c.goto(&format!("{base}/p/{}", tokens[1])).await.unwrap();
        button(&c, 3, "collect")
            .await
            .send_keys("\u{E007}")
            .await
            .unwrap();
        wait_text(&c, "summary", "1 collected, 0 saved").await;
        let fits = c
            .execute(
                "return document.documentElement.scrollWidth <= window.innerWidth",
                vec![],
            )
            .await
            .unwrap();
        assert_eq!(
            fits,
            serde_json::json!(true),
            "the grid overflows a tablet's width"
        );
        c.find(Locator::Id("submit"))
            .await
            .unwrap()
            .send_keys("\u{E007}")
            .await
            .unwrap();
        wait_text(&c, "status", "Saved").await;
        // Each GIF keeps its proportions in its card.
        let skew = c
            .execute(
                "const i = document.querySelector('#grid img'), r = i.getBoundingClientRect(); \
                 return Math.abs(r.width / r.height - i.naturalWidth / i.naturalHeight)",
                vec![],
            )
            .await
            .unwrap();
        assert!(
            skew.as_f64().unwrap() < 0.02,
            "a card's GIF is stretched: {skew}"
        );
        // A change Bob does not send before the round ends: his page says it did not count.
        button(&c, 4, "collect").await.click().await.unwrap();
        wait_text(&c, "summary", "2 collected, 0 saved").await;
        let bob = c.window().await.unwrap();

        // The researcher, in another window: both submitted; advance; generation 2 rendered.
        let researcher = c.new_window(false).await.unwrap().handle;
        c.switch_to_window(researcher).await.unwrap();
        c.set_window_size(1280, 1400).await.unwrap();
        c.goto(&format!("{base}/admin/{admin}")).await.unwrap();
        wait_text(&c, "count", "2 of 2 submitted generation 1").await;
        c.find(Locator::Id("advance"))
            .await
            .unwrap()
            .click()
            .await
            .unwrap();
        wait_text(&c, "title", "generation 2").await;
        for _ in 0..600 {
            let busy = c.find(Locator::Css("#advance:disabled")).await.is_ok();
            if !busy {
                break;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        wait_text(&c, "gallery", "g002-01").await;
        tokio::time::sleep(Duration::from_millis(1500)).await;
        std::fs::write(
            screens().join("researcher.png"),
            c.screenshot().await.unwrap(),
        )
        .unwrap();

        // Bob's page, open all along, moved on by itself.
        c.switch_to_window(bob).await.unwrap();
        wait_text(&c, "title", "round 2").await;
        wait_text(
            &c,
            "status",
            "Round 1 ended before your last changes were sent",
        )
        .await;
        wait_text(&c, "summary", "0 collected, 0 saved").await;

        // Generation 2 appears for both participants.
        for t in &tokens {
            c.goto(&format!("{base}/p/{t}")).await.unwrap();
            wait_text(&c, "title", "round 2").await;
            button(&c, 1, "collect").await;
        }
        c.close().await.unwrap();
    });

    // The export holds exactly those clicks: generation 1's cards are shared by the three
    // arms, so each choice is one row per arm.
    let study = facevo::study::Study::open(&dir).unwrap();
    let id_of = |who: &str, card: usize| {
        study.card_view(who, 1).unwrap().cards[card - 1].members[0]
            .1
            .clone()
    };
    let mut want = Vec::new();
    for arm in ["uniform", "exclusion", "shared"] {
        want.push(format!("ann,{arm},1,{},collect", id_of("ann", 1)));
        want.push(format!("ann,{arm},1,{},save", id_of("ann", 2)));
        want.push(format!("bob,{arm},1,{},collect", id_of("bob", 3)));
    }
    want.sort();
    let csv = server.get(&format!("/api/admin/{admin}/export.csv")).text();
    let mut got: Vec<String> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect();
    got.sort();
    assert_eq!(got, want, "{csv}");
    let _ = std::fs::remove_dir_all(&dir);
}
