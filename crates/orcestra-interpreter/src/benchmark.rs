//! Command lists for the grounding benchmark: 20 commands per object category of the seed's
//! Table 1, each with the label of the object it must ground first, all valid on the default
//! scene (`assets/scenes/default.json`).

use orcestra_plan::ObjectCategory;

const SIMPLE: &[(&str, &str)] = &[
    ("move the gripper to the orange cube", "orange cube"),
    (
        "move the orange cube from table a to table b",
        "orange cube",
    ),
    ("put the red ball on the other table", "red ball"),
    ("move the gripper to the red ball", "red ball"),
    ("pick up the green cube", "green cube"),
    ("move the green cube to table a", "green cube"),
    ("put the orange block on table b", "orange cube"),
    ("approach the red ball", "red ball"),
    ("move the arm to the small orange cube", "orange cube"),
    ("carry the red sphere to table b", "red ball"),
    ("place the green cube on the other table", "green cube"),
    ("go to the orange cube", "orange cube"),
    ("pick up the red ball and put it on table b", "red ball"),
    ("move the ur3 to the green cube", "green cube"),
    ("relocate the orange cube to table b", "orange cube"),
    ("transfer the ball to table b", "red ball"),
    ("put the cube from table b on table a", "green cube"),
    ("move the gripper to the green block", "green cube"),
    ("bring the red ball to table b", "red ball"),
    ("reach the orange cube", "orange cube"),
];

const EVERYDAY: &[(&str, &str)] = &[
    ("move the gripper to the bottle of milk", "bottle of milk"),
    ("put the milk on table b", "bottle of milk"),
    ("move the blue cup to the other table", "blue cup"),
    ("raise the G1's left hand to the bottle", "water bottle"),
    (
        "raise the G1's right hand to the water bottle",
        "water bottle",
    ),
    ("move the gripper to the milk bottle", "bottle of milk"),
    ("pick up the cup", "blue cup"),
    ("place the mug on table b", "blue cup"),
    ("move the milk from table a to table b", "bottle of milk"),
    (
        "reach for the water bottle with the left hand",
        "water bottle",
    ),
    (
        "move the humanoid's hand to the water bottle",
        "water bottle",
    ),
    ("put the white bottle on the other table", "bottle of milk"),
    ("approach the blue cup", "blue cup"),
    ("carry the bottle of milk to table b", "bottle of milk"),
    ("move the arm to the cup", "blue cup"),
    ("lift the g1's left hand to the blue bottle", "water bottle"),
    ("transfer the blue mug to table b", "blue cup"),
    ("go to the milk", "bottle of milk"),
    (
        "move the gripper to the blue cup, then to the milk",
        "blue cup",
    ),
    (
        "extend the left hand of the g1 to the bottle",
        "water bottle",
    ),
];

const UNCONVENTIONAL: &[(&str, &str)] = &[
    ("move the gripper to the hammer", "hammer"),
    ("put the hammer on table b", "hammer"),
    (
        "move the screwdriver from table b to table a",
        "screwdriver",
    ),
    ("drive the scout to the traffic cone", "traffic cone"),
    ("pick up the red tool", "hammer"),
    ("move the gripper to the yellow tool", "screwdriver"),
    ("drive to the cone", "traffic cone"),
    ("move the hammer to the other table", "hammer"),
    ("place the screwdriver on table a", "screwdriver"),
    ("approach the hammer", "hammer"),
    ("move the scout next to the traffic cone", "traffic cone"),
    ("carry the red hand tool to table b", "hammer"),
    ("pick up the screwdriver", "screwdriver"),
    ("bring the hammer to table b", "hammer"),
    ("move the arm to the screwdriver", "screwdriver"),
    ("navigate the mobile base to the cone", "traffic cone"),
    ("relocate the yellow hand tool to table a", "screwdriver"),
    (
        "move the ur3 to the hammer, then to the screwdriver",
        "hammer",
    ),
    ("drive the rover to the orange cone", "traffic cone"),
    ("put the tool from table b on table a", "screwdriver"),
];

const LARGE: &[(&str, &str)] = &[
    ("move the gripper to the black box", "black box"),
    ("drive the scout to the box", "cardboard box"),
    ("move the yellow box to table a", "yellow box"),
    ("put the black box on the other table", "black box"),
    ("move the big arm to the large crate", "large crate"),
    ("move the kuka to the steel drum", "steel drum"),
    ("drive to the cardboard box", "cardboard box"),
    ("drive the scout to the large crate", "large crate"),
    ("move the black box from table a to table b", "black box"),
    ("pick up the yellow box", "yellow box"),
    ("drive the scout to the parcel", "cardboard box"),
    ("move the kr600 to the crate", "large crate"),
    ("navigate to the drum", "steel drum"),
    ("drive the scout to the barrel", "steel drum"),
    ("move the gripper to the small black box", "black box"),
    ("carry the yellow box to the other table", "yellow box"),
    (
        "move the industrial robot to the large crate",
        "large crate",
    ),
    ("drive the mobile base to the brown box", "cardboard box"),
    ("place the black box on table b", "black box"),
    ("move the big arm to the grey drum", "steel drum"),
];

/// The grounding benchmark's command list: `(category, command, expected label)` — 20
/// commands per Table-1 category, each understood on the default scene with its first
/// referenced object (the first grounding, or the first waypoint's object) being the expected
/// label at κ ≥ 0.5.
pub fn benchmark_commands() -> Vec<(ObjectCategory, &'static str, &'static str)> {
    [
        (ObjectCategory::SimpleGeometric, SIMPLE),
        (ObjectCategory::Everyday, EVERYDAY),
        (ObjectCategory::Unconventional, UNCONVENTIONAL),
        (ObjectCategory::Large, LARGE),
    ]
    .into_iter()
    .flat_map(|(cat, list)| list.iter().map(move |(c, l)| (cat, *c, *l)))
    .collect()
}
