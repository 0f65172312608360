//! Cameras: a look-at camera in the world frame, projections for wgpu's clip space
//! (depth 0..1), projecting world points to pixels and pixels to world rays.

use nalgebra::{Isometry3, Matrix4, Point3, Unit, Vector3, Vector4};
use orcestra_plan::Scene;

use crate::RenderError;
use crate::frames::{render_from_world, world_to_render_point, world_to_render_vector};

/// A perspective look-at camera, everything in the world frame (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewCamera {
    /// Eye position, world, m.
    pub eye_world: Point3<f64>,
    /// Point looked at, world, m.
    pub target_world: Point3<f64>,
    /// Up direction, world (normally +z).
    pub up: Vector3<f64>,
    /// Vertical field of view, rad.
    pub fov_y: f64,
    /// Near clip distance, m.
    pub near: f64,
    /// Far clip distance, m.
    pub far: f64,
}

/// The matrices one frame is drawn with (what [`crate::Renderer::render`] takes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameView {
    /// World → view (camera looks down −z, y up; includes [`render_from_world`]).
    pub view_from_world: Matrix4<f32>,
    /// View → clip space (wgpu: depth 0..1).
    pub projection: Matrix4<f32>,
}

impl FrameView {
    /// Eye position in the world (for back-to-front sorting and specular light).
    pub fn eye_world(&self) -> Point3<f32> {
        let inv = self
            .view_from_world
            .try_inverse()
            .unwrap_or_else(Matrix4::identity);
        Point3::from_homogeneous(inv * Vector4::new(0.0, 0.0, 0.0, 1.0))
            .unwrap_or_else(Point3::origin)
    }

    /// Clip space from world.
    pub fn clip_from_world(&self) -> Matrix4<f32> {
        self.projection * self.view_from_world
    }
}

impl ViewCamera {
    /// A camera at `eye` looking at `target` with z up, 50° vertical field of view, clip
    /// planes 0.05–200 m.
    pub fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Self {
        ViewCamera {
            eye_world: eye,
            target_world: target,
            up: Vector3::z(),
            fov_y: 50f64.to_radians(),
            near: 0.05,
            far: 200.0,
        }
    }

    /// The scene's pinhole camera (optical frame: z forward, y down) as a look-at camera
    /// with the same vertical field of view.
    pub fn from_scene_camera(camera: &orcestra_plan::Camera) -> Self {
        let pose = camera.world_from_camera;
        let eye = Point3::from(pose.translation.vector);
        let forward = pose.rotation * Vector3::z();
        let up = -(pose.rotation * Vector3::y());
        let h = f64::from(camera.image_size.height.max(1));
        let fov_y = 2.0 * (0.5 * h / camera.intrinsics.fy.max(1e-6)).atan();
        ViewCamera {
            eye_world: eye,
            target_world: eye + forward,
            up,
            fov_y,
            near: 0.05,
            far: 200.0,
        }
    }

    /// A camera that shows the whole scene (robots, surfaces, objects) from the front-left
    /// and above.
    pub fn overview(scene: &Scene) -> Self {
        let mut pts: Vec<Point3<f64>> = Vec::new();
        for r in &scene.robots {
            let p = r.world_from_base.translation.vector;
            pts.push(Point3::from(p));
            pts.push(Point3::new(p.x, p.y, p.z + 1.0));
        }
        for s in &scene.surfaces {
            pts.push(Point3::new(s.centre[0], s.centre[1], s.height));
        }
        for o in &scene.objects {
            pts.push(Point3::from(o.world_from_object.translation.vector));
        }
        Self::framing(&pts, 1.0)
    }

    /// A camera from the front-left and above that keeps every point (world, m) in view,
    /// at least `min_radius` m of the scene around their centre (an empty set frames the
    /// origin).
    pub fn framing(points: &[Point3<f64>], min_radius: f64) -> Self {
        Self::framing_from(points, min_radius, Vector3::new(-0.35, -0.85, 0.6))
    }

    /// As [`ViewCamera::framing`], looking from `direction` (world, towards the eye; made
    /// unit length; the default direction when it is zero or not finite).
    pub fn framing_from(points: &[Point3<f64>], min_radius: f64, direction: Vector3<f64>) -> Self {
        let pts: Vec<Point3<f64>> = points
            .iter()
            .filter(|p| p.coords.iter().all(|v| v.is_finite()))
            .copied()
            .collect();
        let centre = if pts.is_empty() {
            Point3::origin()
        } else {
            Point3::from(pts.iter().map(|p| p.coords).sum::<Vector3<f64>>() / pts.len() as f64)
        };
        let radius = pts
            .iter()
            .map(|p| (p - centre).norm())
            .fold(min_radius.max(0.05), f64::max);
        let cam = ViewCamera::look_at(centre, centre);
        let dist = radius / (0.5 * cam.fov_y).sin() * 0.95;
        let dir = direction
            .try_normalize(1e-9)
            .filter(|d| d.iter().all(|v| v.is_finite()) && d.z.abs() < 0.999)
            .unwrap_or_else(|| Vector3::new(-0.35, -0.85, 0.6).normalize());
        ViewCamera {
            eye_world: centre + dir * dist,
            ..cam
        }
    }

    /// Checks that the camera can produce a view.
    pub fn validate(&self) -> Result<(), RenderError> {
        let finite = self.eye_world.iter().all(|v| v.is_finite())
            && self.target_world.iter().all(|v| v.is_finite())
            && self.up.iter().all(|v| v.is_finite())
            && self.fov_y.is_finite()
            && self.near.is_finite()
            && self.far.is_finite();
        if !finite {
            return Err(RenderError::InvalidCamera("non-finite value".into()));
        }
        let dir = self.target_world - self.eye_world;
        if dir.norm() < 1e-9 {
            return Err(RenderError::InvalidCamera("eye and target coincide".into()));
        }
        if self.up.norm() < 1e-9 || dir.normalize().cross(&self.up.normalize()).norm() < 1e-6 {
            return Err(RenderError::InvalidCamera(
                "up is zero or parallel to the viewing direction".into(),
            ));
        }
        if !(self.fov_y > 1e-3 && self.fov_y < std::f64::consts::PI - 1e-3) {
            return Err(RenderError::InvalidCamera(format!(
                "vertical field of view {} rad is outside (0, π)",
                self.fov_y
            )));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(RenderError::InvalidCamera(format!(
                "clip planes near {} / far {} (need 0 < near < far)",
                self.near, self.far
            )));
        }
        Ok(())
    }

    /// World → view: `view_from_render · render_from_world` (camera looks down −z, y up).
    pub fn view_from_world(&self) -> Result<Isometry3<f64>, RenderError> {
        self.validate()?;
        let eye = world_to_render_point(&self.eye_world);
        let target = world_to_render_point(&self.target_world);
        let up = world_to_render_vector(&self.up);
        Ok(Isometry3::look_at_rh(&eye, &target, &up) * render_from_world())
    }

    /// The projection for an image of `width / height` = `aspect`.
    pub fn projection(&self, aspect: f64) -> Matrix4<f64> {
        perspective(self.fov_y, aspect, self.near, self.far)
    }

    /// The matrices for an image of `size` pixels.
    pub fn frame(&self, size: (u32, u32)) -> Result<FrameView, RenderError> {
        let view = self.view_from_world()?;
        let aspect = f64::from(size.0.max(1)) / f64::from(size.1.max(1));
        Ok(FrameView {
            view_from_world: view.to_homogeneous().cast::<f32>(),
            projection: self.projection(aspect).cast::<f32>(),
        })
    }

    /// Pixel position (x right, y down, pixel centres at +0.5) of a world point, and its
    /// distance along the view axis; `None` behind the camera or for an invalid camera.
    pub fn project(&self, world: &Point3<f64>, size: (u32, u32)) -> Option<([f64; 2], f64)> {
        let view = self.view_from_world().ok()?;
        let p_view = view * world;
        let depth = -p_view.z;
        if depth <= 0.0 {
            return None;
        }
        let aspect = f64::from(size.0.max(1)) / f64::from(size.1.max(1));
        let clip = self.projection(aspect) * p_view.to_homogeneous();
        let ndc = clip.xyz() / clip.w;
        let x = (ndc.x + 1.0) * 0.5 * f64::from(size.0);
        let y = (1.0 - ndc.y) * 0.5 * f64::from(size.1);
        Some(([x, y], depth))
    }

    /// This view as the scene's pinhole camera for an image of `size` pixels (optical frame:
    /// z forward, x right, y down; square pixels, principal point at the centre), so that a
    /// rendered view can be sent with the scene snapshot and its pixels grounded by rays.
    pub fn to_scene_camera(&self, size: (u32, u32)) -> Result<orcestra_plan::Camera, RenderError> {
        self.validate()?;
        let forward = (self.target_world - self.eye_world).normalize();
        let right = forward.cross(&self.up).normalize();
        let down = forward.cross(&right);
        let rotation = nalgebra::Rotation3::from_basis_unchecked(&[right, down, forward]);
        let (w, h) = (f64::from(size.0.max(1)), f64::from(size.1.max(1)));
        let f = 0.5 * h / (0.5 * self.fov_y).tan();
        Ok(orcestra_plan::Camera {
            intrinsics: orcestra_plan::PinholeIntrinsics {
                fx: f,
                fy: f,
                cx: 0.5 * w,
                cy: 0.5 * h,
            },
            image_size: orcestra_plan::ImageSize {
                width: size.0.max(1),
                height: size.1.max(1),
            },
            world_from_camera: Isometry3::from_parts(
                nalgebra::Translation3::from(self.eye_world.coords),
                nalgebra::UnitQuaternion::from_rotation_matrix(&rotation),
            ),
        })
    }

    /// The world ray through a pixel (x right, y down): origin at the eye, unit direction.
    pub fn pixel_ray(
        &self,
        pixel: [f64; 2],
        size: (u32, u32),
    ) -> Option<(Point3<f64>, Unit<Vector3<f64>>)> {
        let view = self.view_from_world().ok()?;
        let (w, h) = (f64::from(size.0.max(1)), f64::from(size.1.max(1)));
        let ndc_x = 2.0 * pixel[0] / w - 1.0;
        let ndc_y = 1.0 - 2.0 * pixel[1] / h;
        let t = (0.5 * self.fov_y).tan();
        let dir_view = Vector3::new(ndc_x * t * w / h, ndc_y * t, -1.0);
        let dir_world = view.inverse() * dir_view;
        Some((self.eye_world, Unit::new_normalize(dir_world)))
    }
}

/// Right-handed perspective projection into wgpu clip space (x, y in −1..1, depth 0..1 from
/// near to far); the camera looks down −z.
pub fn perspective(fov_y: f64, aspect: f64, near: f64, far: f64) -> Matrix4<f64> {
    let f = 1.0 / (0.5 * fov_y).tan();
    let a = aspect.max(1e-6);
    let mut m = Matrix4::zeros();
    m[(0, 0)] = f / a;
    m[(1, 1)] = f;
    m[(2, 2)] = far / (near - far);
    m[(2, 3)] = near * far / (near - far);
    m[(3, 2)] = -1.0;
    m
}

/// Asymmetric perspective from the tangents of the four half-angles, as OpenXR hands a view's
/// field of view (`angle_left` < 0 < `angle_right`, `angle_down` < 0 < `angle_up`, rad); wgpu
/// clip space, depth 0..1.
pub fn perspective_from_fov(
    angle_left: f64,
    angle_right: f64,
    angle_up: f64,
    angle_down: f64,
    near: f64,
    far: f64,
) -> Matrix4<f64> {
    let (l, r) = (angle_left.tan(), angle_right.tan());
    let (u, d) = (angle_up.tan(), angle_down.tan());
    let w = (r - l).max(1e-9);
    let h = (u - d).max(1e-9);
    let mut m = Matrix4::zeros();
    m[(0, 0)] = 2.0 / w;
    m[(0, 2)] = (r + l) / w;
    m[(1, 1)] = 2.0 / h;
    m[(1, 2)] = (u + d) / h;
    m[(2, 2)] = far / (near - far);
    m[(2, 3)] = near * far / (near - far);
    m[(3, 2)] = -1.0;
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_image_centre_and_rays_go_back() {
        let cam = ViewCamera::look_at(Point3::new(2.0, -3.0, 1.5), Point3::new(0.0, 0.0, 0.5));
        let ([x, y], depth) = cam.project(&cam.target_world, (640, 480)).unwrap();
        assert!((x - 320.0).abs() < 1e-6 && (y - 240.0).abs() < 1e-6);
        assert!((depth - (cam.target_world - cam.eye_world).norm()).abs() < 1e-9);
        let p = Point3::new(0.4, 0.2, 0.9);
        let (px, d) = cam.project(&p, (640, 480)).unwrap();
        let (o, dir) = cam.pixel_ray(px, (640, 480)).unwrap();
        let along = (p - o).dot(&dir);
        assert!(((o + dir.into_inner() * along) - p).norm() < 1e-9, "{d}");
    }

    #[test]
    fn the_scene_camera_of_a_view_projects_like_the_view() {
        let cam = ViewCamera::look_at(Point3::new(1.5, -1.2, 1.6), Point3::new(0.3, 0.1, 0.8));
        let size = (800, 600);
        let pinhole = cam.to_scene_camera(size).unwrap();
        for p in [
            Point3::new(0.3, 0.1, 0.8),
            Point3::new(0.6, -0.2, 1.0),
            Point3::new(-0.1, 0.4, 0.75),
        ] {
            let ([x, y], _) = cam.project(&p, size).unwrap();
            let c = pinhole.world_from_camera.inverse() * p;
            assert!(c.z > 0.0, "in front of the optical frame");
            let u = pinhole.intrinsics.fx * c.x / c.z + pinhole.intrinsics.cx;
            let v = pinhole.intrinsics.fy * c.y / c.z + pinhole.intrinsics.cy;
            assert!(
                (u - x).abs() < 1e-6 && (v - y).abs() < 1e-6,
                "({u}, {v}) vs ({x}, {y})"
            );
        }
        let back = ViewCamera::from_scene_camera(&pinhole);
        assert!((back.fov_y - cam.fov_y).abs() < 1e-9);
        assert!((back.eye_world - cam.eye_world).norm() < 1e-12);
    }

    #[test]
    fn world_up_is_screen_up() {
        let cam = ViewCamera::look_at(Point3::new(0.0, -3.0, 1.0), Point3::new(0.0, 0.0, 1.0));
        let (low, _) = cam
            .project(&Point3::new(0.0, 0.0, 0.5), (100, 100))
            .unwrap();
        let (high, _) = cam
            .project(&Point3::new(0.0, 0.0, 1.5), (100, 100))
            .unwrap();
        assert!(
            high[1] < low[1],
            "higher points are nearer the top of the image"
        );
        let (right, _) = cam
            .project(&Point3::new(0.5, 0.0, 1.0), (100, 100))
            .unwrap();
        assert!(right[0] > 50.0, "+x is to the right when looking along +y");
    }

    #[test]
    fn bad_cameras_are_rejected() {
        let mut cam = ViewCamera::look_at(Point3::origin(), Point3::origin());
        assert!(cam.validate().is_err());
        cam.target_world = Point3::new(0.0, 0.0, -1.0);
        assert!(cam.validate().is_err(), "up parallel to view direction");
        cam.target_world = Point3::new(1.0, 0.0, 0.0);
        cam.near = 0.0;
        assert!(cam.validate().is_err());
    }

    #[test]
    fn symmetric_fov_matches_perspective() {
        let half = 0.4f64;
        let a = perspective(2.0 * half, 1.0, 0.1, 10.0);
        let b = perspective_from_fov(-half, half, half, -half, 0.1, 10.0);
        assert!((a - b).norm() < 1e-9);
    }
}
