//! The committed example episodes (each checks and renders its replay in the default
//! scene), and the binary's behaviour as a Unix filter.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{code, orcestra, stdout_json, temp_dir};

#[test]
fn the_example_episodes_check_and_render_where_their_robots_stand() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("episodes");
    let mut episodes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("episodes/ holds the example episodes")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    episodes.sort();
    assert!(episodes.len() >= 3, "{episodes:?}");
    let out_dir = temp_dir("examples");
    for episode in &episodes {
        let e = episode.to_str().unwrap();
        let out = orcestra(&["episode", "check", e]);
        assert_eq!(
            code(&out),
            0,
            "{e}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let png = out_dir.join("e.png");
        let out = orcestra(&[
            "render",
            "--episode",
            e,
            "--size",
            "160x120",
            "--out",
            png.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(
            code(&out),
            0,
            "{e}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            stdout_json(&out)["valid"],
            true,
            "{e} replays in the default scene"
        );
    }
    std::fs::remove_dir_all(&out_dir).unwrap();
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_orcestra"))
        .arg("schema")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // `orcestra schema | head -c 1`: read a byte, then close the pipe.
    let mut stdout = child.stdout.take().unwrap();
    let mut byte = [0u8; 1];
    std::io::Read::read_exact(&mut stdout, &mut byte).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
