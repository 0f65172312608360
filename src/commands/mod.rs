//! One module per subcommand.

pub mod demo;
pub mod desktop;
pub mod episode;
pub mod export;
pub mod fk;
pub mod gateway;
pub mod ik;
pub mod plan;
pub mod plot;
pub mod render;
pub mod replay;
pub mod schema;
pub mod teach;
pub mod xr;

use std::path::PathBuf;

use orcestra_robot_model::PackagePath;

/// The `--package-path` flag shared by commands that read URDFs.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct PackageArgs {
    /// Folder to search for `package://NAME/...` meshes (before ORCESTRA_PACKAGE_PATH and
    /// ROS_PACKAGE_PATH); repeatable.
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
}

impl PackageArgs {
    /// The search path: flags first, then the environment.
    pub fn search_path(&self) -> PackagePath {
        self.package_path
            .iter()
            .rev()
            .fold(PackagePath::from_env(), |p, dir| p.with_front(dir))
    }
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json(value: &impl serde::Serialize) {
    match serde_json::to_string_pretty(value) {
        Ok(text) => println!("{text}"),
        Err(e) => eprintln!("orcestra: cannot print JSON: {e}"),
    }
}
