//! Points and boxes: a box's size from its text, a segment clipped at a
//! box's border, whether two segments cross.

use super::{ELEMENT_FONT, JUNCTION_FONT};
use crate::draw::{text, Scene};

/// A point in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Rightwards.
    pub x: f64,
    /// Downwards.
    pub y: f64,
}

impl From<(f64, f64)> for Point {
    fn from((x, y): (f64, f64)) -> Point {
        Point { x, y }
    }
}

impl Point {
    pub(super) fn add(self, other: Point, scale: f64) -> Point {
        Point {
            x: self.x + other.x * scale,
            y: self.y + other.y * scale,
        }
    }
}

/// An axis-aligned box: `min` is the top-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// The top-left corner.
    pub min: Point,
    /// The bottom-right corner.
    pub max: Point,
}

impl Rect {
    /// The box of half-size `hx` by `hy` around `center`.
    pub fn around(center: Point, hx: f64, hy: f64) -> Rect {
        Rect {
            min: Point {
                x: center.x - hx,
                y: center.y - hy,
            },
            max: Point {
                x: center.x + hx,
                y: center.y + hy,
            },
        }
    }

    /// Whether the two boxes share interior points.
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.min.x < other.max.x
            && other.min.x < self.max.x
            && self.min.y < other.max.y
            && other.min.y < self.max.y
    }

    /// Whether the segment from `a` to `b` passes through the box.
    pub fn hits_segment(&self, a: Point, b: Point) -> bool {
        clip(self, a, b).is_some_and(|(t0, t1)| t1 - t0 > 1e-9)
    }

    pub(super) fn grow(&self, by: f64) -> Rect {
        Rect {
            min: Point {
                x: self.min.x - by,
                y: self.min.y - by,
            },
            max: Point {
                x: self.max.x + by,
                y: self.max.y + by,
            },
        }
    }

    pub(super) fn shift(&self, dx: f64, dy: f64) -> Rect {
        Rect {
            min: Point {
                x: self.min.x + dx,
                y: self.min.y + dy,
            },
            max: Point {
                x: self.max.x + dx,
                y: self.max.y + dy,
            },
        }
    }

    pub(super) fn union(&self, other: &Rect) -> Rect {
        Rect {
            min: Point {
                x: self.min.x.min(other.min.x),
                y: self.min.y.min(other.min.y),
            },
            max: Point {
                x: self.max.x.max(other.max.x),
                y: self.max.y.max(other.max.y),
            },
        }
    }
}

/// The parameter interval `[t0, t1]` of the segment `a + t (b - a)`,
/// `t` in `[0, 1]`, inside the box (Liang-Barsky), if any.
pub(super) fn clip(rect: &Rect, a: Point, b: Point) -> Option<(f64, f64)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.x - rect.min.x),
        (dx, rect.max.x - a.x),
        (-dy, a.y - rect.min.y),
        (dy, rect.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Whether the segments `a`-`b` and `c`-`d` cross at a point inside both
/// (touching at an end or running along each other does not count).
pub(in crate::draw) fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let orient =
        |p: Point, q: Point, r: Point| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    let eps = 1e-9;
    ((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps))
        && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps))
}

/// The half-size of a node's body: its main label.
pub(super) fn body_half(scene: &Scene, node: usize) -> (f64, f64) {
    let data = &scene.nodes[node];
    if data.junction {
        let glyph = text::width(&data.label, JUNCTION_FONT);
        (glyph / 2.0 + 2.0, JUNCTION_FONT * 0.5 + 1.0)
    } else if data.instance {
        let width = text::width(&data.label, ELEMENT_FONT) + 16.0;
        (width / 2.0, ELEMENT_FONT * 0.5 + 8.0)
    } else {
        let width = text::width(&data.label, ELEMENT_FONT) + 6.0;
        (width / 2.0, ELEMENT_FONT * 0.5 + 3.0)
    }
}
