//! Drawing a plot with plotters, into an SVG string or a PNG buffer: the
//! title, each panel's charts and legend, curves cut into their finite
//! stretches and thinned to a bounded number of points.
//!
//! Every text drawn goes through `plain` first, so the SVG is well-formed
//! XML whatever the model's names.

use super::axes::{scale, time_axes, Axis, TimeAxis};
use super::{
    plot_size, Panel, PlotError, PlotFormat, PlotOptions, COLOURS, FAMILY, LEGEND_CHARS,
    LEGEND_ROW, MAX_POINTS, TITLE_HEIGHT,
};
use crate::sim::window::{clip, Window};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::io::Write;

fn colour(i: usize) -> RGBColor {
    let (r, g, b) = COLOURS[i % COLOURS.len()];
    RGBColor(r, g, b)
}

/// The finite stretches of a curve inside `window`, scaled, each reduced
/// to at most about [`MAX_POINTS`] points by keeping the min and max of
/// each bucket.
fn segments(points: &[(f64, f64)], window: Window, x: &Axis, y: &Axis) -> Vec<Vec<(f64, f64)>> {
    let clipped = clip(points, window);
    let scaled = clipped
        .iter()
        .map(|&(t, v)| (scale(t, x.exp), scale(v, y.exp)));
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (t, v) in scaled {
        if t.is_finite() && v.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push((t, v));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    for run in &mut runs {
        if run.len() > MAX_POINTS {
            let bucket = run.len().div_ceil(MAX_POINTS / 2);
            let mut kept = Vec::with_capacity(MAX_POINTS + 2);
            for chunk in run.chunks(bucket) {
                let by_y = |a: &&(f64, f64), b: &&(f64, f64)| a.1.total_cmp(&b.1);
                let lo = chunk.iter().enumerate().min_by(|a, b| by_y(&a.1, &b.1));
                let hi = chunk.iter().enumerate().max_by(|a, b| by_y(&a.1, &b.1));
                if let (Some((i, &p)), Some((j, &q))) = (lo, hi) {
                    kept.extend(if i <= j { [p, q] } else { [q, p] });
                }
            }
            *run = kept;
        }
    }
    runs
}

/// `text` with every control character replaced by U+FFFD: XML 1.0 allows
/// no C0 control but tab and line breaks, and a line break has no place in
/// a label either.
pub(super) fn plain(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { '\u{fffd}' } else { c })
        .collect()
}

pub(super) fn render(
    format: PlotFormat,
    options: &PlotOptions,
    mut panels: Vec<Panel>,
    times: impl Iterator<Item = f64>,
    out: &mut dyn Write,
) -> Result<(), PlotError> {
    if !crate::raster::register_fonts() {
        return Err(PlotError::Font);
    }
    if panels.is_empty() {
        panels.push(Panel {
            names: Vec::new(),
            quantity: None,
            unit: None,
            curves: Vec::new(),
        });
    }
    for panel in &mut panels {
        panel.names = panel.names.iter().map(|n| plain(n)).collect();
        panel.unit = panel.unit.as_deref().map(plain);
    }
    let x = time_axes(options, &panels, times);
    let size = plot_size(panels.len());
    let title = plain(&options.title);
    match format {
        PlotFormat::Svg => {
            let mut text = String::new();
            let area = SVGBackend::with_string(&mut text, size).into_drawing_area();
            draw(area, &title, &panels, &x).map_err(PlotError::Backend)?;
            Ok(out.write_all(text.as_bytes())?)
        }
        PlotFormat::Png => {
            let (w, h) = size;
            let mut pixels = vec![255u8; 3 * w as usize * h as usize];
            let area = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
            draw(area, &title, &panels, &x).map_err(PlotError::Backend)?;
            let png = crate::raster::encode_png(&pixels, w, h).map_err(PlotError::Backend)?;
            Ok(out.write_all(&png)?)
        }
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    x: &[TimeAxis],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (top, body) = root.split_vertically(TITLE_HEIGHT);
    let title: String = title.chars().take(120).collect();
    let centre = Pos::new(HPos::Center, VPos::Center);
    let style = TextStyle::from((FAMILY, 24).into_font()).pos(centre);
    let (w, _) = top.dim_in_pixel();
    let at = (w as i32 / 2, TITLE_HEIGHT as i32 / 2);
    top.draw_text(&title, &style, at).map_err(err)?;

    // One layout for all panels, so that their plotting areas line up: the
    // y tick labels and the legend (right) get the room the widest needs.
    let font = TextStyle::from((FAMILY, 14).into_font());
    let width = |s: &str| {
        root.estimate_text_size(s, &font)
            .map_or(8 * s.len() as u32, |d| d.0)
    };
    let whole = x.last().map_or(Window { lo: 0.0, hi: 1.0 }, |t| t.window);
    let y_axes: Vec<Axis> = panels.iter().map(|p| p.y_axis(whole)).collect();
    let ticks = y_axes.iter().flat_map(|y| {
        let ticks = [y.lo, y.hi, 0.5 * (y.lo + y.hi), 0.9 * y.lo + 0.1 * y.hi];
        ticks.map(|v| y.tick(v))
    });
    let layout = Layout {
        y_labels: ticks.map(|t| width(&t)).max().unwrap_or(0) + 45,
        legend: panels
            .iter()
            .flat_map(|p| {
                p.curves
                    .iter()
                    .map(|c| width(&truncate(&c.label, LEGEND_CHARS)))
            })
            .max()
            .map_or(120, |w| (w + 60).clamp(120, 360)),
        font: &font,
    };
    let areas = body.split_evenly((panels.len(), 1));
    for ((area, panel), y) in areas.iter().zip(panels).zip(&y_axes) {
        draw_panel(area, panel, x, y, &layout).map_err(err)?;
    }
    root.present().map_err(err)
}

/// Widths shared by all panels of a plot, and the label font.
struct Layout<'a> {
    y_labels: u32,
    legend: u32,
    font: &'a TextStyle<'a>,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x: &[TimeAxis],
    y: &Axis,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let (plot_area, legend) = area.split_horizontally(w.saturating_sub(layout.legend));
    // The zoomed chart, when there is one, takes the larger share.
    let charts = match x {
        [_, _] => {
            let (pw, _) = plot_area.dim_in_pixel();
            let (left, right) = plot_area.split_horizontally(pw * 11 / 20);
            vec![left, right]
        }
        _ => vec![plot_area],
    };
    for (chart_area, time) in charts.iter().zip(x) {
        draw_chart(chart_area, panel, time, y, layout)?;
    }
    draw_legend(&legend, panel, h, layout)
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    time: &TimeAxis,
    y: &Axis,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let x = &time.axis;
    let mut chart = ChartBuilder::on(area)
        .margin_top(15)
        .margin_bottom(5)
        .margin_left(10)
        .margin_right(10)
        .x_label_area_size(45)
        .y_label_area_size(layout.y_labels)
        .build_cartesian_2d(x.lo..x.hi, y.lo..y.hi)?;
    let x_fmt = |v: &f64| x.tick(*v);
    let y_fmt = |v: &f64| y.tick(*v);
    let (chart_width, _) = area.dim_in_pixel();
    chart
        .configure_mesh()
        .x_desc(x.desc.as_str())
        .y_desc(y.desc.as_str())
        .x_labels(if chart_width < 600 { 6 } else { 10 })
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(layout.font.clone())
        .axis_desc_style((FAMILY, 16))
        .max_light_lines(4)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()?;

    let mut drawn = false;
    for curve in &panel.curves {
        let style = colour(curve.colour).stroke_width(2);
        for seg in segments(&curve.points, time.window, x, y) {
            drawn = true;
            if seg.len() == 1 {
                let dot = Circle::new(seg[0], 3, colour(curve.colour).filled());
                chart.draw_series(std::iter::once(dot))?;
            } else if curve.dashed {
                chart.draw_series(DashedLineSeries::new(seg, 8, 5, style))?;
            } else {
                chart.draw_series(LineSeries::new(seg, style))?;
            }
        }
    }
    if !drawn {
        let style = layout.font.pos(Pos::new(HPos::Center, VPos::Center));
        let centre = (0.5 * (x.lo + x.hi), 0.5 * (y.lo + y.hi));
        chart.draw_series(std::iter::once(Text::new("no data", centre, style)))?;
    }
    Ok(())
}

/// Legend rows; what does not fit is summarised on the last row.
fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    panel: &Panel,
    h: u32,
    layout: &Layout,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let labels: Vec<String> = panel
        .curves
        .iter()
        .map(|c| truncate(&c.label, LEGEND_CHARS))
        .collect();
    let top = 15;
    let fits = ((h as i32 - top - 50) / LEGEND_ROW).max(1) as usize;
    let shown = if labels.len() > fits {
        fits - 1
    } else {
        labels.len()
    };
    let rows = shown + usize::from(shown < labels.len());
    if rows > 0 {
        let bottom = top + 8 + LEGEND_ROW * rows as i32;
        let frame = [(2, top), (layout.legend as i32 - 10, bottom)];
        legend.draw(&Rectangle::new(frame, RGBColor(180, 180, 180)))?;
    }
    let text = layout.font.pos(Pos::new(HPos::Left, VPos::Center));
    for (i, (label, curve)) in labels.iter().zip(&panel.curves).take(shown).enumerate() {
        let yy = top + 14 + LEGEND_ROW * i as i32;
        let swatch = colour(curve.colour).stroke_width(3);
        if curve.dashed {
            for x in [10, 20, 30] {
                legend.draw(&PathElement::new(vec![(x, yy), (x + 5, yy)], swatch))?;
            }
        } else {
            legend.draw(&PathElement::new(vec![(10, yy), (34, yy)], swatch))?;
        }
        legend.draw_text(label, &text, (42, yy))?;
    }
    if shown < labels.len() {
        let yy = top + 14 + LEGEND_ROW * shown as i32;
        let more = format!("… {} more", labels.len() - shown);
        legend.draw_text(&more, &text, (42, yy))?;
    }
    Ok(())
}

/// `s` cut to at most `max` characters, with an ellipsis when cut.
pub(super) fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        s.chars()
            .take(max - 1)
            .chain(std::iter::once('…'))
            .collect()
    }
}
