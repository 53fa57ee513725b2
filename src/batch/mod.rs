//! Batch rendering of population files (issue 6): plan and validate everything first, render
//! in a pipeline, write each output atomically, record a manifest, resume and shard.

mod hash;
mod manifest;
mod plan;
mod sheet;

pub use hash::{bytes_hash, render_hash, OUTPUT_REVISION};
pub use manifest::{
    manifest_file_name, Entry, Manifest, ManifestError, OutputRecord, RenderSettingsRecord,
    MANIFEST_VERSION,
};
pub use plan::{find_inputs, plan, Job, PlanError, Shard, POPULATION_EXTENSIONS};
pub use sheet::{contact_sheet, LABEL_HEIGHT};
