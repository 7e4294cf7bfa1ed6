//! Labelled scene images: a CPU rasteriser for primitive shapes with ground-truth boxes.
//!
//! The VLM sees the kitchen as a picture in which objects, surfaces and joints are boxed
//! and named (the paper's Fig. 3, which labelled PyBullet renders from ground-truth
//! segmentation). [`render`] draws [`DrawItem`]s (primitive shapes with a pose, a colour
//! and an optional label id) with a z-buffer and Lambert shading over a checkered floor,
//! keeps an item buffer alongside, and boxes each [`Label`] around the pixels where
//! its id is *visible*: an occluded object gets no box. [`render_panels`] annotates one
//! view with several label sets (Fig. 3's two panels) and [`collage`] stacks them.
//!
//! Pipeline: tessellate each shape ([`Shape`] boxes, cylinders, spheres, capsules) →
//! camera frame → back-face cull → clip at the near plane → perspective-correct
//! barycentric rasterisation (1/z depth, shared-edge ownership so no sample is drawn
//! twice) → opaque pass, silhouette outlines, then translucent items back to front
//! (blended, not writing depth) → box-filter downsampling of the supersampled buffer →
//! boxes and name tags (font8x8 text at 2x on a filled tag) drawn at output resolution.
//!
//! Written here rather than taken from a crate: the 2-D crates (tiny-skia, imageproc)
//! have no depth buffer, and the software 3-D rasterisers (euc and similar) bring their
//! own math types and no per-sample id output; what is needed (a z-buffer, an item
//! buffer, four tessellations) is a few hundred lines over the project's nalgebra types.
//!
//! ```
//! use world::render::{Camera, DrawItem, Label, render};
//! use world::{Point, Pose, Rgba, Shape, Vec3};
//!
//! let camera = Camera::look_at(
//!     Point::new(2.0, -2.0, 1.5), Point::new(0.0, 0.0, 0.3), Vec3::z(), 0.8, 320, 240,
//! )?;
//! let pot = DrawItem {
//!     shape: Shape::Cylinder { radius: 0.15, half_length: 0.1 },
//!     world_from_shape: Pose::translation(0.0, 0.0, 0.1),
//!     color: Rgba::rgb(0.4, 0.4, 0.45),
//!     label: Some(1),
//! };
//! let name = Label { id: 1, text: "pot-body".into(), color: Rgba::rgb(1.0, 0.2, 0.2) };
//! let image = render(&camera, &[pot], &[name]);
//! assert_eq!(image.dimensions(), (320, 240));
//! # Ok::<(), world::render::RenderError>(())
//! ```

mod annotate;
mod camera;
mod collage;
mod mesh;
mod pipeline;
mod raster;
mod text;

use image::RgbaImage;

pub use camera::{Camera, MAX_IMAGE_SIDE, Projection};
pub use collage::{COLLAGE_GAP, collage, collage_with};

use crate::geometry::{Pose, Rgba, Shape, Vec3};

/// Supersampled buffers are kept under this many samples (20 bytes each: ~340 MB).
const MAX_SAMPLES: u64 = 1 << 24;

/// Why a camera cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// Eye and target coincide (or are not finite numbers).
    #[error(
        "camera eye {eye:?} and target {target:?} coincide or are not finite, so the view \
         direction is undefined: put the target at least 1 mm away from the eye"
    )]
    EyeAtTarget {
        /// The eye position given.
        eye: [f64; 3],
        /// The target position given.
        target: [f64; 3],
    },
    /// The up vector is zero or along the view direction.
    #[error(
        "camera up vector {up:?} is zero or parallel to the view direction {forward:?}, so \
         the image roll is undefined: pass an up vector off the eye-target line (e.g. \
         [0, 1, 0] for a camera looking straight down)"
    )]
    UpAlongView {
        /// The up vector given.
        up: [f64; 3],
        /// The unit view direction.
        forward: [f64; 3],
    },
    /// The camera pose has a NaN or infinite component.
    #[error(
        "camera pose (translation {translation:?}) has a non-finite component: check the \
         transform the camera pose was computed from"
    )]
    NonFinitePose {
        /// The translation given.
        translation: [f64; 3],
    },
    /// The vertical field of view is not in (0, π).
    #[error(
        "camera vertical field of view {fov_y} rad is not between 0 and π: give it in \
         radians, e.g. 0.9 (about 52 degrees)"
    )]
    BadFieldOfView {
        /// The angle given.
        fov_y: f64,
    },
    /// Width or height is zero.
    #[error("image size {width}x{height} is empty: width and height must be at least 1 pixel")]
    EmptyImage {
        /// Width given.
        width: u32,
        /// Height given.
        height: u32,
    },
    /// Width or height exceeds [`MAX_IMAGE_SIDE`].
    #[error("image size {width}x{height} is larger than {max} pixels on a side: render smaller")]
    ImageTooLarge {
        /// Width given.
        width: u32,
        /// Height given.
        height: u32,
        /// The limit.
        max: u32,
    },
}

/// One shape to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawItem {
    /// The primitive, centred on its own frame.
    pub shape: Shape,
    /// Where the shape's frame is in the world.
    pub world_from_shape: Pose,
    /// Surface colour; alpha below 1 is blended over what is behind (alpha 0 draws
    /// nothing but still counts as visible for its label, e.g. for a space's volume).
    pub color: Rgba,
    /// The [`Label::id`] whose box this shape's visible pixels belong to.
    pub label: Option<u32>,
}

/// A name to box in the image; several items may share one id (a fridge door and its handle).
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Matches [`DrawItem::label`].
    pub id: u32,
    /// The name written on the tag.
    pub text: String,
    /// Colour of the box and the tag.
    pub color: Rgba,
}

/// A rectangle of pixels: columns `x..x + width`, rows `y..y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Leftmost column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Columns covered.
    pub width: u32,
    /// Rows covered.
    pub height: u32,
}

impl PixelRect {
    /// One past the rightmost column.
    pub fn right(&self) -> u32 {
        self.x.saturating_add(self.width)
    }

    /// One past the bottom row.
    pub fn bottom(&self) -> u32 {
        self.y.saturating_add(self.height)
    }

    /// Pixels shared with `other`.
    pub fn overlap_area(&self, other: &PixelRect) -> u64 {
        let w = self
            .right()
            .min(other.right())
            .saturating_sub(self.x.max(other.x));
        let h = self
            .bottom()
            .min(other.bottom())
            .saturating_sub(self.y.max(other.y));
        u64::from(w) * u64::from(h)
    }
}

/// A label as drawn: its box around the visible pixels and where its tag went.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedLabel {
    /// The label's id.
    pub id: u32,
    /// The text written (cut with `~` if it did not fit across the image).
    pub text: String,
    /// The label's colour.
    pub color: Rgba,
    /// Bounding box of the visible pixels.
    pub bbox: PixelRect,
    /// The filled name tag.
    pub tag: PixelRect,
    /// Visible samples (pixels times the supersampling factor squared).
    pub visible_samples: u64,
}

/// An image and the labels drawn on it.
#[derive(Debug, Clone)]
pub struct Rendering {
    /// The labelled picture.
    pub image: RgbaImage,
    /// The labels that were visible, in the order given.
    pub labels: Vec<PlacedLabel>,
}

/// A checkered floor plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floor {
    /// World z of the floor in metres.
    pub height: f64,
    /// Side of a tile in metres.
    pub tile: f64,
    /// The two tile colours.
    pub colors: [Rgba; 2],
    /// Distance (m) at which the floor has faded into the background.
    pub fade_distance: f64,
}

impl Default for Floor {
    fn default() -> Floor {
        Floor {
            height: 0.0,
            tile: 0.5,
            colors: [Rgba::rgb(0.80, 0.78, 0.74), Rgba::rgb(0.70, 0.68, 0.64)],
            fade_distance: 25.0,
        }
    }
}

/// How boxes and names are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelStyle {
    /// Text scale over the 8x8 font.
    pub text_scale: u32,
    /// Pixels between the text and the tag's edge.
    pub padding: u32,
    /// Thickness of box lines in pixels.
    pub line_width: u32,
    /// Fewer visible samples than this and the label is skipped.
    pub min_visible_samples: u64,
}

impl Default for LabelStyle {
    fn default() -> LabelStyle {
        LabelStyle {
            text_scale: 2,
            padding: 2,
            line_width: 2,
            min_visible_samples: 1,
        }
    }
}

/// Everything about a rendering except the camera and the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Samples per pixel side (1..=4; clamped, and lowered for very large images).
    pub supersample: u32,
    /// Background colour at the top of the image.
    pub background_top: Rgba,
    /// Background colour at the bottom of the image.
    pub background_bottom: Rgba,
    /// The floor, if any.
    pub floor: Option<Floor>,
    /// Direction towards the key light, in the world.
    pub towards_light: Vec3,
    /// Light everywhere, 0..=1.
    pub ambient: f64,
    /// Strength of the key light.
    pub key_light: f64,
    /// Strength of a light at the eye.
    pub head_light: f64,
    /// How much silhouettes are darkened, 0..=1.
    pub outline: f32,
    /// Boxes and names.
    pub labels: LabelStyle,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            supersample: 2,
            background_top: Rgba::rgb(0.86, 0.89, 0.93),
            background_bottom: Rgba::rgb(0.95, 0.95, 0.96),
            floor: Some(Floor::default()),
            towards_light: Vec3::new(0.35, -0.55, 1.0),
            ambient: 0.30,
            key_light: 0.50,
            head_light: 0.30,
            outline: 0.45,
            labels: LabelStyle::default(),
        }
    }
}

/// A distinct, saturated colour for the `index`-th label (cycles after 16).
pub fn label_color(index: usize) -> Rgba {
    const PALETTE: [[f32; 3]; 16] = [
        [0.90, 0.10, 0.10],
        [0.10, 0.35, 0.95],
        [0.05, 0.65, 0.20],
        [1.00, 0.55, 0.00],
        [0.60, 0.15, 0.80],
        [0.00, 0.75, 0.80],
        [0.95, 0.20, 0.65],
        [0.95, 0.85, 0.10],
        [0.55, 0.30, 0.10],
        [0.45, 0.80, 0.10],
        [0.05, 0.15, 0.55],
        [1.00, 0.45, 0.45],
        [0.00, 0.45, 0.45],
        [0.50, 0.50, 0.00],
        [0.70, 0.55, 1.00],
        [0.20, 0.20, 0.20],
    ];
    let [r, g, b] = PALETTE[index % PALETTE.len()];
    Rgba::rgb(r, g, b)
}

/// The scene seen by `camera` with every visible label boxed and named (default options).
pub fn render(camera: &Camera, items: &[DrawItem], labels: &[Label]) -> RgbaImage {
    render_labelled(camera, items, labels, &RenderOptions::default()).image
}

/// The scene seen by `camera`, and where each visible label was drawn.
pub fn render_labelled(
    camera: &Camera,
    items: &[DrawItem],
    labels: &[Label],
    options: &RenderOptions,
) -> Rendering {
    let shaded = pipeline::shade(camera, items, labels.iter().map(|l| l.id), options);
    shaded.annotated(labels, &options.labels)
}

/// One view annotated several ways, e.g. the paper's two panels (movables and joints;
/// movables, surfaces and spaces): the scene is rasterised once, each label set is
/// drawn on its own copy. Stack the images with [`collage`].
pub fn render_panels(
    camera: &Camera,
    items: &[DrawItem],
    panels: &[Vec<Label>],
    options: &RenderOptions,
) -> Vec<Rendering> {
    let ids = panels.iter().flatten().map(|l| l.id);
    let shaded = pipeline::shade(camera, items, ids, options);
    panels
        .iter()
        .map(|labels| shaded.annotated(labels, &options.labels))
        .collect()
}
