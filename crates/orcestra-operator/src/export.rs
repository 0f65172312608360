//! Export of the loaded (else the last) episode for a real controller, validated where its
//! robot stands in the operator's scene now — on a pipeline of its own, so the plan on
//! screen is untouched and nothing moves.

use std::path::Path;

use orcestra_export::{ExportError, ExportFormat, ExportOptions};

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
        let (stem, dir) = orcestra_export::stem_and_dir(path).ok_or_else(|| {
            OperatorError::Export(ExportError::InvalidOption(format!(
                "{} names no file",
                path.display()
            )))
        })?;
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
        // The button is the operator's confirmation of this validated replay.
        let job = match orcestra_export::confirm_episode(
            self.scene.clone(),
            &episode,
            &bytes,
            Some(&robot.id),
        )
        .map_err(OperatorError::Export)?
        {
            Ok(job) => job,
            Err(report) => {
                let reasons: Vec<String> = report.reasons().map(ToString::to_string).collect();
                return Err(OperatorError::ExportRejected {
                    robot: robot.id.clone(),
                    reasons: reasons.join("; "),
                });
            }
        };
        let export = orcestra_export::export(&job, &ExportOptions::new(format), &stem)
            .map_err(OperatorError::Export)?;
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
