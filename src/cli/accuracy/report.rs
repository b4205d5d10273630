//! The results of `bench --accuracy` ([`super::run`]) as files and text:
//! accuracy.csv (a row per knob value), accuracy.md (the table, also printed),
//! accuracy.png (error against time per knob, with the Pareto front), and the cheapest
//! value of each knob under `--budget-flip`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{bail, Context};

use super::{AccuracyArgs, Row};
use crate::cli::output::write_atomic;

/// Writes accuracy.csv, accuracy.md and accuracy.png to the output folder, prints the
/// table (and the cheapest values under `--budget-flip`).
pub(super) fn write_results(
    args: &AccuracyArgs,
    rows: &[Row],
    adapter: &str,
    size_text: &str,
    frames: usize,
) -> anyhow::Result<()> {
    let csv = csv(rows, adapter, size_text, frames);
    write_atomic(&args.out.join("accuracy.csv"), csv.as_bytes())?;
    let md = markdown(rows, adapter, size_text, frames);
    write_atomic(&args.out.join("accuracy.md"), md.as_bytes())?;
    plot(rows, &args.out.join("accuracy.png"))?;
    print!("{md}");
    if let Some(budget) = args.budget_flip {
        println!("\n{}", cheapest_under(rows, budget));
    }
    eprintln!(
        "wrote accuracy.csv, accuracy.md and accuracy.png to {}",
        args.out.display()
    );
    Ok(())
}

const COLUMNS: &str = "knob,value,frame_ms,frame_p90_ms,knob_ms,knob_p90_ms,knob_timer,flip_mean,flip_p99,psnr_db,region,region_flip,own_flip,own_region_flip,adapter,size,frames";

fn csv(rows: &[Row], adapter: &str, size: &str, frames: usize) -> String {
    let mut out = format!("{COLUMNS}\n");
    let adapter = adapter.replace('"', "'");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{:.3},{:.3},{:.3},{:.3},{},{:.5},{:.5},{:.2},{},{:.5},{:.5},{:.5},\"{adapter}\",{size},{frames}",
            r.knob,
            r.value,
            r.frame_ms,
            r.frame_p90_ms,
            r.knob_ms,
            r.knob_p90_ms,
            if r.gpu_timed { "gpu" } else { "wall" },
            r.flip_mean,
            r.flip_p99,
            r.psnr_db,
            r.region,
            r.region_flip,
            r.own_flip,
            r.own_region_flip
        );
    }
    out
}

/// Indices of `rows` on the Pareto front of (knob_ms, flip_mean): no other row is both
/// faster and more accurate.
fn pareto(rows: &[&Row]) -> Vec<usize> {
    (0..rows.len())
        .filter(|&i| {
            !rows.iter().enumerate().any(|(j, o)| {
                j != i
                    && o.knob_ms <= rows[i].knob_ms
                    && o.flip_mean <= rows[i].flip_mean
                    && (o.knob_ms < rows[i].knob_ms || o.flip_mean < rows[i].flip_mean)
            })
        })
        .collect()
}

fn markdown(rows: &[Row], adapter: &str, size: &str, frames: usize) -> String {
    let mut out = format!(
        "Accuracy against time on {adapter}, {size}, median (p90) of {frames} frames; error \
         against the reference (supersample 4, largest shadow map, PCF 5×5, reversed-Z). \
         `pass ms`: GPU time of the passes the knob touches (`*`: wall time, no timestamps). \
         FLIP: the LDR port in src/cli/flip.rs. `own`: mean FLIP against the knob's own \
         reference (only this knob at its best; FXAA's: supersample 4), whole image and in the \
         knob's region. `front`: on the knob's Pareto front of pass time and FLIP mean.\n\n\
         | knob | value | frame ms | pass ms | FLIP mean | FLIP p99 | PSNR dB | region | FLIP in region | own | own in region | front |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let mut knobs: Vec<&str> = rows.iter().map(|r| r.knob).collect();
    knobs.dedup();
    for knob in knobs {
        let of: Vec<&Row> = rows.iter().filter(|r| r.knob == knob).collect();
        let front = pareto(&of);
        for (i, r) in of.iter().enumerate() {
            let _ = writeln!(
                out,
                "| {} | {} | {:.2} ({:.2}) | {:.2}{} ({:.2}) | {:.4} | {:.4} | {:.2} | {} | {:.4} | {:.4} | {:.4} | {} |",
                r.knob,
                r.value,
                r.frame_ms,
                r.frame_p90_ms,
                r.knob_ms,
                if r.gpu_timed { "" } else { "*" },
                r.knob_p90_ms,
                r.flip_mean,
                r.flip_p99,
                r.psnr_db,
                r.region,
                r.region_flip,
                r.own_flip,
                r.own_region_flip,
                if front.contains(&i) { "yes" } else { "" }
            );
        }
    }
    out
}

/// The cheapest value of each knob (by the time of the passes it touches: less noisy
/// than whole frames) whose mean FLIP is at most `budget`.
fn cheapest_under(rows: &[Row], budget: f64) -> String {
    let mut out = format!("cheapest settings with mean FLIP <= {budget}:\n");
    let mut knobs: Vec<&str> = rows.iter().map(|r| r.knob).collect();
    knobs.dedup();
    for knob in knobs {
        let best = rows
            .iter()
            .filter(|r| r.knob == knob && r.flip_mean <= budget)
            .min_by(|a, b| a.knob_ms.total_cmp(&b.knob_ms));
        let _ = match best {
            Some(r) => writeln!(
                out,
                "  {knob} = {}: {:.2} ms in its passes ({:.2} ms a frame), FLIP {:.4}",
                r.value, r.knob_ms, r.frame_ms, r.flip_mean
            ),
            None => writeln!(out, "  {knob}: no value stays under {budget}"),
        };
    }
    out
}

/// Colours of the knobs' panels.
const PALETTE: [(u8, u8, u8); 5] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
];

/// accuracy.png: one panel per knob (titled with its name), pass time (x, ms) against
/// mean FLIP (y), each axis from 0 to the panel's largest value with labelled ticks;
/// values joined in sweep order and labelled, the Pareto front drawn thick and black.
/// Text is drawn with egui's Ubuntu Light through plotters' ab_glyph (no system fonts).
fn plot(rows: &[Row], path: &Path) -> anyhow::Result<()> {
    use plotters::prelude::*;
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        // The bytes are a valid TrueType font; a failure would only lose the labels.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
    let mut knobs: Vec<&str> = rows.iter().map(|r| r.knob).collect();
    knobs.dedup();
    if knobs.is_empty() {
        bail!("nothing was measured");
    }
    let (panel_w, panel_h) = (340u32, 300u32);
    let mut buffer = vec![0u8; (panel_w * knobs.len() as u32 * panel_h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (panel_w * knobs.len() as u32, panel_h))
            .into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let panels = root.split_evenly((1, knobs.len()));
        for (i, (knob, area)) in knobs.iter().zip(panels.iter()).enumerate() {
            let of: Vec<&Row> = rows.iter().filter(|r| r.knob == *knob).collect();
            let x_max = of.iter().map(|r| r.knob_ms).fold(0.0, f64::max) * 1.1 + 1e-6;
            let y_max = of.iter().map(|r| r.flip_mean).fold(0.0, f64::max) * 1.1 + 1e-6;
            let area = area.margin(8, 8, 8, 8);
            let mut chart = ChartBuilder::on(&area)
                .caption(*knob, ("sans-serif", 18))
                .x_label_area_size(34)
                .y_label_area_size(52)
                .build_cartesian_2d(0.0..x_max, 0.0..y_max)
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("pass ms")
                .y_desc("FLIP mean")
                .x_labels(4)
                .y_labels(5)
                .y_label_formatter(&|v| format!("{v:.3}"))
                .x_label_formatter(&|v| {
                    if x_max < 10.0 {
                        format!("{v:.1}")
                    } else {
                        format!("{v:.0}")
                    }
                })
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            let (c0, c1, c2) = PALETTE[i % PALETTE.len()];
            let color = RGBColor(c0, c1, c2);
            chart
                .draw_series(LineSeries::new(
                    of.iter().map(|r| (r.knob_ms, r.flip_mean)),
                    color.stroke_width(1),
                ))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            let mut front: Vec<(f64, f64)> = pareto(&of)
                .into_iter()
                .map(|j| (of[j].knob_ms, of[j].flip_mean))
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            chart
                .draw_series(LineSeries::new(front, BLACK.stroke_width(3)))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            // Each value: a dot, its name beside it (up and right, clear of the dot).
            chart
                .draw_series(of.iter().map(|r| {
                    EmptyElement::at((r.knob_ms, r.flip_mean))
                        + Circle::new((0, 0), 5, color.filled())
                        + Text::new(
                            r.value.clone(),
                            (7, -16),
                            ("sans-serif", 12).into_font().color(&BLACK),
                        )
                }))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        }
        root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    let width = panel_w * knobs.len() as u32;
    let image = image::RgbImage::from_raw(width, panel_h, buffer).context("plot buffer")?;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("encoding accuracy.png")?;
    write_atomic(path, &png)
}
