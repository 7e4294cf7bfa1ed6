//! The scene file as written on disk (TOML); see `scenes/README.md` for the format.

use std::collections::BTreeMap;

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub robot: String,
    #[serde(default)]
    pub default_variant: Option<String>,
    pub robot_start: RobotStart,
    #[serde(default)]
    pub camera: Option<CameraFile>,
    #[serde(default)]
    pub body: Vec<BodyFile>,
    #[serde(default)]
    pub object: Vec<ObjectFile>,
    #[serde(default)]
    pub restrictions: BTreeMap<String, Vec<String>>,
    #[serde(default)]
    pub variant: BTreeMap<String, VariantFile>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotStart {
    pub base: [f64; 3],
    #[serde(default)]
    pub torso: Option<f64>,
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub eye: [f64; 3],
    pub target: [f64; 3],
    #[serde(default = "z_up")]
    pub up: [f64; 3],
    pub fov_y_deg: f64,
    pub width: u32,
    pub height: u32,
}

fn z_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlaceFile {
    #[serde(default)]
    pub xyz: Option<[f64; 3]>,
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    #[serde(default)]
    pub on: Option<String>,
    #[serde(default)]
    pub inside: Option<String>,
    #[serde(default)]
    pub at: Option<[f64; 2]>,
    #[serde(default)]
    pub yaw: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BodyFile {
    pub name: String,
    pub asset: String,
    #[serde(default)]
    pub movable: bool,
    #[serde(flatten)]
    pub place: PlaceFile,
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum RoleFile {
    Movable,
    Surface,
    Space,
    Region,
    Condiment,
    Lid,
    Food,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxFile {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SurfaceFile {
    pub min: [f64; 2],
    pub max: [f64; 2],
    pub z: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub name: String,
    pub body: String,
    #[serde(default)]
    pub link: Option<String>,
    #[serde(default)]
    pub roles: Vec<RoleFile>,
    #[serde(default)]
    pub space: Option<BoxFile>,
    #[serde(default)]
    pub surface: Option<SurfaceFile>,
    #[serde(default)]
    pub joint: Option<String>,
    #[serde(default)]
    pub kind: Option<super::JointSemantic>,
    #[serde(default)]
    pub handle: Option<String>,
    #[serde(default)]
    pub closed: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct VariantFile {
    #[serde(default)]
    pub arms: Option<Vec<String>>,
    #[serde(default)]
    pub joints: BTreeMap<String, f64>,
    #[serde(default)]
    pub jitter: BTreeMap<String, f64>,
    #[serde(default)]
    pub place: BTreeMap<String, PlaceFile>,
}
