//! URDF → [`Model`], via urdf-rs.
//!
//! Only primitive geometry is used (box, cylinder, sphere, capsule). A link whose collision
//! geometry is a mesh loads when the same link also has primitive collision elements (those
//! are the fallback); otherwise loading fails with the file, line and link named, since a
//! planner that silently ignored a link would plan through it. Visual meshes are replaced by
//! the link's collision primitives.

use std::path::Path;

use nalgebra::{Translation3, Unit, UnitQuaternion};

use crate::error::{Error, Location, Result, line_of};
use crate::geometry::{Pose, Rgba, Shape, Vec3};
use crate::model::{Joint, JointId, JointKind, Link, LinkId, LinkShape, Mimic, Model};

/// Grey used for links without a colour.
const DEFAULT_COLOR: Rgba = Rgba([0.6, 0.6, 0.6, 1.0]);

/// Loads a URDF file.
pub fn load_file(path: impl AsRef<Path>) -> Result<Model> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load_str(&text, path)
}

/// Parses URDF text; `path` is only used in error messages.
pub fn load_str(text: &str, path: &Path) -> Result<Model> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        let mut message = e.to_string();
        let (mut line, mut column) = position_in_message(&message);
        if line.is_none()
            && let Some((l, c, what)) = first_nesting_error(text)
        {
            (line, column) = (Some(l), Some(c));
            message = format!("{message} ({what})");
        }
        Error::invalid(
            Location {
                path: path.to_path_buf(),
                line,
                column,
            },
            format!("malformed URDF: {message}"),
        )
    })?;
    from_urdf(&robot, text, path)
}

/// Pulls a `line N ... column M` / `N:M` position out of an XML parser message, if any.
fn position_in_message(message: &str) -> (Option<usize>, Option<usize>) {
    let lower = message.to_ascii_lowercase();
    let number_after = |key: &str| -> Option<usize> {
        let at = lower.find(key)? + key.len();
        let digits: String = lower[at..]
            .trim_start_matches([' ', ':'])
            .chars()
            .take_while(|c| c.is_ascii_digit())
            .collect();
        digits.parse().ok()
    };
    let line = number_after("line");
    let column = number_after("column").or_else(|| number_after("col"));
    if line.is_some() {
        return (line, column);
    }
    // RustyXML reports "N:M Message".
    let mut parts = message
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty());
    if let (Some(l), Some(c)) = (parts.next(), parts.next())
        && message.starts_with(|c: char| c.is_ascii_digit())
    {
        return (l.parse().ok(), c.parse().ok());
    }
    (None, None)
}

/// Finds the first tag that does not nest (the XML parser behind urdf-rs reports no position).
fn first_nesting_error(text: &str) -> Option<(usize, usize, String)> {
    let position = |at: usize| {
        let before = &text[..at];
        let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |n| n + 1) + 1;
        (line, column)
    };
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut i = 0;
    while let Some(rel) = text[i..].find('<') {
        let at = i + rel;
        let rest = &text[at..];
        let close_marker = if rest.starts_with("<!--") {
            "-->"
        } else if rest.starts_with("<![CDATA[") {
            "]]>"
        } else {
            ">"
        };
        let Some(end_rel) = rest.find(close_marker) else {
            let (l, c) = position(at);
            return Some((l, c, "tag is never closed".into()));
        };
        let tag = &rest[..end_rel];
        i = at + end_rel + close_marker.len();
        if close_marker != ">" || tag.starts_with("<?") || tag.starts_with("<!") {
            continue;
        }
        if let Some(name) = tag.strip_prefix("</") {
            let name = name.trim();
            match open.pop() {
                Some((expected, _)) if expected == name => {}
                Some((expected, _)) => {
                    let (l, c) = position(at);
                    return Some((
                        l,
                        c,
                        format!("found </{name}> where </{expected}> was expected"),
                    ));
                }
                None => {
                    let (l, c) = position(at);
                    return Some((l, c, format!("</{name}> closes nothing")));
                }
            }
        } else if !tag.ends_with('/') {
            let name: String = tag[1..]
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            open.push((name, at));
        }
    }
    open.pop().map(|(name, at)| {
        let (l, c) = position(at);
        (l, c, format!("<{name}> is never closed"))
    })
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

/// The primitive for a URDF geometry, or `None` for a mesh.
fn shape_of(g: &urdf_rs::Geometry) -> Option<Shape> {
    match *g {
        urdf_rs::Geometry::Box { ref size } => Some(Shape::Box {
            half_extents: Vec3::new(size.0[0], size.0[1], size.0[2]) * 0.5,
        }),
        urdf_rs::Geometry::Cylinder { radius, length } => Some(Shape::Cylinder {
            radius,
            half_length: length * 0.5,
        }),
        urdf_rs::Geometry::Capsule { radius, length } => Some(Shape::Capsule {
            radius,
            half_length: length * 0.5,
        }),
        urdf_rs::Geometry::Sphere { radius } => Some(Shape::Sphere { radius }),
        urdf_rs::Geometry::Mesh { .. } => None,
    }
}

fn valid_shape(s: &Shape) -> bool {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    match *s {
        Shape::Box { half_extents } => half_extents.iter().all(|&v| positive(v)),
        Shape::Cylinder {
            radius,
            half_length,
        }
        | Shape::Capsule {
            radius,
            half_length,
        } => positive(radius) && half_length.is_finite() && half_length >= 0.0,
        Shape::Sphere { radius } => positive(radius),
    }
}

fn color_of(robot: &urdf_rs::Robot, m: Option<&urdf_rs::Material>) -> Option<Rgba> {
    let m = m?;
    let c = m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
        // A named reference to a top-level material.
        robot
            .materials
            .iter()
            .find(|g| g.name == m.name)
            .and_then(|g| g.color.as_ref().map(|c| c.rgba.0))
    })?;
    Some(Rgba([c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32]))
}

fn from_urdf(robot: &urdf_rs::Robot, text: &str, path: &Path) -> Result<Model> {
    let at_link = |name: &str| Location::line(path, line_of(text, &format!("name=\"{name}\"")));
    let mut links = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        if links.iter().any(|k: &Link| k.name == l.name) {
            return Err(Error::invalid(
                at_link(&l.name),
                format!("link `{}` is defined twice", l.name),
            ));
        }
        let mut color = None;
        let mut visuals = Vec::new();
        let mut visual_mesh = false;
        for v in &l.visual {
            let c = color_of(robot, v.material.as_ref()).unwrap_or(DEFAULT_COLOR);
            color.get_or_insert(c);
            match shape_of(&v.geometry) {
                Some(shape) if valid_shape(&shape) => visuals.push(LinkShape {
                    shape,
                    link_from_shape: pose_of(&v.origin),
                    color: c,
                }),
                Some(_) => {
                    return Err(Error::invalid(
                        at_link(&l.name),
                        format!(
                            "link `{}`: a visual primitive has a zero or negative size",
                            l.name
                        ),
                    ));
                }
                None => visual_mesh = true,
            }
        }
        let color = color.unwrap_or(DEFAULT_COLOR);
        let mut collisions = Vec::new();
        let mut meshes = Vec::new();
        for c in &l.collision {
            match shape_of(&c.geometry) {
                Some(shape) if valid_shape(&shape) => collisions.push(LinkShape {
                    shape,
                    link_from_shape: pose_of(&c.origin),
                    color,
                }),
                Some(_) => {
                    return Err(Error::invalid(
                        at_link(&l.name),
                        format!(
                            "link `{}`: a collision primitive has a zero or negative size",
                            l.name
                        ),
                    ));
                }
                None => {
                    if let urdf_rs::Geometry::Mesh { filename, .. } = &c.geometry {
                        meshes.push(filename.clone());
                    }
                }
            }
        }
        if !meshes.is_empty() && collisions.is_empty() {
            let mesh = &meshes[0];
            return Err(Error::invalid(
                Location::line(path, line_of(text, mesh).or(at_link(&l.name).line)),
                format!(
                    "link `{}`: collision mesh `{mesh}` is not supported and the link has no \
                     primitive collision element to fall back on; add a <collision> with a box, \
                     cylinder, sphere or capsule that covers the mesh",
                    l.name
                ),
            ));
        }
        if visual_mesh && visuals.is_empty() {
            visuals = collisions.clone();
        }
        links.push(Link {
            name: l.name.clone(),
            parent_joint: None,
            visuals,
            collisions,
        });
    }
    let names: Vec<String> = links.iter().map(|l| l.name.clone()).collect();
    let link_id = |name: &str, joint: &str| -> Result<LinkId> {
        names
            .iter()
            .position(|l| l == name)
            .map(LinkId)
            .ok_or_else(|| {
                Error::invalid(
                    Location::line(path, line_of(text, &format!("name=\"{joint}\""))),
                    format!("joint `{joint}` names link `{name}`, which is not defined"),
                )
            })
    };
    let mut joints = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let at = Location::line(path, line_of(text, &format!("name=\"{}\"", j.name)));
        let parent = link_id(&j.parent.link, &j.name)?;
        let child = link_id(&j.child.link, &j.name)?;
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(Error::invalid(
                    at,
                    format!(
                        "joint `{}` has type {other:?}, which is not supported; use revolute, \
                         continuous, prismatic or fixed (a planar base is two prismatic joints \
                         and one continuous joint through dummy links)",
                        j.name
                    ),
                ));
            }
        };
        let a = Vec3::new(j.axis.xyz.0[0], j.axis.xyz.0[1], j.axis.xyz.0[2]);
        let axis = Unit::try_new(a, 1e-9).ok_or_else(|| {
            Error::invalid(at.clone(), format!("joint `{}` has a zero axis", j.name))
        })?;
        let (lower, upper) = match kind {
            JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            JointKind::Fixed => (0.0, 0.0),
            _ => (j.limit.lower, j.limit.upper),
        };
        if lower > upper || lower.is_nan() || upper.is_nan() {
            return Err(Error::invalid(
                at,
                format!(
                    "joint `{}`: lower limit {lower} is above upper limit {upper}",
                    j.name
                ),
            ));
        }
        if links[child.0].parent_joint.is_some() {
            return Err(Error::invalid(
                at,
                format!("link `{}` has two parent joints", j.child.link),
            ));
        }
        links[child.0].parent_joint = Some(JointId(joints.len()));
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            parent_from_joint: pose_of(&j.origin),
            axis,
            lower,
            upper,
            mimic: None,
            dof: None,
        });
    }
    for (i, j) in robot.joints.iter().enumerate() {
        if let Some(m) = &j.mimic {
            let master = joints
                .iter()
                .position(|k| k.name == m.joint)
                .ok_or_else(|| {
                    Error::invalid(
                        Location::line(path, line_of(text, &format!("name=\"{}\"", j.name))),
                        format!("joint `{}` mimics unknown joint `{}`", j.name, m.joint),
                    )
                })?;
            joints[i].mimic = Some(Mimic {
                master: JointId(master),
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            });
        }
    }
    Model::new(robot.name.clone(), links, joints)
        .map_err(|e| Error::invalid(Location::file(path), e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARM: &str = r#"<robot name="arm">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="upper"><collision><origin xyz="0.25 0 0"/><geometry><capsule radius="0.05" length="0.4"/></geometry></collision></link>
  <link name="tool"/>
  <link name="finger"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="fixed"><parent link="upper"/><child link="tool"/><origin xyz="0.5 0 0"/></joint>
  <joint name="slide" type="prismatic"><parent link="upper"/><child link="finger"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="shoulder" multiplier="0.05"/></joint>
</robot>"#;

    #[test]
    fn loads_tree_and_primitives() {
        let m = load_str(ARM, Path::new("arm.urdf")).expect("loads");
        assert_eq!(m.links.len(), 4);
        assert_eq!(m.dof_count(), 1);
        let upper = m.link_id("upper").expect("link");
        assert!(matches!(
            m.link(upper).collisions[0].shape,
            Shape::Capsule { radius, half_length } if radius == 0.05 && half_length == 0.2
        ));
        let poses = m.forward_kinematics(&[std::f64::consts::FRAC_PI_2], &Pose::identity());
        let tool = m.link_id("tool").expect("tool");
        let p = poses[tool.0].translation.vector;
        assert!((p - Vec3::new(0.0, 0.5, 0.1)).norm() < 1e-12, "{p}");
        let finger = m.joint_id("slide").expect("slide");
        assert!((m.joint_value(&[1.0], finger) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn mesh_without_fallback_names_link_and_line() {
        let text = ARM.replace(
            r#"<capsule radius="0.05" length="0.4"/>"#,
            r#"<mesh filename="upper.stl"/>"#,
        );
        let err = load_str(&text, Path::new("arm.urdf")).expect_err("mesh");
        let msg = err.to_string();
        assert!(msg.contains("arm.urdf:3"), "{msg}");
        assert!(
            msg.contains("`upper`") && msg.contains("upper.stl"),
            "{msg}"
        );
    }

    #[test]
    fn malformed_xml_names_file() {
        let err = load_str(
            "<robot name=\"x\"><link name=\"a\"></robot>",
            Path::new("bad.urdf"),
        )
        .expect_err("malformed");
        assert!(err.to_string().starts_with("bad.urdf"), "{err}");
    }

    #[test]
    fn unknown_link_in_joint_is_reported() {
        let text = ARM.replace(r#"<child link="tool"/>"#, r#"<child link="tol"/>"#);
        let err = load_str(&text, Path::new("arm.urdf")).expect_err("unknown");
        assert!(err.to_string().contains("`tol`"), "{err}");
    }

    #[test]
    fn limits_are_checked() {
        let m = load_str(ARM, Path::new("arm.urdf")).expect("loads");
        assert!(m.check_configuration(&[0.5]).is_ok());
        assert!(matches!(
            m.check_configuration(&[1.5]),
            Err(Error::OutOfLimits { .. })
        ));
        assert!(m.check_configuration(&[0.5, 0.1]).is_err());
    }
}
