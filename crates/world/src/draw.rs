//! What the scene image shows: every body's and the robot's visual shapes as
//! [`DrawItem`]s, labelled with planning objects, and the two annotation sets of the paper's
//! Fig. 3 (movables + joints; movables + surfaces + spaces).

use image::RgbaImage;

use crate::error::{Error, Result};
use crate::render::{self, Camera, DrawItem, Label, RenderOptions};
use crate::scene::{Scene, WorldState};

/// Label id of planning object `index` (ids start at 1).
pub fn label_id(index: usize) -> u32 {
    index as u32 + 1
}

/// The planning object index each link of a body is labelled with, if any. A movable body
/// is its object, except links that are themselves a surface (the pot's bottom); an
/// articulated object is its moving link and everything below it (door and handle); a
/// surface or space is its link.
fn link_labels(scene: &Scene, body: usize) -> Vec<Option<usize>> {
    let m = &scene.bodies[body].model;
    let mut labels = vec![None; m.links.len()];
    if let Some(i) = scene
        .objects
        .iter()
        .position(|o| o.body == body && o.roles.movable)
    {
        labels.fill(Some(i));
    }
    for (i, o) in scene.objects.iter().enumerate() {
        if o.body != body || o.roles.movable {
            continue;
        }
        if o.joint.is_some() {
            for (l, slot) in labels.iter_mut().enumerate() {
                if m.chain_to(crate::LinkId(l))
                    .iter()
                    .any(|&j| m.joint(j).child == o.link)
                {
                    *slot = Some(i);
                }
            }
        } else if o.roles.surface || o.roles.space {
            labels[o.link.0] = Some(i);
        }
    }
    labels
}

/// Visual shapes of every body and of the robot in state `st`.
pub fn draw_items(scene: &Scene, st: &WorldState) -> Vec<DrawItem> {
    let mut items = Vec::new();
    for (b, body) in scene.bodies.iter().enumerate() {
        let poses = scene.link_poses(st, b);
        let labels = link_labels(scene, b);
        for (l, link) in body.model.links.iter().enumerate() {
            for v in &link.visuals {
                items.push(DrawItem {
                    shape: v.shape,
                    world_from_shape: poses[l] * v.link_from_shape,
                    color: v.color,
                    label: labels[l].map(label_id),
                });
            }
        }
    }
    let robot = scene.robot_link_poses(st);
    for (l, link) in scene.robot.model.links.iter().enumerate() {
        for v in &link.visuals {
            items.push(DrawItem {
                shape: v.shape,
                world_from_shape: robot[l] * v.link_from_shape,
                color: v.color,
                label: None,
            });
        }
    }
    items
}

/// The two label sets of Fig. 3: (movables + joints, movables + surfaces + spaces).
pub fn annotation_sets(scene: &Scene) -> [Vec<Label>; 2] {
    let label = |i: usize| Label {
        id: label_id(i),
        text: scene.objects[i].name.clone(),
        color: render::label_color(i),
    };
    let pick = |f: &dyn Fn(&crate::Object) -> bool| {
        (0..scene.objects.len())
            .filter(|&i| f(&scene.objects[i]))
            .map(label)
            .collect()
    };
    [
        pick(&|o| o.roles.movable || o.joint.is_some()),
        pick(&|o| o.roles.movable || o.roles.surface || o.roles.space),
    ]
}

/// The scene's camera.
pub fn camera(scene: &Scene) -> Result<Camera> {
    let c = &scene.camera;
    Camera::look_at(c.eye, c.target, c.up, c.fov_y, c.width, c.height)
        .map_err(|e| Error::invalid(crate::Location::file(&scene.path), format!("[camera]: {e}")))
}

/// The labelled image: the two annotated panels stacked, as the VLM sees them.
pub fn scene_image(scene: &Scene, st: &WorldState) -> Result<RgbaImage> {
    let cam = camera(scene)?;
    let items = draw_items(scene, st);
    let sets = annotation_sets(scene);
    let panels = render::render_panels(&cam, &items, &sets, &RenderOptions::default());
    let images: Vec<RgbaImage> = panels.into_iter().map(|p| p.image).collect();
    Ok(render::collage(&images))
}

/// Writes an image as PNG.
pub fn save_png(image: &RgbaImage, path: &std::path::Path) -> Result<()> {
    image.save(path).map_err(|e| match e {
        image::ImageError::IoError(source) => Error::Io {
            path: path.to_path_buf(),
            source,
        },
        other => Error::invalid(
            crate::Location::file(path),
            format!("cannot write PNG: {other}"),
        ),
    })
}
