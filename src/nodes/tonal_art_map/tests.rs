//! The tonal art map's properties from issue #33, on the CPU: nesting, tone, Webb's
//! thresholds and determinism, at the defaults the `tam` node ships with (nesting and
//! tone also with a stroke image).

use std::sync::OnceLock;

use super::construct::quantized;
use super::*;

/// The default map, built once for every test here.
fn default_map() -> &'static TonalArtMap {
    static MAP: OnceLock<TonalArtMap> = OnceLock::new();
    MAP.get_or_init(|| generate(&TamParams::default()).expect("the defaults are valid"))
}

fn mean(bytes: &[u8]) -> f64 {
    bytes.iter().map(|&b| b as f64).sum::<f64>() / (255.0 * bytes.len() as f64)
}

/// FNV-1a over every ink and threshold byte: a hash whose value is fixed by its
/// definition, unlike std's hashers.
fn fingerprint(map: &TonalArtMap) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    let images = (0..map.tones()).flat_map(|t| (0..map.levels()).map(move |l| map.ink(t, l)));
    for byte in images
        .chain((0..map.levels()).map(|l| map.threshold(l)))
        .flatten()
    {
        hash = (hash ^ *byte as u64).wrapping_mul(0x0100_0000_01b3);
    }
    hash
}

#[test]
fn darker_tones_keep_every_texel_of_lighter_ones() {
    let map = default_map();
    for l in 0..map.levels() {
        for t in 1..map.tones() {
            let lighter = map.ink(t - 1, l);
            let darker = map.ink(t, l);
            let lost = lighter.iter().zip(darker).filter(|(a, b)| b < a).count();
            assert_eq!(
                lost,
                0,
                "tone {t} level {l} is lighter than tone {} at {lost} texels",
                t - 1
            );
        }
    }
}

/// The default map, and one drawn with a stroke image, built once: the properties hold
/// for either stroke.
fn maps() -> [&'static TonalArtMap; 2] {
    static MAP: OnceLock<TonalArtMap> = OnceLock::new();
    let imaged = MAP.get_or_init(|| {
        // 16 × 4: dark along the middle rows, lighter at the edges, fading at both ends.
        let darkness = (0..4)
            .flat_map(|y| {
                (0..16).map(move |x| {
                    let end = (2.0 * x as f32 / 15.0 - 1.0).abs().powi(4);
                    (1.0 - end) * if y == 1 || y == 2 { 1.0 } else { 0.5 }
                })
            })
            .collect();
        let stroke = StrokeImage::new(16, 4, darkness).expect("the image has ink");
        let params = TamParams {
            stroke: Some(std::sync::Arc::new(stroke)),
            ..TamParams::default()
        };
        generate(&params).expect("a stroke image's map")
    });
    [default_map(), imaged]
}

#[test]
fn every_stroke_is_in_every_darker_tone_and_finer_level() {
    for map in maps() {
        nested(map);
    }
}

fn nested(map: &TonalArtMap) {
    let mut footprint = Vec::new();
    let mut strokes_per_level = vec![0usize; map.levels() as usize];
    for placed in map.strokes() {
        for l in placed.level..map.levels() {
            strokes_per_level[l as usize] += 1;
            placed
                .stroke
                .footprint(map.side(l), map.width(), map.stroke_image(), &mut footprint);
            for t in placed.tone..map.tones() {
                let ink = map.ink(t, l);
                let missing = footprint
                    .iter()
                    .filter(|&&(i, c)| ink[i as usize] < quantized(c))
                    .count();
                assert_eq!(
                    missing, 0,
                    "a stroke of tone {} level {} misses {missing} texels in tone {t} level {l}",
                    placed.tone, placed.level
                );
            }
        }
    }
    // Finer levels hold their coarser levels' strokes and more of their own.
    assert!(
        strokes_per_level.windows(2).all(|w| w[0] < w[1]),
        "strokes per level {strokes_per_level:?}"
    );
}

#[test]
fn each_tone_is_its_target_on_every_level() {
    for map in maps() {
        on_target(map);
    }
}

fn on_target(map: &TonalArtMap) {
    for t in 0..map.tones() {
        let means: Vec<f64> = (0..map.levels()).map(|l| mean(map.ink(t, l))).collect();
        let target = map.target(t) as f64;
        for (l, m) in means.iter().enumerate() {
            assert!(
                (m - target).abs() <= 0.02,
                "tone {t} level {l}: mean ink {m:.4}, target {target:.4}"
            );
            if t > 0 {
                let lighter = mean(map.ink(t - 1, l as u32));
                assert!(
                    *m > lighter,
                    "tone {t} level {l}: {m:.4} not darker than {lighter:.4}"
                );
            }
        }
        let spread = means.iter().cloned().fold(f64::MIN, f64::max)
            - means.iter().cloned().fold(f64::MAX, f64::min);
        assert!(
            spread <= 0.03,
            "tone {t}: means over levels {means:?} spread {spread:.4}"
        );
    }
}

#[test]
fn thresholds_order_the_texels_as_the_tones_ink_them() {
    let map = default_map();
    for l in 0..map.levels() {
        let threshold = map.threshold(l);
        // Each tone's inked texels are those of the lowest thresholds.
        for t in 0..map.tones() {
            let ink = map.ink(t, l);
            let inked = |c: u8| c >= 128;
            let highest_inked = ink
                .iter()
                .zip(threshold)
                .filter(|(&c, _)| inked(c))
                .map(|(_, &h)| h)
                .max();
            let lowest_blank = ink
                .iter()
                .zip(threshold)
                .filter(|(&c, _)| !inked(c))
                .map(|(_, &h)| h)
                .min();
            if let (Some(highest), Some(lowest)) = (highest_inked, lowest_blank) {
                assert!(highest <= lowest, "level {l} tone {t}: an inked texel's threshold {highest} above a blank one's {lowest}");
            }
        }
        // Webb's point: the share of texels whose threshold is passed follows the tone,
        // so a threshold renders the tones between the images too.
        let darkest = map
            .ink(map.tones() - 1, l)
            .iter()
            .filter(|&&c| c >= 128)
            .count() as f32
            / threshold.len() as f32;
        for step in 1..20 {
            let tone = step as f32 * 0.05;
            if tone > darkest {
                break;
            }
            let share = threshold.iter().filter(|&&h| h <= quantized(tone)).count() as f32
                / threshold.len() as f32;
            assert!(
                (share - tone).abs() <= 0.02,
                "level {l}: {share:.4} of texels inked at tone {tone:.2}"
            );
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_others() {
    let map = default_map();
    assert_eq!(
        fingerprint(map),
        GOLDEN,
        "the default map changed: if on purpose, update GOLDEN"
    );
    let again = generate(&TamParams::default()).expect("valid");
    assert_eq!(&again, map);
    let other = generate(&TamParams {
        seed: 2,
        ..TamParams::default()
    })
    .expect("valid");
    assert_ne!(fingerprint(&other), fingerprint(map));
}

/// FNV-1a of the default map's bytes (seed 1, 6 tones, 256², 4 levels).
const GOLDEN: u64 = 4978171281657695946;

#[test]
fn parameters_no_map_can_have_are_errors_that_say_why() {
    let size = generate(&TamParams {
        size: 200,
        ..TamParams::default()
    })
    .unwrap_err();
    assert_eq!(size, TamError::Size(200));
    assert!(size.to_string().contains("power of two"), "{size}");
    let levels = generate(&TamParams {
        levels: 7,
        ..TamParams::default()
    })
    .unwrap_err();
    assert!(
        levels.to_string().contains("coarsest level of 4 texels"),
        "{levels}"
    );
    let wide = generate(&TamParams {
        width: 9.0,
        ..TamParams::default()
    })
    .unwrap_err();
    assert!(
        matches!(wide, TamError::Levels { coarsest: 32, .. }),
        "{wide}"
    );
    let length = generate(&TamParams {
        length: 0.0,
        ..TamParams::default()
    })
    .unwrap_err();
    assert!(length.to_string().starts_with("length is 0"), "{length}");
}

#[test]
fn the_atlas_holds_every_image_where_the_shader_reads_it() {
    let map = generate(&TamParams {
        size: 64,
        levels: 3,
        ..TamParams::default()
    })
    .expect("valid");
    let atlas = map.atlas();
    let size = map.side(map.levels() - 1);
    assert!(
        atlas.width <= 4 * size && atlas.height <= 4 * size,
        "{}×{} for 7 blocks of {size}×{}",
        atlas.width,
        atlas.height,
        2 * size
    );
    for block in 0..=map.tones() {
        let (column, row) = (block % atlas.columns, block / atlas.columns);
        for m in 0..map.levels() {
            // The shader's rule: level m at y = 2·size·(1 − 2^−m) within its block.
            let y0 = row * 2 * size + 2 * size - ((2 * size) >> m);
            let level = map.levels() - 1 - m;
            let side = map.side(level);
            let image = if block < map.tones() {
                map.ink(block, level)
            } else {
                map.threshold(level)
            };
            for y in 0..side {
                let start = ((y0 + y) * atlas.width + column * size) as usize;
                assert_eq!(
                    &atlas.bytes[start..start + side as usize],
                    &image[(y * side) as usize..((y + 1) * side) as usize],
                    "block {block} level {level} row {y}"
                );
            }
        }
    }
}

#[test]
fn a_stroke_image_without_ink_or_pixels_is_refused() {
    let blank = StrokeImage::new(8, 2, vec![0.0; 16]).expect_err("no ink");
    assert!(blank.contains("no ink"), "{blank}");
    let empty = StrokeImage::new(0, 2, Vec::new()).expect_err("no pixels");
    assert!(empty.contains("no pixels"), "{empty}");
    let map = generate(&TamParams {
        stroke: Some(std::sync::Arc::new(
            StrokeImage::new(1, 1, vec![1.0]).expect("ink"),
        )),
        ..TamParams::default()
    })
    .expect("a one-pixel stroke is a solid bar");
    assert_ne!(fingerprint(&map), fingerprint(default_map()));
}
