//! `vkcrystal bench --sweep`: frame time against tessellation level and resolution, and the
//! triangle count against camera distance, written as a CSV and a PNG plot.

use crate::core::options::Shading;
use crate::core::params::CrystalParams;
use crate::core::properties::Value;
use crate::error::Error;
use crate::host::headless::HeadlessOptions;
use crate::tools::bench::{median, Variant, WARMUP_FRAMES};
use crate::vk::Device;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// One measured configuration.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// Which sweep: "tessellation", "resolution" or "distance".
    pub sweep: &'static str,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The `tessellation` property (the highest level).
    pub tessellation: u32,
    /// The camera distance.
    pub camera_distance: f32,
    /// Median ms per crystal frame.
    pub crystal_ms: f64,
    /// Median ms per flat frame.
    pub flat_ms: f64,
    /// Primitives after clipping, if measured.
    pub primitives: Option<u64>,
    /// Fragment-shader invocations, if measured.
    pub fragments: Option<u64>,
}

fn measure(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &HeadlessOptions,
    frames: u32,
    sweep: &'static str,
) -> Result<SweepPoint, Error> {
    let mut crystal = Variant::new(device, options, Shading::Crystal, "sweep crystal")?;
    let mut flat = Variant::new(device, options, Shading::Flat, "sweep flat")?;
    for i in 0..(WARMUP_FRAMES + frames) {
        crystal.frame(params, options, i >= WARMUP_FRAMES)?;
        flat.frame(params, options, i >= WARMUP_FRAMES)?;
    }
    let stats = crystal.statistics(params, options)?;
    let point = SweepPoint {
        sweep,
        width: options.width,
        height: options.height,
        tessellation: params.tessellation,
        camera_distance: params.camera_distance,
        crystal_ms: median(crystal.wall.clone()),
        flat_ms: median(flat.wall.clone()),
        primitives: stats.map(|s| s.primitives),
        fragments: stats.map(|s| s.fragment_invocations),
    };
    log::info!("{point:?}");
    Ok(point)
}

/// Runs the three sweeps: tessellation 1 to the device limit at the given size, four sizes up
/// to 1920x1080, and five camera distances.
pub fn run(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &HeadlessOptions,
    frames: u32,
) -> Result<Vec<SweepPoint>, Error> {
    run_with_progress(device, params, options, frames, |_, _| {})
}

/// [`run`], calling `progress(points done, points in all)` after each point.
pub fn run_with_progress(
    device: &Arc<Device>,
    params: &CrystalParams,
    options: &HeadlessOptions,
    frames: u32,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<SweepPoint>, Error> {
    let limit = device.info().max_tessellation_level.max(1);
    let mut levels = vec![1];
    while *levels.last().unwrap() < limit {
        levels.push((levels.last().unwrap() * 2).min(limit));
    }
    let sizes = [(640, 360), (960, 540), (1280, 720), (1920, 1080)];
    let distances = [1.8, 2.5, 4.6, 8.0, 16.0];
    let total = levels.len() + sizes.len() + distances.len();
    let mut points = Vec::new();
    let mut push = |point: SweepPoint, points: &mut Vec<SweepPoint>| {
        points.push(point);
        progress(points.len(), total);
    };
    for level in levels {
        let mut p = params.clone();
        p.tessellation = level;
        push(
            measure(device, &p, options, frames, "tessellation")?,
            &mut points,
        );
    }
    for (w, h) in sizes {
        let o = HeadlessOptions {
            width: w,
            height: h,
            ..*options
        };
        push(
            measure(device, params, &o, frames, "resolution")?,
            &mut points,
        );
    }
    for d in distances {
        let mut p = params.clone();
        p.apply("camera_distance", &Value::Number(d))?;
        push(
            measure(device, &p, options, frames, "distance")?,
            &mut points,
        );
    }
    Ok(points)
}

/// The points as CSV.
pub fn to_csv(points: &[SweepPoint]) -> String {
    let mut out = String::from(
        "sweep,width,height,tessellation,camera_distance,crystal_ms,flat_ms,primitives,fragments\n",
    );
    for p in points {
        out.push_str(&format!(
            "{},{},{},{},{},{:.3},{:.3},{},{}\n",
            p.sweep,
            p.width,
            p.height,
            p.tessellation,
            p.camera_distance,
            p.crystal_ms,
            p.flat_ms,
            p.primitives.map(|v| v.to_string()).unwrap_or_default(),
            p.fragments.map(|v| v.to_string()).unwrap_or_default(),
        ));
    }
    out
}

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Unsupported(format!("plotting failed: {e}"))
}

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// One measured series: a line with a dot at each point, and a legend entry if named.
fn draw_line(
    chart: &mut Chart<'_, '_>,
    data: Vec<(f64, f64)>,
    color: RGBColor,
    name: Option<&str>,
) -> Result<(), Error> {
    let series = chart
        .draw_series(LineSeries::new(data.clone(), color.stroke_width(2)))
        .map_err(plot_err)?;
    if let Some(name) = name {
        series
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color));
    }
    chart
        .draw_series(
            data.iter()
                .map(|&(x, y)| Circle::new((x, y), 3, color.filled())),
        )
        .map_err(plot_err)?;
    Ok(())
}

/// One panel: its caption, axes from 0 to a little beyond the largest values, and their labels.
fn panel<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    caption: &str,
    (x_max, x_desc): (f64, &str),
    (y_max, y_desc): (f64, &str),
) -> Result<Chart<'a, 'b>, Error> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(0.0..x_max * 1.05, 0.0..y_max)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

/// The crystal's and the flat baseline's ms per frame against `x`, with their legend.
fn draw_crystal_and_flat<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    points: &[&SweepPoint],
    x: impl Fn(&SweepPoint) -> f64,
    legend: SeriesLabelPosition,
) -> Result<(), Error> {
    let crystal = points.iter().map(|p| (x(p), p.crystal_ms)).collect();
    draw_line(chart, crystal, RED, Some("crystal"))?;
    let flat = points.iter().map(|p| (x(p), p.flat_ms)).collect();
    draw_line(chart, flat, BLUE, Some("flat"))?;
    chart
        .configure_series_labels()
        .position(legend)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// The largest ms per frame of either variant.
fn max_ms(points: &[&SweepPoint]) -> f64 {
    points
        .iter()
        .map(|p| p.crystal_ms.max(p.flat_ms))
        .fold(1.0, f64::max)
}

/// Draws the three sweeps side by side into a PNG.
pub fn plot(points: &[SweepPoint], title: &str, path: &Path) -> Result<(), Error> {
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    );
    let (w, h) = (1500u32, 480u32);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(title, ("sans-serif", 22)).map_err(plot_err)?;
        let panels = root.split_evenly((1, 3));
        let select = |s: &str| points.iter().filter(|p| p.sweep == s).collect::<Vec<_>>();

        // Tessellation level.
        let tess = select("tessellation");
        let max_level = tess.iter().map(|p| p.tessellation).max().unwrap_or(64) as f64;
        let mut chart = panel(
            &panels[0],
            "ms per frame vs tessellation cap",
            (max_level, "tessellation"),
            (max_ms(&tess) * 1.1, "ms"),
        )?;
        draw_crystal_and_flat(
            &mut chart,
            &tess,
            |p| p.tessellation as f64,
            SeriesLabelPosition::MiddleRight,
        )?;

        // Resolution, with the pixel-proportional line through the smallest size.
        let res = select("resolution");
        let mpx = |p: &SweepPoint| p.width as f64 * p.height as f64 / 1e6;
        let max_x = res.iter().map(|p| mpx(p)).fold(0.1, f64::max);
        let mut chart = panel(
            &panels[1],
            "ms per frame vs pixels",
            (max_x, "megapixels"),
            (max_ms(&res) * 1.2, "ms"),
        )?;
        if let Some(first) = res.first() {
            let slope = first.crystal_ms / mpx(first);
            chart
                .draw_series(LineSeries::new(
                    vec![(0.0, 0.0), (max_x, slope * max_x)],
                    BLACK.mix(0.4).stroke_width(1),
                ))
                .map_err(plot_err)?
                .label("proportional to pixels")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.4)));
        }
        draw_crystal_and_flat(&mut chart, &res, mpx, SeriesLabelPosition::UpperLeft)?;

        // Triangles against camera distance (zoom).
        let dist = select("distance");
        let max_k = dist
            .iter()
            .filter_map(|p| p.primitives)
            .map(|v| v as f64 / 1e3)
            .fold(1.0, f64::max);
        let max_d = dist
            .iter()
            .map(|p| p.camera_distance as f64)
            .fold(1.0, f64::max);
        let mut chart = panel(
            &panels[2],
            "triangles drawn vs camera distance",
            (max_d, "camera distance (radii)"),
            (max_k * 1.2, "thousand triangles"),
        )?;
        let data: Vec<(f64, f64)> = dist
            .iter()
            .filter_map(|p| {
                p.primitives
                    .map(|v| (p.camera_distance as f64, v as f64 / 1e3))
            })
            .collect();
        draw_line(&mut chart, data, GREEN, None)?;
        root.present().map_err(plot_err)?;
    }
    let rgba = image::DynamicImage::ImageRgb8(
        image::RgbImage::from_raw(w, h, buffer).expect("plot buffer"),
    )
    .to_rgba8();
    let spec = crate::host::output::ImageSpec::for_path(path, None, None, false)?;
    crate::host::output::save_image(path, crate::host::output::Pixels::Srgb8(&rgba), &spec)
}
