//! Export of validated orcestra episodes to real robot controllers.
//!
//! Only a validated, confirmed plan leaves the simulator: [`ExportJob`] is built from the
//! pipeline's [`orcestra_pipeline::Confirmed`] preview of an episode replay where the robot
//! stands now, never from a bare trajectory. Every output starts with an explicit slow
//! move to `q0` (the exporter cannot know the real robot's joints), carries a provenance
//! header, and is byte-for-byte deterministic.

pub mod ros;
