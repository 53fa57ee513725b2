//! `facevo serve DIR`: the study's web pages for participants and the researcher.

use super::common::{AdapterOpt, JobsOpt, JsonOpt};
use facevo::serve::{bind, ServeOptions};
use facevo::study::Study;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(after_help = "Examples:
  facevo serve lab                        # http://127.0.0.1:8080, this machine only
  facevo serve lab --bind 0.0.0.0:8080    # the lab network: anyone who can reach it sees the front page
  facevo serve lab --bind 127.0.0.1:0 --json   # a free port; prints {\"address\", \"admin\"} on stdout

Participants' links come from `facevo study invite` (run after `serve`, they name its address and
port, recorded in DIR/server.json); the researcher's link is printed here, and the researcher page
lists every participant's link.")]
pub struct ServeArgs {
    /// The study directory (`facevo study new`).
    pub dir: PathBuf,
    /// Address and port to listen on (port 0: any free port).
    #[arg(long, default_value = "127.0.0.1:8080", value_parser = parse_bind)]
    pub bind: SocketAddr,
    #[command(flatten)]
    pub adapter: AdapterOpt,
    #[command(flatten)]
    pub jobs: JobsOpt,
    #[command(flatten)]
    pub json: JsonOpt,
}

pub fn run(a: ServeArgs) -> anyhow::Result<ExitCode> {
    let study = Study::open(&a.dir)?;
    let admin = study.secrets()?.admin_token;
    let options = ServeOptions {
        adapter: a.adapter.adapter.clone(),
        jobs: a.jobs.threads(),
    };
    let server = bind(study, a.bind, options)?;
    let addr = server.addr()?;
    let study_dir = a.dir.display();
    if let Err(e) = Study::open(&a.dir).and_then(|s| s.record_server(addr)) {
        // The pages work without it; only `study invite`'s default links would be stale.
        eprintln!("warning: cannot record the address for `facevo study invite`: {e}");
    }
    let admin_url = format!("http://{addr}/admin/{admin}");
    if a.json.json {
        outln!(
            "{}",
            serde_json::json!({"address": addr.to_string(), "admin": admin_url})
        );
    }
    eprintln!("serving study {study_dir} on http://{addr}");
    eprintln!("researcher page (keep it private): {admin_url}");
    if !addr.ip().is_loopback() {
        eprintln!(
            "warning: listening on {} — anyone on that network can reach the server; only the private links open pages",
            addr.ip()
        );
    }
    server.run()?;
    Ok(ExitCode::SUCCESS)
}

/// `--bind`: an IP address and a port. A host name (`localhost:8080`) is refused with what is
/// expected, rather than the standard library's bare "invalid socket address syntax".
fn parse_bind(s: &str) -> Result<SocketAddr, String> {
    s.parse().map_err(|_| {
        format!(
            "{s:?}: expected an IP address and port, such as 127.0.0.1:8080, 0.0.0.0:8080 or \
             [::1]:8080 (no host names)"
        )
    })
}
