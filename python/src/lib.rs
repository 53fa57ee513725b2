//! Python bindings of the facevo library: thin wrappers that convert arguments and results and
//! call the same library code as the CLI (chromosomes and population files, the
//! pose → render pipeline, the IGA of SPEC §6–8). Nothing here re-implements a formula.
//!
//! Errors become `facevo.FacevoError` (a `ValueError`) carrying the library's message.

use facevo::animation::AnimationRenderer;
use facevo::genome::{Chromosome as RsChromosome, GENE_COUNT};
use facevo::iga::diversity::DiversityTracker as RsTracker;
use facevo::iga::evolution::{
    evolve_with_simulated_users, next_generation_carrying_best, population_state, BreedingConfig,
    EvolutionConfig,
};
use facevo::iga::mutation::MutationOperator;
use facevo::iga::similarity::{self as sim, SimilarityWeights};
use facevo::iga::users::{self, SimulatedUsers as RsUsers};
use facevo::population::{self, Individual as RsIndividual};
use facevo::pose::Poser as RsPoser;
use facevo::render::{AdapterChoice, RenderSettings};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

pyo3::create_exception!(
    facevo,
    FacevoError,
    PyValueError,
    "A facevo error: bad input (genes, files, settings) or a failed render. The message is the library's, naming the file, line, field or value."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    FacevoError::new_err(e.to_string())
}

/// A validated 134-gene chromosome (SPEC §2): `Chromosome(genes)` checks 134 numbers (every
/// gene in its range, flags 0 or 1).
#[pyclass(module = "facevo", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
struct Chromosome {
    inner: RsChromosome,
}

/// Genes as a [`Chromosome`] or any sequence of 134 numbers.
fn chromosome_of(obj: &Bound<'_, PyAny>) -> PyResult<RsChromosome> {
    if let Ok(c) = obj.cast::<Chromosome>() {
        return Ok(c.get().inner.clone());
    }
    let genes: Vec<f64> = obj
        .extract()
        .map_err(|_| err("genes: expected a facevo.Chromosome or a sequence of 134 numbers"))?;
    let genes: [f64; GENE_COUNT] = genes
        .try_into()
        .map_err(|g: Vec<f64>| err(format!("genes: {} values, expected {GENE_COUNT}", g.len())))?;
    RsChromosome::new(genes).map_err(err)
}

fn chromosomes_of(population: &Bound<'_, PyAny>) -> PyResult<Vec<RsChromosome>> {
    population
        .try_iter()?
        .map(|item| {
            let item = item?;
            match item.cast::<Individual>() {
                Ok(ind) => Ok(ind.borrow().chromosome.inner.clone()),
                Err(_) => chromosome_of(&item),
            }
        })
        .collect()
}

fn weights_of(weights: Option<Vec<f64>>) -> PyResult<SimilarityWeights> {
    match weights {
        None => Ok(SimilarityWeights::paper()),
        Some(w) => {
            let w: [f64; GENE_COUNT] = w.try_into().map_err(|w: Vec<f64>| {
                err(format!(
                    "weights: {} values, expected {GENE_COUNT}",
                    w.len()
                ))
            })?;
            SimilarityWeights::from_weights(w).map_err(err)
        }
    }
}

/// `number` if it names a gene (1-based): the library panics on others.
fn gene_number(number: usize) -> PyResult<usize> {
    if (1..=GENE_COUNT).contains(&number) {
        Ok(number)
    } else {
        Err(err(format!(
            "gene number {number}: expected 1..={GENE_COUNT}"
        )))
    }
}

/// Rows of three as a float32 (rows, 3) array.
fn xyz_array<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f32; 3]>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = rows.len();
    let flat: Vec<f32> = rows.flatten().collect();
    Ok(PyArray1::from_vec(py, flat).reshape([n, 3])?.into_any())
}

#[pymethods]
impl Chromosome {
    /// Validates 134 genes (every gene in its range, flags 0 or 1).
    #[new]
    #[pyo3(text_signature = "(genes)")]
    fn new(genes: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Chromosome {
            inner: chromosome_of(genes)?,
        })
    }

    /// The all-zero chromosome: neutral face, a one-frame animation.
    #[staticmethod]
    fn neutral() -> Self {
        Chromosome {
            inner: RsChromosome::neutral(),
        }
    }

    /// A uniformly random chromosome from the seeded generator (the CLI's `random --seed`).
    #[staticmethod]
    fn random(seed: u64) -> Self {
        Chromosome {
            inner: RsChromosome::random(&mut facevo::rng::seeded(seed)),
        }
    }

    /// Parses genes as `render --genes` takes them: 134 comma- or space-separated numbers.
    #[staticmethod]
    fn parse(text: &str) -> PyResult<Self> {
        Ok(Chromosome {
            inner: population::parse_genes(text, "genes").map_err(err)?,
        })
    }

    /// The genes as a float64 array of shape (134,) (a copy).
    #[getter]
    fn genes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.genes())
    }

    /// Gene `number`, 1-based as in SPEC §2 and error messages.
    fn gene(&self, number: usize) -> PyResult<f64> {
        Ok(self.inner.get(gene_number(number)?))
    }

    /// A copy with gene `number` (1-based) set to `value`, validated.
    fn with_gene(&self, number: usize, value: f64) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        inner.set(gene_number(number)?, value).map_err(err)?;
        Ok(Chromosome { inner })
    }

    /// Equal chromosomes hash alike (−0 as 0, as `==` has them), so they can be set members
    /// and dict keys.
    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for g in self.inner.genes() {
            (g + 0.0).to_bits().hash(&mut h);
        }
        h.finish()
    }

    fn __len__(&self) -> usize {
        GENE_COUNT
    }

    fn __getitem__(&self, index: isize) -> PyResult<f64> {
        let i = if index < 0 {
            index + GENE_COUNT as isize
        } else {
            index
        };
        usize::try_from(i)
            .ok()
            .and_then(|i| self.inner.genes().get(i).copied())
            .ok_or_else(|| pyo3::exceptions::PyIndexError::new_err("gene index out of range"))
    }

    /// The genes comma-separated, as `render --genes` reads them back exactly.
    fn __str__(&self) -> String {
        self.inner
            .genes()
            .iter()
            .map(|g| g.to_string())
            .collect::<Vec<_>>()
            .join(",")
    }

    fn __repr__(&self) -> String {
        format!("facevo.Chromosome.parse('{}')", self.__str__())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let parse = slf.get_type().getattr("parse")?;
        Ok((parse, (slf.get().__str__(),)))
    }
}

/// One member of a population file: an id, its chromosome, and any extra JSON Lines fields.
///
/// `id` must be a valid id (letters, digits, `-`, `_`, `.`; see the README); `extra` holds
/// JSON-serialisable fields written back to JSON Lines (not `id` or `genes`).
#[pyclass(module = "facevo", from_py_object)]
#[derive(Clone)]
struct Individual {
    /// Unique within its file, safe as a file name.
    #[pyo3(get)]
    id: String,
    #[pyo3(get, set)]
    chromosome: Chromosome,
    /// 1-based line in the file it was read from (0 when made in memory).
    #[pyo3(get)]
    line: usize,
    extra: serde_json::Map<String, serde_json::Value>,
}

impl Individual {
    fn of(ind: RsIndividual) -> Self {
        Individual {
            id: ind.id,
            chromosome: Chromosome {
                inner: ind.chromosome,
            },
            line: ind.line,
            extra: ind.extra,
        }
    }

    fn to_rs(&self) -> RsIndividual {
        let mut ind = RsIndividual::new(self.id.clone(), self.chromosome.inner.clone());
        ind.line = self.line;
        ind.extra = self.extra.clone();
        ind
    }
}

#[pymethods]
impl Individual {
    /// `id` must be a valid id (letters, digits, `-`, `_`, `.`; see the README); `extra` holds
    /// JSON-serialisable fields written back to JSON Lines.
    #[new]
    #[pyo3(signature = (id, chromosome, extra=None), text_signature = "(id, chromosome, extra=None)")]
    fn new(
        id: String,
        chromosome: &Bound<'_, PyAny>,
        extra: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        population::validate_id(&id).map_err(|e| err(format!("id: {e}")))?;
        let extra: serde_json::Map<String, serde_json::Value> = match extra {
            None => Default::default(),
            Some(d) => {
                // Strict JSON: NaN and infinities are refused here, where the key is known.
                let dumps = d.py().import("json")?.getattr("dumps")?;
                let kwargs = PyDict::new(d.py());
                kwargs.set_item("allow_nan", false)?;
                let json: String = dumps
                    .call((d,), Some(&kwargs))
                    .map_err(|e| err(format!("extra: {e} (expected JSON values)")))?
                    .extract()?;
                serde_json::from_str(&json).map_err(|e| err(format!("extra: {e}")))?
            }
        };
        // A JSON Lines record's own fields: an extra of the same name would be dropped.
        if let Some(key) = ["id", "genes"].into_iter().find(|k| extra.contains_key(*k)) {
            return Err(err(format!(
                "extra: key {key:?} is the record's own field; expected other names"
            )));
        }
        Ok(Individual {
            id,
            chromosome: Chromosome {
                inner: chromosome_of(chromosome)?,
            },
            line: 0,
            extra,
        })
    }

    /// Extra fields of a JSON Lines record (a new dict each time).
    #[getter]
    fn extra<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::Value::Object(self.extra.clone()).to_string();
        py.import("json")?.call_method1("loads", (text,))
    }

    fn __repr__(&self) -> String {
        format!("facevo.Individual(id={:?}, line={})", self.id, self.line)
    }
}

/// Reads a population file (text or JSON Lines), reporting every problem at once.
#[pyfunction]
fn read_population(path: PathBuf) -> PyResult<Vec<Individual>> {
    Ok(population::read_file(&path)
        .map_err(err)?
        .into_iter()
        .map(Individual::of)
        .collect())
}

/// Parses population text; `source` names it in error messages.
#[pyfunction]
#[pyo3(signature = (text, source="<string>"))]
fn parse_population(text: &str, source: &str) -> PyResult<Vec<Individual>> {
    Ok(population::parse(text, source)
        .map_err(err)?
        .into_iter()
        .map(Individual::of)
        .collect())
}

fn individuals_of(items: &Bound<'_, PyAny>) -> PyResult<Vec<RsIndividual>> {
    items
        .try_iter()?
        .map(|i| Ok(i?.cast::<Individual>()?.borrow().to_rs()))
        .collect()
}

fn population_bytes(individuals: &[RsIndividual], format: &str, header: &str) -> PyResult<Vec<u8>> {
    // Only files that `read_population` (and the CLI) read back: one or more individuals,
    // each id once.
    if individuals.is_empty() {
        return Err(err(
            "individuals: none, expected at least one (a population file has one or more)",
        ));
    }
    let mut seen = std::collections::HashMap::new();
    for (i, ind) in individuals.iter().enumerate() {
        if let Some(first) = seen.insert(ind.id.as_str(), i) {
            return Err(err(format!(
                "individuals[{i}]: id {:?} is also individuals[{first}]'s: expected each id once",
                ind.id
            )));
        }
    }
    let mut out = Vec::new();
    match format {
        "text" => population::write_text(&mut out, individuals, header),
        "jsonl" => population::write_jsonl(&mut out, individuals),
        other => {
            return Err(err(format!(
                "format {other:?}: expected \"text\" or \"jsonl\""
            )))
        }
    }
    .map_err(err)?;
    Ok(out)
}

/// The population file's text in `format` "text" (tab-separated, `# header` lines) or
/// "jsonl", as the CLI writes it.
#[pyfunction]
#[pyo3(signature = (individuals, format="text", header=""))]
fn format_population(
    individuals: &Bound<'_, PyAny>,
    format: &str,
    header: &str,
) -> PyResult<String> {
    let bytes = population_bytes(&individuals_of(individuals)?, format, header)?;
    String::from_utf8(bytes).map_err(err)
}

/// Writes a population file by the CLI's `-o` rules (atomic replacement of a regular file;
/// a directory or dangling link is an error naming the path).
#[pyfunction]
#[pyo3(signature = (path, individuals, format="text", header=""))]
fn write_population(
    path: PathBuf,
    individuals: &Bound<'_, PyAny>,
    format: &str,
    header: &str,
) -> PyResult<()> {
    let bytes = population_bytes(&individuals_of(individuals)?, format, header)?;
    facevo::fsutil::write_output(&path, &bytes).map_err(err)
}

fn load_rig(rig: Option<PathBuf>) -> PyResult<Rig> {
    Ok(Rig::load_or_default(rig.as_deref()).map_err(err)?.0)
}

/// Ctrl-C during a call that released the GIL: between frames, Python's signal handlers run
/// (`KeyboardInterrupt` stops a long render or pose instead of waiting for its end). Only on
/// the main thread, the one Python runs them on, and at most every 50 ms, so that taking the
/// GIL back costs other threads little.
struct Interrupts {
    main: bool,
    last: std::time::Instant,
}

impl Interrupts {
    fn new(py: Python<'_>) -> PyResult<Self> {
        let threading = py.import("threading")?;
        let current = threading.call_method0("current_thread")?;
        Ok(Interrupts {
            main: current.is(&threading.call_method0("main_thread")?),
            last: std::time::Instant::now(),
        })
    }

    fn check(&mut self) -> PyResult<()> {
        if !self.main || self.last.elapsed() < std::time::Duration::from_millis(50) {
            return Ok(());
        }
        self.last = std::time::Instant::now();
        Python::attach(|py| py.check_signals())
    }
}

/// The chromosome and timing of one animation request, checked as the CLI checks them
/// (SPEC §3).
fn animation(
    genes: &Bound<'_, PyAny>,
    frame_cap: u32,
    easing: &str,
) -> PyResult<(RsChromosome, AnimationSettings)> {
    let c = chromosome_of(genes)?;
    let easing: Easing = easing.parse().map_err(err)?;
    let settings = AnimationSettings::timing(frame_cap, easing);
    settings.validate(false).map_err(err)?;
    Ok((c, settings))
}

/// An offscreen renderer of whole animations (pose → render, SPEC §4–5); open once, render
/// many chromosomes. Rendering releases the GIL.
///
/// `size`: an int (square) or `(width, height)`; `background`: sRGB RGBA 0–255;
/// `adapter`: "cpu" (lavapipe, the same pixels everywhere), "gpu", "auto" or a name
/// substring; `rig`: a `*.rig.json` path, default the embedded head.
#[pyclass(module = "facevo")]
struct Renderer {
    /// Locked for each render, so that threads sharing one renderer take turns (each waits
    /// without the GIL) instead of failing to borrow it.
    inner: std::sync::Mutex<AnimationRenderer>,
    /// The thread holding `inner` ([`thread_token`]; 0: none): a signal handler that calls the
    /// renderer during one of its renders, on the same thread, gets an error, not a deadlock.
    owner: std::sync::atomic::AtomicUsize,
    settings: RenderSettings,
    adapter: String,
}

/// A number for the calling thread, unique among live threads (the address of a thread-local).
fn thread_token() -> usize {
    thread_local!(static TOKEN: u8 = const { 0 });
    TOKEN.with(|t| t as *const u8 as usize)
}

/// A locked renderer; unlocking clears [`Renderer::owner`].
struct Locked<'a> {
    guard: std::sync::MutexGuard<'a, AnimationRenderer>,
    owner: &'a std::sync::atomic::AtomicUsize,
}

impl Drop for Locked<'_> {
    fn drop(&mut self) {
        self.owner.store(0, std::sync::atomic::Ordering::Release);
    }
}

impl Renderer {
    fn lock(&self) -> PyResult<Locked<'_>> {
        use std::sync::atomic::Ordering;
        let me = thread_token();
        if self.owner.load(Ordering::Acquire) == me {
            return Err(FacevoError::new_err(
                "this Renderer is rendering on this thread already (was it called from a signal \
                 handler during a render?): use another Renderer there",
            ));
        }
        // A render that panicked leaves nothing half-done that the next one reads.
        let guard = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        self.owner.store(me, Ordering::Release);
        Ok(Locked {
            guard,
            owner: &self.owner,
        })
    }
}

#[pymethods]
impl Renderer {
    /// `size`: an int (square) or `(width, height)`; `background`: sRGB RGBA 0–255;
    /// `adapter`: "cpu" (lavapipe, the same pixels everywhere), "gpu", "auto" or a name
    /// substring; `rig`: a `*.rig.json` path, default the embedded head.
    #[new]
    #[allow(clippy::too_many_arguments)] // Python keyword arguments
    #[pyo3(signature = (size=SizeArg::Square(256), *, msaa=4, background=(232, 234, 238, 255), depth=false, shadows=true, adapter="cpu", rig=None),
           text_signature = "(size=256, *, msaa=4, background=(232, 234, 238, 255), depth=False, shadows=True, adapter='cpu', rig=None)")]
    fn new(
        py: Python<'_>,
        size: SizeArg,
        msaa: u32,
        background: (u8, u8, u8, u8),
        depth: bool,
        shadows: bool,
        adapter: &str,
        rig: Option<PathBuf>,
    ) -> PyResult<Self> {
        let (width, height) = size.dims();
        let adapter: AdapterChoice = match adapter.parse() {
            Ok(a) => a,
            Err(never) => match never {},
        };
        let settings = RenderSettings {
            width,
            height,
            msaa,
            background: [background.0, background.1, background.2, background.3],
            adapter,
            depth,
            shadows,
            ..RenderSettings::default()
        };
        let rig = load_rig(rig)?;
        let inner = py
            .detach(|| AnimationRenderer::new(&rig, settings))
            .map_err(err)?;
        let adapter = inner.adapter_description();
        let settings = inner.settings().clone();
        Ok(Renderer {
            inner: std::sync::Mutex::new(inner),
            owner: Default::default(),
            settings,
            adapter,
        })
    }

    /// Renders the animation of `genes`: uint8 RGBA (frames, height, width, 4), sRGB, straight
    /// alpha; with `depth=True` on the renderer, also float32 view depth (frames, height, width),
    /// inf on background. Ctrl-C stops it within a few frames (`KeyboardInterrupt`).
    #[pyo3(signature = (genes, frame_cap=10, easing="smoothstep"))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        genes: &Bound<'py, PyAny>,
        frame_cap: u32,
        easing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (c, timing) = animation(genes, frame_cap, easing)?;
        let mut interrupts = Interrupts::new(py)?;
        let frames = py.detach(|| -> PyResult<Vec<_>> {
            let mut renderer = self.lock()?;
            let mut frames = Vec::new();
            for frame in renderer.guard.frames(&c, &timing).map_err(err)? {
                frames.push(frame.map_err(err)?);
                interrupts.check()?;
            }
            Ok(frames)
        })?;
        let (w, h) = (self.settings.width as usize, self.settings.height as usize);
        let n = frames.len();
        let want_depth = self.settings.depth;
        let mut rgba = Vec::with_capacity(n * w * h * 4);
        let mut depth = Vec::with_capacity(if want_depth { n * w * h } else { 0 });
        for f in frames {
            rgba.extend_from_slice(&f.rgba);
            if let Some(d) = f.depth {
                depth.extend_from_slice(&d);
            }
        }
        let rgba = PyArray1::from_vec(py, rgba).reshape([n, h, w, 4])?;
        if want_depth {
            let depth = PyArray1::from_vec(py, depth).reshape([n, h, w])?;
            Ok((rgba, depth).into_pyobject(py)?.into_any())
        } else {
            Ok(rgba.into_any())
        }
    }

    /// Frames in the animation of `genes` (SPEC §3: 1 + T₁ + T₂).
    #[pyo3(signature = (genes, frame_cap=10))]
    fn frame_count(
        &self,
        py: Python<'_>,
        genes: &Bound<'_, PyAny>,
        frame_cap: u32,
    ) -> PyResult<u32> {
        let (c, timing) = animation(genes, frame_cap, "smoothstep")?;
        py.detach(|| Ok(self.lock()?.guard.frame_count(&c, &timing)))
    }

    /// (width, height) of the frames.
    #[getter]
    fn size(&self) -> (u32, u32) {
        (self.settings.width, self.settings.height)
    }

    /// Whether frames come with depth.
    #[getter]
    fn depth(&self) -> bool {
        self.settings.depth
    }

    /// Adapter and driver that render, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) / Mesa …`.
    #[getter]
    fn adapter(&self) -> String {
        self.adapter.clone()
    }
}

/// An image size: one int (square) or (width, height).
#[derive(FromPyObject)]
enum SizeArg {
    Square(u32),
    Rect(u32, u32),
}

impl SizeArg {
    fn dims(&self) -> (u32, u32) {
        match *self {
            SizeArg::Square(s) => (s, s),
            SizeArg::Rect(w, h) => (w, h),
        }
    }
}

impl<'py> IntoPyObject<'py> for SizeArg {
    type Target = PyAny;
    type Output = Bound<'py, PyAny>;
    type Error = PyErr;
    fn into_pyobject(self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            SizeArg::Square(s) => Ok(s.into_pyobject(py)?.into_any()),
            SizeArg::Rect(w, h) => Ok((w, h).into_pyobject(py)?.into_any()),
        }
    }
}

/// The rig's deformation (two-level DFFD, eye and head rotation, SPEC §4), prepared once:
/// poses animations into vertex arrays for trimesh, pyrender and friends.
#[pyclass(module = "facevo")]
struct Poser {
    inner: RsPoser,
}

#[pymethods]
impl Poser {
    /// `rig`: a `*.rig.json` path, default the embedded head.
    #[new]
    #[pyo3(signature = (rig=None))]
    fn new(py: Python<'_>, rig: Option<PathBuf>) -> PyResult<Self> {
        let rig = load_rig(rig)?;
        let inner = py.detach(|| RsPoser::new(&rig)).map_err(err)?;
        Ok(Poser { inner })
    }

    /// Vertex positions of every frame of `genes`'s animation, float32 (frames, V, 3), in the
    /// rig's model units. Posing releases the GIL; Ctrl-C stops it within a few frames.
    #[pyo3(signature = (genes, frame_cap=10, easing="smoothstep"))]
    fn pose<'py>(
        &self,
        py: Python<'py>,
        genes: &Bound<'py, PyAny>,
        frame_cap: u32,
        easing: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (c, timing) = animation(genes, frame_cap, easing)?;
        let poser = &self.inner;
        let mut interrupts = Interrupts::new(py)?;
        let (n, flat) = py.detach(|| {
            let anim = poser.animate(&c.decode(), &timing);
            let mut mesh = poser.rest_mesh().clone();
            let n = anim.frame_count();
            let mut flat = Vec::with_capacity(n as usize * mesh.positions.len() * 3);
            for f in 0..n {
                anim.pose_into(f, &mut mesh);
                flat.extend(mesh.positions.iter().flat_map(|p| p.to_array()));
                interrupts.check()?;
            }
            PyResult::Ok((n as usize, flat))
        })?;
        let v = poser.rest_mesh().positions.len();
        Ok(PyArray1::from_vec(py, flat).reshape([n, v, 3])?.into_any())
    }

    /// Triangles as vertex indices, uint32 (T, 3), counter-clockwise.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let idx = &self.inner.rest_mesh().indices;
        Ok(PyArray1::from_slice(py, idx)
            .reshape([idx.len() / 3, 3])?
            .into_any())
    }

    /// Rest-pose vertex positions, float32 (V, 3).
    #[getter]
    fn rest_vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        xyz_array(
            py,
            self.inner
                .rest_mesh()
                .positions
                .iter()
                .map(|p| p.to_array()),
        )
    }

    /// Per-vertex linear RGB colours in 0–1, float32 (V, 3).
    #[getter]
    fn colors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        xyz_array(py, self.inner.rest_mesh().colors.iter().copied())
    }

    /// Frames in the animation of `genes` (SPEC §3: 1 + T₁ + T₂).
    #[pyo3(signature = (genes, frame_cap=10))]
    fn frame_count(&self, genes: &Bound<'_, PyAny>, frame_cap: u32) -> PyResult<u32> {
        let (c, timing) = animation(genes, frame_cap, "smoothstep")?;
        Ok(self.inner.animate(&c.decode(), &timing).frame_count())
    }
}

/// sim(a, b) of eq 4 (after the sigmoid stretch), with the paper's weights or 134 given ones.
#[pyfunction]
#[pyo3(signature = (a, b, weights=None))]
fn similarity(
    a: &Bound<'_, PyAny>,
    b: &Bound<'_, PyAny>,
    weights: Option<Vec<f64>>,
) -> PyResult<f64> {
    Ok(sim::similarity(
        &chromosome_of(a)?,
        &chromosome_of(b)?,
        &weights_of(weights)?,
    ))
}

/// simI of a population (eq 5): its mean pairwise similarity.
#[pyfunction]
#[pyo3(signature = (population, weights=None))]
fn sim_i(population: &Bound<'_, PyAny>, weights: Option<Vec<f64>>) -> PyResult<f64> {
    let pop = chromosomes_of(population)?;
    if pop.len() < 2 {
        return Err(err(format!(
            "population of {}: simI needs at least 2 individuals",
            pop.len()
        )));
    }
    Ok(sim::population_similarity(&pop, &weights_of(weights)?))
}

/// The collect and save thresholds (thc, thv) of eq 12 for a generation's simI.
#[pyfunction]
fn thresholds(sim_i: f64) -> PyResult<(f64, f64)> {
    check_sim_i(sim_i)?;
    let t = users::thresholds(sim_i);
    Ok((t.collect, t.save))
}

/// simI (eq 5) is a mean of similarities: a number in [0, 1].
fn check_sim_i(sim_i: f64) -> PyResult<()> {
    if (0.0..=1.0).contains(&sim_i) {
        Ok(())
    } else {
        Err(err(format!(
            "sim_i = {sim_i}: expected a number in [0, 1] (eq 5)"
        )))
    }
}

/// Fitness values (eq 10 counts votes): one or more, each finite and ≥ 0.
fn check_fitness(fitness: &[f64]) -> PyResult<()> {
    if fitness.is_empty() {
        return Err(err("fitness: empty, expected one value per individual"));
    }
    match fitness
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_finite() || **v < 0.0)
    {
        Some((i, v)) => Err(err(format!(
            "fitness[{i}] = {v}: expected a finite number ≥ 0 (eq 10 counts votes)"
        ))),
        None => Ok(()),
    }
}

/// The history of fitness variance across generations that div(t) (eq 5–7) needs; pass the
/// same tracker to `evolve` each generation, in order.
#[pyclass(module = "facevo")]
#[derive(Default)]
struct DiversityTracker {
    inner: RsTracker,
}

#[pymethods]
impl DiversityTracker {
    #[new]
    fn new() -> Self {
        Self::default()
    }

    /// Records one rated generation; returns its div(t).
    fn observe(&mut self, fitness: Vec<f64>, sim_i: f64) -> PyResult<f64> {
        check_fitness(&fitness)?;
        check_sim_i(sim_i)?;
        Ok(self.inner.observe(&fitness, sim_i).div)
    }
}

/// Simulated users (SPEC §7): each user's preferred chromosome; a user collects an individual
/// whose similarity passes thc and saves one past thv (eq 11–12).
#[pyclass(module = "facevo")]
struct SimulatedUsers {
    inner: RsUsers,
}

#[pymethods]
impl SimulatedUsers {
    /// Users from individuals (e.g. `read_population("users.tsv")`).
    #[new]
    fn new(individuals: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(SimulatedUsers {
            inner: RsUsers::from_individuals(&individuals_of(individuals)?).map_err(err)?,
        })
    }

    /// Users read from a population file, as `evolve --users FILE` reads them.
    #[staticmethod]
    fn read(path: PathBuf) -> PyResult<Self> {
        let inds = population::read_file(&path).map_err(err)?;
        Ok(SimulatedUsers {
            inner: RsUsers::from_individuals(&inds).map_err(err)?,
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The users' ids, in order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.inner.ids().to_vec()
    }

    /// sim(U_j, I) of eq 4 for every user j, float64 (M,).
    #[pyo3(signature = (genes, weights=None))]
    fn similarities<'py>(
        &self,
        py: Python<'py>,
        genes: &Bound<'py, PyAny>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self
            .inner
            .similarities(&chromosome_of(genes)?, &weights_of(weights)?);
        Ok(PyArray1::from_vec(py, s))
    }

    /// Rates a generation as the simulated evolution does: thresholds from the population's
    /// own simI (eq 12), votes c and v per individual (eq 11), fitness c + 2v (eq 10). Returns
    /// a dict with `sim_i`, `thresholds` (thc, thv), `collects`, `saves` and `fitness`.
    #[pyo3(signature = (population, weights=None))]
    fn rate<'py>(
        &self,
        py: Python<'py>,
        population: &Bound<'py, PyAny>,
        weights: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let pop = chromosomes_of(population)?;
        let w = weights_of(weights)?;
        let s = if pop.len() < 2 {
            return Err(err(format!(
                "population of {}: rating needs at least 2 individuals (simI)",
                pop.len()
            )));
        } else {
            sim::population_similarity(&pop, &w)
        };
        let th = users::thresholds(s);
        let votes: Vec<users::Votes> = pop
            .iter()
            .map(|c| users::count_votes(&self.inner.similarities(c, &w), th))
            .collect();
        let d = PyDict::new(py);
        d.set_item("sim_i", s)?;
        d.set_item("thresholds", (th.collect, th.save))?;
        d.set_item(
            "collects",
            votes.iter().map(|v| v.collects).collect::<Vec<_>>(),
        )?;
        d.set_item("saves", votes.iter().map(|v| v.saves).collect::<Vec<_>>())?;
        d.set_item(
            "fitness",
            votes.iter().map(|&v| users::fitness(v)).collect::<Vec<_>>(),
        )?;
        Ok(d)
    }
}

fn operator_of(operator: &str, s: f64, k: f64, f: &str) -> PyResult<MutationOperator> {
    MutationOperator::from_name(operator, s, k, f).map_err(err)
}

/// Breeds the next generation from rated parents as `session next` does (SPEC §7): simI and
/// div(t) (recorded in `history`), then N − 2 children by roulette → flat crossover →
/// mutation, followed by the parents' two fittest unchanged. Returns (chromosomes,
/// carried_from), carried_from[i] being the parent index of a carried member or None for a
/// child. Randomness: stream `stream` of `seed` (a session's generation g uses stream g).
#[pyfunction]
#[pyo3(signature = (population, fitness, *, seed, stream=0, operator="exclusion", s=2.0, k=0.4, f="cos", crossover_rate=1.0, mutation_rate=0.2, history=None, weights=None))]
#[allow(clippy::too_many_arguments)] // Python keyword arguments
fn evolve(
    py: Python<'_>,
    population: &Bound<'_, PyAny>,
    fitness: Vec<f64>,
    seed: u64,
    stream: u64,
    operator: &str,
    s: f64,
    k: f64,
    f: &str,
    crossover_rate: f64,
    mutation_rate: f64,
    history: Option<&Bound<'_, DiversityTracker>>,
    weights: Option<Vec<f64>>,
) -> PyResult<(Vec<Chromosome>, Vec<Option<usize>>)> {
    let parents = chromosomes_of(population)?;
    if fitness.len() != parents.len() {
        return Err(err(format!(
            "fitness: {} values for a population of {}",
            fitness.len(),
            parents.len()
        )));
    }
    check_fitness(&fitness)?;
    let breeding = BreedingConfig {
        crossover_rate,
        mutation_rate,
        operator: operator_of(operator, s, k, f)?,
    };
    let weights = weights_of(weights)?;
    EvolutionConfig {
        population_size: parents.len(),
        generations: 1,
        breeding,
        weights: weights.clone(),
    }
    .validate()
    .map_err(err)?;
    let mut fresh = RsTracker::new();
    // Held only for this generation's state, not while breeding; a tracker in use by another
    // thread's call is an error to fix (a tracker follows one evolution), not a panic.
    let mut borrowed = match history.map(|h| h.try_borrow_mut()).transpose() {
        Ok(b) => b,
        Err(_) => {
            return Err(err(
                "history: this DiversityTracker is in use by another call at the same time; \
                 a tracker follows one evolution, generation by generation (give each thread \
                 its own)",
            ))
        }
    };
    let tracker = match borrowed.as_mut() {
        Some(h) => &mut h.inner,
        None => &mut fresh,
    };
    let state = population_state(&parents, &fitness, &weights, tracker);
    drop(borrowed);
    let mut rng = facevo::rng::substream(seed, stream);
    let next =
        py.detach(|| next_generation_carrying_best(&parents, &fitness, state, &breeding, &mut rng));
    Ok((
        next.chromosomes
            .into_iter()
            .map(|inner| Chromosome { inner })
            .collect(),
        next.carried_from,
    ))
}

/// One whole evolution with simulated users (SPEC §7, the CLI's `evolve`): generation 1
/// random from `seed`, then `generations − 1` bred ones. Returns one dict of metrics per
/// generation (the columns of `metrics.csv`); with `populations=True` also each generation's
/// chromosomes.
#[pyfunction]
#[pyo3(signature = (users, *, seed, population_size=10, generations=50, operator="exclusion", s=2.0, k=0.4, f="cos", crossover_rate=1.0, mutation_rate=0.2, weights=None, populations=false))]
#[allow(clippy::too_many_arguments)] // Python keyword arguments
fn evolve_simulated<'py>(
    py: Python<'py>,
    users: &SimulatedUsers,
    seed: u64,
    population_size: usize,
    generations: usize,
    operator: &str,
    s: f64,
    k: f64,
    f: &str,
    crossover_rate: f64,
    mutation_rate: f64,
    weights: Option<Vec<f64>>,
    populations: bool,
) -> PyResult<Bound<'py, PyList>> {
    let config = EvolutionConfig {
        population_size,
        generations,
        breeding: BreedingConfig {
            crossover_rate,
            mutation_rate,
            operator: operator_of(operator, s, k, f)?,
        },
        weights: weights_of(weights)?,
    };
    let mut pops: Vec<Vec<RsChromosome>> = Vec::new();
    let mut rng = facevo::rng::seeded(seed);
    let metrics = py
        .detach(|| {
            evolve_with_simulated_users(&config, &users.inner, &mut rng, |g| {
                if populations {
                    pops.push(g.population.to_vec());
                }
            })
        })
        .map_err(err)?;
    let out = PyList::empty(py);
    for (i, m) in metrics.iter().enumerate() {
        let d = PyDict::new(py);
        d.set_item("generation", m.generation)?;
        d.set_item("mean_f", m.mean_f)?;
        d.set_item("max_f", m.max_f)?;
        d.set_item("sim_i", m.sim_i)?;
        d.set_item("div", m.div)?;
        d.set_item("total_saves", m.total_saves)?;
        d.set_item("total_collects", m.total_collects)?;
        if let Some(p) = pops.get(i) {
            let p: Vec<Chromosome> = p
                .iter()
                .cloned()
                .map(|inner| Chromosome { inner })
                .collect();
            d.set_item("population", p)?;
        }
        out.append(d)?;
    }
    Ok(out)
}

#[pymodule]
fn _facevo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // NumPy's C API now, not at the first array: loading it later, while Ctrl-C is pending,
    // fails inside a call and panics.
    PyArray1::<u8>::zeros(m.py(), [0], false);
    m.add("FacevoError", m.py().get_type::<FacevoError>())?;
    m.add("GENE_COUNT", GENE_COUNT)?;
    m.add_class::<Chromosome>()?;
    m.add_class::<Individual>()?;
    m.add_class::<Renderer>()?;
    m.add_class::<Poser>()?;
    m.add_class::<DiversityTracker>()?;
    m.add_class::<SimulatedUsers>()?;
    m.add_function(wrap_pyfunction!(read_population, m)?)?;
    m.add_function(wrap_pyfunction!(parse_population, m)?)?;
    m.add_function(wrap_pyfunction!(format_population, m)?)?;
    m.add_function(wrap_pyfunction!(write_population, m)?)?;
    m.add_function(wrap_pyfunction!(similarity, m)?)?;
    m.add_function(wrap_pyfunction!(sim_i, m)?)?;
    m.add_function(wrap_pyfunction!(thresholds, m)?)?;
    m.add_function(wrap_pyfunction!(evolve, m)?)?;
    m.add_function(wrap_pyfunction!(evolve_simulated, m)?)?;
    Ok(())
}
