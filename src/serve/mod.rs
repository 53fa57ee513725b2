//! `facevo serve`: a study's web pages and HTTP API (the paper's Fig 10 interface, for the
//! real-user study of its §3.3). Participants rate through a private link; the researcher
//! advances, watches rendering and reads the measures through the admin link.
//!
//! Every route carries a token in its path: a participant's token reaches only their own
//! page and ratings, the admin token only the researcher's. Tokens are compared as SHA-256
//! digests, so a lookup's timing says nothing about a token's text. Nothing from a URL
//! becomes a path: card numbers, arm names and ids are checked against the study before a
//! file is opened. Breeding and rendering run on a background thread; the pages poll.

mod assets;
mod routes;

use crate::batch::{Outcome, Progress};
use crate::render::AdapterChoice;
use crate::study::{Study, StudyError};
use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

/// Largest request body accepted (a submit of every card fits many times over).
pub const MAX_BODY_BYTES: usize = 16 * 1024;

/// Problems starting or running the server.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error("server: {0}")]
    Io(#[from] std::io::Error),
    #[error("{0}: another facevo serve is serving this study; stop it first")]
    Busy(String),
    #[error(transparent)]
    Study(#[from] StudyError),
}

/// How the server renders.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    pub adapter: AdapterChoice,
    /// Encoder threads shared by the arms' renders.
    pub jobs: usize,
}

/// What the background worker is doing, for the researcher's page.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Work {
    /// The running job, shown as "advance to generation N" or "render generation N".
    pub running: Option<Job>,
    /// Per arm: (done, total) animations of the running render.
    pub progress: BTreeMap<String, (usize, usize)>,
    /// The last background job's error, if it failed.
    pub error: Option<String>,
}

/// A background job of the server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Job {
    /// Breeding and rendering generation N (the current one's successor).
    Advance(usize),
    /// Rendering generation N, the current one (left unrendered by a stopped server).
    Render(usize),
}

impl std::fmt::Display for Job {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Job::Advance(g) => write!(f, "advance to generation {g}"),
            Job::Render(g) => write!(f, "render generation {g}"),
        }
    }
}

impl serde::Serialize for Job {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

pub(crate) struct App {
    study: Study,
    options: ServeOptions,
    admin_digest: [u8; 32],
    work: Mutex<Work>,
}

fn digest(token: &str) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(token.as_bytes()).into()
}

impl App {
    fn is_admin(&self, token: &str) -> bool {
        digest(token) == self.admin_digest
    }

    /// The participant whose token this is (read from `secrets.json`, so invites made while
    /// the server runs work at once).
    fn participant(&self, token: &str) -> Result<Option<String>, StudyError> {
        let d = digest(token);
        let names: HashMap<[u8; 32], String> = self
            .study
            .secrets()?
            .participants
            .into_iter()
            .map(|p| (digest(&p.token), p.name))
            .collect();
        Ok(names.get(&d).cloned())
    }

    fn work(&self) -> Work {
        self.work.lock().expect("work lock").clone()
    }

    /// Starts a background advance (or, with `render_only`, a render of the current
    /// generation) unless one is running. Returns whether it started.
    fn start(self: &Arc<Self>, render_only: bool) -> bool {
        let g = self.study.generation().unwrap_or(0);
        {
            let mut w = self.work.lock().expect("work lock");
            if w.running.is_some() {
                return false;
            }
            *w = Work {
                running: Some(if render_only {
                    Job::Render(g)
                } else {
                    Job::Advance(g + 1)
                }),
                ..Work::default()
            };
        }
        let app = Arc::clone(self);
        std::thread::spawn(move || {
            let report = |arm: &str| -> Box<dyn Progress + Send> {
                Box::new(ArmProgress {
                    app: Arc::clone(&app),
                    arm: arm.to_string(),
                })
            };
            let (adapter, jobs) = (app.options.adapter.clone(), app.options.jobs);
            let result = if render_only {
                app.study.render_all(g, adapter, jobs, &report)
            } else {
                app.study.advance(adapter, jobs, &report).map(|_| ())
            };
            let mut w = app.work.lock().expect("work lock");
            w.running = None;
            w.error = result.err().map(|e| e.to_string());
        });
        true
    }
}

struct ArmProgress {
    app: Arc<App>,
    arm: String,
}

impl Progress for ArmProgress {
    fn start(&mut self, total: usize) {
        let mut w = self.app.work.lock().expect("work lock");
        w.progress.insert(self.arm.clone(), (0, total));
    }
    fn done(&mut self, _name: &str, _outcome: &Outcome) {
        let mut w = self.app.work.lock().expect("work lock");
        if let Some(p) = w.progress.get_mut(&self.arm) {
            p.0 += 1;
        }
    }
}

/// A server bound to its address, not yet serving.
pub struct Bound {
    listener: std::net::TcpListener,
    app: Arc<App>,
    /// `DIR/.serve.lock`, held while serving: one server per study.
    _lock: std::fs::File,
}

/// Binds `addr` for `study`. Finishes an interrupted advance, or renders the current
/// generation if it is not rendered, in the background once serving starts.
pub fn bind(study: Study, addr: SocketAddr, options: ServeOptions) -> Result<Bound, ServeError> {
    let path = study.dir().join(".serve.lock");
    let lock = std::fs::File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)?;
    if lock.try_lock().is_err() {
        return Err(ServeError::Busy(study.dir().display().to_string()));
    }
    let listener =
        std::net::TcpListener::bind(addr).map_err(|source| ServeError::Bind { addr, source })?;
    listener.set_nonblocking(true)?;
    let admin_digest = digest(&study.secrets()?.admin_token);
    Ok(Bound {
        listener,
        app: Arc::new(App {
            study,
            options,
            admin_digest,
            work: Mutex::new(Work::default()),
        }),
        _lock: lock,
    })
}

impl Bound {
    pub fn addr(&self) -> Result<SocketAddr, ServeError> {
        Ok(self.listener.local_addr()?)
    }

    /// Serves until the process ends.
    pub fn run(self) -> Result<(), ServeError> {
        let study = &self.app.study;
        if study.advancing()? {
            self.app.start(false);
        } else if !study.is_rendered()? {
            self.app.start(true);
        }
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()?;
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::from_std(self.listener)?;
            axum::serve(listener, routes::router(self.app)).await
        })?;
        Ok(())
    }
}
