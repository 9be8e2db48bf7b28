//! Top-down SVG pictures of a scenario and, optionally, of a run's event log: fixtures,
//! items, the robot's footprint at the start and the end, the path it drove, and where
//! a blind motion hit something — labelled with ids.

use crate::events::Event;
use crate::profile::Profile;
use crate::scenario::Scenario;
use crate::world::ItemShape;
use skillhost_robot::{Isometry, Point, Real, math};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Pixels per metre.
const SCALE: Real = 100.0;
/// Margin around the floor [px].
const MARGIN: Real = 40.0;

struct Canvas {
    height: Real,
    svg: String,
}

impl Canvas {
    fn x(&self, x: Real) -> Real {
        MARGIN + x * SCALE
    }
    fn y(&self, y: Real) -> Real {
        MARGIN + self.height - y * SCALE
    }

    fn polygon(&mut self, pose: &Isometry, w: Real, d: Real, style: &str) {
        let pts: Vec<String> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|(sx, sy)| {
                let p = pose * Point::new(sx * w / 2.0, sy * d / 2.0, 0.0);
                format!("{:.1},{:.1}", self.x(p.x), self.y(p.y))
            })
            .collect();
        let _ = writeln!(self.svg, r#"<polygon points="{}" {style}/>"#, pts.join(" "));
    }

    fn label(&mut self, x: Real, y: Real, text: &str, size: Real, style: &str) {
        let _ = writeln!(
            self.svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="{size}" text-anchor="middle" dominant-baseline="middle" font-family="sans-serif" {style}>{}</text>"#,
            self.x(x),
            self.y(y),
            escape(text)
        );
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn fixture_fill(kind: &str) -> &'static str {
    match kind {
        "shelf" | "warehouse" => "#c9b38f",
        "workstation" => "#9fc5e8",
        "feeder" => "#b6d7a8",
        "station" => "#d5a6bd",
        _ => "#cccccc",
    }
}

/// Renders `scenario` as SVG. With events from a run, also draws the driven path,
/// start and end footprints of the robot, collisions, and items where they were left.
pub fn render(scenario: &Scenario, events: &[Event]) -> String {
    let [fw, fh] = scenario.world.floor;
    let mut c = Canvas {
        height: fh * SCALE,
        svg: String::new(),
    };
    let (width, height) = (fw * SCALE + 2.0 * MARGIN, fh * SCALE + 2.0 * MARGIN);
    let _ = writeln!(
        c.svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}">"#
    );
    let _ = writeln!(
        c.svg,
        r#"<rect x="0" y="0" width="{width:.0}" height="{height:.0}" fill="white"/>"#
    );
    let _ = writeln!(
        c.svg,
        r##"<rect x="{MARGIN}" y="{MARGIN}" width="{:.0}" height="{:.0}" fill="#f4f4f4" stroke="#999"/>"##,
        fw * SCALE,
        fh * SCALE
    );
    for i in 0..=(fw as usize) {
        let x = c.x(i as Real);
        let _ = writeln!(
            c.svg,
            r##"<line x1="{x:.1}" y1="{MARGIN}" x2="{x:.1}" y2="{:.1}" stroke="#e0e0e0"/>"##,
            MARGIN + fh * SCALE
        );
    }
    for j in 0..=(fh as usize) {
        let y = c.y(j as Real);
        let _ = writeln!(
            c.svg,
            r##"<line x1="{MARGIN}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e0e0e0"/>"##,
            MARGIN + fw * SCALE
        );
    }
    for f in &scenario.world.fixtures {
        c.polygon(
            &f.pose,
            f.size.x,
            f.size.y,
            &format!(r##"fill="{}" stroke="#555""##, fixture_fill(&f.kind)),
        );
        // The front edge, where robots approach.
        let a = f.pose * Point::new(-f.size.x / 2.0, -f.size.y / 2.0, 0.0);
        let b = f.pose * Point::new(f.size.x / 2.0, -f.size.y / 2.0, 0.0);
        let _ = writeln!(
            c.svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#333" stroke-width="3"/>"##,
            c.x(a.x),
            c.y(a.y),
            c.x(b.x),
            c.y(b.y)
        );
        let t = f.pose.translation;
        c.label(
            t.x,
            t.y - f.size.y / 2.0 - 0.12,
            &f.id,
            13.0,
            r#"font-weight="bold""#,
        );
    }
    // Items, moved to where the run left them.
    let mut at: BTreeMap<String, [Real; 3]> = scenario
        .world
        .items
        .iter()
        .map(|i| {
            (
                i.id.clone(),
                [
                    i.pose.translation.x,
                    i.pose.translation.y,
                    i.pose.translation.z,
                ],
            )
        })
        .collect();
    let mut removed: Vec<String> = Vec::new();
    let mut pressed: Vec<String> = Vec::new();
    let (mut start, mut end, mut profile) = (None, None, None);
    let mut path: Vec<[Real; 2]> = Vec::new();
    let mut hits: Vec<([Real; 3], String)> = Vec::new();
    let mut clock = 0.0;
    for e in events {
        match e {
            Event::Start {
                profile: p, base, ..
            } => {
                profile = Profile::shipped(p).ok();
                start = Some(*base);
                end = Some(*base);
                path.push([base[0], base[1]]);
            }
            Event::Drive {
                path: p,
                arrived,
                t,
                ..
            } => {
                path.extend(p.iter().skip(1));
                end = Some(*arrived);
                clock = *t;
            }
            Event::Release {
                item, at: pos, t, ..
            } => {
                at.insert(item.clone(), *pos);
                clock = *t;
            }
            Event::Collision { with, tool, t } => {
                hits.push((*tool, with.clone()));
                clock = *t;
            }
            Event::Disturbance { what, t } => {
                if let Some(id) = what.split_whitespace().next()
                    && (what.contains("removed") || what.contains("taken out"))
                {
                    removed.push(id.to_string());
                }
                clock = *t;
            }
            Event::Arm { t, .. }
            | Event::Guarded { t, .. }
            | Event::Gripper { t, .. }
            | Event::Detect { t, .. }
            | Event::Pour { t, .. }
            | Event::Host { t, .. } => clock = *t,
            Event::Button { t, machine, .. } => {
                pressed.push(machine.clone());
                clock = *t;
            }
        }
    }
    // Push buttons: green once pressed in the run.
    for f in &scenario.world.fixtures {
        if let Some(b) = &f.button {
            let p = f.pose * Point::new(b.top.x, b.top.y, 0.0);
            let fill = if pressed.contains(&f.id) {
                "#2a2"
            } else {
                "#c22"
            };
            let _ = writeln!(
                c.svg,
                r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="{fill}" stroke="#333"/>"##,
                c.x(p.x),
                c.y(p.y),
                (b.radius * SCALE).max(3.0)
            );
        }
    }
    for item in &scenario.world.items {
        let p = at[&item.id];
        let pose = Isometry::new(
            skillhost_robot::Vector::new(p[0], p[1], 0.0),
            skillhost_robot::Vector::z() * math::yaw(&item.pose),
        );
        let opacity = if removed.contains(&item.id) {
            r#" opacity="0.3""#
        } else {
            ""
        };
        match item.shape {
            ItemShape::Cylinder => {
                let _ = writeln!(
                    c.svg,
                    r##"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="#ffe599" stroke="#7f6000"{opacity}/>"##,
                    c.x(p[0]),
                    c.y(p[1]),
                    item.size.x / 2.0 * SCALE
                );
            }
            _ => {
                let fill = if item.full { "#f6b26b" } else { "#ffffff" };
                c.polygon(
                    &pose,
                    item.size.x,
                    item.size.y,
                    &format!(r##"fill="{fill}" stroke="#783f04"{opacity}"##),
                );
            }
        }
        c.label(p[0], p[1], &item.id, 9.0, "");
    }
    if path.len() > 1 {
        let pts: Vec<String> = path
            .iter()
            .map(|p| format!("{:.1},{:.1}", c.x(p[0]), c.y(p[1])))
            .collect();
        let _ = writeln!(
            c.svg,
            r##"<polyline points="{}" fill="none" stroke="#1155cc" stroke-width="2" stroke-dasharray="6 3"/>"##,
            pts.join(" ")
        );
    }
    if let Some(p) = &profile {
        let [l, w] = p.base.footprint;
        for (pose, style) in [
            (
                start,
                r##"fill="none" stroke="#1155cc" stroke-dasharray="4 2""##,
            ),
            (
                end,
                r##"fill="#1155cc" fill-opacity="0.25" stroke="#1155cc""##,
            ),
        ] {
            if let Some([x, y, yaw]) = pose {
                let iso = math::planar(x, y, yaw);
                c.polygon(&iso, l, w, style);
                let tip = iso * Point::new(l / 2.0, 0.0, 0.0);
                let _ = writeln!(
                    c.svg,
                    r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#1155cc" stroke-width="2"/>"##,
                    c.x(x),
                    c.y(y),
                    c.x(tip.x),
                    c.y(tip.y)
                );
            }
        }
        if let Some([x, y, _]) = end {
            c.label(x, y, &p.name, 10.0, r##"fill="#0b2e66""##);
        }
    }
    for (p, with) in &hits {
        let (x, y) = (c.x(p[0]), c.y(p[1]));
        let _ = writeln!(
            c.svg,
            r##"<path d="M{:.1},{:.1} l12,12 m0,-12 l-12,12" stroke="#cc0000" stroke-width="3"/>"##,
            x - 6.0,
            y - 6.0
        );
        c.label(
            p[0],
            p[1] + 0.15,
            &format!("collision with {with}"),
            10.0,
            r##"fill="#cc0000""##,
        );
    }
    let title = match &profile {
        Some(p) => format!("{} — {} — {:.1} s simulated", scenario.name, p.name, clock),
        None => scenario.name.clone(),
    };
    let _ = writeln!(
        c.svg,
        r#"<text x="{MARGIN}" y="24" font-size="16" font-family="sans-serif">{}</text>"#,
        escape(&title)
    );
    c.svg.push_str("</svg>\n");
    c.svg
}
