//! The default scene (`assets/scenes/default.json`: all four robots, three tables, 14
//! objects, a camera on the UR3's tables), embedded in the binary like the built-in URDFs,
//! so that no front end (the headset least of all) needs a file to start from.

use std::sync::OnceLock;

use crate::Scene;

/// The default scene file's text, embedded at build time.
pub const DEFAULT_SCENE_JSON: &str = include_str!("../../../assets/scenes/default.json");

/// The default scene, parsed once (strictly, like any scene file) and cloned.
///
/// The embedded file is part of the build and checked by this crate's tests, so it always
/// parses; should it ever not, the error names the embedded file's line and column.
pub fn default_scene() -> Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE
        .get_or_init(|| {
            crate::io::from_json_str(DEFAULT_SCENE_JSON, "<embedded assets/scenes/default.json>")
                .unwrap_or_else(|e| panic!("the embedded default scene does not load: {e}"))
        })
        .clone()
}

/// The pick-and-place scene file's text (`assets/scenes/pick_place.json`): the default
/// scene with a parallel gripper on the UR3, a vacuum plate on the KR 600, and two stands
/// with a 12 kg crate in the KR 600's cell.
pub const PICK_PLACE_SCENE_JSON: &str = include_str!("../../../assets/scenes/pick_place.json");

/// The pick-and-place scene, parsed once and cloned (see [`PICK_PLACE_SCENE_JSON`]).
pub fn pick_place_scene() -> Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE
        .get_or_init(|| {
            crate::io::from_json_str(
                PICK_PLACE_SCENE_JSON,
                "<embedded assets/scenes/pick_place.json>",
            )
            .unwrap_or_else(|e| panic!("the embedded pick-and-place scene does not load: {e}"))
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_default_scene_loads_and_equals_the_file() {
        let scene = default_scene();
        assert_eq!(scene.name, "default");
        assert_eq!(scene.robots.len(), 4);
        // Unit tests run in the crate's folder: the file is two levels up.
        let path = std::path::Path::new("../../assets/scenes/default.json");
        let from_file = crate::io::load_scene(path).unwrap();
        assert_eq!(scene, from_file, "the embedded scene is the file's content");
        let pick_place = pick_place_scene();
        let path = std::path::Path::new("../../assets/scenes/pick_place.json");
        assert_eq!(pick_place, crate::io::load_scene(path).unwrap());
        assert!(
            pick_place
                .robots
                .iter()
                .filter(|r| r.tool.is_some())
                .count()
                == 2
        );
    }
}
