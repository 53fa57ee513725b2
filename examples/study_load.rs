//! Load test of the study server: P simulated participants submit concurrently over loopback
//! for G generations of a three-arm study (the researcher advances between them), then the
//! export is checked for lost and duplicated ratings. Prints submits/s, p50/p99 latency and
//! the process's peak memory (server and clients share the process). See docs/performance.md.
//!
//! `cargo run --example study_load -- [PARTICIPANTS] [GENERATIONS]` (defaults 20 and 3).

use facevo::batch::{Progress, Silent};
use facevo::serve::{bind, ServeOptions};
use facevo::session::{OperatorSettings, SessionRender, SessionSettings};
use facevo::study::Study;
use rand::seq::IndexedRandom;
use rand::Rng;
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// One request on a new connection; (status, body).
fn http(addr: &str, method: &str, path: &str, body: &str) -> (u16, String) {
    let mut s = TcpStream::connect(addr).expect("connect");
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(req.as_bytes()).expect("send");
    let mut raw = String::new();
    s.read_to_string(&mut raw).expect("read");
    let (head, body) = raw.split_once("\r\n\r\n").expect("an HTTP answer");
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (status, body.to_string())
}

fn json(addr: &str, path: &str) -> serde_json::Value {
    let (status, body) = http(addr, "GET", path, "");
    assert_eq!(status, 200, "{path}: {body}");
    serde_json::from_str(&body).expect("JSON")
}

fn memory_kib(field: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .find_map(|l| {
            l.strip_prefix(field)?
                .trim()
                .strip_suffix("kB")?
                .trim()
                .parse()
                .ok()
        })
        .unwrap_or(0)
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let participants: usize = args.next().map_or(Ok(20), |a| a.parse())?;
    let generations: usize = args.next().map_or(Ok(3), |a| a.parse())?;
    let dir = std::env::temp_dir().join(format!("facevo-study-load-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let template = SessionSettings::new(
        5,
        10,
        OperatorSettings::paper("uniform"),
        SessionRender::new(16, 16, 1),
    );
    let arms: Vec<String> = ["uniform", "exclusion", "shared"]
        .map(String::from)
        .to_vec();
    let study = Study::create(&dir, &arms, &template)?;
    let silent = |_: &str| Box::new(Silent) as Box<dyn Progress + Send>;
    study.render_all(1, Default::default(), 2, &silent)?;
    let names: Vec<String> = (0..participants).map(|i| format!("p{i:02}")).collect();
    let invited = study.invite(&names)?;
    let admin = study.secrets()?.admin_token;
    let options = ServeOptions {
        adapter: Default::default(),
        jobs: 2,
    };
    let server = bind(Study::open(&dir)?, "127.0.0.1:0".parse()?, options)?;
    let addr = server.addr()?.to_string();
    std::thread::spawn(move || server.run());
    let rss_before = memory_kib("VmRSS:");
    let mut rss_submits = 0;

    let mut latencies = Vec::new();
    let mut submit_time = Duration::ZERO;
    // What each participant sent: (generation, name) → (collect, save) card numbers.
    let mut sent: BTreeMap<(usize, String), (Vec<usize>, Vec<usize>)> = BTreeMap::new();
    for g in 1..=generations {
        let barrier = std::sync::Barrier::new(participants);
        let start = Instant::now();
        let results: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = invited
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let (addr, barrier) = (&addr, &barrier);
                    s.spawn(move || {
                        let state = json(addr, &format!("/api/p/{}", p.token));
                        assert_eq!(state["generation"], g, "{state}");
                        let n = state["cards"].as_array().map_or(0, |c| c.len());
                        let mut rng = facevo::rng::substream(i as u64, g as u64);
                        let cards: Vec<usize> = (1..=n).collect();
                        let k = rng.random_range(0..=3.min(n));
                        let mut collect: Vec<usize> =
                            cards.choose_multiple(&mut rng, k).cloned().collect();
                        collect.sort();
                        let save: Vec<usize> = collect.iter().take(1).cloned().collect();
                        let body =
                            serde_json::json!({"generation": g, "collect": collect, "save": save});
                        barrier.wait();
                        let t = Instant::now();
                        let (status, answer) = http(
                            addr,
                            "POST",
                            &format!("/api/p/{}/submit", p.token),
                            &body.to_string(),
                        );
                        let took = t.elapsed();
                        assert_eq!(status, 200, "{answer}");
                        (p.name.clone(), collect, save, took)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("client"))
                .collect()
        });
        submit_time += start.elapsed();
        if g == 1 {
            rss_submits = memory_kib("VmRSS:");
        }
        for (name, collect, save, took) in results {
            latencies.push(took);
            sent.insert((g, name), (collect, save));
        }
        let (status, body) = http(&addr, "POST", &format!("/api/admin/{admin}/advance"), "");
        assert_eq!(status, 202, "{body}");
        loop {
            let s = json(&addr, &format!("/api/admin/{admin}"));
            if s["generation"] == g + 1 && s["work"]["running"].is_null() {
                assert!(s["work"]["error"].is_null(), "{s}");
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    // Every sent choice must be in the export exactly once per arm, and nothing else.
    let (status, body) = http(&addr, "GET", &format!("/api/admin/{admin}/export.json"), "");
    assert_eq!(status, 200);
    let export: serde_json::Value = serde_json::from_str(&body)?;
    let mut got: BTreeMap<String, usize> = BTreeMap::new();
    for r in export["ratings"].as_array().expect("rows") {
        let key = format!(
            "{},{},{},{},{}",
            r["participant"], r["arm"], r["generation"], r["id"], r["action"]
        );
        *got.entry(key).or_default() += 1;
    }
    let reader = Study::open(&dir)?;
    let mut want: BTreeMap<String, usize> = BTreeMap::new();
    for ((g, name), (collect, save)) in &sent {
        let view = reader.card_view(name, *g)?;
        let c = view.resolve(collect)?;
        let s = view.resolve(save)?;
        for arm in &arms {
            let mine: Vec<&(String, String)> = c.iter().filter(|(a, _)| a == arm).collect();
            if mine.is_empty() {
                let key = format!("{:?},{:?},{g},\"\",\"none\"", name, arm);
                *want.entry(key).or_default() += 1;
            }
            for (a, id) in mine {
                let action = if s.contains(&(a.clone(), id.clone())) {
                    "save"
                } else {
                    "collect"
                };
                let key = format!("{:?},{:?},{g},{:?},{:?}", name, arm, id, action);
                *want.entry(key).or_default() += 1;
            }
        }
    }
    let lost = want.keys().filter(|k| !got.contains_key(*k)).count();
    let duplicated: usize = got
        .iter()
        .map(|(k, n)| if want.contains_key(k) { n - 1 } else { *n })
        .sum();
    latencies.sort();
    let pct = |p: f64| latencies[((latencies.len() - 1) as f64 * p).round() as usize];
    let submits = latencies.len();
    println!(
        "{participants} participants x {} arms x {generations} generations: {submits} submits ({} rating rows)",
        arms.len(),
        want.values().sum::<usize>()
    );
    println!(
        "submits/s {:.0} (arm ratings/s {:.0}) over {:.2} s of submitting",
        submits as f64 / submit_time.as_secs_f64(),
        (submits * arms.len()) as f64 / submit_time.as_secs_f64(),
        submit_time.as_secs_f64()
    );
    println!(
        "latency p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        pct(0.5).as_secs_f64() * 1e3,
        pct(0.99).as_secs_f64() * 1e3,
        latencies.last().unwrap().as_secs_f64() * 1e3
    );
    println!("lost {lost}, duplicated {duplicated}");
    println!(
        "process memory (server and clients in one process): {} MiB before the submits, {} MiB after generation 1's, peak {} MiB (the peak includes lavapipe rendering each advance)",
        rss_before / 1024,
        rss_submits / 1024,
        memory_kib("VmHWM:") / 1024
    );
    let _ = std::fs::remove_dir_all(&dir);
    anyhow::ensure!(lost == 0 && duplicated == 0, "ratings lost or duplicated");
    Ok(())
}
