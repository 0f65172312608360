//! `orcestra export`: the three example episodes (and a G1 reach taught on the language
//! path) exported in every format that fits their robot, twice (byte-identical), then
//! checked by third-party tools in the pinned venv `cargo xtask test` makes
//! (`tests/export_checks/check_exports.py`: lark grammars, rosbags strict builds and bags,
//! robodk's pose conversions, FK from the vendor URDFs onto the taught waypoints within
//! 0.1 mm); corrupted copies must be rejected. Bad input ends in a clear error and exit 2
//! (1 for an episode that no longer validates), never a panic or a half-written file.

mod common;

use std::path::{Path, PathBuf};

use common::{code, log, orcestra, temp_dir};
use serde_json::json;

/// One export run: the episode, its format and options, and the files it writes.
struct Case {
    episode: PathBuf,
    model: &'static str,
    format: &'static str,
    style: Option<&'static str>,
    flags: Vec<&'static str>,
    out: &'static str,
    files: Vec<&'static str>,
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("episodes")
        .join(format!("{name}.json"))
}

/// A G1 left-hand reach taught through the language path, saved as an episode file.
fn g1_episode(dir: &Path) -> PathBuf {
    use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};
    let scene = orcestra_plan::default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("raise the g1's left hand to the bottle")
        .unwrap();
    let Validation::Valid(validated) = pipeline.validate(proposal) else {
        panic!("the G1 reach validates")
    };
    let robot = scene.robot("g1").unwrap();
    let q0 = orcestra_robot_model::ModelRegistry::shared()
        .get(&robot.model, None)
        .unwrap()
        .joints_of(robot);
    let episode =
        orcestra_pipeline::episode_from_plan("g1_left_hand_reach", validated.plan(), robot, q0);
    let file = dir.join("g1_left_hand_reach.json");
    orcestra_plan::io::save(&file, &episode).unwrap();
    file
}

fn cases(g1: &Path) -> Vec<Case> {
    let ur3 = example("ur3_pick_and_place");
    let kr = example("kr600_crate_inspection");
    let scout = example("scout_patrol");
    let case =
        |episode: &PathBuf, model, format, style, flags: Vec<&'static str>, out, files| Case {
            episode: episode.clone(),
            model,
            format,
            style,
            flags,
            out,
            files,
        };
    vec![
        case(
            &ur3,
            "ur3",
            "urscript",
            Some("dense"),
            vec![],
            "ur3.script",
            vec!["ur3.script", "ur3_pendant.script"],
        ),
        case(
            &ur3,
            "ur3",
            "urscript",
            Some("waypoints"),
            vec!["--style", "waypoints", "--blend-radius", "0.02"],
            "ur3_wp.script",
            vec!["ur3_wp.script", "ur3_wp_pendant.script"],
        ),
        case(
            &ur3,
            "ur3",
            "urscript",
            Some("dense"),
            vec!["--ur-series", "e-series"],
            "ur3_e.script",
            vec!["ur3_e.script", "ur3_e_pendant.script"],
        ),
        case(
            &ur3,
            "ur3",
            "ros2",
            None,
            vec![],
            "ur3.yaml",
            vec!["ur3.yaml", "ur3.approach.yaml"],
        ),
        case(&ur3, "ur3", "csv", None, vec![], "ur3.csv", vec!["ur3.csv"]),
        case(
            &kr,
            "kr600_fortec",
            "krl",
            Some("dense"),
            vec![],
            "kr600.src",
            vec!["kr600.src", "kr600.dat"],
        ),
        case(
            &kr,
            "kr600_fortec",
            "krl",
            Some("waypoints"),
            vec!["--style", "waypoints"],
            "kr600_wp.src",
            vec!["kr600_wp.src", "kr600_wp.dat"],
        ),
        case(
            &kr,
            "kr600_fortec",
            "ros2",
            None,
            vec![],
            "kr600.yaml",
            vec!["kr600.yaml", "kr600.approach.yaml", "kr600_bag"],
        ),
        case(
            &kr,
            "kr600_fortec",
            "ros2",
            None,
            vec!["--kuka-names", "experimental"],
            "kr600_x.yaml",
            vec!["kr600_x.yaml", "kr600_x.approach.yaml", "kr600_x_bag"],
        ),
        case(
            &kr,
            "kr600_fortec",
            "csv",
            None,
            vec![],
            "kr600.csv",
            vec!["kr600.csv"],
        ),
        case(
            &scout,
            "scout_v2",
            "ros2",
            None,
            vec![],
            "scout.yaml",
            vec!["scout.yaml", "scout.speed_limit.yaml", "scout.path.yaml"],
        ),
        case(
            &scout,
            "scout_v2",
            "ros2",
            None,
            vec!["--ros-distro", "rolling"],
            "scout_r.yaml",
            vec![
                "scout_r.yaml",
                "scout_r.speed_limit.yaml",
                "scout_r.path.yaml",
            ],
        ),
        case(
            &scout,
            "scout_v2",
            "csv",
            None,
            vec![],
            "scout.csv",
            vec!["scout.csv"],
        ),
        case(
            &g1.to_path_buf(),
            "g1",
            "unitree",
            None,
            vec![],
            "g1_arm_sdk",
            vec!["g1_arm_sdk"],
        ),
        case(
            &g1.to_path_buf(),
            "g1",
            "csv",
            None,
            vec![],
            "g1.csv",
            vec!["g1.csv"],
        ),
    ]
}

/// Every file under `path` (a file or a bag folder), by relative name, with its bytes.
fn contents(path: &Path) -> Vec<(String, Vec<u8>)> {
    if path.is_dir() {
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(path)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (
                    e.file_name().to_string_lossy().into_owned(),
                    std::fs::read(e.path()).unwrap(),
                )
            })
            .collect();
        files.sort();
        files
    } else {
        vec![(String::new(), std::fs::read(path).unwrap())]
    }
}

fn run_case(case: &Case, dir: &Path) -> Vec<PathBuf> {
    let out = dir.join(case.out);
    let mut args = vec![
        "export",
        case.episode.to_str().unwrap(),
        "--format",
        case.format,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(&case.flags);
    let result = orcestra(&args);
    assert_eq!(code(&result), 0, "{:?}: {}", args, log(&result));
    case.files.iter().map(|f| dir.join(f)).collect()
}

/// Corrupted copies of exported files, each with what was broken.
fn corrupt(dir: &Path, exports: &[(&Case, Vec<PathBuf>)]) -> Vec<serde_json::Value> {
    let file_of = |format: &str, ext: &str| {
        exports
            .iter()
            .find(|(c, _)| c.format == format)
            .and_then(|(_, files)| {
                files
                    .iter()
                    .find(|f| f.extension().is_some_and(|e| e == ext))
            })
            .cloned()
            .unwrap()
    };
    let mut out = Vec::new();
    let mut broken = |format: &str, source: PathBuf, name: &str, edit: &dyn Fn(&str) -> String| {
        let text = std::fs::read_to_string(&source).unwrap();
        let edited = edit(&text);
        assert_ne!(edited, text, "{name} changes the file");
        let path = dir.join(name);
        std::fs::write(&path, edited).unwrap();
        out.push(json!({"format": format, "file": path, "expect": "rejected", "what": name}));
    };
    let script = file_of("urscript", "script");
    broken("urscript", script.clone(), "unclosed_call.script", &|t| {
        t.replacen(", 0.10, 300)", ", 0.10, 300", 1)
    });
    broken("urscript", script, "no_end.script", &|t| {
        t.trim_end().trim_end_matches("end").to_owned()
    });
    let src = file_of("krl", "src");
    broken("krl", src, "c_ptpx.src", &|t| {
        t.replacen(" C_PTP", " C_PTPX", 1)
    });
    let dat = file_of("krl", "dat");
    broken("krl", dat, "missing_comma.dat", &|t| {
        t.replacen(",A2 ", " A2 ", 1)
    });
    let yaml = file_of("ros2", "yaml");
    broken("ros2", yaml.clone(), "typo_field.yaml", &|t| {
        t.replacen("positions:", "positons:", 1)
    });
    broken("ros2", yaml, "times_not_increasing.yaml", &|t| {
        let mut lines: Vec<String> = t.lines().map(String::from).collect();
        if let Some(l) = lines
            .iter_mut()
            .filter(|l| l.contains("time_from_start:"))
            .nth(5)
        {
            *l = l.split("time_from_start:").next().unwrap().to_owned()
                + "time_from_start: {sec: 0, nanosec: 0}";
        }
        lines.join("\n") + "\n"
    });
    out
}

#[test]
fn every_example_exports_in_every_fitting_format_and_passes_the_third_party_checks() {
    let dir = temp_dir("export-check");
    let again = temp_dir("export-check-again");
    let g1 = g1_episode(&dir);
    let cases = cases(&g1);
    let mut exports = Vec::new();
    let mut manifest_exports = Vec::new();
    for case in &cases {
        let files = run_case(case, &dir);
        let second = run_case(case, &again);
        for (a, b) in files.iter().zip(&second) {
            assert_eq!(
                contents(a),
                contents(b),
                "{} is not deterministic",
                a.display()
            );
        }
        let distro = ["rolling", "humble"]
            .into_iter()
            .find(|d| case.flags.contains(d))
            .unwrap_or("jazzy");
        let start_pose = case
            .flags
            .iter()
            .find_map(|f| f.strip_prefix("--start-pose="))
            .map(|p| {
                p.split(',')
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            });
        manifest_exports.push(json!({
            "episode_file": case.episode,
            "model": case.model,
            "format": case.format,
            "style": case.style,
            "options": {
                "ur_series": if case.flags.contains(&"e-series") { "e-series" } else { "cb3" },
                "ros_distro": distro,
                "start_pose": start_pose,
                "kuka_names": if case.flags.contains(&"experimental") { "experimental" } else { "kroshu" },
            },
            "files": files,
            "playback_rate": playback_rate(&case.episode),
        }));
        exports.push((case, files));
    }
    let corrupt = corrupt(&dir, &exports);
    let manifest = json!({
        "schema_version": 1,
        "vendor_robots": std::env::var("ORCESTRA_VENDOR_ROBOTS").ok(),
        "exports": manifest_exports,
        "corrupt": corrupt,
    });
    let manifest_file = dir.join("manifest.json");
    std::fs::write(
        &manifest_file,
        serde_json::to_string_pretty(&manifest).unwrap(),
    )
    .unwrap();
    let Some(python) = std::env::var_os("ORCESTRA_EXPORT_PYTHON") else {
        assert!(
            std::env::var_os("CI").is_none(),
            "ORCESTRA_EXPORT_PYTHON is not set under CI: run the suite with `cargo xtask test`, which makes the checks' venv"
        );
        eprintln!(
            "SKIPPED the third-party export checks: ORCESTRA_EXPORT_PYTHON is not set (cargo xtask test sets it)"
        );
        return;
    };
    let checker =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export_checks/check_exports.py");
    let result = std::process::Command::new(python)
        .arg(&checker)
        .arg("--self-test")
        .arg(&manifest_file)
        .output()
        .expect("run the export checks");
    let report = log(&result);
    assert!(
        result.status.success(),
        "the third-party checks failed:\n{report}"
    );
    println!("{report}");
    let _ = std::fs::remove_dir_all(&again);
}

fn playback_rate(episode: &Path) -> f64 {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(episode).unwrap()).unwrap();
    v["playback_rate"].as_f64().unwrap()
}

/// What is wrong with the input, said plainly, exit 2 and nothing written; an episode that
/// no longer validates where its robot stands: exit 1 with the reason.
#[test]
fn bad_input_is_refused_with_a_clear_error_and_nothing_half_written() {
    let dir = temp_dir("export-bad");
    let ur3 = example("ur3_pick_and_place");
    let ur3 = ur3.to_str().unwrap();
    let refused = |args: &[&str], code_wanted: i32, says: &str| {
        let out = orcestra(args);
        assert_eq!(code(&out), code_wanted, "{args:?}: {}", log(&out));
        let text = String::from_utf8_lossy(&out.stderr);
        assert!(text.contains(says), "{args:?} should say `{says}`: {text}");
        assert!(!text.contains("panicked"), "{text}");
    };
    refused(
        &["export", ur3, "--format", "gcode"],
        2,
        "unknown format `gcode`",
    );
    refused(&["export", ur3, "--format", "krl"], 2, "does not fit `ur3`");
    let kr = example("kr600_crate_inspection");
    let bad_name = dir.join("1st_program.src");
    refused(
        &[
            "export",
            kr.to_str().unwrap(),
            "--format",
            "krl",
            "--out",
            bad_name.to_str().unwrap(),
        ],
        2,
        "not a legal KRL program name",
    );
    let nowhere = dir.join("no/such/folder/ur3.script");
    refused(
        &[
            "export",
            ur3,
            "--format",
            "urscript",
            "--out",
            nowhere.to_str().unwrap(),
        ],
        2,
        "cannot write",
    );
    let g1 = g1_episode(&dir);
    refused(
        &["export", g1.to_str().unwrap(), "--format", "unitree"],
        2,
        "name it with --out",
    );
    // An episode recorded on a KR 600 that names the scene's UR3.
    let mut other: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example("kr600_crate_inspection")).unwrap())
            .unwrap();
    other["robot_id"] = json!("ur3");
    let other_file = dir.join("kr600_on_ur3.json");
    std::fs::write(&other_file, other.to_string()).unwrap();
    refused(
        &["export", other_file.to_str().unwrap(), "--format", "csv"],
        2,
        "kr600_fortec",
    );
    // The Scout moved where its route runs into the furniture: validation says why.
    let scout = example("scout_patrol");
    refused(
        &[
            "export",
            scout.to_str().unwrap(),
            "--format",
            "ros2",
            "--at=-1.5,-1.5,0.3",
        ],
        1,
        "blocked by `table_a`",
    );
    refused(
        &["export", "/no/such/episode.json", "--format", "csv"],
        2,
        "cannot read",
    );
    // Humble keeps base_link goals in base_link: a map pose is needed.
    refused(
        &[
            "export",
            scout.to_str().unwrap(),
            "--format",
            "ros2",
            "--ros-distro",
            "humble",
        ],
        2,
        "--start-pose",
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".json"))
        .collect();
    assert!(leftovers.is_empty(), "nothing half-written: {leftovers:?}");
}

/// `episode show` says what each export would contain.
#[test]
fn episode_show_lists_each_export_with_its_points_duration_and_peak_speed() {
    let out = orcestra(&[
        "episode",
        "show",
        example("ur3_pick_and_place").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", log(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    for format in ["urscript", "ros2", "csv"] {
        let line = text
            .lines()
            .find(|l| l.starts_with("export") && l.contains(format))
            .unwrap_or_else(|| panic!("no {format} line: {text}"));
        assert!(
            line.contains("points") && line.contains(" s, peak ") && line.contains(" of "),
            "{line}"
        );
    }
    assert!(!text.contains("krl"), "KRL does not fit the UR3: {text}");
}
