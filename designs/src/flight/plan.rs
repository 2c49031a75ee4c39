//! The flight plan of section 6.4 as lines and arcs in the x–y (north–east)
//! plane, with switching conditions.
//!
//! Geometry (NED: x north, y east; altitudes positive up). Start at the origin,
//! heading north, altitude 30 m, airspeed 26 m/s (trimmed level flight).
//!
//! | # | sector | path | switch when |
//! |---|---|---|---|
//! | 1 | climb 30 → 60 m at 12 m/s, 26 m/s | line x-axis, heading 0° | along-track 400 m |
//! | 2 | accelerate to 42 m/s | same line | along-track 1400 m |
//! | 3 | 180° right turn, R = 200 m (φ ≈ 43°) | arc, centre (1400, 200), clockwise | swept 180° |
//! | 4 | 180° roll to inverted | line heading 180° from (1400, 400) | along-track 400 m |
//! | 5 | 180° inverted turn, R = 200 m (φ ≈ 137°) | arc, centre (1000, 600), counter-clockwise | swept 180° |
//! | 6 | resume level flight (roll back to 0°) | line heading 0° from (1000, 800) | along-track 600 m |
//! | 7a | 270° right turn, R = 110 m (φ ≈ 60°) | arc, centre (1600, 910), clockwise | swept 270° |
//! | 7b | 270° left turn, R = 110 m (φ ≈ −60°) | arc, centre (1380, 910), counter-clockwise | swept 270° |
//! | 8 | level run-out | line heading 0° from (1380, 1020) | along-track 250 m |
//!
//! Every sector starts where the previous one ends, tangent to it (a continuous,
//! once-differentiable path); the two 270° circles touch at (1490, 910), so
//! sector 7 is a figure of eight ending on a northbound line. The inverted turn
//! at φ ≈ 137° is a *left* turn: with the lift vector pointing down-inside
//! (negative α), a bank of 180° − 43° turns the aircraft to the left of its track.

use core::f64::consts::{FRAC_PI_2, PI};

/// Roll attitude flown on a segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Roll {
    /// Upright (lift up, α > 0).
    Upright,
    /// Inverted (lift from negative α).
    Inverted,
}

/// A path segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// Straight line from `p0` with heading `chi` (rad) of length `length` (m).
    Line {
        /// Start point (north, east).
        p0: [f64; 2],
        /// Course (rad, from north, clockwise).
        chi: f64,
        /// Length (m).
        length: f64,
    },
    /// Circular arc about `center` of radius `radius`; `dir = +1` clockwise seen
    /// from above (right turn), `−1` counter-clockwise; sweep angle `sweep` (rad).
    Arc {
        /// Centre (north, east).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
        /// +1 right turn, −1 left turn.
        dir: f64,
        /// Radial angle of the start point (rad, atan2(east, north) from the centre).
        eta0: f64,
        /// Angle swept before switching (rad).
        sweep: f64,
    },
}

/// One sector of the flight plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sector {
    /// Short label.
    pub name: &'static str,
    /// Path.
    pub segment: Segment,
    /// Roll attitude.
    pub roll: Roll,
    /// Airspeed reference (m/s).
    pub vd: f64,
    /// Altitude reference (m).
    pub hd: f64,
}

/// A flight plan: sectors flown in order.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightPlan {
    /// Sectors.
    pub sectors: Vec<Sector>,
    /// Initial altitude (m).
    pub h0: f64,
    /// Initial airspeed (m/s).
    pub v0: f64,
    /// Climb rate of the first sector (m/s), for the planned altitude profile.
    pub climb_rate: f64,
}

/// Wraps an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = (a + PI).rem_euclid(2.0 * PI) - PI;
    if x <= -PI {
        x += 2.0 * PI;
    }
    x
}

impl FlightPlan {
    /// Section 6.4's seven sectors (see the module docs for the geometry).
    pub fn paper() -> Self {
        let line = |p0: [f64; 2], chi: f64, length: f64| Segment::Line { p0, chi, length };
        let arc = |center: [f64; 2], radius: f64, dir: f64, eta0: f64, deg: f64| Segment::Arc {
            center,
            radius,
            dir,
            eta0,
            sweep: deg.to_radians(),
        };
        let up = Roll::Upright;
        let inv = Roll::Inverted;
        let s = |name, segment, roll, vd| Sector {
            name,
            segment,
            roll,
            vd,
            hd: 60.0,
        };
        FlightPlan {
            h0: 30.0,
            v0: 26.0,
            climb_rate: 12.0,
            sectors: vec![
                s("1 climb", line([0.0, 0.0], 0.0, 400.0), up, 26.0),
                s("2 accelerate", line([400.0, 0.0], 0.0, 1000.0), up, 42.0),
                s(
                    "3 turn R200",
                    arc([1400.0, 200.0], 200.0, 1.0, -FRAC_PI_2, 180.0),
                    up,
                    42.0,
                ),
                s("4 roll 180", line([1400.0, 400.0], PI, 400.0), inv, 42.0),
                s(
                    "5 inverted turn",
                    arc([1000.0, 600.0], 200.0, -1.0, -FRAC_PI_2, 180.0),
                    inv,
                    42.0,
                ),
                s("6 level", line([1000.0, 800.0], 0.0, 600.0), up, 42.0),
                s(
                    "7a turn R110",
                    arc([1600.0, 910.0], 110.0, 1.0, -FRAC_PI_2, 270.0),
                    up,
                    42.0,
                ),
                s(
                    "7b turn R110",
                    arc([1380.0, 910.0], 110.0, -1.0, 0.0, 270.0),
                    up,
                    42.0,
                ),
                s("8 run-out", line([1380.0, 1020.0], 0.0, 250.0), up, 42.0),
            ],
        }
    }

    /// A plan made of sectors `range` of [`FlightPlan::paper`], starting on the
    /// first one's path at its airspeed (used by the single-sector scenarios).
    pub fn paper_sectors(range: core::ops::Range<usize>) -> Option<Self> {
        let p = Self::paper();
        let sectors: Vec<Sector> = p.sectors.get(range.clone())?.to_vec();
        if sectors.is_empty() {
            return None;
        }
        let (h0, v0) = if range.start == 0 {
            (p.h0, p.v0)
        } else {
            (sectors[0].hd, p.sectors[range.start - 1].vd)
        };
        Some(Self {
            sectors,
            h0,
            v0,
            climb_rate: p.climb_rate,
        })
    }

    /// Points on the planned path (for plots), `n` per sector: north, east,
    /// altitude. The altitude climbs from `h0` at the climb rate (flight-path
    /// angle asin(rate / v0)) until it reaches the sector's `hd`.
    pub fn polyline(&self, n: usize) -> Vec<[f64; 3]> {
        let slope = (self.climb_rate / self.v0.max(1.0))
            .clamp(0.0, 1.0)
            .asin()
            .tan();
        let mut out = Vec::new();
        let mut dist = 0.0;
        for s in &self.sectors {
            let len = match s.segment {
                Segment::Line { length, .. } => length,
                Segment::Arc { radius, sweep, .. } => radius * sweep,
            };
            for k in 0..=n {
                let f = k as f64 / n.max(1) as f64;
                let p = s.segment.point_at(f);
                let d = dist + f * len;
                let h = if self.h0 < s.hd {
                    (self.h0 + slope * d).min(s.hd)
                } else {
                    (self.h0 - slope * d).max(s.hd)
                };
                out.push([p[0], p[1], h]);
            }
            dist += len;
        }
        out
    }
}

impl Segment {
    /// Point at fraction `f ∈ [0, 1]` of the segment.
    pub fn point_at(&self, f: f64) -> [f64; 2] {
        match *self {
            Segment::Line { p0, chi, length } => [
                p0[0] + f * length * chi.cos(),
                p0[1] + f * length * chi.sin(),
            ],
            Segment::Arc {
                center,
                radius,
                dir,
                eta0,
                sweep,
            } => {
                let eta = eta0 + dir.signum() * f * sweep;
                [
                    center[0] + radius * eta.cos(),
                    center[1] + radius * eta.sin(),
                ]
            }
        }
    }

    /// Signed path error (m): cross-track distance for a line (positive right of
    /// the course), `r − c` for an arc (positive outside).
    pub fn path_error(&self, p: [f64; 2]) -> f64 {
        match *self {
            Segment::Line { p0, chi, .. } => {
                -chi.sin() * (p[0] - p0[0]) + chi.cos() * (p[1] - p0[1])
            }
            Segment::Arc { center, radius, .. } => {
                ((p[0] - center[0]).powi(2) + (p[1] - center[1]).powi(2)).sqrt() - radius
            }
        }
    }
}

/// Tracks progress along the active sector and switches sectors (the discrete
/// part of the hybrid closed loop).
#[derive(Clone, Debug)]
pub struct Progress {
    /// Index of the active sector.
    pub index: usize,
    /// Swept angle on an arc (rad), along-track distance on a line (m).
    pub done: f64,
    last_eta: Option<f64>,
}

impl Default for Progress {
    fn default() -> Self {
        Self::new()
    }
}

impl Progress {
    /// At the start of the first sector.
    pub fn new() -> Self {
        Self {
            index: 0,
            done: 0.0,
            last_eta: None,
        }
    }

    /// Updates progress for position `p`; returns `true` when the sector changed.
    /// `finished()` tells whether the plan is complete.
    pub fn update(&mut self, plan: &FlightPlan, p: [f64; 2]) -> bool {
        let Some(sector) = plan.sectors.get(self.index) else {
            return false;
        };
        let complete = match sector.segment {
            Segment::Line {
                p0, chi, length, ..
            } => {
                self.done = chi.cos() * (p[0] - p0[0]) + chi.sin() * (p[1] - p0[1]);
                self.done >= length
            }
            Segment::Arc {
                center, dir, sweep, ..
            } => {
                let eta = (p[1] - center[1]).atan2(p[0] - center[0]);
                match self.last_eta {
                    None => self.done = 0.0,
                    Some(prev) => self.done += dir.signum() * wrap(eta - prev),
                }
                self.last_eta = Some(eta);
                self.done >= sweep
            }
        };
        if complete {
            self.index += 1;
            self.done = 0.0;
            self.last_eta = None;
            if let Some(next) = plan.sectors.get(self.index) {
                if let Segment::Arc { center, .. } = next.segment {
                    self.last_eta = Some((p[1] - center[1]).atan2(p[0] - center[0]));
                }
            }
        }
        complete
    }

    /// Whether every sector has been flown.
    pub fn finished(&self, plan: &FlightPlan) -> bool {
        self.index >= plan.sectors.len()
    }
}
