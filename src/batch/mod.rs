//! Batch rendering of population files: plan and validate everything first (inputs and every
//! output path), render in a pipeline, write each output atomically, journal each finished
//! individual, record a manifest, resume and shard.

mod hash;
mod journal;
mod manifest;
mod merge;
mod outputs;
mod plan;
mod request;
mod run;
mod sheet;

pub use hash::{
    bytes_hash, render_hash, rig_hash, OUTPUT_REVISION, TRANSLUCENT_BACKGROUND_REVISION,
};
pub use journal::{journal_path, JOURNAL_VERSION};
pub use manifest::{
    manifest_file_name, read_manifests, settings_diff, Entry, Manifest, ManifestError,
    OutputRecord, RenderSettingsRecord, MANIFEST_OLDEST_VERSION, MANIFEST_VERSION,
};
pub use merge::{merge_shards, MergeReport};
pub use outputs::{outputs_present, write_outputs, Encoding, Existing, Formats};
pub use plan::{
    check_outputs, find_inputs, is_reserved_name, plan, Job, PlanError, Shard,
    POPULATION_EXTENSIONS,
};
pub use request::BatchRequest;
pub use run::{
    default_gpu_workers, run_batch, BatchError, Outcome, Progress, Silent, Summary, TakenOutputs,
};
pub use sheet::{contact_sheet, sheet_columns, sheet_size, LABEL_HEIGHT};
