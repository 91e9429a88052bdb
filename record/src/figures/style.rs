//! Colours, fonts and the SVG class markers of the figures.
//!
//! plotters' SVG backend writes no ids or classes, so every kind of drawn element gets a
//! colour of its own ([`Mark::color`]); after rendering, [`tag`] gives each SVG element of
//! that stroke or fill colour the attribute `class="<mark class>"` (and the dash pattern
//! of dashed marks). Legend samples use [`Mark::legend`], one unit off in blue, and are
//! tagged `legend-<class>`: counting `class="guard"` counts guard markers, never the
//! legend's sample. No text, axis or mesh line uses a mark colour.

use plotters::style::RGBColor;

/// A kind of figure element: its colour, its class, its dash pattern.
#[derive(Debug, Clone, Copy)]
pub struct Mark {
    pub class: &'static str,
    pub color: RGBColor,
    /// SVG `stroke-dasharray`, if dashed.
    pub dash: Option<&'static str>,
}

impl Mark {
    /// The legend sample's colour (indistinguishable to the eye).
    pub fn legend(&self) -> RGBColor {
        let RGBColor(r, g, b) = self.color;
        RGBColor(r, g, if b == 255 { 254 } else { b + 1 })
    }
}

const fn mark(class: &'static str, r: u8, g: u8, b: u8) -> Mark {
    Mark { class, color: RGBColor(r, g, b), dash: None }
}

pub const UGV: Mark = mark("ugv", 20, 60, 160);
pub const UGV_TRAIL: Mark = mark("ugv-trail", 150, 170, 210);
pub const GUARD: Mark = mark("guard", 200, 30, 30);
pub const ASSIGNMENT: Mark = Mark { class: "assignment", color: RGBColor(40, 160, 60), dash: Some("3 3") };
pub const RAY: Mark = mark("sensor-ray", 90, 90, 90);
pub const COLUMN: Mark = mark("column", 236, 240, 246);
pub const COLUMN_ALT: Mark = mark("column", 250, 244, 228);
pub const COLUMN_EDGE: Mark = mark("column-edge", 120, 120, 130);
pub const MIN_DISTANCE: Mark = mark("min-distance", 30, 90, 180);
pub const PROTECTED: Mark = Mark { class: "protected-radius", color: RGBColor(200, 40, 40), dash: Some("8 4") };
pub const SENSING: Mark = Mark { class: "sensing-zone", color: RGBColor(230, 140, 20), dash: Some("8 4") };
pub const GO: Mark = Mark { class: "go", color: RGBColor(100, 40, 150), dash: Some("2 4") };
pub const PHI_G: Mark = mark("phi-g", 20, 110, 190);
pub const THRESHOLD: Mark = Mark { class: "threshold", color: RGBColor(190, 30, 50), dash: Some("8 4") };
pub const UAV_PATHS: [Mark; 6] = [
    mark("uav-path", 214, 39, 40),
    mark("uav-path", 31, 119, 180),
    mark("uav-path", 44, 160, 44),
    mark("uav-path", 255, 127, 14),
    mark("uav-path", 148, 103, 189),
    mark("uav-path", 23, 190, 207),
];
pub const SWITCH: Mark = mark("switch", 0, 0, 0);
pub const COVERED: Mark = mark("covered", 200, 230, 200);
pub const UNCOVERED: Mark = mark("uncovered", 220, 20, 60);
pub const TRACK: Mark = mark("target-track", 150, 30, 150);
pub const TARGET_START: Mark = mark("target-start", 170, 40, 170);
pub const DETECTION: Mark = mark("detection", 255, 140, 0);
pub const BAR: Mark = mark("coverage-bar", 60, 140, 80);

/// Every mark, for [`tag`].
pub const ALL: &[Mark] = &[
    UGV,
    UGV_TRAIL,
    GUARD,
    ASSIGNMENT,
    RAY,
    COLUMN,
    COLUMN_ALT,
    COLUMN_EDGE,
    MIN_DISTANCE,
    PROTECTED,
    SENSING,
    GO,
    PHI_G,
    THRESHOLD,
    UAV_PATHS[0],
    UAV_PATHS[1],
    UAV_PATHS[2],
    UAV_PATHS[3],
    UAV_PATHS[4],
    UAV_PATHS[5],
    SWITCH,
    COVERED,
    UNCOVERED,
    TRACK,
    TARGET_START,
    DETECTION,
    BAR,
];

/// Text colour (never a mark colour).
pub const INK: RGBColor = RGBColor(25, 25, 25);
pub const FONT: &str = "sans-serif";
pub const TITLE_PX: u32 = 22;
pub const DESC_PX: u32 = 17;
pub const LABEL_PX: u32 = 14;

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Add the class markers (see the module docs) to plotters' SVG output, where every
/// element is on its own line. Only shape elements are tagged (never `<text>`).
pub fn tag(svg: &str) -> String {
    let keys: Vec<(String, String, Option<&str>)> = ALL
        .iter()
        .flat_map(|m| {
            [(hex(m.color), m.class.to_string(), m.dash), (hex(m.legend()), format!("legend-{}", m.class), m.dash)]
        })
        .collect();
    let mut out = String::with_capacity(svg.len() + svg.len() / 8);
    for line in svg.split_inclusive('\n') {
        let shape = ["<circle", "<line", "<polyline", "<polygon", "<rect"].iter().find(|t| line.starts_with(**t));
        let hit = shape.and_then(|t| {
            keys.iter()
                .find(|(h, _, _)| line.contains(&format!("stroke=\"{h}\"")) || line.contains(&format!("fill=\"{h}\"")))
                .map(|k| (t, k))
        });
        match hit {
            Some((t, (_, class, dash))) => {
                out.push_str(t);
                out.push_str(&format!(" class=\"{class}\""));
                if let Some(d) = dash {
                    out.push_str(&format!(" stroke-dasharray=\"{d}\""));
                }
                out.push_str(&line[t.len()..]);
            }
            None => out.push_str(line),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_unique_and_legends_differ() {
        let mut seen = std::collections::HashSet::new();
        for m in ALL {
            assert!(seen.insert(hex(m.color)), "{} reused", m.class);
            assert!(seen.insert(hex(m.legend())), "{} legend reused", m.class);
        }
        assert!(!seen.contains(&hex(INK)));
    }

    #[test]
    fn tagging_adds_class_and_dash() {
        let s = "<svg>\n<line opacity=\"1\" stroke=\"#28A03C\" x1=\"0\"/>\n<text fill=\"#28A03C\">a</text>\n";
        let t = tag(s);
        assert!(t.contains("<line class=\"assignment\" stroke-dasharray=\"3 3\" opacity"), "{t}");
        assert!(t.contains("<text fill"));
    }
}
