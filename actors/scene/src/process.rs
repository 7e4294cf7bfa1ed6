//! The scene actor's process: it owns the world state, answers every StateRequest with the
//! WorldState (relations as sentences and literals) and, when asked, a SceneImage first, and
//! takes each successful Executed as the new state.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use bus::BusError;
use bus::local::{LocalBus, LocalConfig, Waiter};
use world::{Scene, WorldState};

use crate::wire::{from_wire, with_relations};

/// The state after a message: a successful Executed replaces it, anything else keeps it.
pub fn step(scene: &Scene, state: &mut WorldState, executed: &schema::Executed) {
    if !executed.ok {
        return;
    }
    match from_wire(scene, &executed.world) {
        Ok(next) => *state = next,
        Err(e) => tracing::warn!(
            "scene: executed state of job {} refused: {e}",
            executed.job_id
        ),
    }
}

/// A send whose only shortfall is a subscriber that died (not cleaned up yet) is not fatal.
pub fn tolerate_dead(r: Result<(), BusError>) -> Result<(), BusError> {
    match r {
        Err(e @ BusError::NotDelivered { .. }) => {
            tracing::warn!("{e}");
            Ok(())
        }
        other => other,
    }
}

/// Draws the labelled image of a state: PNG bytes, width, height.
pub type Render<'a> = &'a dyn Fn(&WorldState) -> Option<(Vec<u8>, u32, u32)>;

/// Serves the scene until `stop`; `render` draws the labelled image (PNG, width, height);
/// `ready` is called once every port exists.
pub fn run(
    scene: &Scene,
    mut state: WorldState,
    config: &LocalConfig,
    render: Render<'_>,
    stop: &AtomicBool,
    ready: &mut dyn FnMut(),
) -> Result<(), BusError> {
    let bus = LocalBus::new(config, "scene")?;
    let requests = bus.subscriber::<schema::StateRequest>()?;
    let executed = bus.subscriber::<schema::Executed>()?;
    let states = bus.publisher::<schema::WorldState>()?;
    let images = bus.publisher::<schema::SceneImage>()?;
    let waiter = Waiter::new()?;
    let _a = waiter.attach(&requests)?;
    let _b = waiter.attach(&executed)?;
    ready();
    while !stop.load(Ordering::Relaxed) {
        // Executions first: a request that follows an execution must see its result.
        executed.drain_events()?;
        while let Some(e) = executed.try_recv()? {
            step(scene, &mut state, &e.decode()?);
        }
        requests.drain_events()?;
        while let Some(r) = requests.try_recv()? {
            let r = r.decode()?;
            if r.with_image
                && let Some((png, width, height)) = render(&state)
            {
                tolerate_dead(images.send(&schema::SceneImage {
                    request_id: r.request_id,
                    png,
                    width,
                    height,
                    annotation: r.annotation.clone(),
                }))?;
            }
            let mut w = with_relations(scene, &state);
            w.request_id = r.request_id;
            tolerate_dead(states.send(&w))?;
        }
        waiter.wait(Duration::from_millis(100), |_| {})?;
    }
    Ok(())
}
