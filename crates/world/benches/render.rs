//! Speed of the labelled-image renderer: the demo kitchen plus clutter, about 300
//! primitives, at 1024x768 (the size the scene actor sends to the VLM).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use world::render::{DrawItem, RenderOptions, render_labelled, render_panels};
use world::{Pose, Rgba, Shape, Vec3};

#[path = "../tests/common/kitchen.rs"]
#[allow(dead_code)]
mod kitchen;

/// The kitchen with jars, balls, boxes and sticks on the floor until there are `total` items.
fn cluttered(total: usize) -> (Vec<DrawItem>, Vec<world::render::Label>) {
    let k = kitchen::kitchen();
    let labels = kitchen::labels(
        &k,
        &[
            kitchen::Role::Movable,
            kitchen::Role::Joint,
            kitchen::Role::Surface,
        ],
    );
    let mut items = k.items;
    let mut i = 0usize;
    while items.len() < total {
        let (col, row) = ((i % 20) as f64, (i / 20) as f64);
        let shape = match i % 4 {
            0 => Shape::Cylinder {
                radius: 0.04,
                half_length: 0.08,
            },
            1 => Shape::Sphere { radius: 0.05 },
            2 => Shape::Box {
                half_extents: Vec3::new(0.04, 0.05, 0.06),
            },
            _ => Shape::Capsule {
                radius: 0.03,
                half_length: 0.06,
            },
        };
        let shade = 0.3 + 0.05 * (i % 10) as f32;
        items.push(DrawItem {
            shape,
            world_from_shape: Pose::translation(-0.5 + 0.18 * col, -1.2 + 0.15 * row, 0.09),
            color: Rgba::rgb(shade, 0.5, 1.0 - shade),
            label: None,
        });
        i += 1;
    }
    (items, labels)
}

fn bench_render(c: &mut Criterion) {
    let (items, labels) = cluttered(300);
    let camera = kitchen::camera(1024, 768);
    let mut group = c.benchmark_group("render_1024x768_300_primitives");
    group.sample_size(10);
    for supersample in [1, 2] {
        let options = RenderOptions {
            supersample,
            ..RenderOptions::default()
        };
        group.bench_function(format!("supersample_{supersample}"), |b| {
            b.iter(|| black_box(render_labelled(&camera, &items, &labels, &options)))
        });
    }
    // The scene actor's picture: one view, two annotation panels (Fig. 3).
    let panels = [labels.clone(), labels.clone()];
    let options = RenderOptions::default();
    group.bench_function("two_panels_supersample_2", |b| {
        b.iter(|| black_box(render_panels(&camera, &items, &panels, &options)))
    });
    group.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
