//! The study's figure in the layout of the paper's Fig. 4: six panels of grouped bars (variants
//! on the x axis, one bar per method), written as PNG and SVG from one layout.
//!
//! Drawn here rather than with `plotters`: its text rendering needs system font libraries
//! (fontconfig, freetype) that a fresh machine does not have; bars, lines and 8x8 bitmap text
//! are all this figure needs.

use image::{Rgba, RgbaImage};

use crate::summary::CellSummary;

/// Something to draw, in pixel coordinates (y down).
#[derive(Debug, Clone, PartialEq)]
enum Prim {
    Rect {
        x: f64,
        y: f64,
        w: f64,
        h: f64,
        rgb: [u8; 3],
    },
    Line {
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        rgb: [u8; 3],
    },
    Text {
        x: f64,
        y: f64,
        text: String,
        scale: u32,
        rgb: [u8; 3],
        centred: bool,
    },
}

/// Bar colours per method: blues for subgoals, oranges for actions, grey for pure TAMP.
fn colour(method_index: usize, label: &str) -> [u8; 3] {
    const SUBGOALS: [[u8; 3]; 3] = [[158, 202, 225], [66, 146, 198], [8, 81, 156]];
    const ACTIONS: [[u8; 3]; 3] = [[253, 208, 162], [253, 141, 60], [217, 72, 1]];
    let shade = method_index % 3;
    if label.starts_with("subgoals") {
        SUBGOALS[shade]
    } else if label.starts_with("actions") {
        ACTIONS[shade]
    } else {
        [120, 120, 120]
    }
}

struct Panel<'a> {
    title: &'a str,
    value: fn(&CellSummary) -> (f64, f64),
    percent: bool,
}

const PANELS: [Panel<'static>; 6] = [
    Panel {
        title: "a) task success",
        value: |c| (100.0 * c.success, 0.0),
        percent: true,
    },
    Panel {
        title: "b) task completion",
        value: |c| (100.0 * c.completion.mean, 100.0 * c.completion.std),
        percent: true,
    },
    Panel {
        title: "c) subproblems",
        value: |c| (c.subproblems.mean, c.subproblems.std),
        percent: false,
    },
    Panel {
        title: "d) solved subproblems",
        value: |c| (c.solved.mean, c.solved.std),
        percent: false,
    },
    Panel {
        title: "e) plan length",
        value: |c| (c.actions.mean, c.actions.std),
        percent: false,
    },
    Panel {
        title: "f) actions added by TAMP",
        value: |c| (c.inserted.mean, c.inserted.std),
        percent: false,
    },
];

const W: f64 = 1500.0;
const H: f64 = 900.0;

/// A rounded-up axis maximum with 5 ticks.
fn nice_max(v: f64) -> f64 {
    if v <= 0.0 {
        return 1.0;
    }
    let mag = 10f64.powf(v.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * mag >= v {
            return m * mag;
        }
    }
    10.0 * mag
}

fn layout(
    summaries: &[CellSummary],
    variants: &[String],
    methods: &[String],
    title: &str,
) -> Vec<Prim> {
    let mut p = Vec::new();
    let black = [30, 30, 30];
    p.push(Prim::Rect {
        x: 0.0,
        y: 0.0,
        w: W,
        h: H,
        rgb: [255, 255, 255],
    });
    p.push(Prim::Text {
        x: W / 2.0,
        y: 12.0,
        text: title.to_string(),
        scale: 2,
        rgb: black,
        centred: true,
    });
    let (pw, ph) = (W / 3.0, (H - 120.0) / 2.0);
    for (k, panel) in PANELS.iter().enumerate() {
        let (ox, oy) = ((k % 3) as f64 * pw, 40.0 + (k / 3) as f64 * ph);
        let (left, right, top, bottom) = (ox + 60.0, ox + pw - 15.0, oy + 30.0, oy + ph - 45.0);
        p.push(Prim::Text {
            x: (left + right) / 2.0,
            y: oy + 6.0,
            text: panel.title.to_string(),
            scale: 2,
            rgb: black,
            centred: true,
        });
        let value = |v: &str, m: &str| {
            summaries
                .iter()
                .find(|c| c.cell.variant == v && c.cell.method.label() == m)
                .map(|c| (panel.value)(c))
                .unwrap_or((0.0, 0.0))
        };
        let max = if panel.percent {
            100.0
        } else {
            let hi = variants
                .iter()
                .flat_map(|v| methods.iter().map(move |m| (v, m)))
                .map(|(v, m)| {
                    let (a, s) = value(v, m);
                    a + s
                })
                .fold(0.0, f64::max);
            nice_max(hi)
        };
        let y_of = |v: f64| bottom - (v / max).clamp(0.0, 1.0) * (bottom - top);
        for t in 0..=4 {
            let v = max * f64::from(t) / 4.0;
            let y = y_of(v);
            p.push(Prim::Line {
                x0: left,
                y0: y,
                x1: right,
                y1: y,
                rgb: [225, 225, 225],
            });
            let label = format!("{v:.2}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string();
            p.push(Prim::Text {
                x: left - 8.0 - 8.0 * label.len() as f64,
                y: y - 4.0,
                text: label,
                scale: 1,
                rgb: black,
                centred: false,
            });
        }
        p.push(Prim::Line {
            x0: left,
            y0: bottom,
            x1: right,
            y1: bottom,
            rgb: black,
        });
        p.push(Prim::Line {
            x0: left,
            y0: top,
            x1: left,
            y1: bottom,
            rgb: black,
        });
        let group = (right - left) / variants.len().max(1) as f64;
        let bar = group * 0.8 / methods.len().max(1) as f64;
        for (vi, v) in variants.iter().enumerate() {
            let gx = left + vi as f64 * group + group * 0.1;
            for (mi, m) in methods.iter().enumerate() {
                let (val, std) = value(v, m);
                let x = gx + mi as f64 * bar;
                let y = y_of(val);
                p.push(Prim::Rect {
                    x,
                    y,
                    w: bar - 1.0,
                    h: bottom - y,
                    rgb: colour(mi, m),
                });
                if std > 0.0 {
                    let cx = x + bar / 2.0;
                    p.push(Prim::Line {
                        x0: cx,
                        y0: y_of(val + std),
                        x1: cx,
                        y1: y_of((val - std).max(0.0)),
                        rgb: black,
                    });
                }
            }
            p.push(Prim::Text {
                x: left + (vi as f64 + 0.5) * group,
                y: bottom + 8.0,
                text: v.replace("obstacles", "obst"),
                scale: 1,
                rgb: black,
                centred: true,
            });
        }
    }
    // Legend.
    let mut x = 40.0;
    let y = H - 40.0;
    for (mi, m) in methods.iter().enumerate() {
        p.push(Prim::Rect {
            x,
            y,
            w: 18.0,
            h: 18.0,
            rgb: colour(mi, m),
        });
        p.push(Prim::Text {
            x: x + 24.0,
            y: y + 1.0,
            text: m.clone(),
            scale: 2,
            rgb: black,
            centred: false,
        });
        x += 34.0 + 16.0 * m.len() as f64;
    }
    p
}

fn put(img: &mut RgbaImage, x: i64, y: i64, rgb: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, Rgba([rgb[0], rgb[1], rgb[2], 255]));
    }
}

fn raster(prims: &[Prim]) -> RgbaImage {
    let mut img = RgbaImage::new(W as u32, H as u32);
    for prim in prims {
        match prim {
            Prim::Rect { x, y, w, h, rgb } => {
                for yy in (*y as i64)..((y + h) as i64) {
                    for xx in (*x as i64)..((x + w) as i64) {
                        put(&mut img, xx, yy, *rgb);
                    }
                }
            }
            Prim::Line {
                x0,
                y0,
                x1,
                y1,
                rgb,
            } => {
                let n = ((x1 - x0).abs().max((y1 - y0).abs()) as i64).max(1);
                for i in 0..=n {
                    let t = i as f64 / n as f64;
                    put(
                        &mut img,
                        (x0 + t * (x1 - x0)) as i64,
                        (y0 + t * (y1 - y0)) as i64,
                        *rgb,
                    );
                }
            }
            Prim::Text {
                x,
                y,
                text,
                scale,
                rgb,
                centred,
            } => {
                let s = i64::from(*scale);
                let width = 8 * s * text.chars().count() as i64;
                let x0 = if *centred {
                    *x as i64 - width / 2
                } else {
                    *x as i64
                };
                for (ci, ch) in text.chars().enumerate() {
                    let glyph = font8x8::legacy::BASIC_LEGACY
                        .get(ch as usize)
                        .copied()
                        .unwrap_or([0; 8]);
                    for (row, bits) in glyph.iter().enumerate() {
                        for col in 0..8 {
                            if bits & (1 << col) != 0 {
                                for dy in 0..s {
                                    for dx in 0..s {
                                        put(
                                            &mut img,
                                            x0 + (ci as i64 * 8 + col) * s + dx,
                                            *y as i64 + row as i64 * s + dy,
                                            *rgb,
                                        );
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    img
}

fn svg(prims: &[Prim]) -> String {
    let hex = |c: &[u8; 3]| format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\">\n"
    );
    for prim in prims {
        match prim {
            Prim::Rect { x, y, w, h, rgb } => {
                s.push_str(&format!("<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"{}\"/>\n", hex(rgb)));
            }
            Prim::Line {
                x0,
                y0,
                x1,
                y1,
                rgb,
            } => {
                s.push_str(&format!("<line x1=\"{x0:.1}\" y1=\"{y0:.1}\" x2=\"{x1:.1}\" y2=\"{y1:.1}\" stroke=\"{}\"/>\n", hex(rgb)));
            }
            Prim::Text {
                x,
                y,
                text,
                scale,
                rgb,
                centred,
            } => {
                let size = 8 * scale + 2;
                let anchor = if *centred { "middle" } else { "start" };
                let escaped = text
                    .replace('&', "&amp;")
                    .replace('<', "&lt;")
                    .replace('>', "&gt;");
                s.push_str(&format!(
                    "<text x=\"{x:.1}\" y=\"{:.1}\" font-family=\"monospace\" font-size=\"{size}\" text-anchor=\"{anchor}\" fill=\"{}\">{escaped}</text>\n",
                    y + f64::from(size) * 0.8,
                    hex(rgb)
                ));
            }
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The figure as (PNG image, SVG text).
pub fn figure(
    summaries: &[CellSummary],
    variants: &[String],
    methods: &[String],
    title: &str,
) -> (RgbaImage, String) {
    let prims = layout(summaries, variants, methods, title);
    (raster(&prims), svg(&prims))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_axis_maxima() {
        assert_eq!(nice_max(0.0), 1.0);
        assert_eq!(nice_max(7.3), 10.0);
        assert_eq!(nice_max(17.0), 20.0);
        assert_eq!(nice_max(2.1), 2.5);
    }
}
