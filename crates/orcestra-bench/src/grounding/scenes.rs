//! Synthetic scenes of the grounding benchmark: the Table 1 examples on tables in front of a
//! camera, their true (visible) image boxes, and the 500-collider timing scene.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use orcestra_grounding::{
    ColliderTag, Hit, SceneColliders, ground_pixel, pixel_to_normalized, project,
};
use orcestra_plan::{
    Camera, Colour, ImageSize, LabelledObject, ObjectCategory, ObjectShape, PinholeIntrinsics,
    Scene, SupportSurface,
};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The examples of the seed's Table 1, by category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Example {
    Cube,
    Ball,
    WaterBottle,
    Cup,
    Hammer,
    Screwdriver,
    Box,
}

impl Example {
    const ALL: [Example; 7] = [
        Example::Cube,
        Example::Ball,
        Example::WaterBottle,
        Example::Cup,
        Example::Hammer,
        Example::Screwdriver,
        Example::Box,
    ];

    fn label(self) -> &'static str {
        match self {
            Example::Cube => "cube",
            Example::Ball => "ball",
            Example::WaterBottle => "water bottle",
            Example::Cup => "cup",
            Example::Hammer => "hammer",
            Example::Screwdriver => "screwdriver",
            Example::Box => "box",
        }
    }

    fn category(self) -> ObjectCategory {
        match self {
            Example::Cube | Example::Ball => ObjectCategory::SimpleGeometric,
            Example::WaterBottle | Example::Cup => ObjectCategory::Everyday,
            Example::Hammer | Example::Screwdriver => ObjectCategory::Unconventional,
            Example::Box => ObjectCategory::Large,
        }
    }

    /// Shape, object pose relative to a frame on the table top (z up, origin on the top
    /// face) and grasp point in the object frame.
    fn make(self, rng: &mut ChaCha8Rng) -> (ObjectShape, Isometry3<f64>, Option<[f64; 3]>) {
        let s = rng.random_range(0.8..1.25);
        let upright = |shape: ObjectShape| {
            let h = shape.half_height();
            (shape, Isometry3::translation(0.0, 0.0, h), None)
        };
        match self {
            Example::Cube => upright(ObjectShape::Box {
                half_extents: [0.025 * s; 3],
            }),
            Example::Ball => upright(ObjectShape::Sphere { radius: 0.03 * s }),
            Example::WaterBottle => upright(ObjectShape::Cylinder {
                radius: 0.033 * s,
                half_height: 0.11 * s,
            }),
            Example::Cup => upright(ObjectShape::Cylinder {
                radius: 0.04 * s,
                half_height: 0.05 * s,
            }),
            Example::Hammer => {
                // Head-and-handle as one flat box; grasp on the handle, 8 cm from the centre.
                let h = [0.14 * s, 0.02 * s, 0.015 * s];
                (
                    ObjectShape::Box { half_extents: h },
                    Isometry3::translation(0.0, 0.0, h[2]),
                    Some([-0.08 * s, 0.0, h[2]]),
                )
            }
            Example::Screwdriver => {
                // A cylinder lying on its side: object z along world y, object y up.
                let (r, hh) = (0.012 * s, 0.09 * s);
                (
                    ObjectShape::Cylinder {
                        radius: r,
                        half_height: hh,
                    },
                    Isometry3::from_parts(
                        Translation3::new(0.0, 0.0, r),
                        UnitQuaternion::from_axis_angle(
                            &Vector3::x_axis(),
                            std::f64::consts::FRAC_PI_2,
                        ),
                    ),
                    // On top of the handle, a third of the way from the centre.
                    Some([0.0, r, hh / 3.0]),
                )
            }
            Example::Box => upright(ObjectShape::Box {
                half_extents: [0.2 * s, 0.15 * s, 0.15 * s],
            }),
        }
    }
}

pub(super) fn category_name(c: ObjectCategory) -> &'static str {
    match c {
        ObjectCategory::SimpleGeometric => "simple_geometric",
        ObjectCategory::Everyday => "everyday",
        ObjectCategory::Unconventional => "unconventional",
        ObjectCategory::Large => "large",
    }
}

pub(super) fn category_examples(c: ObjectCategory) -> &'static str {
    match c {
        ObjectCategory::SimpleGeometric => "cube, ball",
        ObjectCategory::Everyday => "water bottle, cup",
        ObjectCategory::Unconventional => "hand tool (hammer, screwdriver)",
        ObjectCategory::Large => "box",
    }
}

pub(super) const CATEGORIES: [ObjectCategory; 4] = [
    ObjectCategory::SimpleGeometric,
    ObjectCategory::Everyday,
    ObjectCategory::Unconventional,
    ObjectCategory::Large,
];

/// A 1280×960 pinhole camera at `eye_world` looking at `target_world` (optical frame).
pub(super) fn look_at(eye_world: Point3<f64>, target_world: Point3<f64>) -> Camera {
    let z = (target_world - eye_world).normalize();
    let x = z.cross(&Vector3::z()).normalize();
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Camera {
        intrinsics: PinholeIntrinsics {
            fx: 900.0,
            fy: 900.0,
            cx: 640.0,
            cy: 480.0,
        },
        image_size: ImageSize {
            width: 1280,
            height: 960,
        },
        world_from_camera: Isometry3::from_parts(
            Translation3::from(eye_world.coords),
            UnitQuaternion::from_rotation_matrix(&rotation),
        ),
    }
}

pub(super) fn grey() -> Colour {
    Colour {
        name: "grey".into(),
        rgb: [0.5, 0.5, 0.5],
    }
}

/// Footprint radius of an object on the table, for non-overlap placement.
pub(super) fn footprint_radius(shape: &ObjectShape, table_from_object: &Isometry3<f64>) -> f64 {
    let h = shape.half_extents();
    let corners = [-1.0, 1.0].into_iter().flat_map(|sx| {
        [-1.0, 1.0].into_iter().flat_map(move |sy| {
            [-1.0, 1.0].map(move |sz| Point3::new(sx * h[0], sy * h[1], sz * h[2]))
        })
    });
    corners
        .map(|c| (table_from_object * c).xy().coords.norm())
        .fold(0.0, f64::max)
}

/// One synthetic scene: tables with one object of every example, and a camera.
pub(super) fn synthetic_scene(rng: &mut ChaCha8Rng, index: usize) -> Scene {
    let mut scene = Scene::empty(format!("grounding_bench_{index}"), [6.0, 6.0]);
    let tables = rng.random_range(1..=2);
    for t in 0..tables {
        scene.surfaces.push(SupportSurface {
            id: format!("table_{t}"),
            centre: [
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3) + 1.3 * t as f64,
            ],
            height: rng.random_range(0.7..0.9),
            half_extents: [rng.random_range(0.5..0.7), rng.random_range(0.35..0.5)],
            yaw: rng.random_range(-0.4..0.4),
            thickness: 0.04,
        });
    }
    let mut placed: Vec<(usize, [f64; 2], f64)> = Vec::new();
    for example in Example::ALL {
        let (shape, object_from_top, grasp_point) = example.make(rng);
        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let yawed = Isometry3::rotation(Vector3::z() * yaw) * object_from_top;
        let radius = footprint_radius(&shape, &yawed);
        // Rejection-sample a free spot on some table (the last try is taken regardless).
        let mut spot = (0, [0.0, 0.0]);
        for _ in 0..200 {
            let t = rng.random_range(0..tables);
            let s = &scene.surfaces[t];
            let lx = rng.random_range(-1.0..1.0) * (s.half_extents[0] - radius).max(0.0);
            let ly = rng.random_range(-1.0..1.0) * (s.half_extents[1] - radius).max(0.0);
            spot = (t, [lx, ly]);
            let free = placed.iter().all(|(pt, p, r)| {
                *pt != t || ((p[0] - lx).powi(2) + (p[1] - ly).powi(2)).sqrt() > r + radius + 0.01
            });
            if free {
                break;
            }
        }
        placed.push((spot.0, spot.1, radius));
        let s = &scene.surfaces[spot.0];
        let world_from_top = Isometry3::from_parts(
            Translation3::new(s.centre[0], s.centre[1], s.height),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), s.yaw),
        ) * Isometry3::translation(spot.1[0], spot.1[1], 0.0);
        scene.objects.push(LabelledObject {
            label: example.label().to_owned(),
            aliases: Vec::new(),
            colour: grey(),
            shape,
            world_from_object: world_from_top * yawed,
            grasp_point,
            category: Some(example.category()),
            mass: None,
        });
    }
    let table = &scene.surfaces[rng.random_range(0..tables)];
    let target = Point3::new(
        table.centre[0] + rng.random_range(-0.15..0.15),
        table.centre[1] + rng.random_range(-0.15..0.15),
        table.height,
    );
    let distance = rng.random_range(1.0..2.2);
    let elevation = rng.random_range(25f64..65.0).to_radians();
    let azimuth = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let eye = target
        + distance
            * Vector3::new(
                elevation.cos() * azimuth.cos(),
                elevation.cos() * azimuth.sin(),
                elevation.sin(),
            );
    scene.camera = Some(look_at(eye, target));
    scene
}

/// The projection of the object's 3-D bounding box, pixels `[u1, v1, u2, v2]`, or `None`
/// when a corner is behind the camera or outside the image.
pub(super) fn projected_box_px(camera: &Camera, object: &LabelledObject) -> Option<[f64; 4]> {
    let h = object.shape.half_extents();
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                let c = object.world_from_object * Point3::new(sx * h[0], sy * h[1], sz * h[2]);
                let p = project(camera, &c)?;
                b = [
                    b[0].min(p[0]),
                    b[1].min(p[1]),
                    b[2].max(p[0]),
                    b[3].max(p[1]),
                ];
            }
        }
    }
    let (w, hgt) = (
        f64::from(camera.image_size.width),
        f64::from(camera.image_size.height),
    );
    (b[0] >= 0.0 && b[1] >= 0.0 && b[2] <= w && b[3] <= hgt).then_some(b)
}

/// The object's TRUE image box as a perfect VLM would draw it: the box of the pixels where
/// the object is the first thing seen (a grid of ≤ 2 px steps, at most 96 × 96 rays, over
/// the projection of its 3-D bounding box), in Qwen3-VL 0–1000 coordinates. `None` when
/// it is fully hidden behind other things.
pub(super) fn visible_box(
    colliders: &SceneColliders,
    camera: &Camera,
    object: &LabelledObject,
    projected_px: [f64; 4],
) -> Option<[f64; 4]> {
    let [u1, v1, u2, v2] = projected_px;
    let n = |extent: f64| ((extent / 2.0).ceil() as usize).clamp(8, 96);
    let (nu, nv) = (n(u2 - u1), n(v2 - v1));
    let (du, dv) = ((u2 - u1) / nu as f64, (v2 - v1) / nv as f64);
    let me = Hit::Collider(ColliderTag::Object {
        label: object.label.clone(),
    });
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for i in 0..nu {
        for j in 0..nv {
            let p = [u1 + (i as f64 + 0.5) * du, v1 + (j as f64 + 0.5) * dv];
            if ground_pixel(colliders, camera, p).is_ok_and(|g| g.hit == me) {
                b = [
                    b[0].min(p[0] - 0.5 * du),
                    b[1].min(p[1] - 0.5 * dv),
                    b[2].max(p[0] + 0.5 * du),
                    b[3].max(p[1] + 0.5 * dv),
                ];
            }
        }
    }
    if b[0] > b[2] {
        return None;
    }
    let lo = pixel_to_normalized([b[0], b[1]], camera.image_size);
    let hi = pixel_to_normalized([b[2], b[3]], camera.image_size);
    Some([lo[0], lo[1], hi[0], hi[1]])
}

/// 500 random boxes, balls and cylinders over 10 m × 10 m, up to 2 m high, no robots.
pub(super) fn scene_500(rng: &mut ChaCha8Rng) -> Scene {
    let mut scene = Scene::empty("grounding_bench_500", [6.0, 6.0]);
    for i in 0..500 {
        let size = rng.random_range(0.03..0.25);
        let shape = match i % 3 {
            0 => ObjectShape::Box {
                half_extents: [
                    size,
                    rng.random_range(0.03..0.25),
                    rng.random_range(0.03..0.25),
                ],
            },
            1 => ObjectShape::Sphere { radius: size },
            _ => ObjectShape::Cylinder {
                radius: size,
                half_height: rng.random_range(0.03..0.3),
            },
        };
        let world_from_object = Isometry3::from_parts(
            Translation3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(0.0..2.0),
            ),
            UnitQuaternion::from_euler_angles(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ),
        );
        scene.objects.push(LabelledObject {
            label: format!("object {i}"),
            aliases: Vec::new(),
            colour: grey(),
            shape,
            world_from_object,
            grasp_point: None,
            category: None,
            mass: None,
        });
    }
    scene
}
