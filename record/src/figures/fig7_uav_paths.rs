//! Paper Fig. 7: the UAVs' paths from the go to the end of the run over the grid
//! (columns, the UGVs' guard points), each column switch (`C_k > 0`, DESIGN 2.4)
//! marked by a ring numbered k at the UAVs' mean position; the legend and what each
//! number means (leg k of the sweep plan: its column, heading and time) stand in a
//! panel beside the map, so that neither covers the data at any number of columns. As in the paper the view is the area
//! and its turn zones: the approach from the south and the departure are cut at its
//! edges.

use super::common::{self as c, Bounds};
use super::stream::FigureRecorder;
use super::style;
use cordon_core::model::Model;
use cordon_core::V2;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub const FILE: &str = "fig7_uav_paths.svg";

/// Draws one legend sample at a pixel of the panel.
type Glyph<'a> = dyn Fn(&DrawingArea<SVGBackend, Shift>, (i32, i32)) -> Result<(), String> + 'a;

/// Width of the panel beside the map that holds the legend and the switch list, px.
const PANEL_PX: u32 = 300;

pub fn svg(run: &FigureRecorder, model: &Model) -> Result<String, String> {
    let from = run.go.as_ref().or(run.last.as_ref()).ok_or("run.bin holds no tick")?;
    let go = run.go.as_ref().map(|g| g.t);
    let n = run.uav_paths.tracks.len();
    let paths: Vec<Vec<(f64, f64)>> = (0..n).map(|u| run.uav_paths.path(u)).collect();
    let switches = &run.switches;
    let mut b = Bounds::empty();
    b.add_rect(&model.partition.area);
    switches.iter().for_each(|s| b.add(s.0));
    let b = b.pad(model.scenario.uav.turn_margin.max(model.scenario.uav.footprint_width) + 250.0);
    let paths: Vec<Vec<Vec<(f64, f64)>>> = paths.iter().map(|p| c::clip(p, b)).collect();
    let sweep = match (go, switches.last()) {
        (Some(g), Some(s)) => format!(", sweep {g:.0} s to {:.0} s", s.2),
        (Some(g), None) => format!(", go at {g:.0} s"),
        _ => ", no go".to_string(),
    };
    let legs = &model.switching.columns;
    c::render(900 + PANEL_PX, 1000, |root| {
        let title = format!("Fig. 7 - UAV paths, column by column{sweep}{}", c::cut(run));
        let area = c::titled(root, &title)?;
        let (w, _) = area.dim_in_pixel();
        let (map, panel) = area.split_horizontally(w.saturating_sub(PANEL_PX));
        let mut chart = c::map_chart(&map, b)?;
        c::draw_columns(&mut chart, &model.partition.columns, true)?;
        let inside = |p: &V2| p.x >= b.x0 && p.x <= b.x1 && p.y >= b.y0 && p.y <= b.y1;
        let ugvs: Vec<V2> = from.ugvs.iter().copied().filter(inside).collect();
        c::draw_guards(&mut chart, &model.partition.guard_points, style::GUARD, "guard points")?;
        c::draw_dots(&mut chart, &ugvs, 2, style::UGV, "UGVs")?;
        for (u, p) in paths.iter().enumerate() {
            let m = style::UAV_PATHS[u % style::UAV_PATHS.len()];
            let (col, leg) = (m.color, m.legend());
            chart
                .draw_series(p.iter().map(|part| PathElement::new(part.clone(), col.stroke_width(2))))
                .map_err(c::pe)?
                .label(format!("UAV {u}"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], leg.stroke_width(2)));
        }
        // Each switch a numbered ring; what the numbers mean is listed beside the map.
        let col = style::SWITCH.color;
        chart
            .draw_series(switches.iter().map(|(p, _, _)| Circle::new(c::pt(*p), 10, WHITE.filled())))
            .map_err(c::pe)?;
        chart
            .draw_series(switches.iter().map(|(p, _, _)| Circle::new(c::pt(*p), 10, col.stroke_width(2))))
            .map_err(c::pe)?;
        let centred = c::label_font().pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .draw_series(switches.iter().map(|(p, k, _)| Text::new(k.to_string(), c::pt(*p), centred.clone())))
            .map_err(c::pe)?;
        // The legend in the panel, off the map.
        let font = c::label_font().pos(Pos::new(HPos::Left, VPos::Center));
        let mut y = 30;
        let mut entry = |glyph: &Glyph, label: &str| -> Result<(), String> {
            glyph(&panel, (16, y))?;
            panel.draw(&Text::new(label.to_string(), (36, y), font.clone())).map_err(c::pe)?;
            y += 22;
            Ok(())
        };
        let guard = style::GUARD.legend();
        entry(
            &|a, (x, y)| {
                a.draw(&(EmptyElement::at((x, y)) + Polygon::new(c::star(7.0), guard.filled()))).map_err(c::pe)
            },
            "guard points",
        )?;
        let ugv = style::UGV.legend();
        entry(&|a, p| a.draw(&Circle::new(p, 2, ugv.filled())).map_err(c::pe), "UGVs")?;
        for u in 0..n {
            let l = style::UAV_PATHS[u % style::UAV_PATHS.len()].legend();
            entry(
                &|a, (x, y)| a.draw(&PathElement::new(vec![(x - 8, y), (x + 8, y)], l.stroke_width(2))).map_err(c::pe),
                &format!("UAV {u}"),
            )?;
        }
        let ring = style::SWITCH.legend();
        entry(
            &|a, p| a.draw(&Circle::new(p, 8, ring.stroke_width(2))).map_err(c::pe),
            "switch k: C_k > 0 (mean UAV position)",
        )?;
        let mut lines = vec!["k: leg of the sweep plan, its column".to_string()];
        for (_, k, t) in switches {
            let what = legs
                .get((*k as usize).wrapping_sub(1))
                .map_or(String::new(), |l| format!("column {} {}ward", l.column, l.heading.name()));
            lines.push(format!("{k}: {what}, t = {t:.0} s"));
        }
        let font = c::label_font().pos(Pos::new(HPos::Left, VPos::Top));
        let (_, ph) = panel.dim_in_pixel();
        let (top, step) = (y + 20, 17);
        let room = (ph as i32 - top) / step;
        let shown = lines.len().min(room.max(1) as usize);
        for (i, line) in lines.iter().take(shown).enumerate() {
            let text = if i + 1 == shown && shown < lines.len() {
                format!("... and {} more (summary.json)", lines.len() - shown + 1)
            } else {
                line.clone()
            };
            panel.draw(&Text::new(text, (8, top + step * i as i32), font.clone())).map_err(c::pe)?;
        }
        Ok(())
    })
}
