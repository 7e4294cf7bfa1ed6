//! The labelled-image renderer seen from outside: depth order, occlusion, camera
//! geometry, label placement, robustness, and a demo picture of a kitchen.

mod common;

use common::kitchen::{self, Role};
use nalgebra::{Translation3, UnitQuaternion};
use world::render::{
    Camera, DrawItem, Label, PlacedLabel, RenderError, RenderOptions, Rendering, collage, render,
    render_labelled, render_panels,
};
use world::{Point, Pose, Rgba, Shape, Vec3};

fn cube(x: f64, y: f64, z: f64, half: f64, color: Rgba, label: Option<u32>) -> DrawItem {
    DrawItem {
        shape: Shape::Box {
            half_extents: Vec3::repeat(half),
        },
        world_from_shape: Pose::translation(x, y, z),
        color,
        label,
    }
}

fn label(id: u32, text: &str) -> Label {
    Label {
        id,
        text: text.to_string(),
        color: Rgba::rgb(1.0, 0.9, 0.0),
    }
}

/// A camera on the -x axis looking at the origin.
fn front_camera(width: u32, height: u32) -> Camera {
    Camera::look_at(
        Point::new(-5.0, 0.0, 1.0),
        Point::new(0.0, 0.0, 1.0),
        Vec3::z(),
        0.8,
        width,
        height,
    )
    .expect("valid camera")
}

fn no_floor() -> RenderOptions {
    RenderOptions {
        floor: None,
        ..RenderOptions::default()
    }
}

fn find(r: &Rendering, id: u32) -> Option<&PlacedLabel> {
    r.labels.iter().find(|l| l.id == id)
}

const RED: Rgba = Rgba::rgb(0.9, 0.1, 0.1);
const BLUE: Rgba = Rgba::rgb(0.1, 0.1, 0.9);

#[test]
fn nearer_box_hides_the_farther_one_whatever_the_order() {
    let camera = front_camera(200, 150);
    let near = cube(-1.0, 0.0, 1.0, 0.4, RED, None);
    let far = cube(1.0, 0.0, 1.0, 0.8, BLUE, None);
    for items in [[near, far], [far, near]] {
        let image = render_labelled(&camera, &items, &[], &no_floor()).image;
        let [r, g, b, _] = image.get_pixel(100, 75).0;
        assert!(
            r > 100 && b < 60 && g < 60,
            "centre is red, got {r} {g} {b}"
        );
        // Off to the side only the big far box is seen.
        let [r, _, b, _] = image.get_pixel(100, 75 - 24).0;
        assert!(b > 100 && r < 60, "above the red box is blue, got {r} {b}");
    }
}

#[test]
fn occluded_object_gets_no_box_and_visible_ones_do() {
    let camera = front_camera(200, 150);
    let items = [
        cube(0.0, 0.0, 1.0, 0.8, RED, Some(1)),
        cube(1.5, 0.0, 1.0, 0.3, BLUE, Some(2)), // entirely behind the red box
        cube(0.0, 1.2, 1.0, 0.2, BLUE, Some(3)), // beside it, in view
    ];
    let labels = [label(1, "wall"), label(2, "hidden"), label(3, "beside")];
    let r = render_labelled(&camera, &items, &labels, &RenderOptions::default());
    assert!(find(&r, 1).is_some());
    assert!(
        find(&r, 2).is_none(),
        "occluded label was boxed: {:?}",
        find(&r, 2)
    );
    let beside = find(&r, 3).expect("visible label is boxed");
    // -y is on the right when looking along +x with z up, so +y is on the left.
    assert!(beside.bbox.right() < 100);
    // A label whose id no item carries is skipped too.
    let r = render_labelled(
        &camera,
        &items,
        &[label(9, "nothing")],
        &RenderOptions::default(),
    );
    assert!(r.labels.is_empty());
}

#[test]
fn a_partly_hidden_object_is_boxed_around_its_visible_part() {
    let camera = front_camera(400, 300);
    // A wide far box whose right half is covered by a near box.
    let items = [
        DrawItem {
            shape: Shape::Box {
                half_extents: Vec3::new(0.1, 1.0, 0.3),
            },
            world_from_shape: Pose::translation(1.0, 0.0, 1.0),
            color: BLUE,
            label: Some(1),
        },
        DrawItem {
            shape: Shape::Box {
                half_extents: Vec3::new(0.1, 0.6, 0.6),
            },
            world_from_shape: Pose::translation(0.0, -0.6, 1.0),
            color: RED,
            label: Some(2),
        },
    ];
    let labels = [label(1, "far"), label(2, "near")];
    let r = render_labelled(&camera, &items, &labels, &no_floor());
    let far = find(&r, 1).expect("far box partly visible");
    let near = find(&r, 2).expect("near box visible");
    // The far box's visible part ends where the near box begins (image centre column).
    assert!(
        (i64::from(far.bbox.right()) - 200).abs() <= 2,
        "{:?}",
        far.bbox
    );
    assert!((i64::from(near.bbox.x) - 200).abs() <= 2, "{:?}", near.bbox);
}

#[test]
fn the_look_at_target_lands_at_the_image_centre() {
    let target = Point::new(0.4, 1.3, 0.7);
    let camera = Camera::look_at(Point::new(2.5, -1.5, 2.0), target, Vec3::z(), 0.9, 320, 240)
        .expect("valid camera");
    let p = camera.project(&target).expect("target is in front");
    assert!(
        (p.x - 160.0).abs() < 1e-9 && (p.y - 120.0).abs() < 1e-9,
        "{p:?}"
    );
    // And a small sphere drawn there is boxed around the centre.
    let dot = DrawItem {
        shape: Shape::Sphere { radius: 0.05 },
        world_from_shape: Pose::translation(target.x, target.y, target.z),
        color: RED,
        label: Some(7),
    };
    let r = render_labelled(&camera, &[dot], &[label(7, "dot")], &no_floor());
    let b = find(&r, 7).expect("sphere visible").bbox;
    let (cx, cy) = (
        f64::from(b.x) + f64::from(b.width) / 2.0,
        f64::from(b.y) + f64::from(b.height) / 2.0,
    );
    assert!(
        (cx - 160.0).abs() <= 1.0 && (cy - 120.0).abs() <= 1.0,
        "{b:?}"
    );
}

#[test]
fn boxes_and_tags_stay_inside_the_image() {
    let camera = front_camera(160, 120);
    // Objects cut by every image edge, one that fills the view, and a crowd of small ones.
    let mut items = vec![
        cube(0.0, 2.0, 1.0, 0.5, RED, Some(1)),
        cube(0.0, -2.0, 1.0, 0.5, RED, Some(2)),
        cube(0.0, 0.0, 2.6, 0.5, RED, Some(3)),
        cube(0.0, 0.0, -0.6, 0.5, RED, Some(4)),
        cube(12.0, 0.0, 1.0, 8.0, BLUE, Some(5)), // behind the rest,
    ];
    let mut labels: Vec<Label> = (1..=5)
        .map(|i| label(i, "a-name-longer-than-the-image-is-wide"))
        .collect();
    for i in 0..10 {
        let id = 10 + i;
        items.push(cube(
            0.0,
            -0.9 + 0.2 * f64::from(i),
            1.0,
            0.05,
            RED,
            Some(id),
        ));
        labels.push(label(id, &format!("item-{i}")));
    }
    let r = render_labelled(&camera, &items, &labels, &RenderOptions::default());
    assert!(r.labels.len() >= 10, "{} labels drawn", r.labels.len());
    for l in &r.labels {
        for rect in [l.bbox, l.tag] {
            assert!(rect.width > 0 && rect.height > 0, "{l:?}");
            assert!(
                rect.right() <= 160 && rect.bottom() <= 120,
                "{l:?} leaves the image"
            );
        }
    }
}

#[test]
fn tags_do_not_overlap_when_there_is_room() {
    let camera = front_camera(640, 480);
    // A row of small cubes close together: their tags must be pushed apart.
    let items: Vec<DrawItem> = (0..6)
        .map(|i| cube(0.0, 0.5 - 0.2 * f64::from(i), 1.0, 0.05, RED, Some(i)))
        .collect();
    let labels: Vec<Label> = (0..6)
        .map(|i| label(i, &format!("cube-number-{i}")))
        .collect();
    let r = render_labelled(&camera, &items, &labels, &RenderOptions::default());
    assert_eq!(r.labels.len(), 6);
    for (i, a) in r.labels.iter().enumerate() {
        for b in &r.labels[i + 1..] {
            assert_eq!(a.tag.overlap_area(&b.tag), 0, "{a:?} overlaps {b:?}");
        }
    }
}

#[test]
fn objects_behind_glass_are_seen_and_labelled() {
    let camera = front_camera(200, 150);
    let glass = DrawItem {
        color: Rgba([0.6, 0.8, 1.0, 0.3]),
        ..cube(-1.0, 0.0, 1.0, 0.8, RED, Some(1))
    };
    let inside = cube(0.5, 0.0, 1.0, 0.3, RED, Some(2));
    let r = render_labelled(
        &camera,
        &[glass, inside],
        &[label(1, "door"), label(2, "shelf")],
        &no_floor(),
    );
    assert!(find(&r, 1).is_some() && find(&r, 2).is_some());
    let [red, _, blue, _] = r.image.get_pixel(100, 75).0;
    assert!(red > blue, "the red box shows through: {red} {blue}");
}

#[test]
fn degenerate_cameras_are_reported_not_panicked() {
    let p = Point::new(1.0, 2.0, 3.0);
    let err = Camera::look_at(p, p, Vec3::z(), 0.9, 64, 48).expect_err("eye on target");
    assert!(matches!(err, RenderError::EyeAtTarget { .. }));
    assert!(err.to_string().contains("1 mm"));
    let err = Camera::look_at(Point::origin(), p, Vec3::z(), 0.9, 0, 48).expect_err("zero width");
    assert!(matches!(err, RenderError::EmptyImage { .. }));
    let err = Camera::look_at(Point::origin(), p, Vec3::z(), 0.9, 64, 0).expect_err("zero height");
    assert!(matches!(err, RenderError::EmptyImage { .. }));
}

#[test]
fn odd_scenes_render_without_panicking() {
    let camera = front_camera(64, 48);
    let nan_pose = Pose::from_parts(
        Translation3::new(f64::NAN, 0.0, 0.0),
        UnitQuaternion::identity(),
    );
    let items = [
        DrawItem {
            world_from_shape: nan_pose,
            ..cube(0.0, 0.0, 1.0, 0.3, RED, Some(1))
        },
        cube(0.0, 0.0, 1.0, 0.0, RED, Some(2)),   // zero size
        cube(0.0, 0.0, 1.0, -0.2, RED, Some(3)),  // negative size, taken by magnitude
        cube(-5.0, 0.0, 1.0, 1.0, BLUE, Some(4)), // the eye is inside this one
        cube(0.0, 0.0, 1.0, 1e9, BLUE, None),     // enormous
        DrawItem {
            color: Rgba([f32::NAN, 0.5, 0.5, f32::NAN]),
            ..cube(0.0, 0.5, 1.0, 0.1, RED, Some(5))
        },
    ];
    let labels: Vec<Label> = (1..=5).map(|i| label(i, "x")).collect();
    let r = render_labelled(&camera, &items, &labels, &RenderOptions::default());
    assert_eq!(r.image.dimensions(), (64, 48));
    let camera = Camera::look_at(
        Point::origin(),
        Point::new(1.0, 0.0, 0.0),
        Vec3::z(),
        0.9,
        1,
        1,
    )
    .expect("a one-pixel camera is valid");
    let one = render(&camera, &items, &labels);
    assert_eq!(one.dimensions(), (1, 1));
}

#[test]
fn rendering_is_deterministic() {
    let k = kitchen::kitchen();
    let camera = kitchen::camera(256, 192);
    let labels = kitchen::labels(&k, &[Role::Movable, Role::Joint]);
    let a = render_labelled(&camera, &k.items, &labels, &RenderOptions::default());
    let b = render_labelled(&camera, &k.items, &labels, &RenderOptions::default());
    assert_eq!(a.image, b.image);
    assert_eq!(a.labels, b.labels);
}

#[test]
fn panels_match_separate_renderings() {
    let k = kitchen::kitchen();
    let camera = kitchen::camera(200, 150);
    let options = RenderOptions::default();
    let sets = vec![
        kitchen::labels(&k, &[Role::Movable, Role::Joint]),
        kitchen::labels(&k, &[Role::Surface, Role::Space]),
        Vec::new(),
    ];
    let panels = render_panels(&camera, &k.items, &sets, &options);
    assert_eq!(panels.len(), 3);
    for (panel, labels) in panels.iter().zip(&sets) {
        let alone = render_labelled(&camera, &k.items, labels, &options);
        assert_eq!(panel.image, alone.image);
        assert_eq!(panel.labels, alone.labels);
    }
    assert!(panels[2].labels.is_empty());
    assert_ne!(panels[0].image, panels[1].image);
}

/// Writes the paper-style two-panel picture (movables + joints; movables + surfaces +
/// spaces) of the demo kitchen to the cargo target tmp dir, for a person to look at.
#[test]
fn demo_kitchen_png() {
    let k = kitchen::kitchen();
    let camera = kitchen::camera(1024, 768);
    let options = RenderOptions::default();
    let joints = kitchen::labels(&k, &[Role::Movable, Role::Joint]);
    let surfaces = kitchen::labels(&k, &[Role::Movable, Role::Surface, Role::Space]);
    let mut panels = render_panels(
        &camera,
        &k.items,
        &[joints.clone(), surfaces.clone()],
        &options,
    );
    let bottom = panels.pop().expect("two panels");
    let top = panels.pop().expect("two panels");
    let picture = collage(&[top.image.clone(), bottom.image.clone()]);
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("kitchen-labelled.png");
    picture.save(&path).expect("the tmp dir is writable");
    println!("wrote {}", path.display());
    assert_eq!(
        picture.dimensions(),
        (1024, 2 * 768 + world::render::COLLAGE_GAP)
    );
    // Everything in this arrangement is in view of the camera.
    let missing = |r: &Rendering, wanted: &[Label]| -> Vec<String> {
        wanted
            .iter()
            .filter(|l| find(r, l.id).is_none())
            .map(|l| l.text.clone())
            .collect()
    };
    assert!(
        missing(&top, &joints).is_empty(),
        "unlabelled: {:?}",
        missing(&top, &joints)
    );
    assert!(
        missing(&bottom, &surfaces).is_empty(),
        "unlabelled: {:?}",
        missing(&bottom, &surfaces)
    );
}

#[test]
fn the_floor_is_seen_below_the_horizon_even_with_a_rolled_camera() {
    for up in [
        Vec3::z(),
        Vec3::new(0.0, 0.8, 1.0),
        Vec3::new(0.0, -0.8, 1.0),
    ] {
        let camera = Camera::look_at(
            Point::new(0.0, 0.0, 1.5),
            Point::new(5.0, 0.0, 0.5),
            up,
            0.9,
            120,
            90,
        )
        .expect("valid camera");
        let with = render_labelled(&camera, &[], &[], &RenderOptions::default()).image;
        let without = render_labelled(&camera, &[], &[], &no_floor()).image;
        // Bottom corners look at the ground in front of the camera; the top centre at the sky.
        for (x, y) in [(2, 87), (117, 87), (60, 87)] {
            assert_ne!(
                with.get_pixel(x, y),
                without.get_pixel(x, y),
                "({x}, {y}) up {up:?}"
            );
        }
        assert_eq!(with.get_pixel(60, 2), without.get_pixel(60, 2));
        // Row 40 crosses the tilted horizon: part of it must be floor.
        if up != Vec3::z() {
            let floor_samples = (0..120)
                .filter(|&x| with.get_pixel(x, 40) != without.get_pixel(x, 40))
                .count();
            assert!(
                (1..120).contains(&floor_samples),
                "{floor_samples} floor pixels in row 40"
            );
        }
    }
}
