//! Evolution with real people (SPEC §7 "with real users"): a session directory that
//! people rate generation by generation, and that a UI can drive through its files.
//!
//! Layout (all JSON/TSV, documented in the README):
//! ```text
//! DIR/session.json                        fixed settings (SessionSettings)
//! DIR/generations/gen-NNN/population.tsv  the generation (written once, atomically)
//! DIR/generations/gen-NNN/lineage.json    where each individual came from
//! DIR/generations/gen-NNN/ratings/U.json  one file per user (Rating)
//! DIR/generations/gen-NNN/render/         GIFs, manifest.json, sheet.gif
//! DIR/users/U.tsv                         U's library: every save, all generations
//! ```
//! The current generation is the highest one with a population file. Writing that file is
//! the commit point of `next`, so a crash leaves either the old or the new generation, never
//! half of one; the next generation's random stream is `substream(seed, generation)`, so a
//! repeated step gives the same population.

mod ratings;
mod render;
mod settings;

pub use ratings::{fitness, parse_csv, parse_csv_records, CsvRecord, ImportedRating, Rating};
pub use render::SHEET_COLUMNS;
pub use settings::{OperatorSettings, SessionRender, SessionSettings, SESSION_VERSION};

use crate::genome::Chromosome;
use crate::iga::diversity::DiversityTracker;
use crate::iga::evolution::{next_generation_carrying_best, population_state};
use crate::iga::similarity::{population_similarity, SimilarityWeights};
use crate::population::{self, validate_id, Individual, PopulationError};
use std::collections::HashSet;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Problems with a session or a request to it; each names the file, user or id involved.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Settings { path: String, message: String },
    /// Settings given to [`Session::create`] that a session cannot have (a caller's input,
    /// not a file): what is wrong and what was expected.
    #[error("session settings: {0}")]
    BadSettings(String),
    #[error("{0}: already exists and is not empty; choose a new session directory")]
    Exists(String),
    /// [`Session::create`] into a session's directory (perhaps one whose creation was
    /// interrupted before its first generation was rendered).
    #[error(
        "{0}: already holds a session; `facevo session next {0}` finishes rendering a generation \
         an interrupted command left unrendered, `facevo session status {0}` shows where it \
         stands; choose a new directory for a new session"
    )]
    IsSession(String),
    #[error("{0}: not a facevo session (no session.json)")]
    NotASession(String),
    #[error("user name: {0}")]
    BadUser(String),
    #[error("{0}")]
    BadIds(String),
    #[error(transparent)]
    Population(#[from] PopulationError),
    #[error("rendering: {0}")]
    Render(String),
    /// Rating files that cannot be used (corrupt, or not a rating of this generation): how
    /// many, and every problem as "FILE: problem".
    #[error("{}", bad_ratings(*.files, .problems))]
    BadRatings { files: usize, problems: Vec<String> },
    #[error("generation {0} has no ratings yet: rate it first, or evolve it with equal fitness")]
    Unrated(usize),
}

/// The id of individual `i` (0-based) of generation `g` of `n` (`g003-07`): the generation,
/// then the place in the population file, zero-padded to at least two digits.
fn individual_id(g: usize, i: usize, n: usize) -> String {
    let width = n.to_string().len().max(2);
    format!("g{g:03}-{:0width$}", i + 1)
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SessionError + '_ {
    move |source| SessionError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// An open session directory.
#[derive(Clone, Debug)]
pub struct Session {
    dir: PathBuf,
    settings: SessionSettings,
}

/// Where a generation's individuals came from (`lineage.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Lineage {
    pub id: String,
    /// `random` (generation 1), `child` (crossover + mutation) or `carried` (elitism).
    pub origin: String,
    /// For carried individuals, the id they had in the previous generation.
    pub from: Option<String>,
    /// SHA-256 of the genes as written ([`genes_digest`]), so that a hand edit of the
    /// population file is found. Absent in sessions made before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub genes_sha256: Option<String>,
}

/// SHA-256 (hex) of a chromosome's genes (their `f64` bits, little-endian, in gene order):
/// the text format writes each gene so that it reads back bit for bit.
pub fn genes_digest(c: &Chromosome) -> String {
    let bytes: Vec<u8> = c.genes().iter().flat_map(|g| g.to_le_bytes()).collect();
    crate::batch::bytes_hash([bytes.as_slice()])
}

/// What `session status` reports about one generation.
#[derive(Clone, Debug, PartialEq)]
pub struct GenerationStatus {
    pub generation: usize,
    pub sim_i: f64,
    /// The mean and the maximum of F = c + 2v over the population (eq 10, every usable
    /// rating); `None` while nobody has rated the generation.
    pub f_mean: Option<f64>,
    pub f_max: Option<f64>,
    /// Every usable rating, by user.
    pub ratings: Vec<Rating>,
    /// Rating files of this generation that cannot be used: "FILE: problem" each.
    pub bad_ratings: Vec<String>,
}

fn bad_ratings(files: usize, problems: &[String]) -> String {
    format!(
        "{files} unusable rating file{} (fix or remove {}):\n  {}",
        if files == 1 { "" } else { "s" },
        if files == 1 { "it" } else { "them" },
        problems.join("\n  ")
    )
}

impl Session {
    /// Creates the session: `session.json` and a random generation 1 (SPEC §7) drawn from
    /// `substream(seed, 0)`. Settings a session cannot have are refused
    /// ([`SessionError::BadSettings`]) before anything is written: this is where they are
    /// checked, callers need not check first.
    pub fn create(dir: &Path, settings: SessionSettings) -> Result<Self, SessionError> {
        settings.validate().map_err(SessionError::BadSettings)?;
        if crate::fsutil::is_nonempty_dir(dir).map_err(io_err(dir))? {
            if dir.join("session.json").exists() {
                return Err(SessionError::IsSession(dir.display().to_string()));
            }
            return Err(SessionError::Exists(dir.display().to_string()));
        }
        std::fs::create_dir_all(dir.join("users")).map_err(io_err(dir))?;
        let path = dir.join("session.json");
        let json = serde_json::to_string_pretty(&settings).expect("settings serialise") + "\n";
        crate::fsutil::write_atomic(&path, json.as_bytes()).map_err(io_err(&path))?;
        let session = Session {
            dir: dir.to_path_buf(),
            settings,
        };
        let mut rng = crate::rng::substream(session.settings.seed, 0);
        let chromosomes: Vec<Chromosome> = (0..session.settings.population_size)
            .map(|_| Chromosome::random(&mut rng))
            .collect();
        let lineage = vec![None; chromosomes.len()];
        session.write_generation(1, &chromosomes, &lineage)?;
        Ok(session)
    }

    /// Opens an existing session, validating its settings.
    pub fn open(dir: &Path) -> Result<Self, SessionError> {
        let path = dir.join("session.json");
        let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => SessionError::NotASession(dir.display().to_string()),
            _ => SessionError::Io {
                path: path.display().to_string(),
                source: e,
            },
        })?;
        let bad = |message: String| SessionError::Settings {
            path: path.display().to_string(),
            message,
        };
        let settings: SessionSettings =
            serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        settings.validate().map_err(bad)?;
        Ok(Session {
            dir: dir.to_path_buf(),
            settings,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn settings(&self) -> &SessionSettings {
        &self.settings
    }

    /// `DIR/generations/gen-NNN`.
    pub fn generation_dir(&self, g: usize) -> PathBuf {
        self.dir.join("generations").join(format!("gen-{g:03}"))
    }

    /// The population file of generation `g`.
    pub fn population_path(&self, g: usize) -> PathBuf {
        self.generation_dir(g).join("population.tsv")
    }

    /// Where generation `g` is rendered (GIFs, manifest, sheet).
    pub fn render_dir(&self, g: usize) -> PathBuf {
        self.generation_dir(g).join("render")
    }

    /// The current generation: the highest with a population file (at least 1).
    pub fn generation(&self) -> usize {
        let mut g = 1;
        while self.population_path(g + 1).exists() {
            g += 1;
        }
        g
    }

    /// The individuals of generation `g`: `population_size` of them, as every generation of
    /// a session has (a file edited to another size would breed a generation of that size).
    pub fn population(&self, g: usize) -> Result<Vec<Individual>, SessionError> {
        let path = self.population_path(g);
        let pop = population::read_file(&path)?;
        let expected = self.settings.population_size;
        if pop.len() != expected {
            return Err(SessionError::Settings {
                path: path.display().to_string(),
                message: format!(
                    "{} individuals, but session.json's population_size is {expected}: expected \
                     {expected} in every generation",
                    pop.len()
                ),
            });
        }
        // Ratings, libraries and GIFs name individuals by these ids: an edited one would file a
        // rating under another generation's individual.
        for (i, ind) in pop.iter().enumerate() {
            let id = individual_id(g, i, expected);
            if ind.id != id {
                return Err(SessionError::Settings {
                    path: path.display().to_string(),
                    message: format!(
                        "individual {} has id {:?}: expected {id:?} (a session names generation \
                         {g}'s individuals {} … in order; the file was edited)",
                        i + 1,
                        ind.id,
                        individual_id(g, 0, expected)
                    ),
                });
            }
        }
        // People rate what was rendered from these genes: bred or rendered again from edited
        // ones, the ratings would be credited to an animation nobody saw.
        if self.generation_dir(g).join("lineage.json").exists() {
            for (ind, record) in pop.iter().zip(self.lineage(g)?) {
                let recorded = record
                    .genes_sha256
                    .as_deref()
                    .filter(|_| record.id == ind.id);
                if recorded.is_some_and(|d| d != genes_digest(&ind.chromosome)) {
                    return Err(SessionError::Settings {
                        path: path.display().to_string(),
                        message: format!(
                            "{}'s genes differ from those the session wrote (lineage.json \
                             records their SHA-256): the file was edited after the generation \
                             was made; restore it",
                            ind.id
                        ),
                    });
                }
            }
        }
        Ok(pop)
    }

    /// The ids of generation `g`'s individuals, in file order.
    pub fn population_ids(&self, g: usize) -> Result<Vec<String>, SessionError> {
        Ok(self.population(g)?.into_iter().map(|i| i.id).collect())
    }

    /// Every user's rating of generation `g`, sorted by user. Each file is validated (its
    /// `user` is its name, its `generation` is `g`, its ids are `g`'s, it has a choice or
    /// `"none": true`); any unusable file is an error listing every one of them.
    pub fn ratings(&self, g: usize) -> Result<Vec<Rating>, SessionError> {
        let (ratings, files, problems) = self.ratings_and_problems(g)?;
        if problems.is_empty() {
            Ok(ratings)
        } else {
            Err(SessionError::BadRatings { files, problems })
        }
    }

    /// The usable ratings of generation `g` (sorted by user) and, separately, a "FILE: problem"
    /// line per problem of the unusable files, so one corrupt file does not hide the others.
    pub fn ratings_checked(&self, g: usize) -> Result<(Vec<Rating>, Vec<String>), SessionError> {
        let (ratings, _, problems) = self.ratings_and_problems(g)?;
        Ok((ratings, problems))
    }

    /// [`Session::ratings_checked`], also counting the unusable files.
    fn ratings_and_problems(
        &self,
        g: usize,
    ) -> Result<(Vec<Rating>, usize, Vec<String>), SessionError> {
        let dir = self.generation_dir(g).join("ratings");
        let mut out = Vec::new();
        let (mut files, mut bad) = (0, Vec::new());
        let paths = crate::fsutil::files_with_extension(&dir, "json").map_err(io_err(&dir))?;
        if paths.is_empty() {
            return Ok((out, files, bad));
        }
        let pop = self.population(g)?;
        let known: HashSet<&str> = pop.iter().map(|i| i.id.as_str()).collect();
        for path in paths {
            match self.read_rating(&path, g, &known) {
                Ok(r) => out.push(r),
                Err(problems) => {
                    files += 1;
                    bad.extend((problems.into_iter()).map(|p| format!("{}: {p}", path.display())));
                }
            }
        }
        out.sort_by(|a, b| a.user.cmp(&b.user));
        Ok((out, files, bad))
    }

    /// `DIR/generations/gen-NNN/ratings/USER.json`.
    fn rating_path(&self, g: usize, user: &str) -> PathBuf {
        self.generation_dir(g)
            .join("ratings")
            .join(format!("{user}.json"))
    }

    /// Reads and validates one rating file of generation `g`.
    fn read_rating(
        &self,
        path: &Path,
        g: usize,
        known: &HashSet<&str>,
    ) -> Result<Rating, Vec<String>> {
        let text = std::fs::read_to_string(path).map_err(|e| vec![e.to_string()])?;
        let rating: Rating = serde_json::from_str(population::strip_bom(&text))
            .map_err(|e| vec![format!("not a rating file: {e}")])?;
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        rating.checked(&stem, g, known)
    }

    /// Records `user`'s choices for the current generation, replacing earlier ones, and
    /// refreshes the user's library. At least one choice is required (see
    /// [`Session::rate_none`] for "liked none"). Unknown ids, ids of another generation and
    /// bad user names are rejected before anything is written; other users' files are not
    /// read.
    pub fn rate(
        &self,
        user: &str,
        collect: &[String],
        save: &[String],
    ) -> Result<Rating, SessionError> {
        if collect.is_empty() && save.is_empty() {
            return Err(SessionError::BadIds(format!(
                "user {user:?} chose nothing: give the ids collected and/or saved, or rate the generation as liked-none if they saw it and liked none"
            )));
        }
        self.record(user, collect, save, false)
    }

    /// Records that `user` saw the current generation and liked none of it (a rating with
    /// fitness 0 for every individual that counts as rated).
    pub fn rate_none(&self, user: &str) -> Result<Rating, SessionError> {
        self.record(user, &[], &[], true)
    }

    fn record(
        &self,
        user: &str,
        collect: &[String],
        save: &[String],
        none: bool,
    ) -> Result<Rating, SessionError> {
        let _lock = self.lock(false)?;
        validate_id(user).map_err(SessionError::BadUser)?;
        let g = self.generation();
        self.check_ids(g, collect.iter().chain(save))?;
        let rating = if none {
            Rating::liked_none(user, g)
        } else {
            Rating::new(user, g, collect, save)
        };
        let pops = (1..=g)
            .map(|t| self.population(t))
            .collect::<Result<Vec<_>, _>>()?;
        self.write_rating(&rating, &pops)?;
        Ok(rating)
    }

    /// Writes `rating` (of the current generation) and then the user's library; the library
    /// is computed first, from the user's own earlier files only, so a problem writes nothing.
    /// `pops[t - 1]` is generation t. Two ratings of one user at once (two UIs) are written one
    /// after the other, so the library always follows the rating that stays.
    fn write_rating(&self, rating: &Rating, pops: &[Vec<Individual>]) -> Result<(), SessionError> {
        let lock = self
            .dir
            .join("users")
            .join(format!(".{}.lock", rating.user));
        let _mine = crate::fsutil::lock_file(&lock, true, || {}).map_err(io_err(&lock))?;
        let library = self.library_text(rating, pops)?;
        let path = self.rating_path(rating.generation, &rating.user);
        std::fs::create_dir_all(path.parent().unwrap()).map_err(io_err(&path))?;
        let json = serde_json::to_string_pretty(rating).expect("rating serialises") + "\n";
        crate::fsutil::write_atomic(&path, json.as_bytes()).map_err(io_err(&path))?;
        let lpath = self.library_path(&rating.user);
        crate::fsutil::write_atomic(&lpath, &library).map_err(io_err(&lpath))
    }

    /// Imports a `user,id,action` CSV for the current generation: every line is checked first
    /// (problems are reported with their line), then each user's choices replace theirs.
    pub fn import_ratings(&self, csv: &Path) -> Result<Vec<Rating>, SessionError> {
        let text = std::fs::read_to_string(csv).map_err(io_err(csv))?;
        let name = csv.display().to_string();
        // Every problem of every line, reported at once.
        let (records, mut problems) = ratings::csv_records_and_problems(&text, &name);
        let _lock = self.lock(false)?;
        let g = self.generation();
        let pops = (1..=g)
            .map(|t| self.population(t))
            .collect::<Result<Vec<_>, _>>()?;
        let known: HashSet<&str> = pops[g - 1].iter().map(|i| i.id.as_str()).collect();
        for r in &records {
            if let Err(e) = validate_id(&r.user) {
                problems.push((r.line, format!("{name}:line {}: user name: {e}", r.line)));
            }
            if !r.id.is_empty() && !known.contains(r.id.as_str()) {
                let why = match generation_of_id(&r.id) {
                    Some(other) if other != g => {
                        format!("belongs to generation {other}; the current generation is {g}")
                    }
                    _ => format!("is not in generation {g}"),
                };
                problems.push((
                    r.line,
                    format!("{name}:line {}: id {:?} {why}", r.line, r.id),
                ));
            }
        }
        let (users, grouped) = ratings::group_records(&records, &name);
        problems.extend(grouped);
        if !problems.is_empty() {
            return Err(SessionError::BadIds(ratings::join_problems(problems)));
        }
        // Each user's files are their own, so they are written by several threads: the time
        // goes into each write's fsync, and overlapping them is several times faster for many
        // users (the threads wait on the disk, not the CPU).
        use rayon::prelude::*;
        let write = || {
            users
                .par_iter()
                .map(|(user, c, s)| {
                    let rating = if c.is_empty() && s.is_empty() {
                        Rating::liked_none(user, g)
                    } else {
                        Rating::new(user, g, c, s)
                    };
                    self.write_rating(&rating, &pops)?;
                    Ok(rating)
                })
                .collect()
        };
        match rayon::ThreadPoolBuilder::new().num_threads(8).build() {
            Ok(pool) => pool.install(write),
            Err(_) => write(),
        }
    }

    /// Rejects ids that are not in generation `g`, saying which generation they belong to.
    fn check_ids<'a>(
        &self,
        g: usize,
        ids: impl Iterator<Item = &'a String>,
    ) -> Result<(), SessionError> {
        let known = self.population_ids(g)?;
        let problems: Vec<String> = ids
            .filter(|id| !known.contains(id))
            .map(|id| match generation_of_id(id) {
                Some(other) if other != g => {
                    format!("{id:?} belongs to generation {other}; the current generation is {g}")
                }
                _ => format!(
                    "{id:?} is not in generation {g} (its ids: {})",
                    known.join(", ")
                ),
            })
            .collect();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(SessionError::BadIds(problems.join("\n")))
        }
    }

    /// Evolves the current generation into the next (SPEC §7, real users): F = c + 2v from all
    /// ratings (eq 10), simI/div from the whole fitness history (eq 5–7), N − 2 children by the
    /// session's operator plus the two fittest carried unchanged. Returns the new generation.
    pub fn next(&self, allow_unrated: bool) -> Result<usize, SessionError> {
        let _lock = self.lock(true)?;
        let g = self.generation();
        let weights = SimilarityWeights::paper();
        let mut history = DiversityTracker::new();
        let mut last = None;
        for t in 1..=g {
            let pop = self.population(t)?;
            let ratings = self.ratings(t)?;
            if t == g && ratings.is_empty() && !allow_unrated {
                return Err(SessionError::Unrated(g));
            }
            let ids: Vec<String> = pop.iter().map(|i| i.id.clone()).collect();
            let fit = fitness(&ids, &ratings);
            let chromosomes: Vec<Chromosome> = pop.into_iter().map(|i| i.chromosome).collect();
            let state = population_state(&chromosomes, &fit, &weights, &mut history);
            last = Some((ids, chromosomes, fit, state));
        }
        let (ids, parents, fit, state) = last.expect("generation 1 exists");
        let mut rng = crate::rng::substream(self.settings.seed, g as u64);
        let next = next_generation_carrying_best(
            &parents,
            &fit,
            state,
            &self.settings.breeding(),
            &mut rng,
        );
        let carried: Vec<Option<String>> = next
            .carried_from
            .iter()
            .map(|from| from.map(|i| ids[i].clone()))
            .collect();
        self.write_generation(g + 1, &next.chromosomes, &carried)?;
        Ok(g + 1)
    }

    fn write_generation(
        &self,
        g: usize,
        chromosomes: &[Chromosome],
        carried_from: &[Option<String>],
    ) -> Result<(), SessionError> {
        let dir = self.generation_dir(g);
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let inds: Vec<Individual> = chromosomes
            .iter()
            .enumerate()
            .map(|(i, c)| Individual::new(individual_id(g, i, chromosomes.len()), c.clone()))
            .collect();
        let lineage: Vec<Lineage> = inds
            .iter()
            .zip(carried_from)
            .map(|(ind, from)| Lineage {
                id: ind.id.clone(),
                origin: match (g, from) {
                    (1, _) => "random",
                    (_, Some(_)) => "carried",
                    _ => "child",
                }
                .into(),
                from: from.clone(),
                genes_sha256: Some(genes_digest(&ind.chromosome)),
            })
            .collect();
        let lpath = dir.join("lineage.json");
        let ljson = serde_json::to_string_pretty(&lineage).expect("lineage serialises") + "\n";
        crate::fsutil::write_atomic(&lpath, ljson.as_bytes()).map_err(io_err(&lpath))?;
        // The population file last: it is the commit point of the generation.
        let mut text = Vec::new();
        let header = format!(
            "facevo session generation {g} (seed {})",
            self.settings.seed
        );
        population::write_text(&mut text, &inds, &header).expect("write to memory");
        let ppath = self.population_path(g);
        crate::fsutil::remove_temporaries_of(&ppath).map_err(io_err(&ppath))?;
        crate::fsutil::write_atomic(&ppath, &text).map_err(io_err(&ppath))
    }

    /// Generation `g`'s lineage records.
    pub fn lineage(&self, g: usize) -> Result<Vec<Lineage>, SessionError> {
        let path = self.generation_dir(g).join("lineage.json");
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        serde_json::from_str(&text).map_err(|e| SessionError::Settings {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Per generation: simI and who rated what.
    pub fn status(&self) -> Result<Vec<GenerationStatus>, SessionError> {
        let weights = SimilarityWeights::paper();
        (1..=self.generation())
            .map(|g| {
                let (ids, chromosomes): (Vec<String>, Vec<Chromosome>) = self
                    .population(g)?
                    .into_iter()
                    .map(|i| (i.id, i.chromosome))
                    .unzip();
                let (ratings, bad_ratings) = self.ratings_checked(g)?;
                let f = fitness(&ids, &ratings);
                let rated = !ratings.is_empty() && !f.is_empty();
                Ok(GenerationStatus {
                    generation: g,
                    sim_i: population_similarity(&chromosomes, &weights),
                    f_mean: rated.then(|| f.iter().sum::<f64>() / f.len() as f64),
                    f_max: rated.then(|| f.iter().cloned().fold(f64::MIN, f64::max)),
                    ratings,
                    bad_ratings,
                })
            })
            .collect()
    }

    /// `DIR/users/USER.tsv`.
    pub fn library_path(&self, user: &str) -> PathBuf {
        self.dir.join("users").join(format!("{user}.tsv"))
    }

    /// `rating.user`'s library with `rating` as their choice of its generation: every saved
    /// individual of every generation, with its session id (`gNNN-…` names the generation it
    /// came from). Earlier generations come from the user's own rating files only.
    fn library_text(
        &self,
        rating: &Rating,
        pops: &[Vec<Individual>],
    ) -> Result<Vec<u8>, SessionError> {
        let user = &rating.user;
        let mut saved = Vec::new();
        for g in 1..=rating.generation {
            let own;
            let r = if g == rating.generation {
                rating
            } else {
                let path = self.rating_path(g, user);
                if !path.exists() {
                    continue;
                }
                let known: HashSet<&str> = pops[g - 1].iter().map(|i| i.id.as_str()).collect();
                own = self.read_rating(&path, g, &known).map_err(|problems| {
                    SessionError::BadRatings {
                        files: 1,
                        problems: (problems.into_iter())
                            .map(|p| format!("{}: {p}", path.display()))
                            .collect(),
                    }
                })?;
                &own
            };
            saved.extend(
                pops[g - 1]
                    .iter()
                    .filter(|i| r.save.contains(&i.id))
                    .cloned(),
            );
        }
        let mut text = Vec::new();
        let header = format!(
            "library of {user}: every animation saved in session {}\nids gNNN-II name the generation NNN it came from",
            self.dir.display()
        );
        population::write_text(&mut text, &saved, &header).expect("write to memory");
        Ok(text)
    }

    /// Every saved individual in every user's library, as simulated users (SPEC §7 decision:
    /// real users' libraries can replace the designed archetypes). Ids become `USER.ID`.
    pub fn library_users(&self) -> Result<Vec<Individual>, SessionError> {
        let dir = self.dir.join("users");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(io_err(&dir))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "tsv"))
            .collect();
        files.sort();
        let mut out = Vec::new();
        for f in files {
            let user = f
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let lib = match population::read_file(&f) {
                Ok(lib) => lib,
                // An empty library (a user who saved nothing) has no individuals.
                Err(PopulationError::Invalid { problems, .. })
                    if problems.iter().all(|p| p.line == 0) =>
                {
                    continue
                }
                Err(e) => return Err(e.into()),
            };
            out.extend(
                lib.into_iter()
                    .map(|i| Individual::new(format!("{user}.{}", i.id), i.chromosome)),
            );
        }
        Ok(out)
    }

    /// An advisory lock on `DIR/.lock`: shared for `rate` (users rate at once), exclusive for
    /// `next` (no rating may land while a generation is being bred).
    fn lock(&self, exclusive: bool) -> Result<File, SessionError> {
        let path = self.dir.join(".lock");
        let f = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(io_err(&path))?;
        if exclusive { f.lock() } else { f.lock_shared() }.map_err(io_err(&path))?;
        Ok(f)
    }
}

/// The generation named by a session id `gNNN-…`.
fn generation_of_id(id: &str) -> Option<usize> {
    id.strip_prefix('g')?.split('-').next()?.parse().ok()
}
#[cfg(test)]
mod tests;
