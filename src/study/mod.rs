//! The paper's real-user study (SPEC §7 "with real users", the paper's §3.3): several arms,
//! one [`Session`] each (one mutation operator per arm), rated together by invited
//! participants who never learn which arm an animation belongs to.
//!
//! Layout (all JSON, documented in the README):
//! ```text
//! DIR/study.json                           fixed settings (StudySettings)
//! DIR/state.json                           the committed generation, auto-advance (StudyState)
//! DIR/secrets.json                         admin and participant tokens (mode 0600)
//! DIR/arms/ARM/                            one session directory per arm (see `session`)
//! DIR/submissions/gen-NNN/NAME.json        one participant's submit for generation NNN
//! DIR/server.json                          where `facevo serve` last listened (ServerRecord)
//! ```
//! Every arm's session has the study's seed, so all arms share generation 1 (the same random
//! population) and the same random stream per generation: the arms differ by their operator
//! only. A participant's submit is first written as one file (the commit point: atomic, so a
//! crash keeps it whole or not at all) and then applied to every arm's session; opening the
//! study re-applies any submit an arm is missing. `state.json` is the commit point of an
//! advance: until every arm has bred and rendered the next generation, the study stays at the
//! old one, and finishing an interrupted advance breeds the same populations again.

mod cards;
mod export;
mod metrics;

pub use cards::{Card, CardView};
pub use export::{export_csv, RatingRow};
pub use metrics::{chart_svg, ArmMetrics, Metric};

use crate::batch::Progress;
use crate::render::AdapterChoice;
use crate::session::{Session, SessionError, SessionSettings};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Schema version of `study.json`.
pub const STUDY_VERSION: u32 = 1;

/// Problems with a study or a request to it; each names the file, participant or value.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
    #[error("{0}: already exists and is not empty; choose a new study directory")]
    Exists(String),
    #[error("{0}: not a facevo study (no study.json)")]
    NotAStudy(String),
    #[error("arms: {0}")]
    BadArms(String),
    /// Session settings some arm cannot have (`arm ARM: ` first when only some arms are
    /// affected, such as exclusion-zone parameters only the exclusion arm uses).
    #[error("{0}")]
    BadSettings(String),
    #[error("participant name: {0}")]
    BadName(String),
    #[error("participant {0:?} is already invited")]
    AlreadyInvited(String),
    #[error("participant {0:?} is named twice in this invitation: each name once")]
    NamedTwice(String),
    #[error("unknown participant {0:?}")]
    UnknownParticipant(String),
    /// A submit for a generation that is not the current one.
    #[error("generation {given}: the current generation is {current}")]
    WrongGeneration { given: usize, current: usize },
    /// A submit naming cards the participant was not shown.
    #[error("{0}")]
    BadCards(String),
    #[error("generation {0} is being bred and rendered; submits open again when it is ready")]
    Advancing(usize),
    #[error("generation {0} has no submits yet: nobody has rated it")]
    NoSubmits(usize),
    #[error("arm {arm}: {source}")]
    Session { arm: String, source: SessionError },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn arm_err(arm: &str) -> impl FnOnce(SessionError) -> StudyError + '_ {
    move |source| StudyError::Session {
        arm: arm.to_string(),
        source,
    }
}

/// Everything fixed for a study's life (`study.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySettings {
    pub facevo_study: u32,
    pub seed: u64,
    /// Arm names, in order; each is `arms/NAME/`, a session whose operator is the name.
    pub arms: Vec<String>,
}

/// What changes during a study (`state.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyState {
    /// The committed generation every arm has bred and rendered.
    pub generation: usize,
    /// Advance as soon as every invited participant has submitted.
    pub auto_advance: bool,
}

/// Where the study's server last listened (`server.json`, written when it starts), so that
/// links printed later (`study invite`) name the port it really has.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServerRecord {
    /// The socket address it bound (`127.0.0.1:8080`, `[::1]:8080`, `0.0.0.0:8080`).
    pub address: std::net::SocketAddr,
    /// When it started (UTC, RFC 3339).
    pub started: String,
}

/// One invited participant and their private token.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Participant {
    pub name: String,
    pub token: String,
}

/// `secrets.json`: who may open which page.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Secrets {
    pub admin_token: String,
    pub participants: Vec<Participant>,
}

/// One participant's choices for one generation, as stored: per arm, the ids collected and
/// saved (a save implies a collect); an arm with neither was seen and liked none.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Submission {
    pub participant: String,
    pub generation: usize,
    /// When the submit was received (UTC, RFC 3339).
    pub time: String,
    pub arms: Vec<ArmChoice>,
}

/// A submission's choices in one arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmChoice {
    pub arm: String,
    pub collect: Vec<String>,
    pub save: Vec<String>,
}

/// A new token: 128 bits from the operating system's CSPRNG, as 32 hex digits.
pub fn new_token() -> Result<String, StudyError> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| StudyError::Io {
        path: "the operating system's random source".into(),
        source: std::io::Error::other(e.to_string()),
    })?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// An open study directory.
#[derive(Clone, Debug)]
pub struct Study {
    dir: PathBuf,
    settings: StudySettings,
    arms: Vec<Session>,
}

impl Study {
    /// Creates the study: `study.json`, tokens, and one session per arm, all from `template`
    /// with the operator set to the arm's name (so generation 1 is the same in every arm).
    /// The arms ([`StudyError::BadArms`]) and every arm's settings
    /// ([`StudyError::BadSettings`]) are checked here, before anything is written.
    pub fn create(
        dir: &Path,
        arms: &[String],
        template: &SessionSettings,
    ) -> Result<Self, StudyError> {
        check_arms(arms)?;
        let settings: Vec<SessionSettings> = arms
            .iter()
            .map(|arm| {
                let mut s = template.clone();
                s.operator.kind = arm.clone();
                s
            })
            .collect();
        check_arm_settings(arms, &settings)?;
        if crate::fsutil::is_nonempty_dir(dir).map_err(io_err(dir))? {
            return Err(StudyError::Exists(dir.display().to_string()));
        }
        std::fs::create_dir_all(dir.join("arms")).map_err(io_err(dir))?;
        let mut sessions = Vec::new();
        for (arm, s) in arms.iter().zip(settings) {
            sessions.push(Session::create(&dir.join("arms").join(arm), s).map_err(arm_err(arm))?);
        }
        let settings = StudySettings {
            facevo_study: STUDY_VERSION,
            seed: template.seed,
            arms: arms.to_vec(),
        };
        let secrets = Secrets {
            admin_token: new_token()?,
            participants: Vec::new(),
        };
        let study = Study {
            dir: dir.to_path_buf(),
            settings,
            arms: sessions,
        };
        study.write_secrets(&secrets)?;
        study.write_state(&StudyState {
            generation: 1,
            auto_advance: false,
        })?;
        // study.json last: a directory without it is not a study.
        write_json(&dir.join("study.json"), &study.settings)?;
        Ok(study)
    }

    /// Opens a study, validating its files, and re-applies any stored submit that an arm's
    /// session is missing (a crash between the two writes of a submit).
    pub fn open(dir: &Path) -> Result<Self, StudyError> {
        let path = dir.join("study.json");
        if !path.exists() {
            return Err(StudyError::NotAStudy(dir.display().to_string()));
        }
        let settings: StudySettings = read_json(&path)?;
        if settings.facevo_study != STUDY_VERSION {
            return Err(StudyError::Invalid {
                path: path.display().to_string(),
                message: format!(
                    "facevo_study = {}: this facevo reads version {STUDY_VERSION}",
                    settings.facevo_study
                ),
            });
        }
        check_arms(&settings.arms).map_err(|e| StudyError::Invalid {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let arms = settings
            .arms
            .iter()
            .map(|a| Session::open(&dir.join("arms").join(a)).map_err(arm_err(a)))
            .collect::<Result<Vec<_>, _>>()?;
        let study = Study {
            dir: dir.to_path_buf(),
            settings,
            arms,
        };
        study.check_state()?;
        study.secrets()?;
        if !study.advancing()? {
            study.reapply_submissions()?;
        }
        Ok(study)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn settings(&self) -> &StudySettings {
        &self.settings
    }

    /// The arms' sessions, in the order of `settings().arms`.
    pub fn arms(&self) -> &[Session] {
        &self.arms
    }

    /// The arm named `name`.
    pub fn arm(&self, name: &str) -> Option<&Session> {
        self.settings
            .arms
            .iter()
            .position(|a| a == name)
            .map(|i| &self.arms[i])
    }

    pub fn state(&self) -> Result<StudyState, StudyError> {
        let path = self.dir.join("state.json");
        let state: StudyState = read_json(&path)?;
        if state.generation == 0 {
            return Err(StudyError::Invalid {
                path: path.display().to_string(),
                message: "generation = 0: expected 1 or more".into(),
            });
        }
        Ok(state)
    }

    /// [`Study::state`], also checked against the arms (once, on open: it reads every arm's
    /// generations from disk).
    fn check_state(&self) -> Result<StudyState, StudyError> {
        let state = self.state()?;
        let path = self.dir.join("state.json");
        // An advance breeds every arm before it commits, so no arm is ever behind the study.
        let bred = self.arms.iter().map(Session::generation).min().unwrap_or(1);
        if state.generation > bred {
            return Err(StudyError::Invalid {
                path: path.display().to_string(),
                message: format!(
                    "generation = {}: expected at most {bred}, the generation every arm's \
                     session has reached",
                    state.generation
                ),
            });
        }
        Ok(state)
    }

    /// The committed generation.
    pub fn generation(&self) -> Result<usize, StudyError> {
        Ok(self.state()?.generation)
    }

    /// Whether an advance was started and not committed: some arm has bred past the study.
    pub fn advancing(&self) -> Result<bool, StudyError> {
        let g = self.generation()?;
        Ok(self.arms.iter().any(|s| s.generation() > g))
    }

    pub fn set_auto_advance(&self, on: bool) -> Result<(), StudyError> {
        let mut state = self.state()?;
        state.auto_advance = on;
        self.write_state(&state)
    }

    fn write_state(&self, state: &StudyState) -> Result<(), StudyError> {
        write_json(&self.dir.join("state.json"), state)
    }

    /// Records that a server listens on `address` now ([`ServerRecord`]).
    pub fn record_server(&self, address: std::net::SocketAddr) -> Result<(), StudyError> {
        let record = ServerRecord {
            address,
            started: utc_now(),
        };
        write_json(&self.dir.join("server.json"), &record)
    }

    /// Where a server last listened, if one ever ran for this study.
    pub fn last_server(&self) -> Result<Option<ServerRecord>, StudyError> {
        let path = self.dir.join("server.json");
        match std::fs::symlink_metadata(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            _ => read_json(&path).map(Some),
        }
    }

    /// The tokens (`secrets.json`, readable by its owner only).
    ///
    /// Names become file names (`submissions/gen-NNN/NAME.json`) and tokens open pages, so an
    /// edited file is checked: every name a valid id, names and tokens distinct, no token
    /// empty or the admin's.
    pub fn secrets(&self) -> Result<Secrets, StudyError> {
        let path = self.dir.join("secrets.json");
        let secrets: Secrets = read_json(&path)?;
        check_secrets(&secrets).map_err(|message| StudyError::Invalid {
            path: path.display().to_string(),
            message,
        })?;
        Ok(secrets)
    }

    fn write_secrets(&self, secrets: &Secrets) -> Result<(), StudyError> {
        use std::os::unix::fs::PermissionsExt;
        let path = self.dir.join("secrets.json");
        let json = serde_json::to_string_pretty(secrets).expect("secrets serialise") + "\n";
        crate::fsutil::write_atomic_with(&path, |f| {
            f.set_permissions(std::fs::Permissions::from_mode(0o600))?;
            std::io::Write::write_all(f, json.as_bytes())
        })
        .map_err(io_err(&path))
    }

    /// Invites `names` (each a new participant) with a fresh token each; all names are
    /// checked before anything is written.
    pub fn invite(&self, names: &[String]) -> Result<Vec<Participant>, StudyError> {
        let _lock = self.lock()?;
        let mut secrets = self.secrets()?;
        let invited: BTreeSet<&str> = (secrets.participants.iter())
            .map(|p| p.name.as_str())
            .collect();
        let mut named = BTreeSet::new();
        for name in names {
            crate::population::validate_id(name).map_err(StudyError::BadName)?;
            if invited.contains(name.as_str()) {
                return Err(StudyError::AlreadyInvited(name.clone()));
            }
            if !named.insert(name) {
                return Err(StudyError::NamedTwice(name.clone()));
            }
        }
        let new = names
            .iter()
            .map(|name| {
                Ok(Participant {
                    name: name.clone(),
                    token: new_token()?,
                })
            })
            .collect::<Result<Vec<_>, StudyError>>()?;
        secrets.participants.extend(new.iter().cloned());
        self.write_secrets(&secrets)?;
        Ok(new)
    }

    /// `DIR/submissions/gen-NNN/NAME.json`.
    fn submission_path(&self, g: usize, name: &str) -> PathBuf {
        self.dir
            .join("submissions")
            .join(format!("gen-{g:03}"))
            .join(format!("{name}.json"))
    }

    /// Every stored submit of generation `g`, sorted by participant. A file that cannot be
    /// read or is not a submit of `g` is an error naming it.
    pub fn submissions(&self, g: usize) -> Result<Vec<Submission>, StudyError> {
        let dir = self.dir.join("submissions").join(format!("gen-{g:03}"));
        let paths = crate::fsutil::files_with_extension(&dir, "json").map_err(io_err(&dir))?;
        paths
            .iter()
            .map(|p| {
                let s: Submission = read_json(p)?;
                let stem = p.file_stem().unwrap_or_default().to_string_lossy();
                if s.participant != stem || s.generation != g {
                    return Err(StudyError::Invalid {
                        path: p.display().to_string(),
                        message: format!(
                            "participant {:?}, generation {}: expected {stem:?} and {g} (the file's name and folder)",
                            s.participant, s.generation
                        ),
                    });
                }
                Ok(s)
            })
            .collect()
    }

    /// `name`'s submit of generation `g`, if any.
    pub fn submission(&self, g: usize, name: &str) -> Result<Option<Submission>, StudyError> {
        let path = self.submission_path(g, name);
        if !path.exists() {
            return Ok(None);
        }
        read_json(&path).map(Some)
    }

    /// Records `name`'s choices for generation `g` (the current one): the submit file first
    /// (atomic: the commit point), then each arm's session rating. Replaces only `name`'s
    /// earlier choices. `collect` and `save` are (arm, id) pairs; every id must be an id of
    /// `g` in that arm. Two submits of one participant at once (two windows of one link) run
    /// one after the other, so the stored submit and every arm's rating hold the same one.
    pub fn submit(
        &self,
        name: &str,
        g: usize,
        collect: &[(String, String)],
        save: &[(String, String)],
    ) -> Result<Submission, StudyError> {
        let _lock = self.lock_shared()?;
        self.participant(name)?;
        let _mine = self.lock_participant(name)?;
        let current = self.generation()?;
        if self.advancing()? {
            return Err(StudyError::Advancing(current + 1));
        }
        if g != current {
            return Err(StudyError::WrongGeneration { given: g, current });
        }
        let mut arms = Vec::new();
        let mut problems = Vec::new();
        for (arm, session) in self.settings.arms.iter().zip(&self.arms) {
            let known: BTreeSet<String> = session
                .population_ids(g)
                .map_err(arm_err(arm))?
                .into_iter()
                .collect();
            let pick = |list: &[(String, String)]| -> Vec<String> {
                list.iter()
                    .filter(|(a, _)| a == arm)
                    .map(|(_, id)| id.clone())
                    .collect()
            };
            let (c, s) = (pick(collect), pick(save));
            for id in c.iter().chain(&s) {
                if !known.contains(id) {
                    problems.push(format!("arm {arm}: {id:?} is not an id of generation {g}"));
                }
            }
            let r = crate::session::Rating::new(name, g, &c, &s);
            arms.push(ArmChoice {
                arm: arm.clone(),
                collect: r.collect,
                save: r.save,
            });
        }
        for (arm, _) in collect.iter().chain(save) {
            if !self.settings.arms.contains(arm) {
                problems.push(format!("{arm:?} is not an arm of this study"));
            }
        }
        if !problems.is_empty() {
            return Err(StudyError::BadCards(problems.join("\n")));
        }
        let submission = Submission {
            participant: name.to_string(),
            generation: g,
            time: utc_now(),
            arms,
        };
        let path = self.submission_path(g, name);
        std::fs::create_dir_all(path.parent().unwrap()).map_err(io_err(&path))?;
        write_json(&path, &submission)?;
        self.apply(&submission)?;
        Ok(submission)
    }

    /// Writes a submit's ratings into every arm's session.
    fn apply(&self, s: &Submission) -> Result<(), StudyError> {
        for (choice, session) in s.arms.iter().zip(&self.arms) {
            if choice.collect.is_empty() && choice.save.is_empty() {
                session.rate_none(&s.participant)
            } else {
                session.rate(&s.participant, &choice.collect, &choice.save)
            }
            .map_err(arm_err(&choice.arm))?;
        }
        Ok(())
    }

    /// Re-applies every submit of the current generation whose rating an arm lacks or holds
    /// differently.
    fn reapply_submissions(&self) -> Result<(), StudyError> {
        let g = self.generation()?;
        let subs = self.submissions(g)?;
        if subs.is_empty() {
            return Ok(());
        }
        let _lock = self.lock_shared()?;
        for s in &subs {
            // Read again under the participant's lock: a submit that landed since the list
            // was read is the one to keep.
            let _mine = self.lock_participant(&s.participant)?;
            let Some(s) = self.submission(g, &s.participant)? else {
                continue;
            };
            let s = &s;
            let stale = s
                .arms
                .iter()
                .zip(&self.arms)
                .try_fold(false, |stale, (c, session)| {
                    let (ratings, _) = session.ratings_checked(g).map_err(arm_err(&c.arm))?;
                    let same = ratings.iter().any(|r| {
                        r.user == s.participant && r.collect == c.collect && r.save == c.save
                    });
                    Ok::<_, StudyError>(stale || !same)
                })?;
            if stale {
                self.apply(s)?;
            }
        }
        Ok(())
    }

    fn participant(&self, name: &str) -> Result<Participant, StudyError> {
        self.secrets()?
            .participants
            .into_iter()
            .find(|p| p.name == name)
            .ok_or_else(|| StudyError::UnknownParticipant(name.to_string()))
    }

    /// Whether every invited participant has submitted generation `g`.
    pub fn all_submitted(&self, g: usize) -> Result<bool, StudyError> {
        let invited = self.secrets()?.participants;
        let subs = self.submissions(g)?;
        Ok(!invited.is_empty()
            && invited
                .iter()
                .all(|p| subs.iter().any(|s| s.participant == p.name)))
    }

    /// Breeds every arm's next generation from all submits (SPEC §7) and renders it, then
    /// commits it in `state.json`. Finishes an interrupted advance instead of starting one.
    /// `progress(arm)` reports each arm's render. Returns the new generation.
    pub fn advance(
        &self,
        adapter: AdapterChoice,
        jobs: usize,
        progress: &(dyn Fn(&str) -> Box<dyn Progress + Send> + Sync),
    ) -> Result<usize, StudyError> {
        let g = {
            let _lock = self.lock()?;
            let g = self.generation()?;
            if !self.advancing()? {
                if self.submissions(g)?.is_empty() {
                    return Err(StudyError::NoSubmits(g));
                }
                self.reapply_submissions_locked(g)?;
            }
            for (arm, s) in self.settings.arms.iter().zip(&self.arms) {
                if s.generation() == g {
                    s.next(false).map_err(arm_err(arm))?;
                }
            }
            g
        };
        self.render_all(g + 1, adapter, jobs, progress)?;
        let mut state = self.state()?;
        state.generation = g + 1;
        self.write_state(&state)?;
        Ok(g + 1)
    }

    fn reapply_submissions_locked(&self, g: usize) -> Result<(), StudyError> {
        for s in self.submissions(g)? {
            self.apply(&s)?;
        }
        Ok(())
    }

    /// Renders generation `g` of every arm that is not rendered yet, the arms in parallel
    /// (the encoder threads `jobs` shared between them).
    pub fn render_all(
        &self,
        g: usize,
        adapter: AdapterChoice,
        jobs: usize,
        progress: &(dyn Fn(&str) -> Box<dyn Progress + Send> + Sync),
    ) -> Result<(), StudyError> {
        let todo: Vec<(&String, &Session)> = self
            .settings
            .arms
            .iter()
            .zip(&self.arms)
            .filter(|(_, s)| !s.is_rendered(g).unwrap_or(false))
            .collect();
        let per_arm = (jobs / todo.len().max(1)).max(1);
        std::thread::scope(|scope| {
            let handles: Vec<_> = todo
                .iter()
                .map(|(arm, session)| {
                    let adapter = adapter.clone();
                    scope.spawn(move || {
                        let mut p = progress(arm);
                        session
                            .render_generation(g, adapter, per_arm, p.as_mut())
                            .map(|_| ())
                            .map_err(arm_err(arm))
                    })
                })
                .collect();
            // Every thread is joined before returning; the first arm's error is returned.
            let mut result = Ok(());
            for h in handles {
                let r = h.join().expect("render thread");
                if result.is_ok() {
                    result = r;
                }
            }
            result
        })
    }

    /// Whether the committed generation is rendered in every arm.
    pub fn is_rendered(&self) -> Result<bool, StudyError> {
        let g = self.generation()?;
        for (arm, s) in self.settings.arms.iter().zip(&self.arms) {
            if !s.is_rendered(g).map_err(arm_err(arm))? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// `DIR/.lock`: exclusive while inviting or breeding, shared while submitting.
    fn lock(&self) -> Result<std::fs::File, StudyError> {
        let path = self.dir.join(".lock");
        crate::fsutil::lock_file(&path, true, || {}).map_err(io_err(&path))
    }

    fn lock_shared(&self) -> Result<std::fs::File, StudyError> {
        let path = self.dir.join(".lock");
        crate::fsutil::lock_file(&path, false, || {}).map_err(io_err(&path))
    }

    /// `DIR/submissions/.NAME.lock`, exclusive: held by `name`'s submit from writing the
    /// submit file until every arm has its rating (taken after the shared `DIR/.lock`).
    fn lock_participant(&self, name: &str) -> Result<std::fs::File, StudyError> {
        let dir = self.dir.join("submissions");
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let path = dir.join(format!(".{name}.lock"));
        crate::fsutil::lock_file(&path, true, || {}).map_err(io_err(&path))
    }
}

/// Arms a study can have: one or more of the operators' names, each once.
pub fn check_arms(arms: &[String]) -> Result<(), StudyError> {
    if arms.is_empty() {
        return Err(StudyError::BadArms(
            "none given: expected one or more of uniform, exclusion, shared".into(),
        ));
    }
    let mut seen = BTreeSet::new();
    for a in arms {
        if crate::iga::mutation::MutationOperator::from_name(a, 0.5, 1.0, "cos").is_err() {
            return Err(StudyError::BadArms(format!(
                "{a:?}: expected uniform, exclusion or shared"
            )));
        }
        if !seen.insert(a) {
            return Err(StudyError::BadArms(format!("{a:?} is given twice")));
        }
    }
    Ok(())
}

/// Every arm's session settings, checked before a study writes anything (a session checks
/// its own only as it is created, and the arms are created one by one).
fn check_arm_settings(arms: &[String], settings: &[SessionSettings]) -> Result<(), StudyError> {
    let problems: Vec<(&String, String)> = arms
        .iter()
        .zip(settings)
        .filter_map(|(arm, s)| s.validate().err().map(|e| (arm, e)))
        .collect();
    match problems.first() {
        None => Ok(()),
        // The same problem in every arm is the template's, not one arm's.
        Some((_, e)) if problems.len() == arms.len() && problems.iter().all(|(_, p)| p == e) => {
            Err(StudyError::BadSettings(e.clone()))
        }
        Some((arm, e)) => Err(StudyError::BadSettings(format!("arm {arm}: {e}"))),
    }
}

/// The checks of [`Study::secrets`], naming the offending entry.
fn check_secrets(secrets: &Secrets) -> Result<(), String> {
    if secrets.admin_token.is_empty() {
        return Err("admin_token is empty".into());
    }
    let mut names = BTreeSet::new();
    let mut tokens = BTreeSet::from([secrets.admin_token.as_str()]);
    for (k, p) in secrets.participants.iter().enumerate() {
        crate::population::validate_id(&p.name)
            .map_err(|e| format!("participants[{k}].name: {e}"))?;
        if !names.insert(p.name.as_str()) {
            return Err(format!(
                "participants[{k}].name {:?} is listed twice",
                p.name
            ));
        }
        if p.token.is_empty() {
            return Err(format!("participants[{k}].token ({:?}) is empty", p.name));
        }
        if !tokens.insert(p.token.as_str()) {
            return Err(format!(
                "participants[{k}].token ({:?}) is the admin's or another participant's token",
                p.name
            ));
        }
    }
    Ok(())
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, StudyError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    serde_json::from_str(crate::population::strip_bom(&text)).map_err(|e| StudyError::Invalid {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), StudyError> {
    let json = serde_json::to_string_pretty(value).expect("study files serialise") + "\n";
    crate::fsutil::write_atomic(path, json.as_bytes()).map_err(io_err(path))
}

/// The current time, UTC, as RFC 3339 with milliseconds.
pub fn utc_now() -> String {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    rfc3339(d.as_millis() as i64)
}

/// `ms` since the Unix epoch as `YYYY-MM-DDTHH:MM:SS.mmmZ` (the civil-from-days algorithm).
fn rfc3339(ms: i64) -> String {
    let (days, rem) = (ms.div_euclid(86_400_000), ms.rem_euclid(86_400_000));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    let (h, m, s, milli) = (
        rem / 3_600_000,
        rem / 60_000 % 60,
        rem / 1000 % 60,
        rem % 1000,
    );
    format!("{year:04}-{month:02}-{day:02}T{h:02}:{m:02}:{s:02}.{milli:03}Z")
}

#[cfg(test)]
mod tests;
