//! Shared fixtures of the unit tests.

use std::path::PathBuf;

use world::Scene;

/// The chicken-soup kitchen.
pub fn kitchen() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/chicken-soup.toml");
    Scene::load(p).expect("chicken-soup loads")
}
