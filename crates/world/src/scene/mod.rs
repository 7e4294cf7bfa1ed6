//! A scene: the robot, the assets placed in the world, the planning objects and their roles,
//! placement restrictions, variants and the camera. Loaded once; the changing part of the
//! world lives in [`WorldState`].

mod file;
mod state;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

pub use state::{Held, Rider, WorldState};

use crate::error::{Error, Location, Result, line_of};
use crate::geometry::{Aabb, Point, Pose, Vec3};
use crate::model::{JointId, LinkId, Model};
use crate::robot::Robot;
use crate::tomlfile;
use crate::urdf;

/// What an articulated planning object is, for the planner and the prompt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointSemantic {
    /// A door (opened / closed).
    Door,
    /// A stove knob (turned on / off).
    Knob,
    /// A faucet handle (turned on / off).
    Faucet,
}

/// The semantic roles of a planning object.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Roles {
    /// Can be picked and placed.
    pub movable: bool,
    /// Things can be placed on it.
    pub surface: bool,
    /// Things can be put inside it.
    pub space: bool,
    /// A target for sprinkling.
    pub region: bool,
    /// A shaker whose content can be sprinkled (salt, pepper).
    pub condiment: bool,
    /// Covers a container when resting on its rim (nothing goes in, nothing is sprinkled in).
    pub lid: bool,
    /// Food (what goes into the pot).
    pub food: bool,
}

/// The top face of a surface in its link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Lower x, y corner.
    pub min: [f64; 2],
    /// Upper x, y corner.
    pub max: [f64; 2],
    /// Height of the face.
    pub z: f64,
}

/// An articulated planning object: a joint with its handle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRole {
    /// The joint in its body's model.
    pub joint: JointId,
    /// Index into [`WorldState::joints`].
    pub dof: usize,
    /// Door, knob or faucet.
    pub kind: JointSemantic,
    /// The link a gripper grasps.
    pub handle: LinkId,
    /// The closed / off position.
    pub closed: f64,
    /// The fully open / on position (the limit farthest from `closed`).
    pub open: f64,
}

/// A named object the planner and the VLM talk about.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// Planning name (`chicken-leg`, `fridge-door` ...).
    pub name: String,
    /// Index into [`Scene::bodies`].
    pub body: usize,
    /// The link the object is (for joints: the moving child link).
    pub link: LinkId,
    /// Roles.
    pub roles: Roles,
    /// For surfaces: the top face in the link frame.
    pub surface: Option<Surface>,
    /// For spaces: the enclosed volume in the link frame.
    pub space: Option<Aabb>,
    /// For articulated objects.
    pub joint: Option<JointRole>,
}

/// One asset instance.
#[derive(Debug, Clone)]
pub struct Body {
    /// Instance name.
    pub name: String,
    /// The asset's kinematic model (shared between instances of one asset).
    pub model: Arc<Model>,
    /// The asset file.
    pub asset: PathBuf,
    /// Picked and placed by the robot.
    pub movable: bool,
    /// Offset of this body's joints in [`WorldState::joints`].
    pub joint_offset: usize,
}

/// The camera the scene image is rendered from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: Point,
    /// Point looked at.
    pub target: Point,
    /// Up direction.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

/// A loaded scene (static part).
#[derive(Debug, Clone)]
pub struct Scene {
    /// Scene name.
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The scene file.
    pub path: PathBuf,
    /// The robot.
    pub robot: Robot,
    /// Asset instances.
    pub bodies: Vec<Body>,
    /// Planning objects.
    pub objects: Vec<Object>,
    /// Camera for the scene image.
    pub camera: CameraSpec,
    /// Variant names, sorted.
    pub variants: Vec<String>,
    /// The variant used when none is named.
    pub default_variant: String,
    restrictions: BTreeMap<String, Vec<String>>,
    file: file::SceneFile,
    text: String,
}

impl Scene {
    /// Loads a scene file (paths inside are relative to it).
    pub fn load(path: impl AsRef<Path>) -> Result<Scene> {
        Self::load_with_robot(path, None)
    }

    /// Loads a scene file with another robot description than the one it names
    /// (e.g. `scenes/robots/rummy.toml` for the longer-reach robot).
    pub fn load_with_robot(path: impl AsRef<Path>, robot: Option<&Path>) -> Result<Scene> {
        let path = path.as_ref();
        let (file, text): (file::SceneFile, String) = tomlfile::read(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let at = |needle: &str| Location::line(path, line_of(&text, needle));
        let robot = match robot {
            Some(r) => Robot::load(r)?,
            None => Robot::load(dir.join(&file.robot))?,
        };

        let mut models: BTreeMap<PathBuf, Arc<Model>> = BTreeMap::new();
        let mut bodies = Vec::new();
        let mut joint_offset = 0;
        for b in &file.body {
            if bodies.iter().any(|x: &Body| x.name == b.name) {
                return Err(Error::invalid(
                    at(&format!("name = \"{}\"", b.name)),
                    format!("body `{}` is defined twice", b.name),
                ));
            }
            let asset = dir.join(&b.asset);
            let model = match models.get(&asset) {
                Some(m) => m.clone(),
                None => {
                    if !asset.exists() {
                        return Err(Error::invalid(
                            at(&b.asset),
                            format!(
                                "body `{}`: asset file {} does not exist",
                                b.name,
                                asset.display()
                            ),
                        ));
                    }
                    let m = Arc::new(urdf::load_file(&asset)?);
                    models.insert(asset.clone(), m.clone());
                    m
                }
            };
            for name in b.joints.keys() {
                model
                    .dof_of(name)
                    .map_err(|e| Error::invalid(at(name), format!("body `{}`: {e}", b.name)))?;
            }
            let n = model.dof_count();
            bodies.push(Body {
                name: b.name.clone(),
                model,
                asset,
                movable: b.movable,
                joint_offset,
            });
            joint_offset += n;
        }
        let body_index = |name: &str, needle: &str| -> Result<usize> {
            bodies.iter().position(|b| b.name == name).ok_or_else(|| {
                let e = Error::unknown("body", name, bodies.iter().map(|b| b.name.as_str()));
                Error::invalid(at(needle), e.to_string())
            })
        };

        let mut objects: Vec<Object> = Vec::new();
        for o in &file.object {
            let here = at(&format!("name = \"{}\"", o.name));
            if objects.iter().any(|x| x.name == o.name) {
                return Err(Error::invalid(
                    here,
                    format!("object `{}` is defined twice", o.name),
                ));
            }
            let body = body_index(&o.body, &format!("name = \"{}\"", o.name))?;
            let model = &bodies[body].model;
            let link_of = |name: &str| {
                model
                    .link_id(name)
                    .map_err(|e| Error::invalid(here.clone(), format!("object `{}`: {e}", o.name)))
            };
            let roles = Roles {
                movable: o.roles.contains(&file::RoleFile::Movable),
                surface: o.roles.contains(&file::RoleFile::Surface),
                space: o.roles.contains(&file::RoleFile::Space),
                region: o.roles.contains(&file::RoleFile::Region),
                condiment: o.roles.contains(&file::RoleFile::Condiment),
                lid: o.roles.contains(&file::RoleFile::Lid),
                food: o.roles.contains(&file::RoleFile::Food),
            };
            if (roles.condiment || roles.lid || roles.food) && !roles.movable {
                return Err(Error::invalid(
                    here,
                    format!(
                        "object `{}`: condiment, lid and food are roles of movable objects; add \"movable\"",
                        o.name
                    ),
                ));
            }
            if roles.movable && !bodies[body].movable {
                return Err(Error::invalid(
                    here,
                    format!(
                        "object `{}` is movable but body `{}` is not",
                        o.name, o.body
                    ),
                ));
            }
            let mut joint = None;
            let link = if let Some(jname) = &o.joint {
                let jid = model.joint_id(jname).map_err(|e| {
                    Error::invalid(here.clone(), format!("object `{}`: {e}", o.name))
                })?;
                let dof = model.dof_of(jname).map_err(|e| {
                    Error::invalid(here.clone(), format!("object `{}`: {e}", o.name))
                })?;
                let j = model.joint(jid);
                let kind = o.kind.ok_or_else(|| {
                    Error::invalid(
                        here.clone(),
                        format!(
                            "object `{}` names a joint: give it a `kind` (door, knob, faucet)",
                            o.name
                        ),
                    )
                })?;
                let handle = match &o.handle {
                    Some(h) => link_of(h)?,
                    None => j.child,
                };
                let closed = o
                    .closed
                    .unwrap_or(if j.lower.is_finite() { j.lower } else { 0.0 });
                let open = if (j.upper - closed).abs() >= (closed - j.lower).abs() {
                    j.upper
                } else {
                    j.lower
                };
                if !open.is_finite() || (open - closed).abs() < 1e-9 {
                    return Err(Error::invalid(
                        here.clone(),
                        format!(
                            "object `{}`: joint `{jname}` needs finite, distinct limits",
                            o.name
                        ),
                    ));
                }
                joint = Some(JointRole {
                    joint: jid,
                    dof: bodies[body].joint_offset + dof,
                    kind,
                    handle,
                    closed,
                    open,
                });
                j.child
            } else {
                match &o.link {
                    Some(l) => link_of(l)?,
                    None => model.root,
                }
            };
            let shapes_box = || {
                let l = model.link(link);
                l.collisions.iter().fold(Aabb::empty(), |acc, s| {
                    acc.merged(&s.shape.aabb(&s.link_from_shape))
                })
            };
            let surface = if roles.surface {
                Some(match &o.surface {
                    Some(s) => Surface {
                        min: s.min,
                        max: s.max,
                        z: s.z,
                    },
                    None => {
                        let b = shapes_box();
                        if b.is_empty() {
                            return Err(Error::invalid(
                                here,
                                format!(
                                    "surface `{}`: link has no collision geometry; give `surface = {{ min, max, z }}`",
                                    o.name
                                ),
                            ));
                        }
                        Surface {
                            min: [b.min.x, b.min.y],
                            max: [b.max.x, b.max.y],
                            z: b.max.z,
                        }
                    }
                })
            } else {
                None
            };
            let space = if roles.space {
                Some(match &o.space {
                    Some(s) => Aabb {
                        min: Point::from(s.min),
                        max: Point::from(s.max),
                    },
                    None => {
                        return Err(Error::invalid(
                            here,
                            format!(
                                "space `{}` needs `space = {{ min = [..], max = [..] }}`",
                                o.name
                            ),
                        ));
                    }
                })
            } else {
                None
            };
            objects.push(Object {
                name: o.name.clone(),
                body,
                link,
                roles,
                surface,
                space,
                joint,
            });
        }
        let camera = match &file.camera {
            Some(c) => CameraSpec {
                eye: Point::from(c.eye),
                target: Point::from(c.target),
                up: Vec3::from(c.up),
                fov_y: c.fov_y_deg.to_radians(),
                width: c.width,
                height: c.height,
            },
            None => default_camera(&file),
        };
        let variants: Vec<String> = file.variant.keys().cloned().collect();
        let default_variant = file
            .default_variant
            .clone()
            .or_else(|| variants.first().cloned())
            .unwrap_or_default();
        let scene = Scene {
            name: file.name.clone(),
            description: file.description.clone(),
            path: path.to_path_buf(),
            robot,
            bodies,
            objects,
            camera,
            variants,
            default_variant,
            restrictions: file.restrictions.clone(),
            file,
            text,
        };
        scene.validate_references()?;
        // Every variant must build: catch a bad name or limit now, with its line.
        for v in &scene.variants {
            scene.state(v, None)?;
        }
        Ok(scene)
    }

    fn at(&self, needle: &str) -> Location {
        Location::line(&self.path, line_of(&self.text, needle))
    }

    fn validate_references(&self) -> Result<()> {
        for (target, allowed) in &self.restrictions {
            let t = self
                .object(target)
                .map_err(|e| Error::invalid(self.at(target), e.to_string()))?;
            if !t.roles.surface && !t.roles.space {
                return Err(Error::invalid(
                    self.at(target),
                    format!("restriction target `{target}` is neither a surface nor a space"),
                ));
            }
            for m in allowed {
                let o = self
                    .object(m)
                    .map_err(|e| Error::invalid(self.at(target), e.to_string()))?;
                if !o.roles.movable {
                    return Err(Error::invalid(
                        self.at(target),
                        format!("restriction on `{target}` lists `{m}`, which is not movable"),
                    ));
                }
            }
        }
        if !self.variants.is_empty() && !self.variants.contains(&self.default_variant) {
            return Err(Error::invalid(
                self.at("default_variant"),
                format!(
                    "default_variant `{}` is not a variant",
                    self.default_variant
                ),
            ));
        }
        Ok(())
    }

    /// The planning object called `name`.
    pub fn object(&self, name: &str) -> Result<&Object> {
        self.objects.iter().find(|o| o.name == name).ok_or_else(|| {
            Error::unknown("object", name, self.objects.iter().map(|o| o.name.as_str()))
        })
    }

    /// Index of the planning object called `name`.
    pub fn object_index(&self, name: &str) -> Result<usize> {
        self.objects
            .iter()
            .position(|o| o.name == name)
            .ok_or_else(|| {
                Error::unknown("object", name, self.objects.iter().map(|o| o.name.as_str()))
            })
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Result<usize> {
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                Error::unknown("body", name, self.bodies.iter().map(|b| b.name.as_str()))
            })
    }

    /// The movable planning object whose body is `body`, if any.
    pub fn movable_of_body(&self, body: usize) -> Option<&Object> {
        self.objects
            .iter()
            .find(|o| o.body == body && o.roles.movable)
    }

    /// The name a collision with `link` of `body` is reported under: the articulated object
    /// whose moving link it is, else the movable object of the body, else the body's name.
    pub fn collision_name(&self, body: usize, link: LinkId) -> &str {
        let model = &self.bodies[body].model;
        // Walk up from the link: the first joint that is a planning object names it.
        let mut at = link;
        loop {
            if let Some(o) = self
                .objects
                .iter()
                .find(|o| o.body == body && o.joint.is_some() && o.link == at)
            {
                return &o.name;
            }
            match model.link(at).parent_joint {
                Some(j) => at = model.joint(j).parent,
                None => break,
            }
        }
        match self.movable_of_body(body) {
            Some(o) => &o.name,
            None => &self.bodies[body].name,
        }
    }

    /// True when `movable` may be placed on or in `target` (no restriction listed = allowed).
    pub fn may_place(&self, movable: &str, target: &str) -> bool {
        match self.restrictions.get(target) {
            Some(allowed) => allowed.iter().any(|m| m == movable),
            None => true,
        }
    }

    /// The arms a variant lets the robot use.
    pub fn usable_arms(&self, variant: &str) -> Result<Vec<String>> {
        let v = self.variant_file(variant)?;
        Ok(match &v.arms {
            Some(a) => a.clone(),
            None => self.robot.arms.iter().map(|a| a.name.clone()).collect(),
        })
    }

    fn variant_file(&self, variant: &str) -> Result<file::VariantFile> {
        if self.variants.is_empty() && (variant.is_empty() || variant == "default") {
            return Ok(file::VariantFile::default());
        }
        self.file.variant.get(variant).cloned().ok_or_else(|| {
            Error::unknown("variant", variant, self.variants.iter().map(|s| s.as_str()))
        })
    }
}

/// Pose from translation + roll, pitch, yaw.
pub(crate) fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// For scene files without a `[camera]`: a view over the robot's shoulder (from behind its
/// start, raised, turned 30° off its line of sight so it hides less) of every body placed by
/// coordinates.
fn default_camera(file: &file::SceneFile) -> CameraSpec {
    let pts: Vec<[f64; 2]> = file
        .body
        .iter()
        .filter_map(|b| b.place.xyz.map(|p| [p[0], p[1]]))
        .collect();
    let robot = [file.robot_start.base[0], file.robot_start.base[1]];
    let n = pts.len().max(1) as f64;
    let (cx, cy) = if pts.is_empty() {
        (robot[0], robot[1])
    } else {
        (
            pts.iter().map(|p| p[0]).sum::<f64>() / n,
            pts.iter().map(|p| p[1]).sum::<f64>() / n,
        )
    };
    let radius = pts
        .iter()
        .chain(std::iter::once(&robot))
        .map(|p| (p[0] - cx).hypot(p[1] - cy))
        .fold(1.0, f64::max);
    let (dx, dy) = (robot[0] - cx, robot[1] - cy);
    let len = dx.hypot(dy);
    let (ux, uy) = if len > 1e-6 {
        (dx / len, dy / len)
    } else {
        (1.0, 0.0)
    };
    let (sin, cos) = 30f64.to_radians().sin_cos();
    let (vx, vy) = (ux * cos - uy * sin, ux * sin + uy * cos);
    let d = radius * 1.4 + 1.2;
    CameraSpec {
        eye: Point::new(cx + d * vx, cy + d * vy, 0.8 + d * 0.9),
        target: Point::new(cx, cy, 0.6),
        up: Vec3::new(0.0, 0.0, 1.0),
        fov_y: 55f64.to_radians(),
        width: 1024,
        height: 640,
    }
}
