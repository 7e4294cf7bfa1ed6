//! A kitchen-like arrangement of primitives, laid out like the paper's chicken-soup scene:
//! a fridge with its door open (chicken leg on the shelf), a wall cabinet with open doors
//! (salt and pepper inside), counters, a stove with two burners and knobs, a sink with a
//! pot in it and a faucet, and the pot lid on the left counter.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Translation3, UnitQuaternion};
use world::render::{Camera, DrawItem, Label, label_color};
use world::{Point, Pose, Rgba, Shape, Vec3};

/// What a named part is to the planner (decides which panel shows it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Movable,
    Joint,
    Surface,
    Space,
}

/// The scene: shapes plus the named parts they belong to.
pub struct Kitchen {
    pub items: Vec<DrawItem>,
    pub names: Vec<(u32, &'static str, Role)>,
}

const WOOD: Rgba = Rgba::rgb(0.72, 0.56, 0.38);
const TOP: Rgba = Rgba::rgb(0.88, 0.87, 0.84);
const WHITE: Rgba = Rgba::rgb(0.94, 0.94, 0.95);
const STEEL: Rgba = Rgba::rgb(0.62, 0.64, 0.68);
const DARK: Rgba = Rgba::rgb(0.18, 0.18, 0.20);

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose::translation(x, y, z)
}

fn yawed(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

impl Kitchen {
    fn new() -> Kitchen {
        Kitchen {
            items: Vec::new(),
            names: Vec::new(),
        }
    }

    /// Registers a named part and returns its label id.
    fn name(&mut self, name: &'static str, role: Role) -> u32 {
        let id = self.names.len() as u32 + 1;
        self.names.push((id, name, role));
        id
    }

    fn add(&mut self, shape: Shape, pose: Pose, color: Rgba, label: Option<u32>) {
        self.items.push(DrawItem {
            shape,
            world_from_shape: pose,
            color,
            label,
        });
    }

    /// An axis-aligned box from its min and max corners.
    fn slab(&mut self, min: [f64; 3], max: [f64; 3], color: Rgba, label: Option<u32>) {
        let half = Vec3::new(max[0] - min[0], max[1] - min[1], max[2] - min[2]) / 2.0;
        let pose = at(
            (min[0] + max[0]) / 2.0,
            (min[1] + max[1]) / 2.0,
            (min[2] + max[2]) / 2.0,
        );
        self.add(Shape::Box { half_extents: half }, pose, color, label);
    }

    /// A door panel hinged at (hx, hy) about z, `width` long, `yaw` from +x.
    #[allow(clippy::too_many_arguments)]
    fn door(&mut self, hx: f64, hy: f64, z: [f64; 2], width: f64, yaw: f64, color: Rgba, id: u32) {
        let (s, c) = yaw.sin_cos();
        let thick = 0.025;
        let (cx, cy) = (hx + c * width / 2.0, hy + s * width / 2.0);
        let mid = (z[0] + z[1]) / 2.0;
        self.add(
            Shape::Box {
                half_extents: Vec3::new(width / 2.0, thick, (z[1] - z[0]) / 2.0),
            },
            yawed(cx, cy, mid, yaw),
            color,
            Some(id),
        );
        // Handle near the free edge, on the face that points out when closed (-y).
        let (fx, fy) = (hx + c * (width - 0.06), hy + s * (width - 0.06));
        let (nx, ny) = (s * 0.05, -c * 0.05);
        self.add(
            Shape::Capsule {
                radius: 0.012,
                half_length: 0.12,
            },
            at(fx + nx, fy + ny, mid),
            STEEL,
            Some(id),
        );
    }
}

/// The demo kitchen.
pub fn kitchen() -> Kitchen {
    let mut k = Kitchen::new();
    // Room: back wall and a skirting line.
    k.slab(
        [-1.6, 1.0, 0.0],
        [3.8, 1.06, 2.6],
        Rgba::rgb(0.93, 0.90, 0.82),
        None,
    );

    // Fridge: a shell open at the front, shelf inside, door swung open to the front-left.
    let (fx0, fx1, fy0, fy1, fh) = (-1.0, -0.15, 0.3, 1.0, 1.8);
    k.slab([fx0, fy0, 0.0], [fx0 + 0.04, fy1, fh], WHITE, None);
    k.slab([fx1 - 0.04, fy0, 0.0], [fx1, fy1, fh], WHITE, None);
    k.slab(
        [fx0, fy1 - 0.04, 0.0],
        [fx1, fy1, fh],
        Rgba::rgb(0.85, 0.87, 0.9),
        None,
    );
    k.slab([fx0, fy0, fh - 0.04], [fx1, fy1, fh], WHITE, None);
    k.slab([fx0, fy0, 0.0], [fx1, fy1, 0.12], WHITE, None);
    let shelf = k.name("fridge-shelf", Role::Surface);
    k.slab(
        [fx0 + 0.04, fy0 + 0.02, 0.98],
        [fx1 - 0.04, fy1 - 0.04, 1.0],
        Rgba::rgb(0.7, 0.85, 0.95),
        Some(shelf),
    );
    k.slab(
        [fx0 + 0.04, fy0 + 0.02, 0.5],
        [fx1 - 0.04, fy1 - 0.04, 0.52],
        Rgba::rgb(0.7, 0.85, 0.95),
        None,
    );
    let fridge_door = k.name("fridge-door", Role::Joint);
    k.door(
        fx0,
        fy0 - 0.03,
        [0.0, fh],
        fx1 - fx0,
        -1.75,
        WHITE,
        fridge_door,
    );
    let chicken = k.name("chicken-leg", Role::Movable);
    let leg = Pose::from_parts(
        Translation3::new(-0.62, 0.62, 1.04),
        UnitQuaternion::from_euler_angles(0.0, FRAC_PI_2, 0.3),
    );
    let meat = Rgba::rgb(0.85, 0.55, 0.35);
    k.add(
        Shape::Capsule {
            radius: 0.03,
            half_length: 0.07,
        },
        leg,
        Rgba::rgb(0.95, 0.9, 0.8),
        Some(chicken),
    );
    k.add(
        Shape::Sphere { radius: 0.055 },
        leg * at(0.0, 0.0, 0.1),
        meat,
        Some(chicken),
    );

    // Base cabinets with counter tops; the right one has the sink cut out.
    let (cy0, cy1, ch) = (0.4, 1.0, 0.86);
    let left = k.name("left-counter", Role::Surface);
    k.slab([0.0, cy0, 0.0], [1.3, cy1, ch], WOOD, None);
    k.slab([-0.02, cy0 - 0.02, ch], [1.3, cy1, 0.9], TOP, Some(left));
    let right = k.name("right-counter", Role::Surface);
    let (sx0, sx1, sy0, sy1) = (2.6, 3.1, 0.5, 0.9);
    // The right base cabinet is hollowed above z = 0.74 where the basin sits.
    k.slab([2.3, cy0, 0.0], [sx0, cy1, ch], WOOD, None);
    k.slab([sx1, cy0, 0.0], [3.5, cy1, ch], WOOD, None);
    k.slab([sx0, cy0, 0.0], [sx1, sy0, ch], WOOD, None);
    k.slab([sx0, sy1, 0.0], [sx1, cy1, ch], WOOD, None);
    k.slab([sx0, sy0, 0.0], [sx1, sy1, 0.74], WOOD, None);
    k.slab([2.3, cy0 - 0.02, ch], [sx0, cy1, 0.9], TOP, Some(right));
    k.slab([sx1, cy0 - 0.02, ch], [3.52, cy1, 0.9], TOP, Some(right));
    k.slab([sx0, cy0 - 0.02, ch], [sx1, sy0, 0.9], TOP, Some(right));
    k.slab([sx0, sy1, ch], [sx1, cy1, 0.9], TOP, Some(right));
    // Door fronts on the base cabinets (lines between them read as cupboards).
    for x in [0.02, 0.66, 2.32, 2.92] {
        k.slab(
            [x, cy0 - 0.015, 0.1],
            [x + 0.6, cy0, 0.82],
            Rgba::rgb(0.78, 0.62, 0.44),
            None,
        );
    }

    // Sink basin below the cut-out, faucet behind it.
    let sink = k.name("sink-bottom", Role::Surface);
    k.slab([sx0, sy0, 0.74], [sx1, sy1, 0.76], STEEL, Some(sink));
    k.slab([sx0, sy0, 0.76], [sx1, sy0 + 0.01, ch], STEEL, None);
    k.slab([sx0, sy1 - 0.01, 0.76], [sx1, sy1, ch], STEEL, None);
    k.slab([sx0, sy0, 0.76], [sx0 + 0.01, sy1, ch], STEEL, None);
    k.slab([sx1 - 0.01, sy0, 0.76], [sx1, sy1, ch], STEEL, None);
    let (fx, fy) = ((sx0 + sx1) / 2.0, 0.95);
    k.add(
        Shape::Cylinder {
            radius: 0.02,
            half_length: 0.15,
        },
        at(fx, fy, 1.05),
        STEEL,
        None,
    );
    let spout = Pose::from_parts(
        Translation3::new(fx, fy - 0.1, 1.2),
        UnitQuaternion::from_euler_angles(FRAC_PI_2, 0.0, 0.0),
    );
    k.add(
        Shape::Cylinder {
            radius: 0.018,
            half_length: 0.1,
        },
        spout,
        STEEL,
        None,
    );
    let faucet = k.name("faucet-handle", Role::Joint);
    let lever = Pose::from_parts(
        Translation3::new(fx + 0.08, fy - 0.02, 1.0),
        UnitQuaternion::from_euler_angles(0.0, 0.4, 0.0),
    );
    k.add(
        Shape::Capsule {
            radius: 0.012,
            half_length: 0.05,
        },
        lever,
        Rgba::rgb(0.4, 0.4, 0.45),
        Some(faucet),
    );

    // Pot in the sink: steel body, dark interior disc as its bottom surface, two handles.
    let pot = k.name("pot-body", Role::Movable);
    let pot_bottom = k.name("pot-bottom", Role::Surface);
    let (px, py, pz) = (fx, 0.7, 0.76 + 0.09);
    let pot_color = Rgba::rgb(0.55, 0.58, 0.66);
    k.add(
        Shape::Cylinder {
            radius: 0.13,
            half_length: 0.09,
        },
        at(px, py, pz),
        pot_color,
        Some(pot),
    );
    k.add(
        Shape::Cylinder {
            radius: 0.115,
            half_length: 0.002,
        },
        at(px, py, pz + 0.09),
        Rgba::rgb(0.22, 0.23, 0.27),
        Some(pot_bottom),
    );
    for side in [-1.0, 1.0] {
        k.add(
            Shape::Box {
                half_extents: Vec3::new(0.03, 0.015, 0.01),
            },
            at(px + side * 0.155, py, pz + 0.07),
            DARK,
            Some(pot),
        );
    }

    // Stove between the counters: two burners on top, two knobs on the front.
    k.slab(
        [1.3, cy0, 0.0],
        [2.3, cy1, 0.88],
        Rgba::rgb(0.82, 0.82, 0.84),
        None,
    );
    k.slab([1.3, cy0 - 0.02, 0.88], [2.3, cy1, 0.9], DARK, None);
    let burner_color = Rgba::rgb(0.45, 0.12, 0.1);
    for (name, x) in [("left-stove", 1.55), ("right-stove", 2.05)] {
        let id = k.name(name, Role::Surface);
        k.add(
            Shape::Cylinder {
                radius: 0.12,
                half_length: 0.008,
            },
            at(x, 0.7, 0.908),
            burner_color,
            Some(id),
        );
    }
    for (name, x) in [("left-knob", 1.55), ("right-knob", 2.05)] {
        let id = k.name(name, Role::Joint);
        let knob = Pose::from_parts(
            Translation3::new(x, cy0 - 0.02, 0.78),
            UnitQuaternion::from_euler_angles(FRAC_PI_2, 0.0, 0.0),
        );
        k.add(
            Shape::Cylinder {
                radius: 0.035,
                half_length: 0.02,
            },
            knob,
            DARK,
            Some(id),
        );
    }

    // Pot lid on the left counter.
    let lid = k.name("pot-lid", Role::Movable);
    k.add(
        Shape::Cylinder {
            radius: 0.14,
            half_length: 0.008,
        },
        at(0.85, 0.65, 0.908),
        pot_color,
        Some(lid),
    );
    k.add(
        Shape::Sphere { radius: 0.022 },
        at(0.85, 0.65, 0.93),
        DARK,
        Some(lid),
    );

    // Wall cabinet with both doors open; salt and pepper inside.
    let (wx0, wx1, wy0, wy1, wz0, wz1) = (0.15, 1.15, 0.62, 1.0, 1.4, 2.0);
    let cabinet = k.name("cabinet", Role::Space);
    k.slab([wx0, wy0, wz0], [wx0 + 0.03, wy1, wz1], WOOD, Some(cabinet));
    k.slab([wx1 - 0.03, wy0, wz0], [wx1, wy1, wz1], WOOD, Some(cabinet));
    k.slab([wx0, wy0, wz1 - 0.03], [wx1, wy1, wz1], WOOD, Some(cabinet));
    k.slab([wx0, wy0, wz0], [wx1, wy1, wz0 + 0.03], WOOD, Some(cabinet));
    k.slab(
        [wx0, wy1 - 0.03, wz0],
        [wx1, wy1, wz1],
        Rgba::rgb(0.62, 0.48, 0.32),
        Some(cabinet),
    );
    let half = (wx1 - wx0) / 2.0;
    let door_color = Rgba::rgb(0.78, 0.62, 0.44);
    let ldoor = k.name("cabinet-left-door", Role::Joint);
    k.door(wx0, wy0 - 0.03, [wz0, wz1], half, -1.8, door_color, ldoor);
    let rdoor = k.name("cabinet-right-door", Role::Joint);
    k.door(
        wx1,
        wy0 - 0.03,
        [wz0, wz1],
        half,
        std::f64::consts::PI + 1.8,
        door_color,
        rdoor,
    );
    for (name, x, color) in [
        ("salt-shaker", 0.45, Rgba::rgb(0.97, 0.97, 0.97)),
        ("pepper-shaker", 0.8, Rgba::rgb(0.15, 0.12, 0.1)),
    ] {
        let id = k.name(name, Role::Movable);
        k.add(
            Shape::Cylinder {
                radius: 0.028,
                half_length: 0.055,
            },
            at(x, 0.8, wz0 + 0.03 + 0.055),
            color,
            Some(id),
        );
        k.add(
            Shape::Sphere { radius: 0.028 },
            at(x, 0.8, wz0 + 0.03 + 0.11),
            Rgba::rgb(0.7, 0.7, 0.72),
            Some(id),
        );
    }
    k
}

/// The labels of the parts whose role is in `roles`, each in its own colour.
pub fn labels(k: &Kitchen, roles: &[Role]) -> Vec<Label> {
    k.names
        .iter()
        .filter(|(_, _, role)| roles.contains(role))
        .enumerate()
        .map(|(i, (id, name, _))| Label {
            id: *id,
            text: (*name).to_string(),
            color: label_color(i),
        })
        .collect()
}

/// A camera in front of the kitchen, a little above head height.
pub fn camera(width: u32, height: u32) -> Camera {
    Camera::look_at(
        Point::new(0.9, -2.7, 2.9),
        Point::new(0.9, 0.5, 0.95),
        Vec3::z(),
        0.9,
        width,
        height,
    )
    .expect("the demo camera is valid")
}
