//! A pinhole camera placed with `look_at`.
//!
//! The camera frame is the optical frame (x right, y down, z forward), so that a
//! point's camera-frame z is its depth and pixel rows grow downwards as in the image.

use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};

use super::RenderError;
use crate::geometry::{Point, Pose, Vec3};

/// The largest image side the renderer accepts, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 4096;

/// Closer than this to the eye (metres) the view direction is considered undefined.
const MIN_EYE_TARGET_DISTANCE: f64 = 1e-3;

/// A pinhole camera with square pixels and the principal point at the image centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    world_from_camera: Pose,
    camera_from_world: Pose,
    focal: f64,
    fov_y: f64,
    width: u32,
    height: u32,
}

/// A point projected onto the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Column in pixels, continuous: the left edge of the image is 0, its right edge `width`.
    pub x: f64,
    /// Row in pixels, continuous: the top edge is 0, the bottom edge `height`.
    pub y: f64,
    /// Distance along the viewing axis in metres (positive in front of the camera).
    pub depth: f64,
}

impl Camera {
    /// A camera at `eye` looking at `target`, with `up` pointing up in the image.
    ///
    /// `fov_y` is the vertical field of view in radians. Fails when the eye is on the
    /// target, `up` is along the view direction, the field of view is not in (0, π),
    /// or the image is empty or larger than [`MAX_IMAGE_SIDE`].
    pub fn look_at(
        eye: Point,
        target: Point,
        up: Vec3,
        fov_y: f64,
        width: u32,
        height: u32,
    ) -> Result<Camera, RenderError> {
        check_image(width, height)?;
        if !(fov_y.is_finite() && fov_y > 0.0 && fov_y < std::f64::consts::PI) {
            return Err(RenderError::BadFieldOfView { fov_y });
        }
        let finite = |v: &Vec3| v.iter().all(|c| c.is_finite());
        let view = target - eye;
        if !finite(&eye.coords) || !finite(&target.coords) || view.norm() < MIN_EYE_TARGET_DISTANCE
        {
            return Err(RenderError::EyeAtTarget {
                eye: eye.coords.into(),
                target: target.coords.into(),
            });
        }
        let forward = view.normalize();
        let right = forward.cross(&up);
        // sin of the angle between up and forward; below ~0.06 degrees the image roll is noise.
        if !finite(&up) || up.norm() == 0.0 || right.norm() < 1e-6 * up.norm() {
            return Err(RenderError::UpAlongView {
                up: up.into(),
                forward: forward.into(),
            });
        }
        let right = right.normalize();
        let down = forward.cross(&right);
        let rotation =
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
        let world_from_camera = Pose::from_parts(
            Translation3::from(eye.coords),
            UnitQuaternion::from_rotation_matrix(&rotation),
        );
        Camera::from_pose(world_from_camera, fov_y, width, height)
    }

    /// A camera at `world_from_camera`, given in the optical frame (x right, y down,
    /// z along the view), e.g. a robot's head camera link composed with its optical
    /// offset. Fails on a non-finite pose, a field of view not in (0, π), or an empty
    /// or too large image.
    pub fn from_pose(
        world_from_camera: Pose,
        fov_y: f64,
        width: u32,
        height: u32,
    ) -> Result<Camera, RenderError> {
        check_image(width, height)?;
        if !(fov_y.is_finite() && fov_y > 0.0 && fov_y < std::f64::consts::PI) {
            return Err(RenderError::BadFieldOfView { fov_y });
        }
        let t = world_from_camera.translation.vector;
        let q = world_from_camera.rotation.coords;
        if !t.iter().chain(q.iter()).all(|c| c.is_finite()) {
            return Err(RenderError::NonFinitePose {
                translation: t.into(),
            });
        }
        Ok(Camera {
            world_from_camera,
            camera_from_world: world_from_camera.inverse(),
            focal: f64::from(height) / 2.0 / (fov_y / 2.0).tan(),
            fov_y,
            width,
            height,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Vertical field of view in radians.
    pub fn fov_y(&self) -> f64 {
        self.fov_y
    }

    /// Focal length in pixels (the same horizontally and vertically).
    pub fn focal_px(&self) -> f64 {
        self.focal
    }

    /// The camera's pose in the world (optical frame: x right, y down, z forward).
    pub fn world_from_camera(&self) -> &Pose {
        &self.world_from_camera
    }

    /// The inverse of [`Camera::world_from_camera`].
    pub fn camera_from_world(&self) -> &Pose {
        &self.camera_from_world
    }

    /// The eye position in the world.
    pub fn eye(&self) -> Point {
        Point::from(self.world_from_camera.translation.vector)
    }

    /// Where a world point lands on the image; `None` when it is not in front of the camera.
    ///
    /// Points outside the field of view still project (to coordinates outside the image).
    pub fn project(&self, world_point: &Point) -> Option<Projection> {
        let p = self.camera_from_world * world_point;
        let in_front = p.z > 0.0; // false for NaN too
        if !in_front {
            return None;
        }
        let (x, y) = self.camera_to_pixel(&p.coords);
        Some(Projection { x, y, depth: p.z })
    }

    /// Pixel coordinates of a camera-frame point with positive depth.
    pub(crate) fn camera_to_pixel(&self, p: &Vec3) -> (f64, f64) {
        (
            self.focal * p.x / p.z + self.principal_x(),
            self.focal * p.y / p.z + self.principal_y(),
        )
    }

    /// Column of the principal point.
    pub(crate) fn principal_x(&self) -> f64 {
        f64::from(self.width) / 2.0
    }

    /// Row of the principal point.
    pub(crate) fn principal_y(&self) -> f64 {
        f64::from(self.height) / 2.0
    }

    /// The same view at `factor` times the resolution (for supersampling).
    pub(crate) fn scaled(&self, factor: u32) -> Camera {
        Camera {
            focal: self.focal * f64::from(factor),
            width: self.width * factor,
            height: self.height * factor,
            ..*self
        }
    }
}

/// The image size is usable: not empty, not over [`MAX_IMAGE_SIDE`].
fn check_image(width: u32, height: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::EmptyImage { width, height });
    }
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
        return Err(RenderError::ImageTooLarge {
            width,
            height,
            max: MAX_IMAGE_SIDE,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at(
            Point::new(3.0, -2.0, 1.5),
            Point::new(0.0, 0.5, 0.8),
            Vec3::z(),
            0.9,
            640,
            480,
        )
        .expect("valid camera")
    }

    #[test]
    fn target_projects_to_image_centre() {
        let cam = camera();
        let p = cam.project(&Point::new(0.0, 0.5, 0.8)).expect("in front");
        assert!((p.x - 320.0).abs() < 1e-9 && (p.y - 240.0).abs() < 1e-9);
        let expected = (Point::new(0.0, 0.5, 0.8) - Point::new(3.0, -2.0, 1.5)).norm();
        assert!((p.depth - expected).abs() < 1e-9);
    }

    #[test]
    fn up_is_up_and_right_is_right() {
        let cam = Camera::look_at(
            Point::new(-5.0, 0.0, 0.0),
            Point::origin(),
            Vec3::z(),
            1.0,
            100,
            100,
        )
        .expect("valid camera");
        let above = cam.project(&Point::new(0.0, 0.0, 1.0)).expect("in front");
        assert!(
            above.y < 50.0,
            "a point above the target is in the upper half"
        );
        // Looking along +x with z up, -y is on the right.
        let right = cam.project(&Point::new(0.0, -1.0, 0.0)).expect("in front");
        assert!(right.x > 50.0);
        assert!(cam.project(&Point::new(-6.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn field_of_view_edge_maps_to_image_edge() {
        let cam = Camera::look_at(
            Point::origin(),
            Point::new(1.0, 0.0, 0.0),
            Vec3::z(),
            std::f64::consts::FRAC_PI_2,
            200,
            100,
        )
        .expect("valid camera");
        // 45 degrees up from the axis is the top edge.
        let top = cam.project(&Point::new(1.0, 0.0, 1.0)).expect("in front");
        assert!(top.y.abs() < 1e-9);
    }

    #[test]
    fn from_pose_matches_look_at() {
        let a = camera();
        let b = Camera::from_pose(*a.world_from_camera(), a.fov_y(), 640, 480).expect("valid");
        let p = Point::new(0.3, 0.9, 1.1);
        let (pa, pb) = (a.project(&p).expect("front"), b.project(&p).expect("front"));
        assert!((pa.x - pb.x).abs() < 1e-9 && (pa.y - pb.y).abs() < 1e-9);
        let bad = Pose::translation(f64::INFINITY, 0.0, 0.0);
        assert!(matches!(
            Camera::from_pose(bad, 1.0, 10, 10),
            Err(RenderError::NonFinitePose { .. })
        ));
    }

    #[test]
    fn degenerate_cameras_are_errors() {
        let p = Point::new(1.0, 1.0, 1.0);
        assert!(matches!(
            Camera::look_at(p, p, Vec3::z(), 1.0, 10, 10),
            Err(RenderError::EyeAtTarget { .. })
        ));
        assert!(matches!(
            Camera::look_at(p, Point::new(1.0, 1.0, 0.0), Vec3::z(), 1.0, 10, 10),
            Err(RenderError::UpAlongView { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::origin(), p, Vec3::zeros(), 1.0, 10, 10),
            Err(RenderError::UpAlongView { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::origin(), p, Vec3::z(), 1.0, 0, 10),
            Err(RenderError::EmptyImage { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::origin(), p, Vec3::z(), 0.0, 10, 10),
            Err(RenderError::BadFieldOfView { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::origin(), p, Vec3::z(), f64::NAN, 10, 10),
            Err(RenderError::BadFieldOfView { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::new(f64::NAN, 0.0, 0.0), p, Vec3::z(), 1.0, 10, 10),
            Err(RenderError::EyeAtTarget { .. })
        ));
        assert!(matches!(
            Camera::look_at(Point::origin(), p, Vec3::z(), 1.0, 100_000, 10),
            Err(RenderError::ImageTooLarge { .. })
        ));
    }

    #[test]
    fn errors_say_what_to_do() {
        let p = Point::new(1.0, 1.0, 1.0);
        let err = Camera::look_at(p, p, Vec3::z(), 1.0, 10, 10).expect_err("degenerate");
        let text = err.to_string();
        assert!(
            text.contains("coincide") && text.contains("target"),
            "{text}"
        );
    }
}
