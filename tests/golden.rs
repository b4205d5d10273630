//! Regression images: every preset in `graphs/` rendered on the default scene at 128²
//! and compared with its reference in `tests/golden/`. References are written only when
//! `INKGRAPH_UPDATE_GOLDEN=1`; on a mismatch the actual image and an amplified
//! difference go to `target/golden-failures/<name>-actual.png` and `<name>-diff.png`.

mod common;

use std::path::{Path, PathBuf};

/// Frame side: small enough for lavapipe (12 presets render in well under a second),
/// large enough that outlines, hatching and the paper grain are all resolved.
const SIZE: u32 = 128;

/// Mean absolute error bound, per 8-bit channel over the whole image. The same machine
/// renders bit-identical frames; another driver or CPU (LLVM's rounding and FMA, another
/// GPU's rasterizer) may move values by a unit or two and flip single edge pixels. A
/// mean under 1/255 allows that, yet fails any change of a curve, a colour or a
/// parameter default that moves the whole image by one level or more.
const MEAN_LIMIT: f64 = 1.0 / 255.0;

/// 99th-percentile bound: at most 1% of the channel values may differ by 8/255 or more,
/// which is the budget for silhouette and stroke pixels that flip between drivers (the
/// outlines and hatching cover about 10% of a frame; a fraction of their edge pixels
/// may flip). A misplaced line, stroke set or shadow moves far more than 1% of values.
const P99_LIMIT: f64 = 8.0 / 255.0;

fn failures_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("the target directory")
        .join("golden-failures")
}

/// Mean and 99th percentile of the absolute channel differences, in [0, 1].
fn compare(actual: &image::RgbImage, expected: &image::RgbImage) -> (f64, f64) {
    let mut diffs: Vec<u8> = actual
        .as_raw()
        .iter()
        .zip(expected.as_raw())
        .map(|(a, b)| a.abs_diff(*b))
        .collect();
    let mean = diffs.iter().map(|d| f64::from(*d)).sum::<f64>() / diffs.len() as f64 / 255.0;
    diffs.sort_unstable();
    let p99 = f64::from(diffs[(diffs.len() * 99) / 100]) / 255.0;
    (mean, p99)
}

#[test]
fn every_preset_matches_its_reference_image() {
    let update = std::env::var("INKGRAPH_UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    let mut renderer = common::renderer(inkgraph::defaults::model());
    let mut problems = Vec::new();
    for file in common::preset_files() {
        let name = file
            .file_stem()
            .expect("stem")
            .to_string_lossy()
            .to_string();
        let graph = inkgraph::graph::load_file(&file, inkgraph::nodes::registry())
            .unwrap_or_else(|e| panic!("{e}"));
        let frame = renderer
            .render(&graph, SIZE, SIZE)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            frame.image.pixels.iter().flatten().all(|v| v.is_finite()),
            "{name}: NaN or Inf in the output"
        );
        let actual = frame.image.to_rgb8();
        let reference = common::root().join(format!("tests/golden/{name}.png"));
        if update {
            std::fs::create_dir_all(reference.parent().expect("dir")).expect("tests/golden");
            actual.save(&reference).expect("write reference");
            continue;
        }
        let Ok(expected) = image::open(&reference).map(|i| i.to_rgb8()) else {
            problems.push(format!(
                "{name}: no reference {} (run INKGRAPH_UPDATE_GOLDEN=1 cargo test --test golden)",
                reference.display()
            ));
            continue;
        };
        let (mean, p99) = compare(&actual, &expected);
        println!(
            "{name}: mean {:.3}/255, p99 {:.0}/255",
            mean * 255.0,
            p99 * 255.0
        );
        if expected.dimensions() != actual.dimensions() || mean >= MEAN_LIMIT || p99 >= P99_LIMIT {
            let dir = failures_dir();
            std::fs::create_dir_all(&dir).expect("target/golden-failures");
            actual
                .save(dir.join(format!("{name}-actual.png")))
                .expect("write actual");
            let diff = image::RgbImage::from_fn(SIZE, SIZE, |x, y| {
                let (a, b) = (actual.get_pixel(x, y), expected.get_pixel(x, y));
                // Amplified ×4 so one-level differences are visible.
                image::Rgb(std::array::from_fn(|c| {
                    a[c].abs_diff(b[c]).saturating_mul(4)
                }))
            });
            diff.save(dir.join(format!("{name}-diff.png")))
                .expect("write diff");
            problems.push(format!(
                "{name}: mean {:.2}/255 (limit {:.0}), p99 {:.0}/255 (limit {:.0}); see {}",
                mean * 255.0,
                MEAN_LIMIT * 255.0,
                p99 * 255.0,
                P99_LIMIT * 255.0,
                dir.display()
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
