//! The provenance header every exported file carries, in the target's comment syntax.

use crate::number::{ascii, fixed};
use crate::{ExportJob, ExportOptions};

/// The provenance lines (without comment markers), ASCII only: episode, model, orcestra,
/// ρ (written `rho`), the episode's hash, the export options and the reduced-speed warning.
pub fn provenance_lines(job: &ExportJob, options: &ExportOptions, summary: &str) -> Vec<String> {
    let p = &job.provenance;
    let [x, y, z, yaw] = p.world_from_base_at_record;
    vec![
        format!("orcestra export of episode {}", ascii(&p.episode)),
        format!(
            "episode {} (schema {}, created {})",
            ascii(&p.episode),
            p.schema_version,
            ascii(&p.created)
        ),
        format!("model {} (robot {})", p.model, ascii(&p.robot_id)),
        format!(
            "recorded at world x {} y {} z {} m, yaw {} rad",
            fixed(x, 3),
            fixed(y, 3),
            fixed(z, 3),
            fixed(yaw, 4)
        ),
        format!(
            "playback rate {} (rho: time x1/rho, speed x rho)",
            fixed(p.playback_rate, 3)
        ),
        format!("orcestra {}", p.orcestra_version),
        format!("sha256 {}", p.episode_sha256),
        format!("export {}", options.describe()),
        summary.to_owned(),
        "generated from a simulation; first run at reduced speed (UR reduced mode / KUKA T1)"
            .to_owned(),
    ]
}
