//! Export of the loaded (else the last) episode for a real controller, validated where its
//! robot stands in the operator's scene now — on a pipeline of its own, so the plan on
//! screen is untouched and nothing moves.

use std::path::{Path, PathBuf};

use orcestra_export::{ExportFormat, ExportJob, ExportOptions};
use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};

use crate::apply::StepOutcome;
use crate::error::OperatorError;
use crate::state::{Level, Operator};

impl Operator {
    /// Exports the episode in `format` to `path` (its stem names the program).
    pub(crate) fn export_episode(
        &mut self,
        format: &str,
        path: &Path,
    ) -> Result<StepOutcome, OperatorError> {
        let format = ExportFormat::from_name(format)
            .ok_or_else(|| OperatorError::UnknownExportFormat(format.to_owned()))?;
        let (episode, robot) = self.episode_and_robot()?;
        let mut pipeline = Pipeline::new(self.scene.clone(), PipelineOptions::default())?;
        let proposal = pipeline.propose_episode(&episode, Some(&robot.id))?;
        let validated = match pipeline.validate(proposal) {
            Validation::Valid(v) => v,
            Validation::Invalid(r) => {
                let reasons: Vec<String> = r.report().reasons().map(ToString::to_string).collect();
                return Err(OperatorError::ExportRejected {
                    robot: robot.id.clone(),
                    reasons: reasons.join("; "),
                });
            }
        };
        // The button is the operator's confirmation of this validated replay.
        let confirmed = pipeline.confirm(validated);
        // The provenance hashes the episode file it was loaded from; an episode not saved
        // yet, its document as it would be saved.
        let bytes = match (&self.loaded_episode, &self.loaded_episode_bytes) {
            (Some(loaded), Some(bytes)) if *loaded == episode => bytes.clone(),
            _ => orcestra_plan::io::to_json_string(&episode)
                .map_err(|e| OperatorError::ExportRejected {
                    robot: robot.id.clone(),
                    reasons: format!("the episode cannot be written as JSON: {e}"),
                })?
                .into_bytes(),
        };
        let job = ExportJob::from_confirmed(&confirmed, &episode, &bytes, &robot.world_from_base)
            .map_err(OperatorError::Export)?;
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .filter(|s| !s.is_empty())
            .unwrap_or("episode");
        let export = orcestra_export::export(&job, &ExportOptions::new(format), stem)
            .map_err(OperatorError::Export)?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let files = orcestra_export::write_export(&dir, &export).map_err(OperatorError::Export)?;
        let s = &export.summary;
        self.say(
            Level::Info,
            format!(
                "`{}` exported as {} ({} points, {:.2} s): {}",
                episode.name,
                format.name(),
                s.points,
                s.duration_s,
                s.files.join(", ")
            ),
        );
        Ok(StepOutcome::EpisodeExported { files })
    }
}
